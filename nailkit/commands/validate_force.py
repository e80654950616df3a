"""``nailkit validate-force``: simulated contact forces against the model N_c(d) over the slack window.

Exit code 0 when every simulation settled healthy (whether or not within tolerance: see the
summary), 1 when one failed (MuJoCo warning, NaN, not at rest, cable lost), 2 on bad input.
"""

from __future__ import annotations

import json


def add_arguments(parser) -> None:
    parser.add_argument("--design", required=True, metavar="D.toml", help="design TOML file or shipped design name")
    parser.add_argument("--cable-diameter", type=float, required=True, metavar="MM",
                        help="cable diameter D_c (the catalogue cable of that diameter, else the nearest one rescaled)")
    parser.add_argument("--strokes", type=int, default=10, metavar="N", help="strokes evenly inside the slack window (default 10)")
    parser.add_argument("--cable", choices=("rigid", "flex"), default="rigid", help="rigid capsule (default) or flexcomp cable")
    parser.add_argument("--friction", type=float, default=0.0, metavar="MU", help="friction coefficient (default 0: frictionless)")
    parser.add_argument("--length", type=float, default=100.0, metavar="MM", help="cable length L (default 100)")
    parser.add_argument("--facet-angle", type=float, metavar="DEG", help="facet angle of the collision boxes (default: the design's)")
    parser.add_argument("--json", action="store_true", help="print one JSON object (settings, summary, rows)")
    parser.add_argument("--plot", metavar="FILE", help="write a figure overlaying model and simulation (PNG/PDF/SVG)")


def run(args) -> int:
    from nailkit.geometry.design import load_design
    from nailkit.sim.force_validation import ValidationSettings, cable_for_diameter, validate_force
    from nailkit.sim.report import table_lines
    from nailkit.files import check_folder
    from nailkit.sim.validation_plot import figure_format, plot_validation

    if args.plot:  # a bad file name fails before the simulations run
        figure_format(check_folder(args.plot))
    design = load_design(args.design)
    settings = ValidationSettings(
        cable_model=args.cable, friction=args.friction, cable_length_mm=args.length, facet_angle_deg=args.facet_angle
    ).validate()
    result = validate_force(design, cable_for_diameter(args.cable_diameter), count=args.strokes, settings=settings)
    if args.plot:
        plot_validation(result, args.plot)
    if args.json:
        print(json.dumps(result.to_dict(), indent=1, allow_nan=False))
    else:
        print("\n".join(table_lines(result)))
        if args.plot:
            print(f"wrote {args.plot}")
    return 1 if any(not r.ok for r in result.rows) else 0
