"""SIGINT / SIGTERM at chosen and random points of real ``nailkit`` processes: outputs whole or not at all.

Each trial starts the command over a complete earlier output, sends the signal at one phase of the
run (before any output, as the staging folder appears, while each kind of file is written into it,
once it has been swapped in) or after a random delay, and checks that the target folder then holds
exactly the earlier set or exactly the new one (file names and SHA-256), that the process said one
true "interrupted" line (or finished), and that no staging folder is left behind. Linux only (the
start is synchronised on /proc/PID/status: nailkit's first line installs a SIGTERM handler).
"""

from __future__ import annotations

import hashlib
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import nailkit
from nailkit.files import STAGE_TAG

pytestmark = pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc")

ENV = dict(os.environ, PYTHONPATH=str(Path(nailkit.__file__).resolve().parents[1]), MUJOCO_GL="egl")
SWEEP = ["sweep", "--inner-radius", "4:40:4", "--cable-diameter", "4:24:4", "--mu", "0.5", "--no-progress"]
DESIGN = ["design", "robotiq-2f140-default", "--format", "stl,3mf"]


def _start(args: list[str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "nailkit", *args], env=ENV, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _handlers_installed(pid: int) -> bool:
    """Whether process ``pid`` catches SIGTERM (nailkit's first line has run), or has ended."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return True
    mask = next(int(line.split()[1], 16) for line in status.splitlines() if line.startswith("SigCgt:"))
    return bool(mask >> (signal.SIGTERM - 1) & 1)


def _digest(folder: Path) -> dict[str, str] | None:
    if not folder.is_dir():
        return None
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def _state(target: Path, work: Path) -> str:
    """"old" or "new" when ``target`` holds exactly that set, else "mixed".

    matplotlib stamps each SVG with the time and random ids, so a new SVG counts when it is
    complete and not the old one; every other file must equal the uncut run's byte for byte.
    """
    names = sorted(p.name for p in (work / "new").iterdir())
    if not target.is_dir() or sorted(p.name for p in target.iterdir()) != names:
        return "mixed"
    old = [(target / n).read_bytes() == (work / "old" / n).read_bytes() for n in names]
    new = [(target / n).read_bytes() == (work / "new" / n).read_bytes()
           or (n.endswith(".svg") and (target / n).read_bytes().rstrip().endswith(b"</svg>") and not was_old)
           for n, was_old in zip(names, old)]
    return "old" if all(old) else "new" if all(new) else "mixed"


def _hidden(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def _old_set(new: Path, old: Path) -> None:
    """An earlier output of the same names whose every file differs from the new one."""
    shutil.copytree(new, old)
    for path in old.iterdir():
        path.write_bytes(path.read_bytes() + b"\n(earlier run)\n")


def _started(process: subprocess.Popen) -> float:
    """The time (``perf_counter``) at which ``process`` had installed its signal handlers, waiting for it."""
    while not _handlers_installed(process.pid):
        time.sleep(0.001)
    return time.perf_counter()


def _stages(work: Path) -> list[Path]:
    return [p for p in work.iterdir() if STAGE_TAG in p.name]


def _reached(work: Path, point: str, seen: list[bool]) -> bool:
    """Whether the run writing into ``work`` is at ``point``: "stage" (its staging folder exists), "swap" (the
    staging folder, once seen, has become the target) or a suffix such as ".png" (that kind of file is being written
    into the staging folder); ``seen`` notes whether a staging folder was seen."""
    try:
        stages = _stages(work)
        seen[0] = seen[0] or bool(stages)
        if point == "stage":
            return bool(stages)
        if point == "swap":
            return seen[0] and not stages
        return any(name.endswith(f".tmp{point}") for stage in stages for name in os.listdir(stage))
    except FileNotFoundError:  # the staging folder went while it was listed
        return False


def _wait_for(process: subprocess.Popen, work: Path, start: float, point: float | str) -> None:
    """Return when ``process`` (writing into ``work``) is at ``point``, or has ended: a delay in s after ``start``,
    or a phase of :func:`_reached`."""
    if not isinstance(point, str):
        time.sleep(max(0.0, start + point - time.perf_counter()))
        return
    seen = [False]
    while process.poll() is None and not _reached(work, point, seen):
        time.sleep(0.0002)


def _reference(tmp_path: Path, args: list[str]) -> tuple[Path, float, float]:
    """Run ``args`` uncut into ``new``; make ``old``; returns (the work folder, the time at which the staging folder
    appeared, the run time), in s after the signal handlers were installed."""
    process = _start([*args, "--out", str(tmp_path / "new")])
    start = _started(process)
    _wait_for(process, tmp_path, start, "stage")
    staged_s = time.perf_counter() - start
    _, err = process.communicate(timeout=600)
    assert process.returncode == 0, err
    _old_set(tmp_path / "new", tmp_path / "old")
    return tmp_path, staged_s, time.perf_counter() - start


def _trial(work: Path, args: list[str], signum: int, point: float | str) -> str:
    """One run over the earlier set, sent ``signum`` at ``point`` (see :func:`_wait_for`); returns which set the
    target holds."""
    target = work / "target"
    shutil.rmtree(target, ignore_errors=True)
    shutil.copytree(work / "old", target)
    process = _start([*args, "--out", str(target)])
    _wait_for(process, work, _started(process), point)
    process.send_signal(signum)
    _, err = process.communicate(timeout=600)
    at = f"{point:.2f} s" if isinstance(point, float) else point
    state = _state(target, work)
    assert state != "mixed", f"at {at}: target holds a mix: {_digest(target)}"
    assert _hidden(work) == [], f"at {at}: left behind {_hidden(work)}"
    assert "Traceback" not in err and process.returncode >= 0, err
    if process.returncode == 0:  # finished before the signal came
        assert state == "new" and err == ""
    else:
        name = signal.Signals(signum).name
        assert process.returncode == 128 + signum, err
        assert err.count("\n") == 1 and f"interrupted ({name})" in err, err
        said = str(target.resolve())
        assert (f"{said} left as it was" in err) <= (state == "old")  # what it says is what happened
        assert (f"{said} written completely" in err) <= (state == "new")
        assert state == "old" or "written completely" in err
    return state


SIGNALS = (signal.SIGTERM, signal.SIGINT)
SWEEP_FILES = (".csv", ".json", ".png", ".svg")
"""The kinds of file a sweep writes (temporary files end in ``.tmp<suffix>``), in the order written."""
DESIGN_FILES = (".stl", ".3mf", ".txt", ".json")
"""The kinds of file a design export writes (meshes, report, manifest), in the order written."""


def _run_trials(tmp_path: Path, args: list[str], count: int, seed: int) -> list[str]:
    work, _, run_s = _reference(tmp_path, args)
    rng = random.Random(seed)
    late = (0.0, 0.75)  # every other trial aims at the end of the run, where the files are written and swapped in
    return [_trial(work, args, SIGNALS[k % 2], rng.uniform(late[k % 2] * run_s, 1.05 * run_s)) for k in range(count)]


def _phase_points(staged_s: float, files: tuple[str, ...]) -> list[float | str]:
    """Every phase of a run: before any output (half-way to the staging folder), the staging folder's creation,
    the writing of each kind of file, the swap."""
    return [staged_s / 2, "stage", *files, "swap"]


def _run_phases(tmp_path: Path, args: list[str], files: tuple[str, ...]) -> list[str]:
    work, staged_s, _ = _reference(tmp_path, args)
    points = _phase_points(staged_s, files)
    return [_trial(work, args, SIGNALS[k % 2], point) for k, point in enumerate(points)]


def test_sweep_interrupted_leaves_the_earlier_set_or_the_new_one(tmp_path):
    states = _run_trials(tmp_path, SWEEP, count=3, seed=1)
    assert states  # each trial asserted old-or-new itself


@pytest.mark.slow
def test_sweep_interrupted_in_every_phase_of_its_writing(tmp_path):
    states = _run_phases(tmp_path, SWEEP, SWEEP_FILES)
    assert "old" in states and states[-1] == "new"  # once swapped in, the new set stays


@pytest.mark.slow
def test_design_export_over_an_earlier_one_interrupted_in_every_phase_of_its_writing(tmp_path):
    states = _run_phases(tmp_path, DESIGN, DESIGN_FILES)
    assert "old" in states and states[-1] == "new"


@pytest.mark.slow
def test_a_run_killed_outright_is_repaired_by_the_next_run(tmp_path):
    """SIGKILL cannot be handled: the next run puts the earlier set back or removes the staging folder."""
    from nailkit.files import staged_folder

    work, staged_s, _ = _reference(tmp_path, SWEEP)
    target = work / "target"
    for point in _phase_points(staged_s, SWEEP_FILES)[1:]:  # a kill before any output leaves nothing to repair
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(work / "old", target)
        process = _start([*SWEEP, "--out", str(target)])
        _wait_for(process, work, _started(process), point)
        process.kill()
        process.communicate()
        with pytest.raises(RuntimeError), staged_folder(target):  # what the next run does first
            raise RuntimeError("stop after the clean-up")
        assert _state(target, work) != "mixed", point
        assert _hidden(work) == [], point


def test_an_early_signal_during_imports_is_one_line_without_traceback(tmp_path):
    rng = random.Random(5)
    for k in range(6):
        signum = (signal.SIGINT, signal.SIGTERM)[k % 2]
        process = _start(["perceive", "--seed", "3"])
        _wait_for(process, tmp_path, _started(process), rng.uniform(0.0, 0.4))
        process.send_signal(signum)
        out, err = process.communicate(timeout=120)
        if process.returncode == 0:
            continue
        assert process.returncode == 128 + signum, err
        assert err.count("\n") == 1 and f"interrupted ({signal.Signals(signum).name})" in err, err
