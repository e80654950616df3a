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
