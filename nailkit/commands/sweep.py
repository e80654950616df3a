"""``nailkit sweep``: inner radius x cable diameter x stroke x mu; CSV, figures, recommendation.

Writes into ``--out`` the files listed in :mod:`nailkit.model.study` and ends with the nail
``nailkit recommend`` gives for the design's gripper and the cable set (criterion:
:mod:`nailkit.model.recommend`).
"""

from __future__ import annotations

import dataclasses
import json
import sys

from nailkit.errors import DesignError
from nailkit.model.force import DEFAULT_LIFTED_LENGTH_MM


def axis(text: str, flag: str) -> tuple[float, ...]:
    """Parse START:STOP:STEP (inclusive), a comma list, or one number."""
    from nailkit.model.sweep import inclusive_range

    try:
        parts = [float(part) for part in text.split(":" if ":" in text else ",")]
    except ValueError:
        raise DesignError(flag, text, "expected START:STOP:STEP, a comma list or a number") from None
    if ":" in text:
        if len(parts) != 3:
            raise DesignError(flag, text, "expected START:STOP:STEP")
        return tuple(float(v) for v in inclusive_range(*parts, flag))
    return tuple(parts)


def add_arguments(parser) -> None:
    parser.add_argument("--design", metavar="D.toml", default="robotiq-2f140-default",
                        help="base design (gripper, stroke range, figure-1 nail, strength shape); default: %(default)s")
    parser.add_argument("--gripper", metavar="NAME", help="use this gripper profile instead of the design's")
    parser.add_argument("--inner-radius", default="4:60:1", metavar="START:STOP:STEP", help="R_i axis, mm (default %(default)s)")
    parser.add_argument("--cable-diameter", default="2:30:1", metavar="START:STOP:STEP", help="D_c axis, mm (default %(default)s)")
    parser.add_argument("--stroke-step", type=float, default=2.0, metavar="MM", help="stroke spacing of grid.csv (default %(default)s)")
    parser.add_argument("--mu", type=float, nargs="+", default=[0.3, 0.5, 0.7], metavar="X",
                        help="friction values (default 0.3 0.5 0.7; the recommendation takes the largest)")
    parser.add_argument("--cables", metavar="NAME,...",
                        help="catalogue cables of the set (default: those within the design's cable diameter range)")
    parser.add_argument("--lifted-length", type=float, default=DEFAULT_LIFTED_LENGTH_MM, metavar="MM", help="lifted cable length L (default %(default)s)")
    parser.add_argument("--set-point-margin", type=float, default=1.0, metavar="MM",
                        help="keep stroke set points this far inside 2 R_i (default %(default)s)")
    parser.add_argument("--min-safety-factor", type=float, metavar="X",
                        help="smallest envelope safety factor of the recommended nail (default 2)")
    parser.add_argument("--out", default="out/sweep", metavar="DIR", help="output folder (default %(default)s)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print the recommendation as one JSON object")


def _config(args):
    from nailkit.geometry.design import load_design, load_gripper
    from nailkit.model.study import SweepConfig, design_cables
    from nailkit.cables import cable_catalogue, load_cable

    design = load_design(args.design)
    if args.gripper:
        design = dataclasses.replace(design, gripper=load_gripper(args.gripper)).validate()
    if args.cables:
        cables = tuple(load_cable(name.strip()) for name in args.cables.split(",") if name.strip())
    else:
        cables = design_cables(design, cable_catalogue().values())
    return SweepConfig(
        design=design,
        cables=cables,
        inner_radii_mm=axis(args.inner_radius, "--inner-radius"),
        cable_diameters_mm=axis(args.cable_diameter, "--cable-diameter"),
        stroke_step_mm=args.stroke_step,
        mus=tuple(args.mu),
        lifted_length_mm=args.lifted_length,
        set_point_margin_mm=args.set_point_margin,
        **_criterion(args),
    ).validate()


def _criterion(args) -> dict:
    """``recommend=`` for SweepConfig when a criterion flag was given (else its defaults hold)."""
    if args.min_safety_factor is None:
        return {}
    from nailkit.model.recommend import RecommendSettings

    return {"recommend": dataclasses.replace(RecommendSettings(), min_safety_factor=args.min_safety_factor)}


def run(args) -> int:
    from pathlib import Path

    from nailkit.model.report import sweep_summary_lines
    from nailkit.model.study import run_sweep

    config = _config(args)
    out = Path(args.out)
    result = run_sweep(config, out, progress=not args.no_progress and sys.stderr.isatty())
    if args.json:
        print(json.dumps(result.report, allow_nan=False))
    else:
        print("\n".join(sweep_summary_lines(config, result, out)))
    return 0
