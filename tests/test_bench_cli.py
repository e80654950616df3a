"""``nailkit bench``: the benchmark command over the library (tasks, resumable run, tables, report)."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from provenance_checks import assert_names_versions
from nailkit.cli import main


@pytest.mark.slow
def test_tiny_benchmark_writes_its_outputs_and_a_rerun_skips_finished_trials(tmp_path, capsys):
    out = tmp_path / "bench"
    argv = [
        "bench",
        "--cables",
        "usb-6mm",
        "--trials",
        "1",
        "--slots",
        "1",  # one slot: the test is about the benchmark machinery, not routing two slots
        "--strategies",
        "single-grasp,pick-and-place",
        "--workers",
        "1",
        "--out",
        str(out),
        "--no-progress",
    ]
    assert main(argv) == 0
    first, err = capsys.readouterr()
    assert "2 trials (2 run, 0 kept)" in first
    assert "re-run" not in err, err  # the example videos' re-runs ended as the benchmark's trials did
    trials = sorted((out / "trials").glob("*.json"))
    assert len(trials) == 2
    strategies = {json.loads(p.read_text())["strategy"] for p in trials}
    assert strategies == {"single-grasp", "pick-and-place"}
    for name in ("trials.csv", "table.md", "table.csv", "results.json", "report.html", "design/manifest.json"):
        assert (out / name).is_file(), name
    assert len((out / "trials.csv").read_text().strip().splitlines()) == 3  # header + one row per trial
    videos = sorted((out / "media").glob("*.mp4"))
    assert 2 <= len(videos) <= 4 and all(v.stat().st_size > 0 for v in videos)
    assert all(v.stem + ".json" in {t.name for t in trials} for v in videos)
    html = (out / "report.html").read_text()
    assert "pick-and-place" in html and "single-grasp" in html and "data:image/png" in html
    for produced in [json.loads((out / "bench.json").read_text())["provenance"],
                     json.loads((out / "design" / "manifest.json").read_text())["provenance"],
                     *(json.loads(p.read_text())["provenance"] for p in trials)]:
        assert_names_versions(produced)  # every output names what produced it
    produced_by = html.split("<h2>Produced by</h2>", 1)[1]
    assert "<th>2 trial(s)</th>" in produced_by and "<th>mujoco</th>" in produced_by
    stamps = {p: p.stat().st_mtime_ns for p in [*trials, *videos]}

    assert main(argv) == 0
    assert "2 trials (0 run, 2 kept)" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps


@pytest.mark.slow
def test_sigint_keeps_the_finished_trials_stops_the_workers_and_a_rerun_resumes(tmp_path, capsys):
    out = tmp_path / "bench"
    argv = [
        "bench",
        "--cables",
        "usb-6mm,pvc-hose-14mm",
        "--trials",
        "1",
        "--slots",
        "1",
        "--strategies",
        "pick-and-place",
        "--out",
        str(out),
        "--no-progress",
    ]
    root = Path(__file__).resolve().parents[1]
    # stderr is a pipe the workers inherit: communicate() returns only once every worker is gone
    proc = subprocess.Popen([sys.executable, "-m", "nailkit", *argv], cwd=root, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(root)})
    try:
        deadline = time.monotonic() + 240
        while not list((out / "trials").glob("*.json")) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130 and "interrupted (SIGINT); 1 finished trials kept" in err, err
    assert len(list((out / "trials").glob("*.json"))) == 1
    assert main(argv) == 0
    assert "2 trials (1 run, 1 kept)" in capsys.readouterr().out


def test_a_folder_of_another_benchmark_is_refused(tmp_path, capsys):
    out = tmp_path / "bench"
    out.mkdir()
    (out / "bench.json").write_text(json.dumps({"n_slots": 4, "design": None, "noise": "l515"}))
    assert (
        main(["bench", "--cables", "usb-6mm", "--trials", "1", "--slots", "2", "--out", str(out), "--no-progress"]) == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "n_slots" in err
    assert not (out / "trials").exists()


@pytest.mark.parametrize("argv, text", [
    (["--cables", "no-such-cable"], "--cables"),
    (["--cables", "usb-6mm,usb-6mm"], "--cables"),
    (["--strategies", "single-grasp,teleport"], "--strategies"),
    (["--trials", "0"], "--trials"),
    (["--seed-base", "-1"], "--seed-base"),
    (["--seed-base", str(2**32 - 2), "--trials", "3"], "MAX_SEED"),
    (["--workers", "0"], "--workers"),
    (["--slots", "9"], "n_slots"),
    (["--trials", "1000"], "at most"),
    (["--cables", "usb-6mm,,usb-4mm"], "--cables"),
    (["--cables", "usb-6mm,"], "--cables"),
    (["--design", "no-such-design"], "design"),
])
def test_bad_input_is_one_line_exit_2(argv, text, tmp_path, capsys):
    out = tmp_path / "bench"
    assert main(["bench", *argv, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and text in err
    assert not out.exists()


# --- the folder: refused places and foreign contents (issue 20, section 3) ----------------------------------------

SMALL = ["--cables", "usb-6mm", "--trials", "1", "--slots", "2", "--strategies", "pick-and-place", "--no-progress"]


def one_line(capsys) -> str:
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and "Traceback" not in captured.err, captured.err
    return captured.err


def test_an_out_that_is_a_file_or_lies_under_one_is_refused(tmp_path, capsys):
    plain = tmp_path / "plain"
    plain.write_text("not a folder\n")
    assert main(["bench", *SMALL, "--out", str(plain)]) == 2
    assert "exists and is not a folder" in one_line(capsys)
    assert main(["bench", *SMALL, "--out", str(plain / "bench")]) == 2  # NotADirectoryError
    assert "cannot create the folder" in one_line(capsys)
    assert plain.read_text() == "not a folder\n"


@pytest.mark.skipif(not Path("/sys/kernel").is_dir(), reason="needs Linux sysfs (where root may not create a folder)")
def test_an_out_where_no_folder_can_be_made_is_refused(capsys):
    """We run as root: chmod does not stop root, so the test uses sysfs, where mkdir fails with EPERM
    (PermissionError) for root too; as another user it fails the same way."""
    assert main(["bench", *SMALL, "--out", "/sys/nailkit-test/bench"]) == 2
    assert "cannot create the folder" in one_line(capsys) and not Path("/sys/nailkit-test").exists()


def test_trials_that_is_a_file_and_settings_that_are_not_an_object_are_refused(tmp_path, capsys):
    out = tmp_path / "bench"
    out.mkdir()
    (out / "trials").write_text("")
    assert main(["bench", *SMALL, "--out", str(out)]) == 2
    assert "trials: exists and is not a folder" in one_line(capsys)
    (out / "trials").unlink()
    (out / "bench.json").write_text("[]\n")
    assert main(["bench", *SMALL, "--out", str(out)]) == 2
    assert "bench.json: not benchmark settings (a JSON list" in one_line(capsys)
    assert not (out / "trials").exists()


def test_an_empty_out_and_an_empty_cable_name_are_refused(tmp_path, capsys):
    assert main(["bench", *SMALL, "--out", ""]) == 2
    assert "empty name" in one_line(capsys)
    assert list(tmp_path.iterdir()) == []  # nothing written into the current folder
    assert main(["bench", *SMALL, "--cables", "usb-6mm,,usb-4mm", "--out", "b"]) == 2
    assert "--cables" in one_line(capsys) and not Path("b").exists()


def pin_like_the_command(out: Path, design: str | None, robot: str, strategies: list[str]) -> None:
    """Write ``OUT/bench.json`` as a ``nailkit bench`` run with these choices pins it."""
    from nailkit.routing.bench import make_tasks, pin_settings
    from nailkit.routing.benchmark import pinned_settings
    from nailkit.routing.trial import BenchSettings, trial_design

    _, ref = trial_design(design)
    tasks = make_tasks(ref, ["usb-6mm"], [1], strategies, robot, "l515")
    pin_settings(out, pinned_settings(BenchSettings(n_slots=2, design=design), tasks))


def test_another_robot_strategy_or_design_is_refused_naming_the_stored_one(tmp_path, capsys):
    out = tmp_path / "bench"
    pin_like_the_command(out, None, "ur10", ["pick-and-place"])
    pinned = (out / "bench.json").read_text()
    assert main(["bench", *SMALL, "--robot", "floating", "--out", str(out)]) == 2
    assert "other robots (robots=[\"ur10\"])" in one_line(capsys)
    assert main(["bench", *SMALL, "--strategies", "single-grasp,pick-and-place", "--out", str(out)]) == 2
    assert 'strategies=["pick-and-place"]' in one_line(capsys)
    assert main(["bench", *SMALL, "--design", "robotiq-2f85-small", "--out", str(out)]) == 2
    err = one_line(capsys)
    assert "design_name='robotiq-2f140-default'" in err and "None" not in err
    assert (out / "bench.json").read_text() == pinned and not (out / "trials").exists()


def test_a_second_benchmark_on_the_same_folder_is_refused(tmp_path, capsys):
    from nailkit.routing.bench import bench_folder

    out = tmp_path / "bench"
    with bench_folder(out):  # as a running benchmark holds it
        assert main(["bench", *SMALL, "--out", str(out)]) == 2
        assert "another benchmark is running in this folder" in one_line(capsys)
        script = f"from nailkit.cli import main; raise SystemExit(main({['bench', *SMALL, '--out', str(out)]!r}))"
        other = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                               env={**os.environ, "PYTHONPATH": str(ROOT)})
        assert other.returncode == 2 and other.stderr.count("\n") == 1, other.stderr
        assert "another benchmark is running" in other.stderr
    assert not (out / "trials").exists()


# --- interrupts and a killed parent -------------------------------------------------------------------------------

ROOT = Path(__file__).resolve().parents[1]


def children(pid: int) -> list[int]:
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def is_worker(pid: int) -> bool:
    try:
        return b"spawn_main" in Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return False


def running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def start_bench(out: Path) -> tuple[subprocess.Popen, int]:
    """A real ``nailkit bench`` (one pick-and-place trial) in a session of its own, once its pool worker runs."""
    proc = subprocess.Popen([sys.executable, "-m", "nailkit", "bench", *SMALL, "--out", str(out)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    deadline = time.monotonic() + 120
    while proc.poll() is None and time.monotonic() < deadline:
        workers = [c for c in children(proc.pid) if is_worker(c)]
        if workers:
            time.sleep(3.0)  # into its trial
            return proc, workers[0]
        time.sleep(0.1)
    proc.kill()
    raise AssertionError(f"no pool worker started: {proc.communicate()}")


@pytest.mark.skipif(not Path(f"/proc/{os.getpid()}/task/{os.getpid()}/children").exists(), reason="needs Linux /proc")
@pytest.mark.parametrize("signum, whom", [(signal.SIGINT, "group"), (signal.SIGTERM, "parent")],
                         ids=["SIGINT-to-the-terminal-group", "SIGTERM-to-the-parent"])
def test_an_interrupted_bench_says_one_line_and_leaves_no_worker(tmp_path, signum, whom):
    proc, worker = start_bench(tmp_path / "bench")
    try:
        if whom == "group":
            os.killpg(proc.pid, signum)  # what Ctrl-C in a terminal does
        else:
            proc.send_signal(signum)
        out, err = proc.communicate(timeout=60)  # returns once no process holds the pipes
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    name = signal.Signals(signum).name
    assert proc.returncode == 128 + signum and out == "", (out, err)
    assert err == f"nailkit bench: interrupted ({name}); 0 finished trials kept in {tmp_path / 'bench' / 'trials'}; " \
                  "a re-run resumes\n"
    assert not running(worker)


@pytest.mark.skipif(not Path(f"/proc/{os.getpid()}/task/{os.getpid()}/children").exists(), reason="needs Linux /proc")
def test_the_workers_of_a_killed_bench_end_with_it(tmp_path):
    proc, worker = start_bench(tmp_path / "bench")
    try:
        proc.kill()  # SIGKILL: no clean-up of any kind in the parent
        started = time.monotonic()
        proc.communicate(timeout=20)  # before the fix the orphan held the pipes for the whole trial
        deadline = started + 20
        while running(worker) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not running(worker)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
