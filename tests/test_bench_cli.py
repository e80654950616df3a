"""``nailkit bench``: the benchmark command over the library (tasks, resumable run, tables, report)."""

from __future__ import annotations

import json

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
    for name in ("trials.csv", "table.md", "table.csv", "report.html", "design/manifest.json"):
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
    (["--robot", "floating"], "robot"),
    (["--trials", "1000"], "at most"),
    (["--design", "no-such-design"], "design"),
])
def test_bad_input_is_one_line_exit_2(argv, text, tmp_path, capsys):
    out = tmp_path / "bench"
    assert main(["bench", *argv, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and text in err
    assert not out.exists()
