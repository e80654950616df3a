"""The baseline's pinch, lift and carry (nailkit.routing.carry) under pad-contact variants, per routing-paper scene.

Prints one line per (variant, scene): the event, the slip along the pads at the end of the carry and its largest
magnitude, the largest growth of the cable's distance from the pinch point, the slip to the end of the place's
descent (mm), the wrist turn (deg), the carry distance (mm) and the squeeze (N). ``--cone`` and ``--impratio`` change
the scene's global options after compiling (they touch every contact, the nails' too: measured, not kept).

    MUJOCO_GL=egl python analysis/pad_carry.py --variants default final --scenes 0 1 2
"""

from __future__ import annotations

import argparse
import os
from dataclasses import replace

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402

from nailkit.routing.carry import carry_cable  # noqa: E402
from nailkit.routing_world import routing_scene  # noqa: E402
from nailkit.sim.cable import ContactSettings  # noqa: E402
from nailkit.sim.gripper import PadSettings  # noqa: E402
from nailkit.routing_world.scenario import scenario_set  # noqa: E402

_FINAL = PadSettings()
_C = _FINAL.contact
_MEASURED_BEFORE = ContactSettings(friction=1.0, solimp=(0.99, 0.9999, 0.001, 0.5, 2.0), priority=1)
VARIANTS = {
    "default": PadSettings(ContactSettings()),  # today's: one box, the default contact mixed with the cable's
    "rubber": PadSettings(_MEASURED_BEFORE),  # the measurement: friction 1.0, solimp 0.99/0.9999
    "rubber-condim4": PadSettings(replace(_MEASURED_BEFORE, condim=4)),
    "rubber-mu1.5": PadSettings(replace(_MEASURED_BEFORE, friction=1.5)),
    "rubber-solimp-0.999": PadSettings(replace(_MEASURED_BEFORE, solimp=(0.999, 0.99999, 0.001, 0.5, 2.0))),
    "rubber-solimp-hard": PadSettings(replace(_MEASURED_BEFORE, solimp=(0.9999, 0.9999, 0.001, 0.5, 2.0))),
    "rubber-torsion-10mm": PadSettings(replace(_MEASURED_BEFORE, condim=4, torsional_friction_m=0.01)),
    "final": _FINAL,
    "final-condim3": PadSettings(replace(_C, condim=3)),
    "final-damping-20000": PadSettings(replace(_C, solref=(_C.solref[0], -20000.0))),
    "final-stiffness-250000": PadSettings(replace(_C, solref=(-250000.0, -10000.0))),
    "final-solimp-0.999": PadSettings(replace(_C, solimp=(0.999, 0.99999, 0.001, 0.5, 2.0))),
    "final-pieces-4": PadSettings(_C, 4),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", nargs="+", default=["default", "final"], choices=sorted(VARIANTS))
    parser.add_argument("--scenes", nargs="+", type=int, default=list(range(9)),
                        help="indices into the routing-paper scenario set (default 0-8: one per catalogue cable)")
    parser.add_argument("--squeeze", type=float, help="squeeze, N (default: the plan's)")
    parser.add_argument("--cone", choices=("elliptic", "pyramidal"), help="friction cone (global; default: elliptic)")
    parser.add_argument("--impratio", type=float, help="frictional-to-normal impedance ratio (global; default 1)")
    args = parser.parse_args()
    build = routing_scene.build_routing_scene

    def patched(*a, **k):
        scene = build(*a, **k)
        if args.cone:
            scene.model.opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{args.cone.upper()}")
        if args.impratio:
            scene.model.opt.impratio = args.impratio
        return scene

    routing_scene.build_routing_scene = patched  # carry_cable looks it up when called
    scenes = scenario_set("routing-paper")
    for name in args.variants:
        for index in args.scenes:
            r = carry_cable(scenes[index], routing_scene.SceneSettings(pads="flat", pad=VARIANTS[name]),
                            squeeze_n=args.squeeze)
            print(f"{name:24s} scene {index:2d} {r.cable:16s} {r.event or 'held':28s} slip {r.slip_mm:7.2f} "
                  f"max {r.max_slip_mm:7.2f} out {r.max_offset_mm:7.2f} placed {r.placed_slip_mm:7.2f} mm | "
                  f"turn {r.turn_deg:4.0f} deg carry {r.carried_mm:4.0f} mm squeeze {r.squeeze_n:4.0f} N "
                  f"({r.wall_time_s:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
