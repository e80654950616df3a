"""``nailkit force``: grasp mode, contact angle and forces at one stroke (the analytic model).

Forces need the lifted weight: ``--mass`` (g), or a linear density (``--linear-density`` or the
catalogue's via ``--cable``) with ``--lifted-length``. The tight-mode squeeze force needs the
cable's modulus (``--cable`` or ``--cable-modulus``), the gripper's force limit and the gripped
length (both from ``--design``, or ``--gripper`` and ``--gripped-length``). Quantities that are
undefined, or not computable from what was given, are null in ``--json`` and the reason is in
``notes``.
"""

from __future__ import annotations

import json

from nailkit.model.force import DEFAULT_LIFTED_LENGTH_MM
from nailkit.model.grasp import DEFAULT_MU


def add_arguments(parser) -> None:
    from nailkit.flags import poisson_ratio, positive

    # every value is checked as parsed: a bad one is refused even where this run would not use it
    nail = parser.add_mutually_exclusive_group(required=True)
    nail.add_argument("--design", metavar="D.toml", help="design TOML file or shipped design name")
    nail.add_argument("--inner-radius", type=positive, metavar="MM", help="inner arc radius R_i")
    cable = parser.add_mutually_exclusive_group(required=True)
    cable.add_argument("--cable-diameter", type=positive, metavar="MM", help="cable diameter D_c")
    cable.add_argument("--cable", metavar="NAME", help="catalogue cable (sim/cables.toml): diameter, density, modulus")
    parser.add_argument(
        "--stroke", type=positive, required=True, metavar="MM", help="stroke d: separation of the two jaw planes"
    )
    parser.add_argument(
        "--lifted-length", type=positive, metavar="MM",
        help=f"lifted cable length L (with a linear density; default {DEFAULT_LIFTED_LENGTH_MM:g})",
    )
    weight = parser.add_mutually_exclusive_group()
    weight.add_argument("--linear-density", type=positive, metavar="G_PER_M", help="cable mass per length rho_l")
    weight.add_argument("--mass", type=positive, metavar="G", help="lifted cable mass m")
    parser.add_argument(
        "--mu", type=positive, default=DEFAULT_MU, metavar="X",
        help=f"friction of the flat gripper compared (default {DEFAULT_MU})",
    )
    parser.add_argument("--gripper", metavar="NAME", help="gripper profile (force limit); default: the design's")
    parser.add_argument(
        "--gripped-length", type=positive, metavar="MM",
        help="cable length squeezed in tight mode; default: the design's nail-set span",
    )
    parser.add_argument(
        "--cable-modulus", type=positive, metavar="MPA",
        help="cable Young's modulus (tight mode); default: the catalogue's",
    )
    parser.add_argument(
        "--cable-poisson", type=poisson_ratio, metavar="X",
        help="cable Poisson's ratio (default: the catalogue's, else 0.4)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def query(args):
    """The :class:`~nailkit.model.point.ForceQuery` of parsed ``args`` (designs and names looked up)."""
    from nailkit.geometry.design import load_design, load_gripper
    from nailkit.model.point import ForceQuery

    cable = None
    if args.cable:
        from nailkit.cables import load_cable

        cable = load_cable(args.cable)
    return ForceQuery(
        stroke_mm=args.stroke,
        design=load_design(args.design) if args.design else None,
        inner_radius_mm=args.inner_radius,
        cable=cable,
        cable_diameter_mm=args.cable_diameter,
        gripper=load_gripper(args.gripper) if args.gripper else None,
        mass_g=args.mass,
        linear_density_g_per_m=args.linear_density,
        lifted_length_mm=args.lifted_length,
        mu=args.mu,
        gripped_length_mm=args.gripped_length,
        cable_modulus_mpa=args.cable_modulus,
        cable_poisson=args.cable_poisson,
    )


def evaluate(args) -> dict:
    """The JSON report of ``nailkit force`` for parsed ``args``."""
    from nailkit.model.point import force_report

    return force_report(query(args))


def _text(report: dict) -> str:
    def show(key: str, unit: str = "", fmt: str = ".4g") -> str:
        value = report[key]
        if value is None:
            return "-"
        if isinstance(value, list):
            return "(" + ", ".join(f"{v:{fmt}}" for v in value) + f"){unit}"
        return f"{value:{fmt}}{unit}"

    lines = [
        f"mode                 {report['mode']}  (slack window {show('slack_window_mm', ' mm')})",
        f"theta                {show('theta_deg', ' deg')}",
        f"cable centre         {show('cable_center_mm', ' mm')}",
        f"contact point        {show('contact_point_mm', ' mm')}",
        _force_line(report, show),
        f"N_p flat gripper     {show('n_p_N', ' N')}  (mu = {report['mu']:g})",
        f"N_c / N_p            {show('ratio_nail_to_parallel')}",
        f"crossover stroke d*  {show('crossover_stroke_mm', ' mm')}",
        f"jaw force            {show('jaw_force_N', ' N')}",
    ]
    if report["safety_factor"] is not None:
        lines.append(f"nail safety factor   {show('safety_factor')}")
    lines += [f"note: {note}" for note in report["notes"]]
    return "\n".join(lines)


def _force_line(report: dict, show) -> str:
    """The contact force per side; in the tight mode the squeeze estimate, its model and whether it is capped."""
    if report["diverged"]:
        return "N_c per side         +inf (diverges at d = D_c)"
    squeeze = report["squeeze"]
    if squeeze is None:
        return f"N_c per side         {show('n_c_N', ' N')}"
    how = "capped at the gripper's force limit" if squeeze["capped_by_gripper"] else (
        "within the model's validity" if squeeze["within_validity"] else "outside the model's validity")
    return f"squeeze per side     {show('n_c_N', ' N')}  (estimate: {squeeze['model']}; {how})"


def run(args) -> int:
    report = evaluate(args)
    print(json.dumps(report, allow_nan=False) if args.json else _text(report))
    return 0
