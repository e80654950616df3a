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
finished trial at once, atomically, to ``OUT/trials/<task.file_name>``:

* resumable: a task whose JSON is there, readable and of the same task key is skipped
  (:func:`pin_settings` guards what the key leaves out, e.g. the slot count);
* an interrupt (SIGINT, SIGTERM) loses at most the trials in flight: the workers are stopped,
  a JSON being written is finished first, and no partial file is left (``KeyboardInterrupt``
  is raised to the caller afterwards);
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

from nailkit.errors import DesignError, InputFileError, MissingExtraError, NailkitError, SimulationError
from nailkit.files import atomic_write, json_safe
from nailkit.routing.record import SINGLE_GRASP, DesignRef, TrialRecord
from nailkit.routing.score import OTHER, ScoreSettings
from nailkit.sim.robots import ROBOTS

PICK_AND_PLACE = "pick-and-place"
STRATEGIES = (SINGLE_GRASP, PICK_AND_PLACE)
EXECUTORS = ("local", "ray")
TRIALS_FOLDER = "trials"
SETTINGS_FILE = "bench.json"
CRASH_KIND = "exception"
"""``failure_detail["kind"]`` of a trial whose function raised."""
TRACEBACK_LINES = 12
"""Last lines of a crashed trial's traceback kept as evidence."""
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
_HASH = re.compile(r"^[0-9a-f]{12,}$")

TrialFn = Callable[["TrialTask"], TrialRecord]


@dataclass(frozen=True)
class TrialTask:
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
    """One of :data:`~nailkit.sim.robots.ROBOTS`."""
    noise: str
    """Depth-noise model ("none", "l515", ...)."""

    def validate(self) -> "TrialTask":
        if not (isinstance(self.design.sha256, str) and _HASH.match(self.design.sha256)):
            raise DesignError("task design.sha256", self.design.sha256, "must be a lower-case hex digest (>= 12 digits)")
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
        """What makes two trials the same: design hash, cable, seed, strategy, robot, noise."""
        return (self.design.sha256, self.cable, int(self.seed), self.strategy, self.robot, self.noise)

    @property
    def file_name(self) -> str:
        """Stable JSON file name, e.g. ``usb-6mm_seed3_single-grasp_ur10_l515_5c358dd181d2.json``."""
        return f"{self.cable}_seed{int(self.seed)}_{self.strategy}_{self.robot}_{self.noise}_{self.design.sha256[:12]}.json"

    def matches(self, record: TrialRecord) -> bool:
        """True if ``record`` is this task's trial."""
        return record_key(record) == self.key


def record_key(record: TrialRecord) -> tuple:
    """The task key of a record (see :attr:`TrialTask.key`)."""
    return (record.design.sha256, record.cable, int(record.seed), record.strategy, record.robot, record.noise)


def task_of(record: TrialRecord) -> TrialTask:
    """The task whose trial ``record`` is."""
    return TrialTask(record.design, record.cable, int(record.seed), record.strategy, record.robot, record.noise)


def make_tasks(design: DesignRef, cables: Sequence[str], seeds: Sequence[int], strategies: Sequence[str],
               robot: str, noise: str) -> list[TrialTask]:
    """Every (cable, seed, strategy) task, cable-major, validated."""
    return [TrialTask(design, c, int(s), st, robot, noise).validate() for c in cables for s in seeds for st in strategies]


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


def run_trial(trial_fn: TrialFn, task: TrialTask) -> TrialRecord:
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

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.records)


def trials_dir(out_dir: str | Path) -> Path:
    return Path(out_dir) / TRIALS_FOLDER


def pin_settings(out_dir: str | Path, settings: Mapping) -> None:
    """Keep what every trial of ``OUT`` shares but its task key does not (slot count, scorer settings, ...).

    The first call writes ``OUT/bench.json``; a later call with other settings raises
    :class:`InputFileError` naming the keys that differ, so a resumed run never mixes trials
    of different benchmarks. ``settings`` must be JSON-ready.
    """
    path = Path(out_dir) / SETTINGS_FILE
    wanted = json.loads(json.dumps(json_safe(dict(settings)), sort_keys=True))
    if path.is_file():
        try:
            pinned = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise InputFileError(f"{path}: unreadable benchmark settings ({exc})") from None
        if pinned != wanted:
            keys = sorted(k for k in set(pinned) | set(wanted) if pinned.get(k) != wanted.get(k))
            raise InputFileError(f"{path}: this folder holds a benchmark with other {', '.join(keys)} "
                                 f"({', '.join(f'{k}={pinned.get(k)!r}' for k in keys)}); use another output folder")
        return
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    atomic_write(path, json.dumps(wanted, indent=1, sort_keys=True) + "\n")


def read_trials(out_dir: str | Path) -> list[TrialRecord]:
    """Every trial record in ``OUT/trials`` (sorted by file name); unreadable files raise."""
    return [TrialRecord.read(p) for p in sorted(trials_dir(out_dir).glob("*.json")) if not p.name.startswith(".")]


def finished_record(path: Path, task: TrialTask) -> TrialRecord | None:
    """The record at ``path`` if it is ``task``'s, else None (missing, unreadable or another task's)."""
    if not path.is_file():
        return None
    try:
        record = TrialRecord.read(path)
    except InputFileError:
        return None
    return record if task.matches(record) else None


def run_benchmark(
    tasks: Sequence[TrialTask],
    trial_fn: TrialFn,
    out_dir: str | Path,
    executor: str = "local",
    workers: int = 1,
    progress: bool = True,
) -> BenchResult:
    """Run every task not yet finished in ``OUT/trials`` (see the module docstring); one record per task.

    ``workers``: processes of the local pool, or CPUs of a local Ray instance (a cluster at
    ``RAY_ADDRESS`` brings its own). ``progress``: draw the bar when stderr is a terminal.
    """
    if executor not in EXECUTORS:
        raise DesignError("executor", executor, f"must be one of {', '.join(EXECUTORS)}")
    if not (isinstance(workers, int) and workers >= 1):
        raise DesignError("workers", workers, "must be an integer >= 1")
    tasks = [t.validate() for t in tasks]
    names = [t.file_name for t in tasks]
    if len(set(names)) != len(names):
        repeated = sorted({n for n in names if names.count(n) > 1})
        raise DesignError("tasks", repeated[:3], "each task must appear once")
    folder = trials_dir(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    for stale in folder.glob(".*.tmp.json"):  # left by a killed (SIGKILL) run: never a trial file
        stale.unlink(missing_ok=True)
    records: dict[str, TrialRecord] = {}
    for task in tasks:
        record = finished_record(folder / task.file_name, task)
        if record is not None:
            records[task.file_name] = record
    pending = [t for t in tasks if t.file_name not in records]
    skipped = len(records)
    bar = _progress_bar(len(tasks), skipped, sum(r.success for r in records.values()), progress)
    guard = _SignalGuard()
    try:
        run = _run_local if executor == "local" else _run_ray
        with guard, contextlib.closing(run(trial_fn, pending, workers)) as finished:  # closing: stop workers at once
            for task, record in finished:
                with guard.deferred():
                    record.write(folder / task.file_name)
                records[task.file_name] = record
                bar.update(record.success)
    finally:
        bar.close()
    return BenchResult(records=tuple(records[t.file_name] for t in tasks), ran=len(pending), skipped=skipped)


# --- executors --------------------------------------------------------------------------------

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


def _pool_run(trial_fn: TrialFn, tasks: list[TrialTask], workers: int) -> Iterator[tuple[TrialTask, TrialRecord]]:
    """One process pool with at most ``workers`` trials in flight (so a broken pool knows which they were)."""
    pool = cf.ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=multiprocessing.get_context("spawn"))
    todo = iter(tasks)
    running: dict[cf.Future, TrialTask] = {}
    unstarted: list[TrialTask] = []  # refused by a pool that broke meanwhile
    broken: list[TrialTask] = []

    def submit(task: TrialTask) -> None:
        try:
            running[pool.submit(run_trial, trial_fn, task)] = task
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


def _stop_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers (their trials in flight are lost)."""
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    if terminate is not None:
        pool.shutdown(wait=False, cancel_futures=True)
        terminate()
        return
    processes = list((getattr(pool, "_processes", None) or {}).values())  # before shutdown, which forgets them
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()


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
    remote = ray.remote(num_cpus=1, max_retries=0)(run_trial)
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


# --- interrupts and progress ------------------------------------------------------------------

class _SignalGuard:
    """SIGINT and SIGTERM raise ``KeyboardInterrupt`` in the main thread, but never inside :meth:`deferred`.

    Outside the main thread (where handlers cannot be set) it does nothing.
    """

    def __init__(self):
        self._pending: int | None = None
        self._deferring = False
        self._previous: dict[int, object] = {}

    def _handle(self, signum, frame):
        if self._deferring:
            self._pending = signum
            return
        raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")

    def __enter__(self) -> "_SignalGuard":
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous = {}

    @contextlib.contextmanager
    def deferred(self) -> Iterator[None]:
        """A block a signal does not cut short; the signal takes effect right after it."""
        self._deferring = True
        try:
            yield
        finally:
            self._deferring = False
            if self._pending is not None:
                signum, self._pending = self._pending, None
                raise KeyboardInterrupt(f"signal {signal.Signals(signum).name}")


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
