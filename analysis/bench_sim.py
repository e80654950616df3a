"""Simulation benchmark: wall time of a 30-stroke validate-force sweep (aim: < 15 s on 2 cores),
the real-time factor of the flexible-cable pickup, and the cost of the per-jaw contact forces
(numpy over ``data.contact`` against the per-contact ``mj_contactForce`` walk) at every step of
that pickup. Prints its figures. Usage::

    python analysis/bench_sim.py
"""

from __future__ import annotations

import os
import statistics
import time

from nailkit.geometry.design import load_design
from nailkit.cables import load_cable
from nailkit.sim.force_validation import ValidationSettings, cable_for_diameter, validate_force
from nailkit.sim import pickup
from nailkit.sim.contacts import cable_contacts_walk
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


def bench_contacts(design) -> None:
    """Time both contact extractions on the states of a real flex pickup (the pickup itself uses the numpy one)."""
    cable = load_cable("usb-6mm")
    settings = PickupSettings(cable_model="flex")
    fast_s, walk_s, counts = [], [], []
    reader = pickup.CableContactReader

    class TimedReader(reader):
        def __call__(self, data):
            started = time.perf_counter()
            result = super().__call__(data)
            middle = time.perf_counter()
            cable_contacts_walk(self.model, data, self.jaw_geoms, self.cable_geoms)
            fast_s.append(middle - started)
            walk_s.append(time.perf_counter() - middle)
            counts.append(data.ncon)
            return result

    pickup.CableContactReader = TimedReader  # measurement only: restored below
    try:
        result = run_pickup(design, cable, settings, "nails")
    finally:
        pickup.CableContactReader = reader
    steps = round(result.sim_time_s / settings.timestep_s)
    step_s = (result.wall_time_s - sum(fast_s) - sum(walk_s)) / steps
    fast, walk = statistics.mean(fast_s), statistics.mean(walk_s)
    print(
        f"per-jaw contact forces over {len(fast_s)} steps of the flex pickup (mean {statistics.mean(counts):.0f} "
        "contacts): "
        f"numpy {1e6 * fast:.0f} us, mj_contactForce walk {1e6 * walk:.0f} us per call, speed-up {walk / fast:.1f}x; "
        f"mj_step and the rest {1e6 * step_s:.0f} us per step"
    )


def main() -> None:
    print(f"{os.cpu_count()} CPUs")
    design = load_design("robotiq-2f140-default")
    bench_validate_force(design)
    bench_pickup(design)
    bench_contacts(design)


if __name__ == "__main__":
    main()
