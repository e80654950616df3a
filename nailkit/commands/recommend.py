"""``nailkit recommend``: the smallest nail with a robust slack window for every cable of a set.

Writes a design TOML (a valid ``nailkit design`` input), its printable set, the recommendation
figure, ``recommendation.json`` and a short report into ``--out``, all or nothing; the criterion
is :mod:`nailkit.model.recommend`. ``--verify`` picks each cable up in MuJoCo (a long cable,
one end clamped) at its recommended set point before anything is written (10-40 s a cable).
"""

from __future__ import annotations

import dataclasses
import json
import sys

from nailkit.errors import DesignError

SETTING_FLAGS = {  # flag -> RecommendSettings field
    "diameter_tolerance": "diameter_tolerance",
    "stroke_steps": "stroke_steps",
    "positioning_error": "positioning_error_mm",
    "min_safety_factor": "min_safety_factor",
    "mu": "mu",
}


def add_arguments(parser) -> None:
    from nailkit.flags import file_stem, out_path, positive

    parser.add_argument("--gripper", required=True, metavar="NAME", help="gripper profile (designs/grippers/)")
    parser.add_argument(
        "--cables", required=True, metavar="NAME,...", help="catalogue cables the nail must serve (sim/cables.toml)"
    )
    parser.add_argument(
        "--material", metavar="M", help="print material (designs/materials/materials.toml; default the design default)"
    )
    parser.add_argument(
        "--name", type=file_stem, metavar="NAME", help="design name, the TOML's stem (default GRIPPER-recommended)"
    )
    parser.add_argument(
        "--out", type=out_path, default="out/recommend", metavar="DIR", help="output folder (default %(default)s)"
    )
    parser.add_argument(
        "--diameter-tolerance", type=positive, metavar="X", help="relative cable diameter tolerance +- (default 0.05)"
    )
    parser.add_argument(
        "--stroke-steps", type=positive, metavar="N",
        help="set-point error to absorb, position steps each way (default 1)",
    )
    parser.add_argument("--positioning-error", type=positive, metavar="MM", help="lateral approach error (default 5)")
    parser.add_argument(
        "--min-safety-factor", type=positive, metavar="X", help="least envelope safety factor (default 2)"
    )
    parser.add_argument("--mu", type=positive, metavar="X", help="flat-pad friction the nail must beat (default 0.7)")
    parser.add_argument(
        "--verify", action="store_true", help="pick every cable up in simulation at its set point (slow)"
    )
    parser.add_argument(
        "--verify-length", type=positive, metavar="MM",
        help="cable length of the --verify pickups, >= 600 (default 1000)",
    )
    parser.add_argument("--json", action="store_true", help="print recommendation.json instead of the report")


def settings_from(args):
    """:class:`RecommendSettings` with the given flags applied onto its defaults."""
    from nailkit.model.recommend import RecommendSettings

    given = {field: getattr(args, flag) for flag, field in SETTING_FLAGS.items() if getattr(args, flag) is not None}
    return dataclasses.replace(RecommendSettings(), **given)


def run(args) -> int:
    from nailkit.cables import load_cable
    from pathlib import Path

    from nailkit.errors import InputFileError
    from nailkit.geometry.design import load_gripper, load_material
    from nailkit.model.recommend import recommend
    from nailkit.model.recommend_files import JSON_NAME, report_lines, write_recommendation

    names = [n.strip() for n in args.cables.split(",") if n.strip()]
    if not names:
        raise DesignError("cables", args.cables, "needs at least one catalogue cable name")
    if args.verify_length is not None and not args.verify:
        raise DesignError("verify_length", args.verify_length, "applies only with --verify")
    if not args.out:
        raise DesignError("out", args.out, "needs a folder name")
    if Path(args.out).exists() and not Path(args.out).is_dir():  # before the slow part
        raise InputFileError(f"{args.out}: exists and is not a folder")
    cables = [load_cable(n) for n in names]
    gripper = load_gripper(args.gripper)
    if args.material is not None:
        load_material(args.material)
    rec = recommend(gripper, cables, settings_from(args), args.material)
    name = f"{gripper.name}-recommended" if args.name is None else args.name
    rows = lines = None
    if args.verify and rec.best is not None:
        from nailkit.sim.verify import verify_design, verify_lines

        design = rec.design(name)
        progress = (
            (lambda row: print(f"  verified {row.cable}: {'ok' if row.success else row.reason}", file=sys.stderr))
            if sys.stderr.isatty()
            else None
        )
        length = {} if args.verify_length is None else {"cable_length_mm": args.verify_length}
        rows = verify_design(design, rec.best.fits, rec.cables, progress=progress, **length)
        lines = verify_lines(rows)
    if rec.best is None:
        print("\n".join(report_lines(rec, name)))
        return 1
    paths = write_recommendation(
        rec, args.out, name, description=_description(rec), verify_rows=rows, verify_lines=lines
    )
    if args.json:
        print(json.dumps(json.loads((paths[0].parent / JSON_NAME).read_text()), allow_nan=False))
    else:
        print("\n".join(report_lines(rec, name, lines)))
        print(f"wrote {len(paths)} files to {args.out}")
    failed = rows is not None and any(not r.success and r.rigidity != "low" for r in rows)
    return 1 if rec.choice is None or failed else 0


def _description(rec) -> str:
    low, high = min(c.diameter_mm for c in rec.cables), max(c.diameter_mm for c in rec.cables)
    verdict = "recommended" if rec.choice is not None else "best compromise"
    return (
        f"2+1 nail set for the {rec.gripper.display_name}, cables {low:g}-{high:g} mm ({verdict} by nailkit recommend)"
    )
