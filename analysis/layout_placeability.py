"""How many scenes of a declared layout can be placed, at a given clear-scene circle margin (no simulation).

Usage: python analysis/layout_placeability.py LAYOUT MARGIN_MM [MAX_TRIES]
Samples every catalogue cable x seeds 1-5, 3 slots, with the cable outside every collision circle
(``near_slot=False``) and ``clear_circle_margin_mm`` = MARGIN_MM, and prints the scenes the sampler
could not place within MAX_TRIES attempts (default 300; the sampler's own limit is 4000).
"""

import sys
import time
from dataclasses import replace

import nailkit.routing_world.scenario as sc
from nailkit.cables import cable_catalogue


def main() -> None:
    name, margin = sys.argv[1], float(sys.argv[2])
    sc.MAX_TRIES = int(sys.argv[3]) if len(sys.argv) > 3 else 300
    layout = sc.declared_layout(name)
    rules = replace(layout.rules, clear_circle_margin_mm=margin)
    started, bad = time.time(), []
    for cable in sorted(cable_catalogue()):
        for seed in range(1, 6):
            try:
                sc.Scenario(seed=seed, cable=cable, n_slots=3, noise="l515", rules=rules, near_slot=False).layout()
            except sc.SimulationError:
                bad.append((cable, seed))
    print(f"{name}, clear margin {margin:g} mm: {len(bad)} of {5 * len(cable_catalogue())} scenes not placed "
          f"in {sc.MAX_TRIES} tries {bad} ({time.time() - started:.0f} s)")


if __name__ == "__main__":
    main()
