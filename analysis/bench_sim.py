"""Simulation benchmark: wall time of a 30-stroke validate-force sweep (aim: < 15 s on 2 cores)
and the real-time factor of the flexible-cable pickup. Prints its figures. Usage::

    python analysis/bench_sim.py
"""

from __future__ import annotations

import os
import statistics
import time

from nailkit.geometry.design import load_design
from nailkit.cables import load_cable
from nailkit.sim.force_validation import ValidationSettings, cable_for_diameter, validate_force
from nailkit.sim.pickup import PickupSettings, run_pickup

REPEATS = 3


def bench_validate_force(design) -> None:
    cable = cable_for_diameter(6.0)
    times = []
    for _ in range(REPEATS):
        started = time.perf_counter()
        result = validate_force(design, cable, count=30, settings=ValidationSettings())
        times.append(time.perf_counter() - started)
    failed = sum(not r.ok for r in result.rows)
    print(f"validate-force, 30 strokes, {design.name}, D_c 6 mm, rigid frictionless: "
          f"median {statistics.median(times):.2f} s, min {min(times):.2f} s over {REPEATS} runs "
          f"({failed} failed rows; aim < 15 s)")
    flex = ValidationSettings(cable_model="flex")
    started = time.perf_counter()
    validate_force(design, cable, count=30, settings=flex)
    print(f"validate-force, 30 strokes, flex cable (100 mm): {time.perf_counter() - started:.2f} s")


def bench_pickup(design) -> None:
    cable = load_cable("usb-6mm")
    for label, settings, pads, force in (
        ("flex cable (200 mm), nails", PickupSettings(cable_model="flex"), "nails", None),
        ("flex cable (200 mm), flat pads at 0.2 N", PickupSettings(cable_model="flex"), "flat", 0.2),
        ("rigid cable (200 mm), nails", PickupSettings(cable_model="rigid"), "nails", None),
    ):
        result = run_pickup(design, cable, settings, pads, force)
        print(f"pickup {label}, {cable.name}: simulated {result.sim_time_s:.2f} s in {result.wall_time_s:.2f} s, "
              f"real-time factor {result.real_time_factor:.2f} ({'success' if result.success else result.reason})")


def main() -> None:
    print(f"{os.cpu_count()} CPUs")
    design = load_design("robotiq-2f140-default")
    bench_validate_force(design)
    bench_pickup(design)


if __name__ == "__main__":
    main()
