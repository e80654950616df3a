"""Running many routing trials: one picklable trial function mapped over tasks, locally or on Ray.

A :class:`TrialTask` names one trial (design hash, cable, seed, strategy, robot, noise). A
*trial function* is a top-level picklable callable ``trial_fn(task) -> TrialRecord`` (e.g. a
``functools.partial`` of a module-level function over a frozen settings dataclass holding
what all trials share: the design file, the slot count, the scorer settings). It runs in a
worker process: it builds its own MuJoCo state and must not rely on the parent's.

:func:`run_benchmark` maps it over the tasks with a standard executor, never a scheduler of
its own: ``"local"`` is a :class:`concurrent.futures.ProcessPoolExecutor` whose workers are
*spawned* (no MuJoCo / EGL state is forked), fed so that at most ``workers`` trials are in
flight (a dead worker then names its trials); ``"ray"`` submits the same function as
``ray.remote`` tasks to the cluster at ``RAY_ADDRESS``, or to a local Ray instance with
``workers`` CPUs (optional extra ``nailkit[ray]``). Either way the parent process writes each
finished trial at once, atomically, to ``OUT/trials/<task.file_name>``, stamped with the
task's :func:`trial_digest` (a digest of the exact configuration the trial runs, the code
revision and the MuJoCo version):

* resumable: a task whose JSON is there, readable, of the same task and the same digest is
  skipped; a record of another digest (a changed setting, code revision or engine) is run
  again (the run says how many), and a file that is unreadable (corrupt, truncated, empty, of
  another schema or another task) is run again with one warning line naming it;
* one benchmark at a time per folder: :func:`bench_folder` holds a lock on ``OUT`` for the
  run (a second run on it is refused), and :func:`pin_settings` keeps a folder's trials of one
  benchmark (its robot, strategies, slot count, design, ...) so its tables never mix two;
* an interrupt (SIGINT, SIGTERM) loses at most the trials in flight: the workers are stopped,
  a JSON being written is finished first, and no partial file is left
  (:class:`~nailkit.interrupts.Interrupted` is raised to the caller afterwards). Local
  workers ignore SIGINT (the parent stops them) and die with the parent, even a killed one;
* a trial function that raises becomes a recorded failure (reason "other", the exception
  and the end of its traceback as evidence), never a crashed benchmark; so does a trial
  whose worker process dies (a native crash: the local pool re-runs the trials that were in
  flight alone to find it; Ray reports the task);
* a progress bar (trials done / total, successes so far, ETA) is drawn on stderr when it is
  a terminal.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import dataclasses
import hashlib
import itertools
import json
import math
import multiprocessing
import os
import re
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nailkit.checks import Validated
from nailkit.errors import DesignError, InputFileError, MissingExtraError, NailkitError, SimulationError
from nailkit.files import atomic_write, json_safe, sweep_stale_files
from nailkit.interrupts import SIGNALS, deferred, handled
from nailkit.provenance import code_revision, package_version, process_provenance
from nailkit.planning.plan import STRATEGIES
from nailkit.routing.record import DesignRef, TrialRecord
from nailkit.routing.score import OTHER, ScoreSettings
from nailkit.routing_world.robots import ROBOTS

EXECUTORS = ("local", "ray")
TRIALS_FOLDER = "trials"
SETTINGS_FILE = "bench.json"
LOCK_FILE = ".bench.lock"
"""File in ``OUT`` locked (``flock``) while a benchmark runs there."""
PROVENANCE_KEY = "provenance"
"""Key of ``bench.json`` naming what ran the folder's last benchmark (not compared: not a setting)."""
CRASH_KIND = "exception"
"""``failure_detail["kind"]`` of a trial whose function raised."""
TRACEBACK_LINES = 12
"""Last lines of a crashed trial's traceback kept as evidence."""
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
_HASH = re.compile(r"^[0-9a-f]{12,}$")

TrialFn = Callable[["TrialTask"], TrialRecord]
ConfigFn = Callable[["TrialTask"], Mapping]
Log = Callable[[str], None]


@dataclass(frozen=True)
class TrialTask(Validated):
    """One benchmark trial: what the trial function runs and what its record is filed under."""

    design: DesignRef
    """The nail design (its ``sha256`` is required: it tells designs apart)."""
    cable: str
    """Cable catalogue name."""
    seed: int
    """Scenario seed (>= 0)."""
    strategy: str
    """One of :data:`STRATEGIES`."""
    robot: str
    """One of :data:`~nailkit.routing_world.robots.ROBOTS`."""
    noise: str
    """Depth-noise model ("none", "l515", ...)."""

    def validate(self) -> "TrialTask":
        if not (isinstance(self.design.sha256, str) and _HASH.match(self.design.sha256)):
            raise DesignError(
                "task design.sha256", self.design.sha256, "must be a lower-case hex digest (>= 12 digits)"
            )
        for attr in ("cable", "noise"):
            if not _NAME.match(str(getattr(self, attr))):
                raise DesignError(f"task {attr}", getattr(self, attr), "must be letters, digits, '.', '_' or '-'")
        if not (isinstance(self.seed, (int, np.integer)) and not isinstance(self.seed, bool) and self.seed >= 0):
            raise DesignError("task seed", self.seed, "must be an integer >= 0")
        if self.strategy not in STRATEGIES:
            raise DesignError("task strategy", self.strategy, f"must be one of {', '.join(STRATEGIES)}")
        if self.robot not in ROBOTS:
            raise DesignError("task robot", self.robot, f"must be one of {', '.join(ROBOTS)}")
        return self

    @property
    def key(self) -> tuple:
        """Which trial this is: design hash, cable, seed, strategy, robot, noise (whether a finished record of it
        is still valid is its :func:`trial_digest`)."""
        return (self.design.sha256, self.cable, int(self.seed), self.strategy, self.robot, self.noise)

    @property
    def file_name(self) -> str:
        """Stable JSON file name, e.g. ``usb-6mm_seed3_single-grasp_ur10_l515_5c358dd181d2.json``."""
        return (f"{self.cable}_seed{int(self.seed)}_{self.strategy}_{self.robot}_{self.noise}_"
                f"{self.design.sha256[:12]}.json")

    def matches(self, record: TrialRecord) -> bool:
        """True if ``record`` is this task's trial."""
        return record_key(record) == self.key


def record_key(record: TrialRecord) -> tuple:
    """The task key of a record (see :attr:`TrialTask.key`)."""
    return (record.design.sha256, record.cable, int(record.seed), record.strategy, record.robot, record.noise)


def task_of(record: TrialRecord) -> TrialTask:
    """The task whose trial ``record`` is."""
    return TrialTask(record.design, record.cable, int(record.seed), record.strategy, record.robot, record.noise)


def run_revision() -> dict:
    """What a trial's outcome depends on besides its configuration: the code revision
    (:func:`~nailkit.provenance.code_revision`) and the MuJoCo version."""
    return {"code": code_revision(), "mujoco": package_version("mujoco")}


def trial_digest(task: TrialTask, config: Mapping | None, revision: Mapping) -> str:
    """sha256 over the task's key, the whole configuration the trial runs (``config``: e.g.
    ``TrialConfig.to_dict()``, None if the trial function has none) and ``revision`` (:func:`run_revision`)."""
    payload = {"task": list(task.key), "config": None if config is None else json_safe(dict(config)),
               "revision": json_safe(dict(revision))}
    return hashlib.sha256(json.dumps(payload, sort_keys=True, allow_nan=False).encode()).hexdigest()


def make_tasks(design: DesignRef, cables: Sequence[str], seeds: Sequence[int], strategies: Sequence[str],
               robot: str, noise: str) -> list[TrialTask]:
    """Every (cable, seed, strategy) task, cable-major, validated."""
    return [
        TrialTask(design, c, int(s), st, robot, noise) for c in cables for s in seeds for st in strategies
    ]


# --- one trial, in a worker -------------------------------------------------------------------

def failure_record(task: TrialTask, exc: BaseException, wall_time_s: float = math.nan) -> TrialRecord:
    """The record of a trial whose function raised: reason "other", the exception as evidence.

    It holds no truth (empty centreline, slots and fixed end), so it cannot be re-scored.
    """
    lines = traceback.format_exception(type(exc), exc, exc.__traceback__)
    tail = "".join(lines).rstrip().splitlines()[-TRACEBACK_LINES:]
    message = str(exc) or type(exc).__name__
    return TrialRecord(
        seed=int(task.seed), cable=task.cable, cable_diameter_m=_catalogue_diameter_m(task.cable), design=task.design,
        robot=task.robot, strategy=task.strategy, noise=task.noise, success=False, failure_reason=OTHER,
        failure_detail={"kind": CRASH_KIND, "text": f"the trial function raised {type(exc).__name__}: {message}",
                        "evidence": {"exception": type(exc).__name__, "message": message, "traceback": tail}},
        failure_primitive=None, phase_trace=(), slots_routed=0, n_grasps=0,
        peak_squeeze_N=math.nan, peak_jaw_force_N=math.nan, peak_tension_N=math.nan,
        sim_time_s=0.0, wall_time_s=float(wall_time_s), per_slot=(), final_centreline_m=np.zeros((0, 3)),
        fixed_end_m=(), slots_truth=(), slot_floors_m=(), event=None, score_settings=ScoreSettings(),
    )


def _catalogue_diameter_m(cable: str) -> float:
    from nailkit.cables import load_cable
    from nailkit.units import mm_to_m

    try:
        return float(mm_to_m(load_cable(cable).diameter_mm))
    except NailkitError:
        return math.nan


def record_or_failure(trial_fn: TrialFn, task: TrialTask) -> TrialRecord:
    """``trial_fn(task)``, with an exception (or a record of another task) turned into a failure record."""
    start = time.perf_counter()
    try:
        record = trial_fn(task)
        if not isinstance(record, TrialRecord):
            raise TypeError(f"the trial function returned {type(record).__name__}, not a TrialRecord")
        if not task.matches(record):
            raise ValueError(f"the trial function returned the record of {record_key(record)} for task {task.key}")
        return record
    except Exception as exc:  # noqa: BLE001 -- any trial bug is a recorded failure
        return failure_record(task, exc, time.perf_counter() - start)


# --- the benchmark ----------------------------------------------------------------------------

@dataclass(frozen=True)
class BenchResult:
    """What :func:`run_benchmark` did."""

    records: tuple[TrialRecord, ...]
    """One record per task, in task order (the skipped ones read back from disk)."""
    ran: int
    """Trials run now."""
    skipped: int
    """Trials found finished in ``OUT/trials``."""
    stale: int = 0
    """Of those run now: finished records of another digest (configuration, code revision or engine)."""
    unusable: int = 0
    """Of those run now: files in their place that were not a readable record of their task."""

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.records)


def trials_dir(out_dir: str | Path) -> Path:
    return Path(out_dir) / TRIALS_FOLDER


def _folder_path(out_dir: str | Path) -> Path:
    if str(out_dir).strip() == "":
        raise InputFileError("benchmark folder: empty name (it would be the current folder)")
    return Path(out_dir)


def _make_folder(path: Path) -> Path:
    """``path`` as an existing folder (made with its parents); :class:`InputFileError` if it cannot be."""
    if path.exists() and not path.is_dir():
        raise InputFileError(f"{path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputFileError(f"{path}: cannot create the folder: {exc.strerror or exc}") from None
    return path


def prepare_folder(out_dir: str | Path) -> Path:
    """``OUT`` with its ``trials`` folder, made if needed; refuses an empty name (the current folder), a file,
    and a place where they cannot be made, with :class:`InputFileError`."""
    out = _make_folder(_folder_path(out_dir))
    _make_folder(trials_dir(out))
    return out


@contextlib.contextmanager
def bench_folder(out_dir: str | Path) -> Iterator[Path]:
    """``OUT`` (made if needed, as :func:`prepare_folder` checks it), locked for the block: a second benchmark on
    the same ``OUT`` (any process) is refused with :class:`InputFileError` instead of running the same trials twice."""
    import fcntl

    out = _make_folder(_folder_path(out_dir))
    path = out / LOCK_FILE
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
    except OSError as exc:
        raise InputFileError(f"{path}: cannot open the benchmark's lock: {exc.strerror or exc}") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputFileError(f"{out}: another benchmark is running in this folder; wait for it to end or use "
                                 "another output folder") from None
        except OSError as exc:
            raise InputFileError(f"{path}: cannot lock: {exc.strerror or exc}") from None
        yield out
    finally:
        os.close(fd)  # releases the lock


def _shown(value) -> str:
    return "null" if value is None else (repr(value) if isinstance(value, str) else json.dumps(value, sort_keys=True))


def pin_settings(out_dir: str | Path, settings: Mapping, provenance: Mapping | None = None) -> None:
    """Keep what every trial of ``OUT`` shares (robot, strategies, slot count, design, scorer settings, ...).

    The first call writes ``OUT/bench.json``; a later call with other settings raises
    :class:`InputFileError` naming the keys that differ and their stored values, so a folder
    never holds the trials of two benchmarks. ``settings`` must be JSON-ready. ``provenance``
    (what runs this benchmark, :func:`nailkit.provenance.provenance`) is stored under
    :data:`PROVENANCE_KEY`, replaced by each run and not compared.
    """
    if PROVENANCE_KEY in settings:
        raise DesignError("settings", PROVENANCE_KEY, "is not a setting (pass it as provenance)")
    out = _make_folder(_folder_path(out_dir))
    path = out / SETTINGS_FILE
    wanted = json.loads(json.dumps(json_safe(dict(settings)), sort_keys=True))
    stored = None
    if path.exists():
        try:
            stored = json.loads(path.read_bytes().decode("utf-8"))
        except (OSError, ValueError) as exc:
            raise InputFileError(f"{path}: unreadable benchmark settings ({exc})") from None
        if not isinstance(stored, dict):
            raise InputFileError(f"{path}: not benchmark settings (a JSON {type(stored).__name__}, expected an "
                                 "object); use another output folder")
        pinned = {k: v for k, v in stored.items() if k != PROVENANCE_KEY}
        if pinned != wanted:
            keys = sorted(k for k in set(pinned) | set(wanted) if pinned.get(k) != wanted.get(k))
            raise InputFileError(f"{path}: this folder holds a benchmark with other {', '.join(keys)} "
                                 f"({', '.join(f'{k}={_shown(pinned.get(k))}' for k in keys)}); "
                                 "use another output folder")
    values = {**wanted, **({} if provenance is None else {PROVENANCE_KEY: json_safe(dict(provenance))})}
    if stored is None or (provenance is not None and stored.get(PROVENANCE_KEY) != values[PROVENANCE_KEY]):
        atomic_write(path, json.dumps(values, indent=1, sort_keys=True) + "\n")


def read_trials(out_dir: str | Path) -> list[TrialRecord]:
    """Every trial record in ``OUT/trials`` (sorted by file name); unreadable files raise."""
    return [TrialRecord.read(p) for p in sorted(trials_dir(out_dir).glob("*.json")) if not p.name.startswith(".")]


KEPT, STALE, UNUSABLE, MISSING = "kept", "stale", "unusable", "missing"
"""What :func:`finished_record` found."""


def finished_record(path: Path, task: TrialTask, digest: str | None,
                    log: Log | None = None) -> tuple[TrialRecord | None, str]:
    """(record, :data:`KEPT`) if ``path`` holds ``task``'s record of ``digest``, else (None, why): :data:`MISSING`,
    :data:`STALE` (another digest) or :data:`UNUSABLE` (unreadable, or another task's: one line to ``log``)."""
    if not path.exists():
        return None, MISSING
    try:
        record = TrialRecord.read(path)
    except InputFileError as exc:
        if log is not None:
            log(f"warning: {exc}; running the trial again")
        return None, UNUSABLE
    if not task.matches(record):
        if log is not None:
            log(f"warning: {path}: holds the record of another trial {record_key(record)}; running the trial again")
        return None, UNUSABLE
    return (record, KEPT) if record.digest == digest else (None, STALE)


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def run_benchmark(
    tasks: Sequence[TrialTask],
    trial_fn: TrialFn,
    out_dir: str | Path,
    executor: str = "local",
    workers: int = 1,
    progress: bool = True,
    config_of: ConfigFn | None = None,
    log: Log | None = _stderr,
) -> BenchResult:
    """Run every task not yet finished in ``OUT/trials`` (see the module docstring); one record per task.

    ``workers``: processes of the local pool, or CPUs of a local Ray instance (a cluster at
    ``RAY_ADDRESS`` brings its own). ``progress``: draw the bar when stderr is a terminal.
    ``config_of(task)``: the whole configuration ``trial_fn`` runs for a task (a JSON-ready
    mapping), digested into each record (:func:`trial_digest`). ``log``: where the lines about
    unusable and stale records go (stderr; None: nowhere). Run it inside :func:`bench_folder`
    to keep other benchmarks out of ``OUT``.
    """
    if executor not in EXECUTORS:
        raise DesignError("executor", executor, f"must be one of {', '.join(EXECUTORS)}")
    if not (isinstance(workers, int) and workers >= 1):
        raise DesignError("workers", workers, "must be an integer >= 1")
    tasks = list(tasks)
    names = [t.file_name for t in tasks]
    if len(set(names)) != len(names):
        repeated = sorted({n for n in names if names.count(n) > 1})
        raise DesignError("tasks", repeated[:3], "each task must appear once")
    folder = trials_dir(prepare_folder(out_dir))
    sweep_stale_files(folder)  # temporary files of killed runs
    revision = run_revision()
    digests = {t.file_name: trial_digest(t, None if config_of is None else config_of(t), revision) for t in tasks}
    records: dict[str, TrialRecord] = {}
    found = {KEPT: 0, STALE: 0, UNUSABLE: 0, MISSING: 0}
    for task in tasks:
        record, status = finished_record(folder / task.file_name, task, digests[task.file_name], log)
        found[status] += 1
        if record is not None:
            records[task.file_name] = record
    if found[STALE] and log is not None:
        log(f"{found[STALE]} finished trial(s) in {folder} ran with another configuration, code revision or MuJoCo "
            "version: running them again")
    pending = [t for t in tasks if t.file_name not in records]
    skipped = len(records)
    bar = _progress_bar(len(tasks), skipped, sum(r.success for r in records.values()), progress)
    try:
        with running(trial_fn, pending, executor, workers) as finished:
            for task, record in finished:
                record = dataclasses.replace(record, digest=digests[task.file_name])
                with deferred():
                    record.write(folder / task.file_name)
                records[task.file_name] = record
                bar.update(record.success)
    finally:
        bar.close()
    return BenchResult(records=tuple(records[t.file_name] for t in tasks), ran=len(pending), skipped=skipped,
                       stale=found[STALE], unusable=found[UNUSABLE])


# --- executors --------------------------------------------------------------------------------

@contextlib.contextmanager
def running(trial_fn: TrialFn, tasks: Sequence[TrialTask], executor: str = "local",
            workers: int = 1) -> Iterator[Iterator[tuple[TrialTask, TrialRecord]]]:
    """The (task, ``trial_fn(task)``) pairs as they finish, on the ``executor``'s ``workers`` (module docstring);
    leaving the block (an interrupt, an error) stops the workers at once."""
    run = _run_local if executor == "local" else _run_ray
    with handled(), contextlib.closing(run(trial_fn, list(tasks), workers)) as finished:
        yield finished


class _PoolBroke(Exception):
    """A worker of the pool died; which tasks were in flight and which had not started."""

    def __init__(self, in_flight: list[TrialTask], not_started: list[TrialTask]):
        super().__init__(f"{len(in_flight)} trial(s) in flight")
        self.in_flight, self.not_started = in_flight, not_started


def worker_died(detail: str) -> SimulationError:
    """The error recorded for a trial whose worker process died (native crash or kill)."""
    return SimulationError(f"the trial's worker process died ({detail}): a crash in native code (MuJoCo, "
                           "rendering) or the process was killed")


def _run_local(trial_fn: TrialFn, tasks: list[TrialTask], workers: int) -> Iterator[tuple[TrialTask, TrialRecord]]:
    """Finished (task, record) pairs from spawned process pools, as they complete.

    If a worker dies, the trials that were in flight run again one at a time in a pool of
    their own; one whose worker dies again is a failure record (:func:`worker_died`).
    """
    queue = list(tasks)
    while queue:
        try:
            yield from _pool_run(trial_fn, queue, workers)
            return
        except _PoolBroke as broke:
            for task in broke.in_flight:
                try:
                    yield from _pool_run(trial_fn, [task], 1)
                except _PoolBroke:
                    yield task, failure_record(task, worker_died("twice, the second time running this trial alone"))
            queue = broke.not_started


PR_SET_PDEATHSIG = 1
"""Linux ``prctl`` option: the signal a process gets when its parent dies."""
PARENT_WATCH_S = 1.0
"""Where ``prctl`` is not available: how often a worker checks that its parent still runs, s."""


def _worker_start(parent_pid: int) -> None:
    """Initializer of a local pool's worker: SIGINT ignored and SIGTERM the default (the parent stops its workers;
    a terminal's Ctrl-C reaches only it), then unblocked (see :func:`_spawning`); and it dies with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, SIGNALS)
    watched = False
    if sys.platform.startswith("linux"):
        import ctypes

        with contextlib.suppress(OSError, AttributeError):
            watched = ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    if os.getppid() != parent_pid:  # the parent died before the death signal was set
        os._exit(1)
    if not watched:
        threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True).start()
    process_provenance()  # what this worker runs: the code as it starts (a commit during the run changes nothing)


def _watch_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(PARENT_WATCH_S)
    os._exit(1)


@contextlib.contextmanager
def _spawning() -> Iterator[None]:
    """SIGINT and SIGTERM blocked while the pool may start a worker: the worker starts with them blocked until
    :func:`_worker_start` sets its handlers (a signal meanwhile would run the handlers it imported)."""
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _pool_run(trial_fn: TrialFn, tasks: list[TrialTask], workers: int) -> Iterator[tuple[TrialTask, TrialRecord]]:
    """One process pool with at most ``workers`` trials in flight (so a broken pool knows which they were)."""
    pool = cf.ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=multiprocessing.get_context("spawn"),
                                  initializer=_worker_start, initargs=(os.getpid(),))
    todo = iter(tasks)
    running: dict[cf.Future, TrialTask] = {}
    unstarted: list[TrialTask] = []  # refused by a pool that broke meanwhile
    broken: list[TrialTask] = []

    def submit(task: TrialTask) -> None:
        try:
            with _spawning():
                running[pool.submit(record_or_failure, trial_fn, task)] = task
        except cf.process.BrokenProcessPool:
            unstarted.append(task)

    finished = False
    try:
        for task in itertools.islice(todo, workers):
            submit(task)
        while running:
            done, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
            for future in done:
                task = running.pop(future)
                if isinstance(future.exception(), cf.process.BrokenProcessPool):
                    broken.append(task)
                    continue
                yield task, future.result()
                if not (broken or unstarted):
                    following = next(todo, None)
                    if following is not None:
                        submit(following)
        if broken or unstarted:
            raise _PoolBroke(broken, unstarted + list(todo))
        finished = True
    finally:
        if not finished:
            _stop_pool(pool)
        pool.shutdown(wait=True, cancel_futures=True)


STOP_TIMEOUT_S = 30.0
"""Longest wait for a stopped pool's manager thread, s."""


def _stop_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers (their trials in flight are lost), then wait until the
    pool's manager thread is done with its queues (else their semaphores outlive the process: the resource
    tracker's "leaked semaphore objects" warning)."""
    manager = getattr(pool, "_executor_manager_thread", None)  # before shutdown, which forgets it
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        pool.shutdown(wait=False, cancel_futures=True)
        terminate()
    else:
        processes = list((getattr(pool, "_processes", None) or {}).values())  # before shutdown, which forgets them
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            with contextlib.suppress(Exception):
                process.terminate()
    if manager is not None:
        manager.join(STOP_TIMEOUT_S)


def _import_ray():
    try:
        import ray
    except ImportError:
        raise MissingExtraError("the Ray executor", "ray", "ray") from None
    return ray


def _run_ray(trial_fn: TrialFn, tasks: list[TrialTask], workers: int) -> Iterator[tuple[TrialTask, TrialRecord]]:
    """Finished (task, record) pairs from ``ray.remote`` tasks, as they complete.

    Joins the cluster at ``RAY_ADDRESS`` if set, else starts a local instance with
    ``workers`` CPUs whose workers import from this process's ``sys.path`` (as the local pool's do).
    """
    ray = _import_ray()
    if not tasks:
        return
    started = not ray.is_initialized()
    if started:
        address = os.environ.get("RAY_ADDRESS") or None
        local = {} if address else {"num_cpus": workers, "runtime_env": {"env_vars": {"PYTHONPATH": _python_path()}}}
        ray.init(address=address, include_dashboard=False, log_to_driver=False, configure_logging=False, **local)
    remote = ray.remote(num_cpus=1, max_retries=0)(record_or_failure)
    finished = False
    try:
        fn_ref = ray.put(trial_fn)
        refs = {remote.remote(fn_ref, t): t for t in tasks}
        waiting = list(refs)
        while waiting:
            done, waiting = ray.wait(waiting, num_returns=1)
            task = refs[done[0]]
            try:
                record = ray.get(done[0])
            except (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError) as exc:
                record = failure_record(task, worker_died(f"Ray: {type(exc).__name__}"))
            yield task, record
        finished = True
    finally:
        if not finished:
            for ref in refs:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


def _python_path() -> str:
    return os.pathsep.join(p for p in (os.path.abspath(p) for p in sys.path if p) if os.path.isdir(p))


# --- progress ---------------------------------------------------------------------------------

class _Progress:
    """tqdm bar of trials done / total with the successes so far (a no-op when hidden)."""

    def __init__(self, total: int, done: int, successes: int, show: bool):
        self.successes = successes
        self._bar = None
        if show:
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done, unit="trial", desc="trials", dynamic_ncols=True)
            self._bar.set_postfix(successes=successes)

    def update(self, success: bool) -> None:
        self.successes += bool(success)
        if self._bar is not None:
            self._bar.set_postfix(successes=self.successes, refresh=False)
            self._bar.update(1)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _progress_bar(total: int, done: int, successes: int, progress: bool) -> _Progress:
    return _Progress(total, done, successes, bool(progress) and sys.stderr.isatty())
