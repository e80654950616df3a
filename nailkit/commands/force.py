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
import math

from nailkit.errors import DesignError
from nailkit.model.force import DEFAULT_LIFTED_LENGTH_MM
from nailkit.model.grasp import DEFAULT_MU, SLACK, TIGHT


def add_arguments(parser) -> None:
    nail = parser.add_mutually_exclusive_group(required=True)
    nail.add_argument("--design", metavar="D.toml", help="design TOML file or shipped design name")
    nail.add_argument("--inner-radius", type=float, metavar="MM", help="inner arc radius R_i")
    cable = parser.add_mutually_exclusive_group(required=True)
    cable.add_argument("--cable-diameter", type=float, metavar="MM", help="cable diameter D_c")
    cable.add_argument("--cable", metavar="NAME", help="catalogue cable (sim/cables.toml): diameter, density, modulus")
    parser.add_argument("--stroke", type=float, required=True, metavar="MM", help="stroke d: separation of the two jaw planes")
    parser.add_argument("--lifted-length", type=float, metavar="MM", help=f"lifted cable length L (with a linear density; default {DEFAULT_LIFTED_LENGTH_MM:g})")
    weight = parser.add_mutually_exclusive_group()
    weight.add_argument("--linear-density", type=float, metavar="G_PER_M", help="cable mass per length rho_l")
    weight.add_argument("--mass", type=float, metavar="G", help="lifted cable mass m")
    parser.add_argument("--mu", type=float, default=DEFAULT_MU, metavar="X", help=f"friction of the flat gripper compared (default {DEFAULT_MU})")
    parser.add_argument("--gripper", metavar="NAME", help="gripper profile (force limit); default: the design's")
    parser.add_argument("--gripped-length", type=float, metavar="MM", help="cable length squeezed in tight mode; default: the design's nail-set span")
    parser.add_argument("--cable-modulus", type=float, metavar="MPA", help="cable Young's modulus (tight mode); default: the catalogue's")
    parser.add_argument("--cable-poisson", type=float, metavar="X", help="cable Poisson's ratio (default: the catalogue's, else 0.4)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _weight(args, cable, notes: list[str]) -> float | None:
    from nailkit.model.force import cable_weight_n

    if args.mass is not None:
        if args.lifted_length is not None:
            raise DesignError("lifted_length_mm", args.lifted_length, "not used with --mass (the mass is the lifted mass)")
        return cable_weight_n(mass_g=args.mass)
    density = args.linear_density if args.linear_density is not None else getattr(cable, "linear_density_g_per_m", None)
    if density is None:
        notes.append("no weight: give --mass, or --linear-density with --lifted-length, for forces")
        return None
    length = args.lifted_length
    if length is None:
        length = DEFAULT_LIFTED_LENGTH_MM
        notes.append(f"lifted length L = {length:g} mm assumed (the paper gives none): set --lifted-length, or --mass")
    return cable_weight_n(linear_density_g_per_m=density, lifted_length_mm=length)


def _tight_model(args, design, gripper, cable, notes: list[str]):
    from nailkit.model.tight import TightModel

    modulus = args.cable_modulus if args.cable_modulus is not None else getattr(cable, "youngs_modulus_mpa", None)
    poisson = args.cable_poisson if args.cable_poisson is not None else getattr(cable, "poisson", 0.4)
    length = args.gripped_length if args.gripped_length is not None else getattr(design, "span_mm", None)
    missing = [flag for flag, value in (("--cable-modulus or --cable", modulus), ("--gripper", gripper),
                                        ("--gripped-length", length)) if value is None]
    if missing:
        notes.append("tight-mode force needs " + ", ".join(missing))
        return None
    return TightModel(modulus, poisson, length, gripper.force_max_n)


def evaluate(args) -> dict:
    """The JSON report of ``nailkit force`` for parsed ``args``."""
    from nailkit.geometry.design import load_design, load_gripper
    from nailkit.geometry.profile import Profile
    from nailkit.model.grasp import grasp_state
    from nailkit.model.strength import nail_stress

    notes: list[str] = []
    design = load_design(args.design) if args.design else None
    gripper = load_gripper(args.gripper) if args.gripper else getattr(design, "gripper", None)
    cable = None
    if args.cable:
        from nailkit.cables import load_cable

        cable = load_cable(args.cable)
    inner_radius = design.inner_radius_mm if design else args.inner_radius
    diameter = cable.diameter_mm if cable else args.cable_diameter
    weight = _weight(args, cable, notes)
    state = grasp_state(args.stroke, inner_radius, diameter, weight_n=weight, mu=args.mu,
                        tight=_tight_model(args, design, gripper, cable, notes))
    report = state.record()
    mode = int(state.mode_code)
    report.update(
        design=design.name if design else None,
        cable=cable.name if cable else None,
        gripper=gripper.name if gripper else None,
        force_max_N=gripper.force_max_n if gripper else None,
        slack_window_mm=[diameter, 2 * inner_radius],
        jaw_force_exceeds_gripper=None,
        safety_factor=None,
    )
    jaw = report["jaw_force_N"]
    if gripper is not None and (jaw is not None or report["diverged"]):
        report["jaw_force_exceeds_gripper"] = bool(report["diverged"] or jaw > gripper.force_max_n)
        if report["jaw_force_exceeds_gripper"] and mode == SLACK:
            notes.append("the gripper cannot hold this stroke: the cable would push the jaws open to a larger stroke")
    if report["diverged"]:
        notes.append("d = D_c: the slack-mode force diverges (N_c -> +inf)")
    if design is not None and report["n_c_N"] is not None:
        theta = 0.0 if mode == TIGHT else float(state.theta_rad)
        stress = nail_stress(Profile.from_design(design), design.width_mm, theta, report["n_c_N"])
        value = float(stress.safety_factor(design.material.yield_strength_mpa))
        report["safety_factor"] = value if math.isfinite(value) else None
    if mode != SLACK:
        notes.append(f"{report['mode']} mode: theta and the cradle geometry are defined only in the slack window")
    report["notes"] = notes
    return report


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
        f"N_c per side         {'+inf (diverges at d = D_c)' if report['diverged'] else show('n_c_N', ' N')}",
        f"N_p flat gripper     {show('n_p_N', ' N')}  (mu = {report['mu']:g})",
        f"N_c / N_p            {show('ratio_nail_to_parallel')}",
        f"crossover stroke d*  {show('crossover_stroke_mm', ' mm')}",
        f"jaw force            {show('jaw_force_N', ' N')}",
    ]
    if report["safety_factor"] is not None:
        lines.append(f"nail safety factor   {show('safety_factor')}")
    lines += [f"note: {note}" for note in report["notes"]]
    return "\n".join(lines)


def run(args) -> int:
    report = evaluate(args)
    print(json.dumps(report, allow_nan=False) if args.json else _text(report))
    return 0
