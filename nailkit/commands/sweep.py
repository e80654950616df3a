"""``nailkit sweep``: inner radius x cable diameter x stroke x mu; CSV, figures, recommendation.

Writes into ``--out`` the files listed in :mod:`nailkit.model.study` and ends with the nail
``nailkit recommend`` gives for the design's gripper and the cable set (criterion:
:mod:`nailkit.model.recommend`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys

from nailkit.errors import DesignError


def axis(text: str, flag: str) -> tuple[float, ...]:
    """Parse START:STOP:STEP (inclusive), a comma list, or one number; an axis beyond the grid cap is refused."""
    from nailkit.limits import MAX_SWEEP_GRID_ROWS, check_count
    from nailkit.model.sweep import inclusive_range

    try:
        parts = [float(part) for part in text.split(":" if ":" in text else ",")]
    except ValueError:
        raise DesignError(flag, text, "expected START:STOP:STEP, a comma list or a number") from None
    if ":" in text:
        if len(parts) != 3:
            raise DesignError(flag, text, "expected START:STOP:STEP")
        start, stop, step = parts
        if step > 0 and stop >= start and math.isfinite(stop - start):  # else inclusive_range says why
            check_count(
                flag, math.floor((stop - start) / step) + 1, MAX_SWEEP_GRID_ROWS, "MAX_SWEEP_GRID_ROWS", "points"
            )
        return tuple(float(v) for v in inclusive_range(start, stop, step, flag))
    return tuple(parts)


SETTINGS = {"stroke_step": "stroke_step_mm", "mu": "mus", "lifted_length": "lifted_length_mm",
            "set_point_margin": "set_point_margin_mm"}
"""Flag dest -> SweepConfig field (the axes are parsed apart)."""


def add_arguments(parser) -> None:
    from nailkit.flags import default_text, names, non_negative, out_path, positive
    from nailkit.model.recommend import RecommendSettings as R
    from nailkit.model.study import SweepConfig as S

    parser.add_argument(
        "--design", metavar="D.toml",
        help="base design (gripper, stroke range, figure-1 nail, strength shape); default: the shipped default design",
    )
    parser.add_argument("--gripper", metavar="NAME", help="use this gripper profile instead of the design's")
    parser.add_argument(
        "--inner-radius", metavar="START:STOP:STEP",
        help=f"R_i axis, mm (default {default_text(S.inner_radii_mm, axis=True)})",
    )
    parser.add_argument("--cable-diameter", metavar="START:STOP:STEP",
                        help=f"D_c axis, mm (default {default_text(S.cable_diameters_mm, axis=True)})")
    parser.add_argument(
        "--stroke-step", type=positive, metavar="MM",
        help=f"stroke spacing of grid.csv (default {default_text(S.stroke_step_mm)})",
    )
    parser.add_argument("--mu", type=positive, nargs="+", metavar="X",
                        help=f"friction values (default {default_text(S.mus)}; the recommendation takes the largest)")
    parser.add_argument("--cables", type=names, metavar="NAME,...",
                        help="catalogue cables of the set (default: those within the design's cable diameter range)")
    parser.add_argument(
        "--lifted-length", type=positive, metavar="MM",
        help=f"lifted cable length L (default {default_text(S.lifted_length_mm)})",
    )
    parser.add_argument(
        "--set-point-margin", type=non_negative, metavar="MM",
        help=f"keep stroke set points this far inside 2 R_i (default {default_text(S.set_point_margin_mm)})",
    )
    parser.add_argument(
        "--min-safety-factor", type=positive, metavar="X",
        help=f"smallest envelope safety factor of the recommended nail (default {default_text(R.min_safety_factor)})",
    )
    parser.add_argument(
        "--out", type=out_path, default=DEFAULT_OUT, metavar="DIR", help="output folder (default %(default)s)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--json", action="store_true", help="print the recommendation as one JSON object")


DEFAULT_OUT = "out/sweep"
"""Output folder of a sweep run from the command line."""


def _config(args):
    from nailkit.cables import cable_catalogue, load_cable
    from nailkit.flags import given
    from nailkit.geometry.design import default_design, load_design, load_gripper
    from nailkit.model.study import SweepConfig, design_cables

    design = load_design(args.design) if args.design else default_design()
    if args.gripper:
        design = dataclasses.replace(design, gripper=load_gripper(args.gripper))
    if args.cables:
        cables = tuple(load_cable(name) for name in args.cables)
    else:
        cables = design_cables(design, cable_catalogue().values())
    axes = {field: axis(getattr(args, dest), f"--{dest.replace('_', '-')}")
            for dest, field in (("inner_radius", "inner_radii_mm"), ("cable_diameter", "cable_diameters_mm"))
            if getattr(args, dest) is not None}
    return SweepConfig(design=design, cables=cables, **given(args, SETTINGS), **axes, **_criterion(args))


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
