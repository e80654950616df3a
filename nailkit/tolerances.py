"""Numerical tolerances of nailkit in one place (as ``trimesh.tol`` does): named, documented, frozen.

These guard divisions, comparisons and rounding. Physical thresholds a user may tune (settle
speeds, slip, acceptance bands, meshing and bisection tolerances, perception thresholds) are
fields of their settings dataclasses instead, next to the code that uses them.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerances:
    """Numerical tolerances (unitless unless stated)."""

    zero: float = 1e-12
    """A determinant below this magnitude is zero (a ray parallel to a triangle's plane)."""
    count: float = 1e-9
    """Slack of a float count: a ratio this close below an integer counts as that integer (0.1 / 0.002 = 49.999...)."""
    direction: float = 1e-9
    """A vector shorter than this (m, or unitless for cross products of unit vectors) has no direction."""
    parallel: float = 1e-6
    """A unit vector's rejection from a helper axis shorter than this: the two are parallel, use another axis."""
    weight: float = 1e-6
    """A filter weight or a colour-model determinant below this carries no information."""
    ray_offset: float = 1e-6
    """Rays start this far inside a surface, relative to the mesh size (>= 1 mm), so they miss their own face."""
    time_s: float = 1e-9
    """Slack of a simulated-time comparison, s (a sum of timesteps rounds: 50 x 0.002 s is not exactly 0.1 s)."""
    merge_decimals: int = 9
    """Tessellated vertices equal to this many decimals (mm) are one vertex."""


TOL = Tolerances()
"""The tolerances every module uses."""
