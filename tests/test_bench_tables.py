"""Benchmark tables and figures from hand-made records against hand-counted numbers; the paper's column."""

from __future__ import annotations

import csv
import dataclasses
import io
import math
import xml.etree.ElementTree as ET

import pytest
from PIL import Image

from bench_trials import laid_record
from nailkit.cables import PaperResult, cable_catalogue
from nailkit.errors import DesignError
from nailkit.planning.plan import PICK_AND_PLACE, SINGLE_GRASP
from nailkit.routing.bench import failure_record, make_tasks
from nailkit.routing.record import DesignRef
from nailkit.routing.tables import (
    FIGURES,
    UNKNOWN_PHASE,
    Spread,
    cable_table,
    failure_phase_table,
    strategy_summaries,
    sweep_points,
    write_tables,
)

DESIGN = DesignRef("hand-made", "ab" * 32)
USB, ROPE = "usb-6mm", "nylon-rope-4mm"
# (cable, strategy, seed) -> outcome and squeeze force (N); "crash" = the trial function raised
OUTCOMES = {
    (USB, SINGLE_GRASP, 1): ("success", 10.0), (USB, SINGLE_GRASP, 2): ("success", 12.0),
    (USB, SINGLE_GRASP, 3): ("misaligned", 14.0),
    (ROPE, SINGLE_GRASP, 1): ("folded", 10.0), (ROPE, SINGLE_GRASP, 2): ("crash", math.nan),
    (ROPE, SINGLE_GRASP, 3): ("success", 8.0),
    (USB, PICK_AND_PLACE, 1): ("success", 30.0), (USB, PICK_AND_PLACE, 2): ("folded", 34.0),
    (USB, PICK_AND_PLACE, 3): ("folded", 32.0),
    (ROPE, PICK_AND_PLACE, 1): ("misaligned", 20.0), (ROPE, PICK_AND_PLACE, 2): ("misaligned", 22.0),
    (ROPE, PICK_AND_PLACE, 3): ("success", 24.0),
}


def hand_made_records():
    records = []
    for task in make_tasks(DESIGN, [USB, ROPE], [1, 2, 3], [SINGLE_GRASP, PICK_AND_PLACE], "ur10", "l515"):
        outcome, squeeze = OUTCOMES[(task.cable, task.strategy, task.seed)]
        if outcome == "crash":
            record = failure_record(task, RuntimeError("boom"))
        else:
            record = laid_record(task, offset_m=0.003 if outcome == "misaligned" else 0.0,
                                 folded=outcome == "folded", squeeze_n=squeeze)
        assert (record.failure_reason or "success") == {"crash": "other"}.get(outcome, outcome)
        records.append(record)
    return records


RECORDS = hand_made_records()


def test_table_matches_hand_counts():
    table = cable_table(RECORDS)
    assert table.strategies == (SINGLE_GRASP, PICK_AND_PLACE)
    got = {row.label: [(t.success, t.trials, t.folded, t.misaligned, t.other) for t in row.tallies]
           for row in table.rows}
    assert list(got) == ["USB cable", "Nylon rope", "medium + high rigidity", "low rigidity", "all cables"]
    assert got["USB cable"] == [(2, 3, 0, 1, 0), (1, 3, 2, 0, 0)]
    assert got["Nylon rope"] == [(1, 3, 1, 0, 1), (1, 3, 0, 2, 0)]
    assert got["medium + high rigidity"] == got["USB cable"]
    assert got["low rigidity"] == got["Nylon rope"]
    assert got["all cables"] == [(3, 6, 1, 1, 1), (2, 6, 2, 2, 0)]
    papers = [row.paper for row in table.rows]
    assert papers == [PaperResult(5, 5, 0, 0), PaperResult(0, 5, 5, 0), PaperResult(5, 5, 0, 0),
                      PaperResult(0, 5, 5, 0), PaperResult(5, 10, 5, 0)]
    sg, pnp = strategy_summaries(RECORDS, table.strategies)
    assert (sg.trials, sg.squeeze_N, sg.mean_grasps) == (6, Spread(pytest.approx(10.8), 10.0, 14.0), 1.0)
    assert (pnp.trials, pnp.squeeze_N, pnp.mean_grasps) == (6, Spread(pytest.approx(27.0), 27.0, 34.0), 3.0)
    assert (sg.jaw_force_N, pnp.jaw_force_N.max) == (Spread(pytest.approx(11.8), 11.0, 15.0), 35.0)  # squeeze + 1 N
    assert sg.tension_N == Spread(1.0, 1.0, 1.0)  # the crashed trial measured none
    assert (sg.mean_wall_time_s, sg.mean_sim_time_s) == (pytest.approx(0.01), 2.0)


def test_where_the_trials_failed_counts_reason_and_phase_per_strategy():
    lines = failure_phase_table(RECORDS, (SINGLE_GRASP, PICK_AND_PLACE))
    assert [(f.letter, f.phase, f.counts) for f in lines] == [
        ("A", "place_1", (0, 2)), ("B", "place_1", (0, 2)), ("A", "insert_1", (1, 0)), ("B", "insert_1", (1, 0)),
        ("C", UNKNOWN_PHASE, (1, 0))]
    assert failure_phase_table(RECORDS, (PICK_AND_PLACE,))[0].counts == (2,)


def test_sweep_points_group_the_records_that_carry_an_anchor_angle():
    """Per strategy, cable group and angle: trials routed / run and inserts seated / tried; every record counts in
    its rigidity class, and a stiff one also in the medium + high total."""
    assert sweep_points(RECORDS, (SINGLE_GRASP, PICK_AND_PLACE)) == []  # the default layout fixes no angle
    swept = []
    for record in RECORDS:
        record = dataclasses.replace(record)
        object.__setattr__(record, "anchor_angle_deg", 30.0 if record.seed == 1 else 0.0)
        swept.append(record)
    # seed 3's USB record stands for a high-rigidity cable (its catalogue entry, the hose's)
    hose = next(r for r in swept if (r.cable, r.strategy, r.seed) == (USB, SINGLE_GRASP, 3))
    object.__setattr__(hose, "cable", "pvc-hose-20mm")
    points = {(p.strategy, p.cables, p.anchor_angle_deg): (p.tally.success, p.tally.trials,
                                                           p.inserts_seated, p.inserts_tried)
              for p in sweep_points(swept, (SINGLE_GRASP, PICK_AND_PLACE))}
    stiff, medium, high, low = "medium + high rigidity", "medium rigidity", "high rigidity", "low rigidity"
    assert points == {
        (SINGLE_GRASP, stiff, 0.0): (1, 2, 3, 6), (SINGLE_GRASP, stiff, 30.0): (1, 1, 3, 3),
        (SINGLE_GRASP, medium, 0.0): (1, 1, 3, 3), (SINGLE_GRASP, medium, 30.0): (1, 1, 3, 3),
        (SINGLE_GRASP, high, 0.0): (0, 1, 0, 3),
        (SINGLE_GRASP, low, 0.0): (1, 2, 3, 3), (SINGLE_GRASP, low, 30.0): (0, 1, 2, 3),  # the crash tried none
        (PICK_AND_PLACE, stiff, 0.0): (0, 2, 4, 6), (PICK_AND_PLACE, stiff, 30.0): (1, 1, 3, 3),
        (PICK_AND_PLACE, medium, 0.0): (0, 2, 4, 6), (PICK_AND_PLACE, medium, 30.0): (1, 1, 3, 3),
        (PICK_AND_PLACE, low, 0.0): (1, 2, 3, 6), (PICK_AND_PLACE, low, 30.0): (0, 1, 0, 3)}
    assert not any(p.total for p in sweep_points(swept, (SINGLE_GRASP,)) if p.cables != stiff)


def test_written_tables_and_figures(tmp_path):
    paths = write_tables(tmp_path / "out", RECORDS)
    assert sorted(p.name for p in paths) == sorted(["trials.csv", "table.md", "table.csv", "inserts.csv"] +
                                                   [f"{f}.{x}" for f in FIGURES for x in ("png", "svg")])
    rows = list(csv.DictReader(io.StringIO((tmp_path / "out" / "table.csv").read_text())))
    usb = rows[0]
    assert (usb["category"], usb["cable"], usb["diameter_mm"], usb["rigidity"]) == ("USB cable", USB, "6", "medium")
    assert [usb[f"{SINGLE_GRASP}_{k}"] for k in ("success", "trials", "failures_a", "failures_b", "failures_c")] == \
        ["2", "3", "0", "1", "0"]
    assert [usb[f"paper_{k}"] for k in ("success", "trials", "failures_a", "failures_b")] == ["5", "5", "0", "0"]
    assert rows[-1]["category"] == "all cables" and rows[-1][f"{PICK_AND_PLACE}_failures_b"] == "2"

    md = (tmp_path / "out" / "table.md").read_text()
    assert "| Nylon rope | 4 | low | 1/3 | 1 | 0 | 1 | 1/3 | 0 | 2 | 0 | 0/5 (A:5 B:0) |" in md
    assert "| single-grasp | 6 | 10.8 | 10.0 | 14.0 | 11.8 | 15.0 | 1.0 | 1.0 | 1.0 | 1.00 | 0.0 | 2.0 |" in md
    assert ("| Failure | During | single-grasp | pick-and-place |\n| --- | --- | --- | --- |\n"
            "| A | place_1 | 0 | 2 |\n") in md and "| C | an unknown phase | 1 | 0 |\n" in md

    trials = list(csv.DictReader(io.StringIO((tmp_path / "out" / "trials.csv").read_text())))
    assert len(trials) == 12
    crash = next(t for t in trials if t["cable"] == ROPE and t["seed"] == "2" and t["strategy"] == SINGLE_GRASP)
    assert crash["failure_reason"] == "other" and crash["failure_kind"] == "exception" and crash["peak_squeeze_N"] == ""
    miss = next(t for t in trials if t["cable"] == USB and t["seed"] == "3" and t["strategy"] == SINGLE_GRASP)
    assert miss["failure_kind"] == "missed_slot" and float(miss["slot1_lateral_offset_mm"]) == pytest.approx(3.0)
    assert miss["slot1_routed"] == "False" and miss["n_slots"] == "3"

    for stem in FIGURES:
        with Image.open(tmp_path / "out" / f"{stem}.png") as image:
            assert image.width > 300 and image.height > 300
        assert ET.parse(tmp_path / "out" / f"{stem}.svg").getroot().tag.endswith("svg")


def test_one_table_is_one_benchmark():
    other = laid_record(make_tasks(DesignRef("b", "cd" * 32), [USB], [1], [SINGLE_GRASP], "ur10", "l515")[0])
    with pytest.raises(DesignError, match="design"):
        cable_table(RECORDS + [other])


def test_uncatalogued_cables_get_their_own_rows():
    task = make_tasks(DESIGN, ["my-cable"], [1], [SINGLE_GRASP], "ur10", "l515")[0]
    crash = failure_record(task, RuntimeError("boom"))
    table = cable_table(RECORDS + [crash, laid_record(dataclasses.replace(task, seed=2))])
    mine = next(row for row in table.rows if row.cable == "my-cable")
    assert (mine.label, mine.diameter_mm, mine.rigidity, mine.paper) == ("my-cable", pytest.approx(6.0), "", None)
    assert [(t.success, t.trials, t.other) for t in mine.tallies] == [(1, 2, 1), (0, 0, 0)]
    assert table.rows[-1].paper is None  # the paper has no result for my-cable: no total either
    only_crash = cable_table([crash])
    assert math.isnan(only_crash.rows[0].diameter_mm)


def test_catalogue_holds_the_papers_table_one():
    catalogue = cable_catalogue()
    stiff = [c.paper for c in catalogue.values() if c.rigidity != "low"]
    assert (
        len(stiff) == 7 and sum(p.success for p in stiff) == 31 and sum(p.trials for p in stiff) == 35
    )  # the text's 31/35
    assert catalogue["nylon-rope-8mm"].paper == PaperResult(1, 5, 3, 1)


def test_paper_fields_come_all_or_none(tmp_path):
    path = tmp_path / "cables.toml"
    path.write_text('[c]\ndiameter_mm = 5\nlinear_density_g_per_m = 10\nyoungs_modulus_mpa = 5\n'
                    'paper_success = 4\npaper_trials = 5\n')
    with pytest.raises(DesignError, match="paper_failures_a"):
        cable_catalogue(path)
    path.write_text('[c]\ndiameter_mm = 5\nlinear_density_g_per_m = 10\nyoungs_modulus_mpa = 5\n'
                    'paper_success = 4\npaper_trials = 5\npaper_failures_a = 1\npaper_failures_b = 1\n')
    with pytest.raises(DesignError, match="paper_trials"):
        cable_catalogue(path)
    path.write_text('[c]\ndiameter_mm = 5\nlinear_density_g_per_m = 10\nyoungs_modulus_mpa = 5\n')
    assert cable_catalogue(path)["c"].paper is None
