"""``nailkit bench``: the benchmark command over the library (tasks, resumable run, tables, report)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from nailkit.cli import main


@pytest.mark.slow
def test_tiny_benchmark_writes_its_outputs_and_a_rerun_skips_finished_trials(tmp_path, capsys):
    out = tmp_path / "bench"
    argv = ["bench", "--cables", "usb-6mm", "--trials", "1", "--slots", "2", "--strategies", "single-grasp,pick-and-place",
            "--workers", "1", "--out", str(out), "--no-progress"]
    assert main(argv) == 0
    first = capsys.readouterr().out
    assert "2 trials (2 run, 0 kept)" in first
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
    stamps = {p: p.stat().st_mtime_ns for p in [*trials, *videos]}

    assert main(argv) == 0
    assert "2 trials (0 run, 2 kept)" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps


@pytest.mark.slow
def test_sigint_keeps_the_finished_trials_stops_the_workers_and_a_rerun_resumes(tmp_path, capsys):
    out = tmp_path / "bench"
    argv = ["bench", "--cables", "usb-6mm,pvc-hose-14mm", "--trials", "1", "--slots", "2", "--strategies", "pick-and-place",
            "--out", str(out), "--no-progress"]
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
    assert main(["bench", "--cables", "usb-6mm", "--trials", "1", "--slots", "2", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "n_slots" in err
    assert not (out / "trials").exists()


@pytest.mark.parametrize("argv, text", [
    (["--cables", "no-such-cable"], "--cables"),
    (["--cables", "usb-6mm,usb-6mm"], "--cables"),
    (["--strategies", "single-grasp,teleport"], "--strategies"),
    (["--trials", "0"], "--trials"),
    (["--seed-base", "-1"], "--seed-base"),
    (["--workers", "0"], "--workers"),
    (["--slots", "9"], "n_slots"),
    (["--trials", "1000"], "at most"),
    (["--design", "no-such-design"], "design"),
])
def test_bad_input_is_one_line_exit_2(argv, text, tmp_path, capsys):
    out = tmp_path / "bench"
    assert main(["bench", *argv, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and text in err
    assert not out.exists()
