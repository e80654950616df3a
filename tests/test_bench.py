"""The benchmark runner: task names, resuming, crash records, interrupts (a real killed subprocess), local vs Ray.

The trial functions are the test doubles of ``bench_trials.py`` (real scored records of laid
cables, no simulation): these tests check the runner's mechanics, not routing.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from bench_trials import CALLS_ENV, KILLING_SEED, RAISING_SEED, seeded_trial
from nailkit.errors import DesignError, InputFileError, MissingExtraError
from nailkit.routing.bench import (
    CRASH_KIND,
    TrialTask,
    make_tasks,
    pin_settings,
    read_trials,
    run_benchmark,
    task_of,
    trials_dir,
)
from nailkit.planning.plan import PICK_AND_PLACE, SINGLE_GRASP
from nailkit.routing.record import DesignRef, TrialRecord
from nailkit.routing.score import OTHER

TESTS = Path(__file__).resolve().parent
DESIGN = DesignRef("test-design", hashlib.sha256(b"test-design").hexdigest())


def tasks(seeds, strategies=(SINGLE_GRASP, PICK_AND_PLACE)) -> list[TrialTask]:
    return make_tasks(DESIGN, ["usb-6mm"], list(seeds), list(strategies), "floating", "none")


def calls(folder: Path) -> list[str]:
    """Task file names of the trial calls counted in ``folder``."""
    return sorted(p.name.split(".json.")[0] + ".json" for p in folder.iterdir())


def comparable(record: TrialRecord) -> dict:
    values = record.to_dict()
    del values["wall_time_s"], values["real_time_factor"], values["digest"]
    return values


def test_task_names_are_stable_and_tasks_are_checked():
    task = tasks([3])[0]
    assert task.file_name == f"usb-6mm_seed3_single-grasp_floating_none_{DESIGN.sha256[:12]}.json"
    assert task_of(seeded_trial(task)) == task
    with pytest.raises(DesignError, match="task strategy"):
        TrialTask(DESIGN, "usb-6mm", 1, "teleport", "ur10", "none").validate()
    with pytest.raises(DesignError, match="design.sha256"):
        TrialTask(DesignRef("x"), "usb-6mm", 1, SINGLE_GRASP, "ur10", "none").validate()
    with pytest.raises(DesignError, match="task cable"):
        TrialTask(DESIGN, "../etc", 1, SINGLE_GRASP, "ur10", "none").validate()
    with pytest.raises(DesignError, match="each task must appear once"):
        run_benchmark(tasks([1]) * 2, seeded_trial, "out")
    with pytest.raises(DesignError, match="executor"):
        run_benchmark(tasks([1]), seeded_trial, "out", executor="slurm")


def test_resume_skips_finished_tasks(tmp_path, monkeypatch):
    counted = tmp_path / "calls"
    counted.mkdir()
    monkeypatch.setenv(CALLS_ENV, str(counted))
    first = run_benchmark(tasks([1, 2]), seeded_trial, "out", workers=2, progress=False)
    assert (first.ran, first.skipped) == (4, 0) and len(calls(counted)) == 4
    stamps = {p.name: p.stat().st_mtime_ns for p in trials_dir("out").iterdir()}
    assert len(stamps) == 4 and not any(name.startswith(".") for name in stamps)

    # one finished file replaced by garbage and one by another task's record: both run again
    bad, other = (t.file_name for t in tasks([2]))
    (trials_dir("out") / bad).write_text("{not json")
    (trials_dir("out") / other).write_text(seeded_trial(tasks([7])[0]).to_json())
    for p in counted.iterdir():
        p.unlink()
    again = run_benchmark(tasks([1, 2, 3]), seeded_trial, "out", workers=2, progress=False)
    assert (again.ran, again.skipped) == (4, 2)
    assert calls(counted) == sorted([bad, other] + [t.file_name for t in tasks([3])])
    kept = [t.file_name for t in tasks([1])]
    assert all((trials_dir("out") / n).stat().st_mtime_ns == stamps[n] for n in kept)
    assert [task_of(r) for r in again.records] == tasks([1, 2, 3])  # task order
    assert [comparable(r) for r in again.records[:4]] == [comparable(r) for r in first.records]
    assert sorted(map(comparable, read_trials("out")), key=json.dumps) == sorted(map(comparable, again.records),
                                                                                 key=json.dumps)


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_raising_trial_is_a_recorded_failure_and_the_bar_shows_on_a_terminal(monkeypatch, capsys):
    terminal = FakeTerminal()
    with monkeypatch.context() as patch:
        patch.setattr(sys, "stderr", terminal)
        result = run_benchmark(tasks([RAISING_SEED, 2], [SINGLE_GRASP]), seeded_trial, "out")
    assert "2/2" in terminal.getvalue() and f"successes={result.successes}" in terminal.getvalue()
    crashed, fine = result.records
    assert not crashed.success and crashed.failure_reason == OTHER
    assert crashed.failure_detail["kind"] == CRASH_KIND
    assert crashed.failure_detail["evidence"]["exception"] == "RuntimeError"
    assert crashed.failure_detail["evidence"]["message"] == f"test trial refuses seed {RAISING_SEED}"
    assert any("bench_trials.py" in line for line in crashed.failure_detail["evidence"]["traceback"])
    assert fine.failure_detail is None or fine.failure_detail["kind"] != CRASH_KIND
    back = TrialRecord.read(trials_dir("out") / tasks([RAISING_SEED], [SINGLE_GRASP])[0].file_name)
    assert back.to_dict() == crashed.to_dict()
    assert run_benchmark(tasks([RAISING_SEED, 2], [SINGLE_GRASP]), seeded_trial, "out").skipped == 2
    assert capsys.readouterr().err == ""  # not a terminal: no bar


def test_a_trial_whose_worker_dies_is_a_recorded_failure(tmp_path, monkeypatch):
    counted = tmp_path / "calls"
    counted.mkdir()
    monkeypatch.setenv(CALLS_ENV, str(counted))
    result = run_benchmark(tasks([1, KILLING_SEED, 2, 3], [SINGLE_GRASP]), seeded_trial, "out", workers=2,
                           progress=False)
    died = result.records[1]
    assert died.failure_reason == OTHER and "worker process died" in died.failure_detail["text"]
    assert [comparable(r) for i, r in enumerate(result.records) if i != 1] == \
        [comparable(seeded_trial(t)) for t in tasks([1, 2, 3], [SINGLE_GRASP])]
    killer = tasks([KILLING_SEED], [SINGLE_GRASP])[0].file_name
    assert calls(counted).count(killer) == 2  # once in the pool, once alone


def test_a_trial_returning_another_tasks_record_is_a_failure():
    result = run_benchmark(tasks([4], [SINGLE_GRASP]), _wrong_record, "out", progress=False)
    (record,) = result.records
    assert record.failure_reason == OTHER and "returned the record of" in record.failure_detail["text"]


def test_settings_are_pinned_per_output_folder():
    pin_settings("out", {"slots": 3, "noise": "l515"})
    pin_settings("out", {"noise": "l515", "slots": 3})  # same settings: fine
    with pytest.raises(InputFileError, match=r"other slots \(slots=3\)"):
        pin_settings("out", {"slots": 2, "noise": "l515"})


def _wrong_record(task: TrialTask) -> TrialRecord:
    return seeded_trial(tasks([task.seed + 1], [task.strategy])[0])


SCRIPT = """
import sys
sys.path[:0] = [{root!r}, {tests!r}]
from bench_trials import slow_trial
from test_bench import tasks
from nailkit.routing.bench import run_benchmark

if __name__ == "__main__":
    try:
        run_benchmark(tasks(range(1, 7)), slow_trial, {out!r}, workers=2, progress=False)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(130)
    print("finished", flush=True)
"""


@pytest.mark.parametrize("signum", [signal.SIGINT, pytest.param(signal.SIGTERM, marks=pytest.mark.slow)],
                         ids=["SIGINT", "SIGTERM"])
def test_an_interrupted_run_resumes_without_rerunning_finished_trials(tmp_path, monkeypatch, signum):
    out = tmp_path / "out"
    script = tmp_path / "bench_script.py"
    script.write_text(textwrap.dedent(SCRIPT.format(root=str(TESTS.parent), tests=str(TESTS), out=str(out))))
    process = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env={**os.environ, "MUJOCO_GL": "egl"})
    deadline = time.monotonic() + 60
    while len(list(trials_dir(out).glob("*.json"))) < 3 and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.02)
    process.send_signal(signum)
    stdout, stderr = process.communicate(timeout=30)
    assert process.returncode == 130 and "interrupted" in stdout, stderr

    files = sorted(trials_dir(out).iterdir())
    assert all(not p.name.startswith(".") for p in files), "a temporary file was left behind"
    finished = [TrialRecord.read(p) for p in files]  # every file is a whole record
    assert 3 <= len(finished) < 12, "interrupt the run mid-way"
    stamps = {p.name: p.stat().st_mtime_ns for p in files}

    counted = tmp_path / "calls"
    counted.mkdir()
    monkeypatch.setenv(CALLS_ENV, str(counted))
    result = run_benchmark(tasks(range(1, 7)), seeded_trial, out, workers=2, progress=False)
    assert (result.ran, result.skipped) == (12 - len(finished), len(finished))
    assert calls(counted) == sorted(set(t.file_name for t in tasks(range(1, 7))) - set(stamps))
    assert all((trials_dir(out) / n).stat().st_mtime_ns == s for n, s in stamps.items())
    assert len(read_trials(out)) == 12


def test_the_ray_executor_needs_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(MissingExtraError, match=r"nailkit\[ray\]"):
        run_benchmark(tasks([1]), seeded_trial, "out", executor="ray")


@pytest.mark.slow
def test_ray_gives_the_same_records_as_the_local_pool(monkeypatch):
    pytest.importorskip("ray", reason="Ray is not installed (pip install 'nailkit[ray]'); the Ray executor is untested")
    monkeypatch.delenv("RAY_ADDRESS", raising=False)  # a local instance with 2 CPUs, not a cluster
    seeds = [1, 2, RAISING_SEED, KILLING_SEED]
    local = run_benchmark(tasks(seeds), seeded_trial, "local", workers=2, progress=False)
    ray = run_benchmark(tasks(seeds), seeded_trial, "ray", executor="ray", workers=2, progress=False)
    assert ray.ran == 8
    for a, b in zip(local.records, ray.records):
        if a.seed == KILLING_SEED:
            assert a.failure_reason == b.failure_reason == OTHER
            assert (
                "worker process died" in a.failure_detail["text"] and "worker process died" in b.failure_detail["text"]
            )
            continue
        a, b = comparable(a), comparable(b)
        if a["failure_detail"] and a["failure_detail"]["kind"] == CRASH_KIND:  # traceback paths differ per worker
            a["failure_detail"]["evidence"].pop("traceback"), b["failure_detail"]["evidence"].pop("traceback")
        assert a == b
    assert sorted(p.name for p in trials_dir("ray").iterdir()) == sorted(p.name for p in trials_dir("local").iterdir())
