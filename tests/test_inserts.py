"""Insert success per anchor-angle band and per cable, from hand-made records against hand counts."""

from __future__ import annotations

import csv
import dataclasses
import io
import math

import numpy as np
import pytest

from nailkit.planning.plan import PICK_AND_PLACE, SINGLE_GRASP
from nailkit.routing.inserts import ALL_CABLES, band_of, insert_band_table, inserts_csv, trial_inserts
from nailkit.routing.tables import write_tables
from nailkit.routing_world.scenario import anchor_angles_deg, declared_layout
from nailkit.slots import load_slot
from test_bench_tables import RECORDS, ROPE, USB
from test_layouts import _anchored_angles

STRATEGIES = (SINGLE_GRASP, PICK_AND_PLACE)


def turned(record, slot_index: int, degrees: float):
    """The record with slot ``slot_index`` (0-based) turned about its centre by ``degrees``."""
    slots = list(record.slots_truth)
    a = math.radians(degrees)
    slots[slot_index] = dataclasses.replace(slots[slot_index], axis=(math.cos(a), math.sin(a), 0.0))
    return dataclasses.replace(record, slots_truth=tuple(slots))


def test_anchor_angles_follow_the_route_from_the_fixed_end():
    # slot 1 on the fixed end's line but turned 25 deg; slot 2 straight ahead of slot 1's centre
    angles = anchor_angles_deg((0.0, 0.0, 0.01), [(0.1, 0.0), (0.2, 0.0)],
                                     [(math.cos(math.radians(25)), math.sin(math.radians(25))), (1.0, 0.0)],
                                     [0.04, 0.04])
    exit_1 = np.array([0.1, 0.0]) + 0.02 * np.array([math.cos(math.radians(25)), math.sin(math.radians(25))])
    line = np.array([0.2, 0.0]) - exit_1
    assert angles == pytest.approx([25.0, -math.degrees(math.atan2(line[1], line[0]))])
    assert band_of(angles[0]) == "20-30" and band_of(-9.99) == "< 10" and band_of(30.0) == ">= 30"


def test_anchor_angles_are_those_the_paper_layout_bounds():
    paper = declared_layout("paper")
    for seed in (1, 2):
        layout = paper.scenario(seed, "usb-6mm", 3, "l515").layout()
        lengths = [load_slot(s.slot_type).length_mm / 1000 for s in layout.slots]
        angles = anchor_angles_deg(layout.fixed_end_m, [s.centre_xy_m for s in layout.slots],
                                   [s.axis for s in layout.slots], lengths)
        assert angles == pytest.approx([axis for _, axis in _anchored_angles(layout)])
        assert np.all(np.abs(angles) <= 15.0 + 1e-6)


def test_inserts_per_band_and_cable_match_hand_counts():
    # in line: every anchor angle under 10 deg (slot 1's line from the fixed end is at most 1.7 deg off)
    header, rows = insert_band_table(RECORDS, STRATEGIES, [USB, ROPE])
    cells = {row[0]: dict(zip(header[1:], row[1:])) for row in rows}
    assert list(cells) == [USB, ROPE, ALL_CABLES]
    # single grasp: USB seeds 1-2 seat all three, seed 3 (3 mm off) none; rope seed 1 folds before slot 3,
    # seed 2 crashed (no truth: no insert), seed 3 seats all
    assert cells[USB][f"{SINGLE_GRASP} < 10"] == "6/9" and cells[ROPE][f"{SINGLE_GRASP} < 10"] == "5/6"
    assert cells[ALL_CABLES][f"{SINGLE_GRASP} < 10"] == "11/15"
    # pick-and-place: USB 3 + 2 + 2 (two folded), rope 0 + 0 + 3 (two misaligned)
    assert cells[USB][f"{PICK_AND_PLACE} < 10"] == "7/9" and cells[ROPE][f"{PICK_AND_PLACE} < 10"] == "3/9"
    assert all(cells[c][f"{s} {b}"] == "-" for c in cells for s in STRATEGIES for b in ("10-20", "20-30", ">= 30"))


def test_a_turned_slot_moves_its_insert_and_the_next_slots_anchor():
    record = turned(RECORDS[0], 1, 25.0)  # usb-6mm single grasp seed 1: all three seated
    inserts = trial_inserts(record)
    assert [(i.slot, i.band, i.seated) for i in inserts] == [(1, "< 10", True), (2, "20-30", True),
                                                             (3, "< 10", True)]
    half = record.slots_truth[1].length_m / 2  # slot 2's exit moved off the line: slot 3 is seen from aside
    exit_2 = np.array([0.2, 0.0]) + half * np.array([math.cos(math.radians(25)), math.sin(math.radians(25))])
    line = np.array([0.3, 0.0]) - exit_2
    assert inserts[2].anchor_angle_deg == pytest.approx(-math.degrees(math.atan2(line[1], line[0])))
    assert inserts[2].anchor_angle_deg > 1.0


def test_a_trial_stopped_early_tried_only_the_inserts_it_reached():
    record = RECORDS[0]
    stopped = dataclasses.replace(record, phase_trace=record.phase_trace[:1])  # ended after insert_1
    assert [i.slot for i in trial_inserts(stopped)] == [1]
    pnp = next(r for r in RECORDS if r.strategy == PICK_AND_PLACE and r.cable == USB and r.seed == 1)
    assert [i.slot for i in trial_inserts(pnp)] == [1, 2, 3]  # judged at the end of place_j


def test_inserts_csv_is_written_with_the_tables(tmp_path):
    paths = write_tables(tmp_path / "out", RECORDS)
    assert "inserts.csv" in {p.name for p in paths}
    rows = list(csv.DictReader(io.StringIO((tmp_path / "out" / "inserts.csv").read_text())))
    assert rows == list(csv.DictReader(io.StringIO(inserts_csv(RECORDS))))
    assert len(rows) == 15 + 18 and {r["band"] for r in rows} == {"< 10"}
    assert "## Inserts against the anchor angle" in (tmp_path / "out" / "table.md").read_text()
