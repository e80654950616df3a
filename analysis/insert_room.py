"""Single-grasp inserts of routing benchmark folders against what a clamped beam predicts: can the held cable lie
within its channel at all, from where its anchor leaves it?

    python analysis/insert_room.py OUT [OUT2 ...]

Per insert of every single-grasp record (its scene rebuilt from the record's seed, cable and settings): the planner's
insert-end fit (:func:`nailkit.planning.cable_shape.insert_pose`, within the record's planner bounds) computed from the
*true* anchor (the clamp's direction for slot 1, the previous slot's exit and axis after), its residual -- the largest
lateral offset of the predicted cable from the channel's centreline over the slot, mm -- against the channel's room
(inner width less the cable's diameter, halved, mm), and whether the insert put the slot in (inside fraction >= the
scorer's 60 % at the end of ``insert_j``). Then per folder and per cable: inserts in, by residual / room band. Truth is
used here for analysis only; the planner fits the perceived anchors.
"""

from __future__ import annotations

import json
import math
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from insert_phase_summary import ROUTED, last_state
from nailkit.cables import load_cable
from nailkit.planning.cable_shape import insert_pose
from nailkit.planning.hand import hand_parameters
from nailkit.planning.single_grasp import past_end_m
from nailkit.routing.settings import RoutingSettings
from nailkit.geometry.design import load_design
from nailkit.slots import load_slot
from nailkit.units import mm_to_m

BANDS = (0.0, 0.5, 1.0, 2.0, 4.0, math.inf)
"""Edges of the residual / room bands."""


def insert_rows(record: dict) -> list[dict]:
    """One row per slot the record's plan inserted: cable, seed, slot, residual mm, room mm, inserted (or None)."""
    settings = RoutingSettings.from_dict(record["routing_settings"])
    planner, cable = settings.planner, load_cable(record["cable"])
    layout = settings.declared_layout().scenario(record["seed"], record["cable"], len(record["slots_truth"]),
                                                 record["noise"]).layout()
    hand = hand_parameters(load_design(record["design"]["name"]), cable, 0.0, planner)
    anchor = np.array(layout.fixed_end_m[:2])
    direction = np.array([math.cos(layout.clamp_yaw_rad), math.sin(layout.clamp_yaw_rad)])
    rows = []
    for j, placement in enumerate(layout.slots, start=1):
        slot = load_slot(placement.slot_type)
        length = mm_to_m(slot.length_mm)
        centre = np.array(placement.centre_xy_m)
        axis = np.array([math.cos(placement.yaw_rad), math.sin(placement.yaw_rad)])
        past_end = float(past_end_m(hand.w_g_m, length, planner.delta_m))
        pose = insert_pose(anchor, direction, centre, axis, length, past_end, hand.r_g_m, planner.insert_max_shift_m,
                           planner.insert_max_turn_rad)
        state = last_state(record["phase_trace"], f"insert_{j}")
        rows.append(dict(cable=record["cable"], seed=record["seed"], slot=j, residual_mm=pose.residual_m * 1e3,
                         room_mm=(slot.inner_width_mm - cable.diameter_mm) / 2,
                         inserted=None if state is None else state["inside_fraction"][j - 1] >= ROUTED))
        anchor, direction = centre + length / 2 * axis, axis
    return rows


def band_counts(rows: list[dict]) -> list[tuple[str, int, int]]:
    """(band label, inserts in, inserts tried) per residual / room band."""
    out = []
    for lo, hi in zip(BANDS, BANDS[1:]):
        tried = [r for r in rows if r["inserted"] is not None and lo <= r["residual_mm"] / r["room_mm"] < hi]
        out.append((f"[{lo:g}, {hi:g})", sum(r["inserted"] for r in tried), len(tried)))
    return out


def summarise(folder: Path) -> None:
    rows = []
    for path in sorted((folder / "trials").glob("*single-grasp*.json")):
        rows += insert_rows(json.loads(path.read_text()))
    print(f"{folder}: {len(rows)} slots")
    print("  residual / room: " + ", ".join(f"{label} {a}/{n}" for label, a, n in band_counts(rows)))
    by_cable = defaultdict(list)
    for row in rows:
        by_cable[row["cable"]].append(row)
    for cable, cable_rows in sorted(by_cable.items()):
        residuals = np.array([r["residual_mm"] for r in cable_rows])
        fits = [r for r in cable_rows if r["inserted"] is not None and r["residual_mm"] <= r["room_mm"]]
        misses = [r for r in cable_rows if r["inserted"] is not None and r["residual_mm"] > r["room_mm"]]
        fit_in, miss_in = sum(r["inserted"] for r in fits), sum(r["inserted"] for r in misses)
        print(f"  {cable:16s} room {cable_rows[0]['room_mm']:4.1f} mm, residual median {np.median(residuals):4.1f} "
              f"max {residuals.max():4.1f} mm; in where it fits the room {fit_in}/{len(fits)}, where it does not "
              f"{miss_in}/{len(misses)}")


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__.splitlines()[2].strip(), file=sys.stderr)
        return 2
    for folder in map(Path, argv):
        summarise(folder)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
