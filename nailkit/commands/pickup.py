"""``nailkit pickup``: simulate picking a catalogue cable off the table with nails or flat pads.

Nails close to the slack stroke of ``--theta`` (model contact angle); flat pads search the
smallest closing force that lifts and holds the cable (or run once at ``--force``) and compare
it with N_p = m g / (2 mu). Exit code 0 on a successful pickup, 1 when it failed (including a
simulation that warned or went NaN), 2 on bad input.
"""

from __future__ import annotations

import json
import math


def add_arguments(parser) -> None:
    parser.add_argument("--design", required=True, metavar="D.toml", help="design TOML file or shipped design name")
    parser.add_argument("--cable", required=True, metavar="NAME", help="catalogue cable (sim/cables.toml)")
    parser.add_argument("--gripper", choices=("nails", "flat"), default="nails", help="the design's nails (default) or flat pads")
    parser.add_argument("--cable-model", choices=("flex", "rigid"), default="flex", help="flexcomp cable (default) or rigid capsule")
    parser.add_argument("--length", type=float, default=200.0, metavar="MM", help="cable length (default 200)")
    parser.add_argument("--friction", type=float, default=0.5, metavar="MU", help="friction of every contact (default 0.5)")
    parser.add_argument("--theta", type=float, default=60.0, metavar="DEG", help="nails: grasp at the stroke of this model contact angle (default 60)")
    parser.add_argument("--force", type=float, metavar="N", help="with --gripper flat only: one pickup at this closing force per jaw instead of the search")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def _f(value: float, digits: int = 4) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}g}"


def describe_lines(r) -> list[str]:
    verdict = "SUCCESS" if r.success else f"FAILED ({r.reason})"
    grip = f"stroke {_f(r.grasp_stroke_mm)} mm" if r.gripper == "nails" else f"closing force {_f(r.closing_force_n)} N"
    return [
        f"{r.design}, {r.gripper} ({grip}), cable {r.cable} ({r.cable_model}, {_f(r.cable_mass_g)} g): {verdict}",
        f"  normal force per jaw: peak {_f(r.peak_normal_force_n)} N, holding {_f(r.holding_normal_force_n)} N "
        f"(model {'N_c' if r.gripper == 'nails' else 'N_p'} {_f(r.model_force_n)} N for the carried weight {_f(r.carried_weight_n)} N)",
        f"  peak penetration {_f(r.peak_penetration_mm)} mm, contact angle {_f(r.theta_sim_deg)} deg, slip {_f(r.slip_mm, 3)} mm, "
        f"lifted length {_f(r.lifted_length_mm)} mm",
        f"  simulated {r.sim_time_s:.2f} s in {r.wall_time_s:.2f} s (real-time factor {_f(r.real_time_factor, 3)})",
    ]


def settable_line(search) -> str:
    """How the smallest holding force compares with the gripper's smallest settable force."""
    if not math.isfinite(search.min_force_n):
        return f"nothing held up to the {search.gripper}'s largest force"
    if search.below_settable:
        return (f"below the {search.gripper}'s smallest settable force {_f(search.settable_min_n)} N: the gripper would "
                f"squeeze with {_f(search.squeeze_n)} N, {_f(search.squeeze_ratio, 3)} times N_p")
    return f"settable on the {search.gripper} (smallest settable force {_f(search.settable_min_n)} N)"


def run(args) -> int:
    from nailkit.errors import DesignError
    from nailkit.geometry.design import load_design
    from nailkit.cables import load_cable
    from nailkit.sim.pickup import PickupSettings, flat_force_search, run_pickup

    if args.force is not None and args.gripper != "flat":
        raise DesignError("--force", args.force, "applies only with --gripper flat (the nails close to the stroke of --theta)")
    design = load_design(args.design)
    cable = load_cable(args.cable)
    settings = PickupSettings(
        cable_model=args.cable_model, cable_length_mm=args.length, friction=args.friction, grasp_theta_deg=args.theta
    ).validate()
    if args.gripper == "nails" or args.force is not None:
        result = run_pickup(design, cable, settings, args.gripper, args.force)
        print(json.dumps(result.to_dict(), indent=1) if args.json else "\n".join(describe_lines(result)))
        return 0 if result.success else 1
    search = flat_force_search(design, cable, settings)
    if args.json:
        print(json.dumps(search.to_dict(), indent=1))
    else:
        holding = [r for r in search.tried if r.success and r.closing_force_n == search.min_force_n]
        lines = [f"flat pads, {design.name}, cable {cable.name}: closing forces tried (N per jaw):"]
        lines += [f"  {r.closing_force_n:9.5f}  {'holds' if r.success else r.reason}" for r in search.tried]
        lines.append(
            f"smallest holding force {_f(search.min_force_n)} N vs N_p = m g / (2 mu) = {_f(search.n_p_n)} N "
            f"(ratio {_f(search.ratio, 3)}, weight {_f(search.weight_n)} N, mu {settings.friction:g})"
        )
        lines.append(settable_line(search))
        lines += describe_lines(holding[0]) if holding else ["no closing force up to the gripper's limit held the cable"]
        print("\n".join(lines))
    return 0 if math.isfinite(search.min_force_n) else 1
