"""``nailkit pickup``: simulate picking a catalogue cable off the table with nails or flat pads.

Nails close to the slack stroke of ``--theta`` (model contact angle); flat pads search the
smallest closing force that lifts and holds the cable (or run once at ``--force``) and compare
it with N_p = m g / (2 mu). Exit code 0 on a successful pickup, 1 when it failed (including a
simulation that warned or went NaN), 2 on bad input.
"""

from __future__ import annotations

import json
import math


SETTINGS = {
    "cable_model": "cable_model",
    "length": "cable_length_mm",
    "friction": "friction",
    "theta": "grasp_theta_deg",
}
"""Flag dest -> PickupSettings field."""


def add_arguments(parser) -> None:
    from nailkit.flags import positive
    from nailkit.sim.pickup import CABLE_MODELS, PickupSettings as S

    parser.add_argument("--design", required=True, metavar="D.toml", help="design TOML file or shipped design name")
    parser.add_argument("--cable", required=True, metavar="NAME", help="catalogue cable (sim/cables.toml)")
    parser.add_argument(
        "--gripper", choices=("nails", "flat"), default="nails", help="the design's nails (default) or flat pads"
    )
    parser.add_argument(
        "--cable-model", choices=CABLE_MODELS, help=f"flexcomp cable or rigid capsule (default {S.cable_model})"
    )
    parser.add_argument("--length", type=positive, metavar="MM", help=f"cable length (default {S.cable_length_mm:g})")
    parser.add_argument(
        "--friction", type=positive, metavar="MU", help=f"friction of every contact (default {S.friction:g})"
    )
    parser.add_argument("--theta", type=positive, metavar="DEG",
                        help=f"nails: grasp at the stroke of this model contact angle (default {S.grasp_theta_deg:g})")
    parser.add_argument(
        "--force", type=positive, metavar="N",
        help="with --gripper flat only: one pickup at this closing force per jaw instead of the search",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def run(args) -> int:
    from nailkit.errors import DesignError
    from nailkit.flags import apply
    from nailkit.geometry.design import load_design
    from nailkit.cables import load_cable
    from nailkit.sim.pickup import PickupSettings, flat_force_search, run_pickup
    from nailkit.sim.report import flat_search_lines, pickup_lines

    if args.force is not None and args.gripper != "flat":
        raise DesignError(
            "--force", args.force, "applies only with --gripper flat (the nails close to the stroke of --theta)"
        )
    design = load_design(args.design)
    cable = load_cable(args.cable)
    settings = apply(PickupSettings(), args, SETTINGS)
    if args.gripper == "nails" or args.force is not None:
        result = run_pickup(design, cable, settings, args.gripper, args.force)
        print(json.dumps(result.to_dict(), indent=1) if args.json else "\n".join(pickup_lines(result)))
        return 0 if result.success else 1
    search = flat_force_search(design, cable, settings)
    if args.json:
        print(json.dumps(search.to_dict(), indent=1))
    else:
        print("\n".join(flat_search_lines(search, design.name, cable.name, settings.friction)))
    return 0 if math.isfinite(search.min_force_n) else 1
