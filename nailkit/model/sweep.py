"""Sweeps of the grasp model over nail radius, cable diameter, stroke and friction; the strength map.

Strokes are jaw-plane separations d (mm), as in :mod:`nailkit.model.grasp`; a gripper reaches
d in [0, stroke - 2 * mount thickness] (:class:`StrokeRange`). Per nail radius R_i and cable
diameter D_c (R_c = D_c / 2), with [lo, hi] the stroke range:

* slack window: (D_c, 2 R_i] within [lo, hi]; its width min(2 R_i, hi) - max(D_c, lo), 0 if empty;
* advantage window: (d*, 2 R_i] within [lo, hi], where the nail needs less force than a flat
  gripper (sin theta > mu); empty for mu >= 1;
* best ratio: the least N_c / N_p = mu / sin(theta) over set points of the slack window at
  least ``set_point_margin_mm`` inside the release edge 2 R_i (a set point on the edge drops the
  cable at the first stroke error); NaN when no set point qualifies;
* approach clearance: hi - (2 R_i + D_c). To pick a cable off a table the open jaws straddle it
  with both nail tips (each R_i out from its jaw plane) at table level, so the tip gap
  hi - 2 R_i must exceed D_c.

These maps describe the design space; which nail to print is :mod:`nailkit.model.recommend`
(robust set points under the gripper's stroke resolution and the cables' diameter tolerance),
which ``nailkit sweep`` calls for its recommendation. :func:`strength_map` sweeps R_o x t_tip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nailkit.checks import require_positive_array
from nailkit.errors import DesignError
from nailkit.geometry.profile import Profile
from nailkit.model.domain import check_mu
from nailkit.model.grasp import crossover_stroke_mm, grasp_state
from nailkit.model.strength import envelope_stress
from nailkit.tolerances import TOL


@dataclass(frozen=True)
class StrokeRange:
    """Jaw-plane separations a gripper can reach, mm."""

    min_mm: float
    """Smallest separation (0: the mount plates touch)."""
    max_mm: float
    """Largest separation: gripper stroke less both mount plates."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min_mm) and self.min_mm >= 0):
            raise DesignError("stroke_range.min_mm", self.min_mm, "must be a finite number >= 0")
        if not (math.isfinite(self.max_mm) and self.max_mm > self.min_mm):
            raise DesignError("stroke_range.max_mm", self.max_mm, f"must exceed min_mm = {self.min_mm:g}")

    @classmethod
    def of_design(cls, design) -> "StrokeRange":
        """[0, design.max_stroke_mm] for a :class:`~nailkit.geometry.design.NailDesign`."""
        return cls(0.0, design.max_stroke_mm)


def inclusive_range(start: float, stop: float, step: float, name: str = "range") -> np.ndarray:
    """start, start + step, ... up to stop inclusive (to ``TOL.count`` step), as floats."""
    if not (math.isfinite(start) and math.isfinite(stop) and step > 0 and stop >= start):
        raise DesignError(name, f"{start:g}:{stop:g}:{step:g}", "needs START <= STOP and STEP > 0")
    count = int(math.floor((stop - start) / step + TOL.count)) + 1
    return start + step * np.arange(count)


# --- closed-form maps over (R_i, D_c, mu) ---------------------------------------------------------


def slack_window_width_mm(inner_radius_mm, cable_diameter_mm, strokes: StrokeRange) -> np.ndarray:
    """Width (mm) of the slack window (D_c, 2 R_i] within the stroke range; 0 where empty."""
    r_i = require_positive_array("inner_radius_mm", inner_radius_mm)
    d_c = require_positive_array("cable_diameter_mm", cable_diameter_mm)
    return np.maximum(np.minimum(2 * r_i, strokes.max_mm) - np.maximum(d_c, strokes.min_mm), 0.0)


def advantage_window_width_mm(inner_radius_mm, cable_diameter_mm, mu, strokes: StrokeRange) -> np.ndarray:
    """Width (mm) of (d*, 2 R_i] within the stroke range, where sin(theta) > mu; 0 where empty."""
    r_i = require_positive_array("inner_radius_mm", inner_radius_mm)
    d_star = crossover_stroke_mm(r_i, cable_diameter_mm, mu)
    width = np.minimum(2 * r_i, strokes.max_mm) - np.maximum(d_star, strokes.min_mm)
    return np.where(np.isnan(d_star), 0.0, np.maximum(width, 0.0))


def approach_clearance_mm(inner_radius_mm, cable_diameter_mm, strokes: StrokeRange) -> np.ndarray:
    """Spare opening (mm) when the open jaws straddle the cable: max stroke - 2 R_i - D_c."""
    r_i = require_positive_array("inner_radius_mm", inner_radius_mm)
    d_c = require_positive_array("cable_diameter_mm", cable_diameter_mm)
    return strokes.max_mm - 2 * r_i - d_c


def best_ratio(inner_radius_mm, cable_diameter_mm, mu, strokes: StrokeRange, set_point_margin_mm: float) -> np.ndarray:
    """Least N_c / N_p over slack set points at least ``set_point_margin_mm`` inside 2 R_i; NaN if none."""
    r_i = require_positive_array("inner_radius_mm", inner_radius_mm)
    d_c = require_positive_array("cable_diameter_mm", cable_diameter_mm)
    mu = check_mu(mu)
    if not (math.isfinite(set_point_margin_mm) and set_point_margin_mm >= 0):
        raise DesignError("set_point_margin_mm", set_point_margin_mm, "must be a finite number >= 0")
    top = np.minimum(2 * r_i - set_point_margin_mm, strokes.max_mm)
    usable = (top > np.maximum(d_c, strokes.min_mm)) & (d_c < 2 * r_i)
    top = np.where(usable, top, 2 * r_i)  # any valid stroke; masked below
    ratio = grasp_state(np.maximum(top, d_c), r_i, d_c, mu=mu).ratio
    return np.where(usable, ratio, np.nan)


def crossover_map_mm(inner_radius_mm, cable_diameter_mm, mu, strokes: StrokeRange) -> np.ndarray:
    """d* (mm) where it lies inside the stroke range, else NaN."""
    d_star = crossover_stroke_mm(inner_radius_mm, cable_diameter_mm, mu)
    return np.where((d_star >= strokes.min_mm) & (d_star <= strokes.max_mm), d_star, np.nan)


# --- strength -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StrengthMap:
    """Thickness and envelope safety factor over outer radius x tip thickness for one R_i."""

    inner_radius_mm: float
    outer_radii_mm: np.ndarray
    """R_o axis, mm."""
    tip_thicknesses_mm: np.ndarray
    """t_tip axis, mm."""
    root_depth_mm: np.ndarray
    """(R_o, t_tip) nail thickness in the jaw plane, mm; NaN where R_o <= R_i + t_tip."""
    mid_thickness_mm: np.ndarray
    """(R_o, t_tip) thickness along the normal half way down the arc (45 deg), mm."""
    safety_factor: np.ndarray
    """(R_o, t_tip) envelope safety factor; NaN where the profile is invalid."""


def strength_map(
    inner_radius_mm: float,
    outer_radii_mm,
    tip_thicknesses_mm,
    *,
    width_mm: float,
    weight_n: float,
    force_max_n: float,
    yield_strength_mpa: float,
) -> StrengthMap:
    """Sweep R_o x t_tip at fixed R_i: root depth, mid-arc thickness, envelope safety factor."""
    r_o = require_positive_array("outer_radii_mm", outer_radii_mm).ravel()
    t_tip = require_positive_array("tip_thicknesses_mm", tip_thicknesses_mm).ravel()
    shape = (r_o.size, t_tip.size)
    root, mid, sf = (np.full(shape, np.nan) for _ in range(3))
    for i, outer in enumerate(r_o):
        for j, tip in enumerate(t_tip):
            if outer <= inner_radius_mm + tip:
                continue
            profile = Profile(inner_radius_mm, float(outer), float(tip))
            root[i, j] = profile.root_depth_mm
            mid[i, j] = float(profile.thickness_along_normal(np.array([1.25 * math.pi]))[0])
            sf[i, j] = envelope_stress(profile, width_mm, weight_n, force_max_n).safety_factor(yield_strength_mpa)
    return StrengthMap(float(inner_radius_mm), r_o, t_tip, root, mid, sf)

