"""A resumed benchmark never reuses a stale or unreadable record (issue 20, section 2).

The trial function is the test double of ``bench_trials.py`` (real scored records, no
simulation): these tests check what the runner keeps, re-runs and says. The code revision is
real git: a throw-away checkout stands in for nailkit's own (``nailkit.provenance.SOURCE_ROOT``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import subprocess
from pathlib import Path

import pytest

from bench_trials import CALLS_ENV, seeded_trial
from provenance_checks import assert_names_versions
from nailkit import provenance as provenance_module
from nailkit.routing.bench import (
    SETTINGS_FILE,
    bench_folder,
    make_tasks,
    run_benchmark,
    run_revision,
    trial_digest,
    trials_dir,
)
from nailkit.routing.benchmark import pinned_settings, trial_config
from nailkit.planning.plan import SINGLE_GRASP
from nailkit.routing.record import DesignRef, TrialRecord
from nailkit.routing.trial import BenchSettings, bench_config

DESIGN = DesignRef("test-design", hashlib.sha256(b"test-design").hexdigest())
TASKS = make_tasks(DESIGN, ["usb-6mm"], [1, 2, 3], [SINGLE_GRASP], "floating", "none")


@pytest.fixture
def calls(tmp_path, monkeypatch):
    """A function returning the task file names the trial function ran since the last call."""
    folder = tmp_path / "calls"
    folder.mkdir()
    monkeypatch.setenv(CALLS_ENV, str(folder))

    def ran() -> list[str]:
        names = sorted(p.name.split(".json.")[0] + ".json" for p in folder.iterdir())
        for p in folder.iterdir():
            p.unlink()
        return names

    return ran


def run(config: dict, lines: list[str]):
    return run_benchmark(TASKS, seeded_trial, "out", workers=1, progress=False, config_of=lambda task: config,
                         log=lines.append)


def test_every_record_carries_its_digest_and_a_changed_setting_reruns_it(calls):
    lines: list[str] = []
    first = run({"n_slots": 3}, lines)
    assert first.ran == 3 and lines == [] and len(calls()) == 3
    revision = run_revision()
    for task, record in zip(TASKS, first.records):
        on_disk = json.loads((trials_dir("out") / task.file_name).read_text())
        assert on_disk["digest"] == record.digest == trial_digest(task, {"n_slots": 3}, revision)
        assert_names_versions(on_disk["provenance"])
    same = run({"n_slots": 3}, lines)
    assert (same.ran, same.skipped, same.stale) == (0, 3, 0) and calls() == [] and lines == []
    changed = run({"n_slots": 2}, lines)
    assert (changed.ran, changed.skipped, changed.stale) == (3, 0, 3)
    assert calls() == sorted(t.file_name for t in TASKS)
    assert lines == [f"3 finished trial(s) in {trials_dir('out')} ran with another configuration, code revision or "
                     "MuJoCo version: running them again"]
    assert {r.digest for r in changed.records}.isdisjoint({r.digest for r in first.records})


def test_the_digest_covers_the_whole_trial_config():
    """Every field of the config a benchmark trial runs enters its digest (so do fields added later)."""
    task, revision = TASKS[0], run_revision()
    settings = BenchSettings(n_slots=3)
    assert trial_config(settings, task) == bench_config(settings, task).to_dict()
    base = trial_digest(task, trial_config(settings, task), revision)
    config = bench_config(settings, task)
    for f in dataclasses.fields(config):
        other = {**config.to_dict(), f.name: ["changed", f.name]}
        assert trial_digest(task, other, revision) != base, f.name
    for variant in (BenchSettings(n_slots=2), BenchSettings(design="robotiq-2f85-small"),
                    BenchSettings(scenario_set="routing-aligned")):
        assert trial_digest(task, trial_config(variant, task), revision) != base
    assert trial_digest(task, trial_config(settings, task), {**revision, "mujoco": "0.0.1"}) != base
    assert trial_digest(TASKS[1], trial_config(settings, TASKS[1]), revision) != base


def git(folder: Path, *args: str) -> str:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
           "GIT_COMMITTER_EMAIL": "t@t"}
    return subprocess.run(["git", "-C", str(folder), *args], check=True, capture_output=True, text=True, env=env).stdout


@pytest.fixture
def checkout(tmp_path, monkeypatch):
    """A real git checkout taken for nailkit's source root (one committed file, ``code.py``)."""
    root = tmp_path / "checkout"
    root.mkdir()
    git(root, "init", "-q")
    (root / "code.py").write_text("A = 1\n")
    git(root, "add", "code.py")
    git(root, "commit", "-qm", "first")
    monkeypatch.setattr(provenance_module, "SOURCE_ROOT", root.resolve())
    return root


def test_the_code_revision_is_the_commit_and_the_uncommitted_edit(checkout):
    head = git(checkout, "rev-parse", "HEAD").strip()
    assert provenance_module.code_revision() == {"commit": head, "dirty": False}
    assert provenance_module.provenance()["git"] == {"commit": head, "dirty": False}
    (checkout / "code.py").write_text("A = 2\n")
    one = provenance_module.code_revision()
    (checkout / "code.py").write_text("A = 3\n")
    two = provenance_module.code_revision()
    assert one["commit"] == two["commit"] == head and one["dirty"] and two["dirty"]
    assert one["diff_sha256"] != two["diff_sha256"]  # two different edits are two revisions
    git(checkout, "commit", "-qam", "second")
    assert provenance_module.code_revision() == {"commit": git(checkout, "rev-parse", "HEAD").strip(), "dirty": False}


def test_outside_a_checkout_or_without_git_the_revision_is_the_version(tmp_path, monkeypatch):
    monkeypatch.setattr(provenance_module, "SOURCE_ROOT", tmp_path.resolve())  # no .git
    assert provenance_module.git_state() is None
    assert provenance_module.code_revision() == {"nailkit": provenance_module.__version__}
    (tmp_path / ".git").mkdir()  # looks like one, but git is not on the PATH
    monkeypatch.setenv("PATH", str(tmp_path / "no-bin"))
    assert provenance_module.git_state() is None and provenance_module.provenance()["git"] is None


def test_a_changed_code_revision_reruns_every_trial(checkout, calls):
    lines: list[str] = []
    assert run({"n_slots": 3}, lines).ran == 3 and len(calls()) == 3
    assert run({"n_slots": 3}, lines).skipped == 3 and calls() == []
    (checkout / "code.py").write_text("A = 2\n")  # an uncommitted edit
    edited = run({"n_slots": 3}, lines)
    assert (edited.ran, edited.stale) == (3, 3) and len(calls()) == 3
    git(checkout, "commit", "-qam", "second")  # the same code, committed: another revision
    assert run({"n_slots": 3}, lines).stale == 3 and len(calls()) == 3
    assert len(lines) == 2


@pytest.mark.parametrize("kind", ["random bytes", "truncated", "empty", "another schema", "another task"])
def test_an_unreadable_or_foreign_record_is_rerun_with_one_line_naming_it(kind, calls, capsys):
    first = run_benchmark(TASKS, seeded_trial, "out", workers=1, progress=False)
    path = trials_dir("out") / TASKS[1].file_name
    text = path.read_text()
    values = json.loads(text)
    path.write_bytes({"random bytes": os.urandom(4096) + b"\xff\xfe", "truncated": text[:len(text) // 2].encode(),
                      "empty": b"",
                      "another schema": json.dumps({**values, "schema_version": 3}).encode(),
                      "another task": seeded_trial(TASKS[2]).to_json().encode()}[kind])
    capsys.readouterr()
    calls()
    again = run_benchmark(TASKS, seeded_trial, "out", workers=1, progress=False)
    err = capsys.readouterr().err
    assert (again.ran, again.skipped, again.unusable) == (1, 2, 1) and calls() == [TASKS[1].file_name]
    assert err.count("\n") == 1 and err.startswith(f"warning: {path}: ") and err.endswith("running the trial again\n")
    assert TrialRecord.read(path).digest == first.records[1].digest


def test_bench_json_pins_the_settings_and_names_what_ran(tmp_path):
    from nailkit.routing.bench import pin_settings
    from nailkit.provenance import provenance

    settings = pinned_settings(BenchSettings(n_slots=2), TASKS)
    assert settings["robots"] == ["floating"] and settings["strategies"] == [SINGLE_GRASP]
    assert (settings["design_name"], settings["design_sha256"]) == (DESIGN.name, DESIGN.sha256)
    with bench_folder("out") as out:
        pin_settings(out, settings, provenance())
    stored = json.loads((Path("out") / SETTINGS_FILE).read_text())
    assert_names_versions(stored["provenance"])
    assert {k: v for k, v in stored.items() if k != "provenance"} == json.loads(json.dumps(settings))


def test_temporary_files_of_killed_runs_are_swept_but_not_those_of_a_live_one():
    gone = subprocess.Popen(["true"])
    gone.wait()  # a pid that no longer runs
    folder = trials_dir("out")
    folder.mkdir(parents=True)
    dead = folder / f".{TASKS[0].file_name}.{gone.pid}.k2j3x9_a.tmp.json"
    live = folder / f".{TASKS[0].file_name}.{os.getpid()}.q8w7e6r5.tmp.json"  # as if another thread were writing it
    dead.write_text("{")
    live.write_text("{")
    run_benchmark(TASKS[:1], seeded_trial, "out", workers=1, progress=False)
    assert not dead.exists() and live.exists()


def test_a_process_names_the_code_it_started_with_though_the_checkout_moves_on(checkout):
    """A commit during a long benchmark does not change what the running workers' records say produced them."""
    provenance_module.process_provenance.cache_clear()
    try:
        head = git(checkout, "rev-parse", "HEAD").strip()
        assert provenance_module.process_provenance()["git"] == {"commit": head, "dirty": False}
        (checkout / "code.py").write_text("A = 2\n")
        git(checkout, "commit", "-qam", "second")
        assert provenance_module.provenance()["git"]["commit"] != head  # the checkout moved on
        assert provenance_module.process_provenance()["git"] == {"commit": head, "dirty": False}
    finally:
        provenance_module.process_provenance.cache_clear()
