"""Clip datasheet: insertion and pull-out force of every catalogue slot type with every cable that fits.

Measured in simulation with :mod:`nailkit.sim.clip_rig` (a straight 240 mm stretch of the
catalogue cable, the routing world's 15 mm flex edges, both ends free): the **insertion** force
is the peak vertical force on a flat presser coming down at 10 mm/s from above the resting
stretch to the seated cable's top; the **pull-out** force is the upward force, growing at 2 N/s
on the stretch's middle vertex, at which the middle's underside passes the lip line (the wall
tops of an open slot); the **lever-out** moment is that of an upward force 30 mm past the
slot's exit, the stretch's far end pinned (where the nails lift the cable on the climb to the
next slot), about the exit when the middle leaves, N m ("held": still in at 40 N). Next to them,
what the tight-mode nails can push: the plan's tight squeeze P per side
(:func:`nailkit.planning.hand.tight_stroke_mm`, the shipped default design, 300 mm lifted) held
by friction on both jaws, 2 mu P, mu the planner's cable/jaw friction.
The arm itself (UR10-like, 150-330 N m shoulder/elbow torques) pushes far more than that, so the
nails' grip is the limit. But the paper's insert stands the nails just past the slot's end, so the
stretch inside the clip is pressed down only by the cable's own bending and tension, a few tenths
of a newton for a USB cable: a clip must be one-way. Acceptance (issue 21 and the lead's paper-layout
measurements): pull-out >= 2 N for every clip, insertion below 1 N (and below the nails' push).

Prints the table and writes ``OUT/clip_datasheet.csv`` and ``OUT/clip_datasheet.json``. Usage::

    python analysis/clip_datasheet.py --out out/clips [--kinds clip,open]
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

from nailkit.cables import cable_catalogue
from nailkit.errors import NailkitError
from nailkit.files import atomic_write, json_safe
from nailkit.geometry.design import default_design
from nailkit.planning.hand import tight_stroke_mm
from nailkit.planning.settings import PlannerSettings
from nailkit.sim.cable import ROUTING_EDGE_M
from nailkit.sim.clip_rig import RigSettings, insertion_force, lever_out_moment, pullout_force
from nailkit.slots import SLOT_KINDS, slot_catalogue

LIFTED_LENGTH_M = 0.3
"""Lifted cable length the tight squeeze is sized for here, m (the force model's default assumption)."""
RETENTION_MIN_N = 2.0
"""Issue 21's acceptance: a clip holds a seated stretch against at least this pull, N."""
INSERTION_MAX_N = 1.0
"""A clip takes a stretch pressed in with less than this, N: the paper's insert presses the stretch inside
the clip with a few tenths of a newton only (the cable's bending and tension; the nails stay outside)."""
COLUMNS = ("slot", "kind", "cable", "diameter_mm", "rest_gap_mm", "lip_line_mm", "insertion_n", "seated", "pullout_n",
           "lever_out_nm", "tight_squeeze_n", "nail_push_n", "retains", "insertable", "wall_s")


def nail_push_n(cable, design, settings: PlannerSettings) -> tuple[float, float]:
    """(tight squeeze per side N, the push it holds by friction on both jaws N)."""
    _, squeeze = tight_stroke_mm(design, cable, LIFTED_LENGTH_M, settings)
    return squeeze, 2 * settings.mu * squeeze


def measure(kinds: tuple[str, ...], rig: RigSettings) -> list[dict]:
    design, planner = default_design(), PlannerSettings()
    rows = []
    for slot in slot_catalogue().values():
        if slot.kind not in kinds:
            continue
        for cable in cable_catalogue().values():
            if not slot.fits(cable.diameter_mm):
                continue
            started = time.perf_counter()
            inserted = insertion_force(slot, cable, rig)
            pulled = pullout_force(slot, cable, rig)
            levered = lever_out_moment(slot, cable, rig)
            squeeze, push = nail_push_n(cable, design, planner)
            rows.append({
                "slot": slot.name, "kind": slot.kind, "cable": cable.name, "diameter_mm": cable.diameter_mm,
                "rest_gap_mm": round(slot.rest_gap_mm, 2),
                "lip_line_mm": round(slot.lips.height_mm if slot.lips else slot.wall_height_mm, 2),
                "insertion_n": round(float(inserted.peak_force_n), 3),
                "seated": bool(inserted.seated), "pullout_n": None if pulled is None else round(pulled, 3),
                "lever_out_nm": None if levered is None else round(levered, 3),
                "tight_squeeze_n": round(squeeze, 2), "nail_push_n": round(push, 2),
                "retains": bool(pulled is None or pulled >= RETENTION_MIN_N),
                "insertable": bool(inserted.seated and inserted.peak_force_n < min(push, INSERTION_MAX_N)),
                "wall_s": round(time.perf_counter() - started, 2),
            })
            print(_line(rows[-1]), flush=True)
    return rows


def _line(row: dict) -> str:
    pull = "held" if row["pullout_n"] is None else f"{row['pullout_n']:.2f}"
    lever = "held" if row["lever_out_nm"] is None else f"{row['lever_out_nm']:.3f}"
    return (f"{row['slot']:<10} {row['kind']:<5} {row['cable']:<16} {row['diameter_mm']:>5.1f} "
            f"{row['rest_gap_mm']:>5.1f} {row['lip_line_mm']:>5.1f} "
            f"{row['insertion_n']:>7.2f} {'yes' if row['seated'] else 'NO':>6} {pull:>7} {lever:>8} "
            f"{row['nail_push_n']:>7.1f} "
            f"{'yes' if row['retains'] else 'no':>7} {'yes' if row['insertable'] else 'no':>6}")


HEADER = (f"{'slot':<10} {'kind':<5} {'cable':<16} {'D mm':>5} {'gap':>5} {'line':>5} {'in N':>7} {'seated':>6} "
          f"{'out N':>7} {'lever Nm':>8} {'push N':>7} {'retains':>7} {'insert':>6}")


def _csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="folder for clip_datasheet.csv / .json")
    parser.add_argument("--kinds", default="clip,open", help=f"slot kinds, comma separated ({', '.join(SLOT_KINDS)})")
    args = parser.parse_args(argv)
    kinds = tuple(k.strip() for k in args.kinds.split(",") if k.strip())
    bad = [k for k in kinds if k not in SLOT_KINDS]
    if bad or not kinds:
        print(f"error: --kinds {args.kinds!r}: each must be one of {', '.join(SLOT_KINDS)}", file=sys.stderr)
        return 2
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
        rig = RigSettings()
        print(HEADER)
        rows = measure(kinds, rig)
        clips = [r for r in rows if r["kind"] == "clip"]
        ok = all(r["retains"] and r["insertable"] for r in clips)
        summary = {"rig": asdict(rig) | {"segment_m": ROUTING_EDGE_M}, "retention_min_n": RETENTION_MIN_N,
                   "insertion_max_n": INSERTION_MAX_N,
                   "lifted_length_m": LIFTED_LENGTH_M, "rows": rows,
                   "clips_accepted": ok}
        atomic_write(out / "clip_datasheet.csv", _csv(rows))
        atomic_write(out / "clip_datasheet.json", json.dumps(json_safe(summary), indent=1))
    except (NailkitError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"clips: {'all retain >= 2 N and insert below 1 N' if ok else 'NOT all accepted'}; "
          f"wrote {out / 'clip_datasheet.csv'} and .json")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
