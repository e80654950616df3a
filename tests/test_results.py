"""results.json holds the benchmark's tables and what produced them; the README's block is generated from it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from nailkit import __version__
from nailkit.planning.plan import PICK_AND_PLACE, SINGLE_GRASP
from nailkit.routing.bench import SETTINGS_FILE
from nailkit.routing.results import (
    BEGIN,
    END,
    RESULTS_JSON,
    block_source,
    read_results,
    readme_block,
    results_markdown,
    write_results,
)
from nailkit.errors import InputFileError
from test_bench_tables import RECORDS

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "analysis" / "readme_results.py"


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("bench")
    (out / SETTINGS_FILE).write_text(json.dumps({"n_slots": 3, "design": None, "noise": "l515"}))
    path = write_results(out, RECORDS)
    return path, json.loads(path.read_text())


def test_results_json_holds_the_tables(results):
    path, values = results
    assert path.name == RESULTS_JSON and read_results(path) == values
    assert values["benchmark"]["strategies"] == [SINGLE_GRASP, PICK_AND_PLACE] and values["benchmark"]["trials"] == 12
    rows = {row["label"]: row for row in values["cable_table"]["rows"]}
    assert list(rows) == ["USB cable", "Nylon rope", "medium + high rigidity", "low rigidity", "all cables"]
    rope = rows["Nylon rope"]  # hand-counted in test_bench_tables
    assert (rope["cable"], rope["diameter_mm"], rope["rigidity"], rope["total"]) == \
        ("nylon-rope-4mm", 4.0, "low", False)
    assert rope["strategies"][SINGLE_GRASP] == {"trials": 3, "success": 1, "failures_a": 1, "failures_b": 0,
                                                "failures_c": 1}
    assert rope["paper"] == {"success": 0, "trials": 5, "failures_a": 5, "failures_b": 0}
    assert rope["cells"] == ["Nylon rope", "4", "low", "1/3", "1", "0", "1", "1/3", "0", "2", "0", "0/5 (A:5 B:0)"]
    assert rows["all cables"]["strategies"][PICK_AND_PLACE]["failures_b"] == 2 and rows["all cables"]["total"]
    single = values["summary"]["strategies"][SINGLE_GRASP]
    assert single["squeeze_N"] == {"mean": pytest.approx(10.8), "median": 10.0, "max": 14.0}
    assert single["jaw_force_N"]["max"] == 15.0 and single["tension_N"]["median"] == 1.0
    assert (single["mean_grasps"], single["mean_sim_time_s"]) == (1.0, 2.0)
    assert values["summary"]["strategies"][PICK_AND_PLACE]["mean_grasps"] == 3.0
    phases = values["failure_phases"]["rows"]
    assert phases[0] == {"failure": "A", "during": "place_1", "counts": {SINGLE_GRASP: 0, PICK_AND_PLACE: 2},
                         "cells": ["A", "place_1", "0", "2"]}
    assert sum(sum(row["counts"].values()) for row in phases) == 7  # every failure, once
    assert values["anchor_angle_sweep"] == []
    bands = {(r["strategy"], r["cable"], r["band"]): (r["seated"], r["tried"]) for r in values["insert_bands"]["rows"]}
    assert bands[(SINGLE_GRASP, "all cables", "< 10")] == (11, 15)  # hand-counted in test_inserts
    assert bands[(PICK_AND_PLACE, "nylon-rope-4mm", "< 10")] == (3, 9)
    assert bands[(SINGLE_GRASP, "usb-6mm", ">= 30")] == (0, 0)


def test_the_block_shows_the_inserts_per_band_and_reads_results_written_before_them(results):
    _, values = results
    block = results_markdown(values, "r.json")
    assert f"| {SINGLE_GRASP} | 11/15 | - | - | - |" in block and f"| {PICK_AND_PLACE} | 10/18 | - | - | - |" in block
    older = {k: v for k, v in values.items() if k != "insert_bands"}
    assert "Inserts against the anchor angle" not in results_markdown(older, "r.json")


def test_results_json_names_what_produced_them(results):
    _, values = results
    produced = values["produced_by"]
    assert produced["bench_settings"] == {"n_slots": 3, "design": None, "noise": "l515"}
    assert sum(g["trials"] for g in produced["provenance"]) == len(RECORDS)
    for group in produced["provenance"]:
        assert group["provenance"]["nailkit"] == __version__
        assert group["provenance"]["packages"]["mujoco"]  # the simulator's version
    assert produced["score_settings"] == [RECORDS[0].score_settings.to_dict()]


def _script(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=120,
                          cwd=ROOT)


def test_the_script_writes_the_block_generated_from_a_results_file(results, tmp_path):
    path, values = results
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\n## Status\n\nbefore\n{BEGIN}\nstale figures\n{END}\nafter\n")
    run = _script("--readme", str(readme), "--from", str(path))
    assert run.returncode == 0, run.stderr
    committed = tmp_path / "docs" / "results" / "latest.json"
    assert json.loads(committed.read_text()) == values  # copied where the block says it came from
    text = readme.read_text()
    block = readme_block(text)
    assert block == results_markdown(values, "docs/results/latest.json")
    assert text.startswith("# x\n\n## Status\n\nbefore\n") and text.endswith(f"{END}\nafter\n")
    assert "| Nylon rope | 4 | low | 1/3 | 1 | 0 | 1 | 1/3 | 0 | 2 | 0 | 0/5 (A:5 B:0) |" in block
    assert _script("--readme", str(readme), "--check").returncode == 0

    values["cable_table"]["rows"][0]["cells"][3] = "3/3"  # the results changed: the block is out of date
    committed.write_text(json.dumps(values))
    check = _script("--readme", str(readme), "--check")
    assert check.returncode == 1 and "OUT OF DATE" in check.stdout
    assert readme.read_text() == text  # --check writes nothing


def test_the_script_refuses_a_file_that_is_not_results(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text(f"{BEGIN}\n{END}\n")
    other = tmp_path / "other.json"
    other.write_text('{"n_slots": 3}')
    run = _script("--readme", str(readme), "--from", str(other))
    assert run.returncode == 2 and "not a nailkit benchmark results file" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and not (tmp_path / "docs").exists()
    with pytest.raises(InputFileError, match="exactly one"):
        readme_block(f"{BEGIN}\n{END}\n{BEGIN}\n{END}\n")


def test_the_readme_block_matches_the_committed_results_file():
    block = readme_block((ROOT / "README.md").read_text(encoding="utf-8"))
    source = block_source(block)
    assert source is not None, "the README's results block names no results file"
    assert block == results_markdown(read_results(ROOT / source), source), \
        "README's results block is stale: run python analysis/readme_results.py"


def test_benchmark_folders_combine_into_one_report(tmp_path):
    from nailkit.routing.bench import task_of

    folders = [tmp_path / "usb", tmp_path / "rope"]
    for folder, cable in zip(folders, ("usb-6mm", "nylon-rope-4mm")):
        (folder / "trials").mkdir(parents=True)
        (folder / SETTINGS_FILE).write_text(json.dumps({"n_slots": 3, "cable": cable}))
        (folder / "media").mkdir()
        for record in (r for r in RECORDS if r.cable == cable):
            record.write(folder / "trials" / task_of(record).file_name)
            frames = np.full((3, 8, 8, 3), 40 * (1 + record.seed), dtype=np.uint8)  # each trial's own "video"
            iio.imwrite(folder / "media" / (Path(task_of(record).file_name).stem + ".gif"), frames)
    script = ROOT / "analysis" / "combine_benchmarks.py"
    run = subprocess.run([sys.executable, str(script), *map(str, folders), "--out", str(tmp_path / "both")],
                         capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    values = read_results(tmp_path / "both" / RESULTS_JSON)
    whole = json.loads(write_results(tmp_path, RECORDS).read_text())
    assert values["cable_table"] == whole["cable_table"]  # the two folders' trials as one benchmark
    assert values["produced_by"]["bench_settings"]["folders"][str(folders[1])] == {"n_slots": 3,
                                                                                   "cable": "nylon-rope-4mm"}
    page = (tmp_path / "both" / "report.html").read_text()
    assert "<table class=\"cables\">" in page
    assert "keyframe 1 of " in page and "No trial video" not in page  # the examples' videos from their folders

    (tmp_path / "empty" / "trials").mkdir(parents=True)
    run = subprocess.run([sys.executable, str(script), str(tmp_path / "empty"), "--out", str(tmp_path / "x")],
                         capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert run.returncode == 2 and "no trial records" in run.stderr and len(run.stderr.splitlines()) == 1


def test_a_sweep_is_in_the_results_and_its_block_with_the_trials_left_out(tmp_path):
    import dataclasses

    swept = []
    for record in RECORDS:
        record = dataclasses.replace(record)
        if record.seed != 2:  # seed 2: records that name no angle
            object.__setattr__(record, "anchor_angle_deg", 10.0 * record.seed)
        swept.append(record)
    values = read_results(write_results(tmp_path, swept))
    assert values["anchor_angle_sweep_left_out"] == 4
    point = next(p for p in values["anchor_angle_sweep"] if (p["strategy"], p["cables"], p["anchor_angle_deg"]) ==
                 (PICK_AND_PLACE, "low rigidity", 30.0))
    assert (point["success"], point["trials"]) == (1, 1)
    block = results_markdown(values, "r.json")
    assert "Success against the anchor angle (4 trials name no angle, not counted):" in block
    assert "| pick-and-place | low rigidity | 30 | 1/1 |" in block
