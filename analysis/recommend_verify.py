"""The recommendation for every shipped gripper and the paper's cables, and its simulated proof.

Prints, per gripper, the recommended nail (or why none fits) and, for the Robotiq 2F-140, the
``--verify`` pickups of every catalogue cable (flexible, first end clamped, lifted at mid-length
at the recommended set point) for each cable length given: at the default 1000 mm, and at
600 mm where the grasp lies only 300 mm from the clamp. ``--design`` repeats the pickups with
a shipped design (e.g. the former default, robotiq-2f140-compact) at its own robust set points.

    python analysis/recommend_verify.py [--lengths 1000 600] [--design robotiq-2f140-compact] [--skip-sim]
"""

from __future__ import annotations

import argparse
import time

from nailkit.cables import cable_catalogue
from nailkit.geometry.design import gripper_names, load_design, load_gripper
from nailkit.model.recommend import cable_fits, recommend
from nailkit.model.recommend_files import report_lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--lengths", type=float, nargs="+", default=[1000.0, 600.0], help="verification cable lengths, mm"
    )
    parser.add_argument("--design", help="also verify this shipped design (2F-140) at its own set points")
    parser.add_argument("--skip-sim", action="store_true", help="recommendations only")
    args = parser.parse_args()
    cables = tuple(cable_catalogue().values())
    for name in gripper_names():
        start = time.perf_counter()
        rec = recommend(load_gripper(name), cables)
        print(f"== {name} ({time.perf_counter() - start:.1f} s)")
        print("\n".join(report_lines(rec, f"{name}-recommended")))
    if args.skip_sim:
        return
    from nailkit.sim.verify import verify_design, verify_lines

    rec = recommend(load_gripper("robotiq-2f140"), cables)
    designs = [("recommended", rec.design("robotiq-2f140-recommended"), rec.best.fits)]
    if args.design:
        design = load_design(args.design)
        designs.append(
            (
                args.design,
                design,
                cable_fits(design.inner_radius_mm, cables, rec.step_mm, design.max_stroke_mm, rec.settings),
            )
        )
    for label, design, fits in designs:
        fits = [f for f in fits if f.half_window_steps > 0]  # a cable without a band has no set point to try
        for length in args.lengths:
            start = time.perf_counter()
            rows = verify_design(design, fits, cables, cable_length_mm=length)
            print(
                f"== {label} (R_i {design.inner_radius_mm:g} mm), {length:g} mm cable, "
                f"{time.perf_counter() - start:.0f} s"
            )
            print("\n".join(verify_lines(rows)))


if __name__ == "__main__":
    main()
