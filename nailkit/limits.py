"""Caps on the work or the output one call may ask for; an input beyond a cap is refused up front.

Each cap is one named constant here; the error names it. They keep a typo (a step of 0.0001
instead of 1) from running for hours or filling the disk.
"""

from __future__ import annotations

import math

from nailkit.errors import DesignError

MIN_FACET_ANGLE_DEG = 0.01
"""Smallest facet angle of the collision boxes, degrees: at most 9000 boxes on a nail's 90 deg inner arc."""
MAX_FACET_ANGLE_DEG = 10.0
"""Largest facet angle of the collision boxes, degrees (coarser boxes misplace the contact)."""
MAX_SWEEP_GRID_ROWS = 2_000_000
"""Most rows of a sweep's grid.csv (R_i x D_c x strokes x mu): about 90 MB."""
MAX_VALIDATION_STROKES = 200
"""Most strokes one force validation simulates (a few seconds each with the flexible cable)."""
MAX_BENCH_TRIALS = 2000
"""Most trials (cables x trials x strategies) one ``nailkit bench`` call runs (about two CPU-days)."""

MAX_SEED = 2**32 - 1
"""Largest scenario seed: a seed any RNG and JSON reader takes as it is (numpy's legacy seed range)."""
MAX_TASK_NODES = 1000
"""Most cable nodes of a task (perceive --nodes, a plan's task file); the default chain has 20."""
MAX_TASK_SLOTS = 8
"""Most slots of a task file (a scene has at most 4)."""
MAX_TASK_RADIUS_M = 1.3
"""Farthest a task's node or slot centre may lie from the world origin horizontally, m (a UR10's reach; the
routing table is 1.2 x 1.0 m around the origin)."""
MAX_TASK_HEIGHT_M = 0.3
"""Farthest a task's node or slot centre may lie from the perceived table plane, m."""
MAX_TASK_CABLE_DIAMETER_M = 0.05
"""Largest perceived cable diameter of a task, m (the catalogue's thickest cable is 24 mm)."""
MAX_INSERT_RETRIES = 3
"""Most further tries of one insert after a check saw it missed (routing settings' ``check.retries``): each costs
a lift, a look and an insert, about 3 s of simulated time."""
MAX_OBSERVE_LOOKS = 3
"""Most looks again of one observation that finds the cable running out of the image
(``PlannerSettings.observe_looks``): each costs an arm move and a perception, about 2 s of simulated time."""
MIN_TASK_CHAIN_M = 0.001
"""Shortest node chain of a task, m (nodes at one point are no cable)."""


def check_facet_angle(name: str, value: float) -> float:
    """``value`` if it lies in [MIN_FACET_ANGLE_DEG, MAX_FACET_ANGLE_DEG], else :class:`DesignError`."""
    if not (math.isfinite(value) and MIN_FACET_ANGLE_DEG <= value <= MAX_FACET_ANGLE_DEG):
        raise DesignError(name, value, f"must lie in [{MIN_FACET_ANGLE_DEG:g}, {MAX_FACET_ANGLE_DEG:g}] deg "
                                       f"(MIN_FACET_ANGLE_DEG caps the collision boxes per nail)")
    return value


def check_count(name: str, count: int, cap: int, cap_name: str, what: str) -> int:
    """``count`` if it is at most ``cap``, else :class:`DesignError` naming the cap ``cap_name``."""
    if count > cap:
        raise DesignError(name, count, f"{what} exceeds the cap {cap_name} = {cap:,}")
    return count
