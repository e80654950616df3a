"""SIGINT / SIGTERM at random points of real ``nailkit`` processes: outputs whole or not at all.

Each trial starts the command over a complete earlier output, sends the signal after a random
delay, and checks that the target folder then holds exactly the earlier set or exactly the new
one (file names and SHA-256), that the process said one true "interrupted" line (or finished),
and that no staging folder is left behind. Linux only (the start is synchronised on
/proc/PID/status: nailkit's first line installs a SIGTERM handler).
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


def _reference(tmp_path: Path, args: list[str]) -> tuple[Path, float]:
    """Run ``args`` uncut into ``new``; make ``old``; returns (the work folder, the run time)."""
    start = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "nailkit", *args, "--out", str(tmp_path / "new")],
                            env=ENV, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    _old_set(tmp_path / "new", tmp_path / "old")
    return tmp_path, time.perf_counter() - start


def _trial(work: Path, args: list[str], signum: int, delay_s: float) -> str:
    """One interrupted run over the earlier set; returns which set the target holds."""
    target = work / "target"
    shutil.rmtree(target, ignore_errors=True)
    shutil.copytree(work / "old", target)
    process = _start([*args, "--out", str(target)])
    while not _handlers_installed(process.pid):
        time.sleep(0.001)
    time.sleep(delay_s)
    process.send_signal(signum)
    _, err = process.communicate(timeout=600)
    state = _state(target, work)
    assert state != "mixed", f"delay {delay_s:.2f} s: target holds a mix: {_digest(target)}"
    assert _hidden(work) == [], f"delay {delay_s:.2f} s: left behind {_hidden(work)}"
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


def _run_trials(tmp_path: Path, args: list[str], count: int, seed: int) -> list[str]:
    work, run_s = _reference(tmp_path, args)
    rng = random.Random(seed)
    signals = (signal.SIGTERM, signal.SIGINT)
    late = (0.0, 0.75)  # every other trial aims at the end of the run, where the files are written and swapped in
    return [_trial(work, args, signals[k % 2], rng.uniform(late[k % 2] * run_s, 1.05 * run_s)) for k in range(count)]


def test_sweep_interrupted_leaves_the_earlier_set_or_the_new_one(tmp_path):
    states = _run_trials(tmp_path, SWEEP, count=3, seed=1)
    assert states  # each trial asserted old-or-new itself


@pytest.mark.slow
def test_sweep_interrupted_at_20_random_points(tmp_path):
    states = _run_trials(tmp_path, SWEEP, count=20, seed=2)
    assert "old" in states


@pytest.mark.slow
def test_design_export_over_an_earlier_one_interrupted_at_20_random_points(tmp_path):
    states = _run_trials(tmp_path, DESIGN, count=20, seed=3)
    assert "old" in states


@pytest.mark.slow
def test_a_run_killed_outright_is_repaired_by_the_next_run(tmp_path):
    """SIGKILL cannot be handled: the next run puts the earlier set back or removes the staging folder."""
    from nailkit.files import staged_folder

    work, run_s = _reference(tmp_path, SWEEP)
    target, rng = work / "target", random.Random(4)
    for _ in range(6):
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(work / "old", target)
        process = _start([*SWEEP, "--out", str(target)])
        time.sleep(rng.uniform(0.3 * run_s, 1.1 * run_s))
        process.kill()
        process.communicate()
        with pytest.raises(RuntimeError), staged_folder(target):  # what the next run does first
            raise RuntimeError("stop after the clean-up")
        assert _state(target, work) != "mixed"
        assert _hidden(work) == []


def test_an_early_signal_during_imports_is_one_line_without_traceback(tmp_path):
    rng = random.Random(5)
    for k in range(6):
        signum = (signal.SIGINT, signal.SIGTERM)[k % 2]
        process = _start(["perceive", "--seed", "3"])
        while not _handlers_installed(process.pid):
            time.sleep(0.0005)
        time.sleep(rng.uniform(0.0, 0.4))
        process.send_signal(signum)
        out, err = process.communicate(timeout=120)
        if process.returncode == 0:
            continue
        assert process.returncode == 128 + signum, err
        assert err.count("\n") == 1 and f"interrupted ({signal.Signals(signum).name})" in err, err
