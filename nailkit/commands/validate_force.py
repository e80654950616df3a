"""``nailkit validate-force``: simulated contact forces against the model N_c(d) over the slack window.

Exit code 0 when every simulation settled healthy (whether or not within tolerance: see the
summary), 1 when one failed (MuJoCo warning, NaN, not at rest, cable lost), 2 on bad input.
"""

from __future__ import annotations

import json


SETTINGS = {
    "cable": "cable_model",
    "friction": "friction",
    "length": "cable_length_mm",
    "facet_angle": "facet_angle_deg",
}
"""Flag dest -> ValidationSettings field."""


def add_arguments(parser) -> None:
    import inspect

    from nailkit.flags import count, facet_angle, non_negative, out_path, positive
    from nailkit.limits import MAX_VALIDATION_STROKES
    from nailkit.sim.force_validation import ValidationSettings as S, validate_force

    strokes = inspect.signature(validate_force).parameters["count"].default
    parser.add_argument("--design", required=True, metavar="D.toml", help="design TOML file or shipped design name")
    parser.add_argument("--cable-diameter", type=positive, required=True, metavar="MM",
                        help="cable diameter D_c (the catalogue cable of that diameter, else the nearest one rescaled)")
    parser.add_argument(
        "--strokes",
        type=count(MAX_VALIDATION_STROKES, "MAX_VALIDATION_STROKES"),
        metavar="N",
        help=f"strokes evenly inside the slack window (default {strokes}, at most {MAX_VALIDATION_STROKES})",
    )
    parser.add_argument(
        "--cable", choices=("rigid", "flex"), help=f"rigid capsule or flexcomp cable (default {S.cable_model})"
    )
    parser.add_argument(
        "--friction", type=non_negative, metavar="MU",
        help=f"friction coefficient (default {S.friction:g}: frictionless)",
    )
    parser.add_argument("--length", type=positive, metavar="MM", help=f"cable length L (default {S.cable_length_mm:g})")
    parser.add_argument(
        "--facet-angle", type=facet_angle, metavar="DEG",
        help="facet angle of the collision boxes (default: the design's)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object (settings, summary, rows)")
    parser.add_argument(
        "--plot", type=out_path, metavar="FILE", help="write a figure overlaying model and simulation (PNG/PDF/SVG)"
    )


def run(args) -> int:
    from nailkit.flags import apply
    from nailkit.geometry.design import load_design
    from nailkit.sim.force_validation import ValidationSettings, cable_for_diameter, validate_force
    from nailkit.sim.report import table_lines
    from nailkit.files import check_folder
    from nailkit.sim.validation_plot import figure_format, plot_validation

    if args.plot:  # a bad file name fails before the simulations run
        figure_format(check_folder(args.plot))
    design = load_design(args.design)
    settings = apply(ValidationSettings(), args, SETTINGS)
    counts = {} if args.strokes is None else {"count": args.strokes}
    result = validate_force(design, cable_for_diameter(args.cable_diameter), settings=settings, **counts)
    if args.plot:
        plot_validation(result, args.plot)
    if args.json:
        print(json.dumps(result.to_dict(), indent=1, allow_nan=False))
    else:
        print("\n".join(table_lines(result)))
        if args.plot:
            print(f"wrote {args.plot}")
    return 1 if any(not r.ok for r in result.rows) else 0
