"""Grasp state of a cable held by two facing nails: mode, contact geometry, forces (paper Eqs. 1-8).

Profile frame of jaw A (mm): jaw plane x = 0, x toward jaw B, y up, inner arc centre
O_f = (R_i, 0); d is the separation of the two jaw planes (the model's "stroke"), D_c = 2 R_c
the cable diameter. Modes by stroke (Sec. "Enhanced DLO Manipulation Ability"):

* ``tight``   d < D_c: the cable is squeezed (force from :mod:`nailkit.model.tight`);
* ``slack``   D_c <= d <= 2 R_i: the arcs cradle the cable (Eqs. 1-7); at d = D_c the model
  force is +inf (``diverged``), the limit of N_c as d -> D_c+;
* ``release`` d > 2 R_i: the cable centre would pass the arc centre, off the quarter arc.
  When D_c >= 2 R_i there is no slack window: d < D_c is tight, the rest release.

The contact geometry (theta, O_c, A) comes from :mod:`nailkit.model.contact`; on top of it:

    N_c = m g / (2 sin(theta))  (Eqs. 6-7),  N_p = m g / (2 mu)  (Eq. 8),  N_c / N_p = mu / sin(theta)
    d* = 2 R_i - 2 (R_i - R_c) sqrt(1 - mu^2)  where sin(theta) = mu (mu < 1)

Every function broadcasts over arrays and
returns NaN where a quantity is undefined in the mode; sizes must be finite and > 0 and mu in
(0, 1.5] everywhere; a call with scalar R_i and D_c where D_c >= 2 R_i raises, while arrays of
R_i or D_c mark such pairs (no slack window) so that a sweep grid may cross the line. Units: mm, N, degrees in reports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from nailkit.checks import require_positive_array
from nailkit.errors import DesignError
from nailkit.model.contact import (
    cable_center,
    contact_point,
    slack_cos_theta,
    slack_sin_theta,
    stroke_for_angle_mm,
)
from nailkit.model.domain import check_mu
from nailkit.model.tight import TightModel

MODES = ("tight", "slack", "release")
"""Mode names, indexed by :attr:`GraspState.mode_code`."""
TIGHT, SLACK, RELEASE = 0, 1, 2
DEFAULT_MU = 0.5
"""Default cable/jaw friction coefficient (a typical rubber pad on a PVC jacket; measure yours)."""


def check_nails_hold(design, cable) -> None:
    """Raise :class:`DesignError` unless the nails of ``design`` can cradle the catalogue ``cable``: D_c < 2 R_i.

    The one check of a design and cable pair, up front, wherever the nails grasp (pickup, force
    validation, single-grasp routing and its benchmark).
    """
    if not cable.diameter_mm < 2 * design.inner_radius_mm:
        raise DesignError("cable_diameter_mm", cable.diameter_mm,
                          f"must be below 2*inner_radius_mm = {2 * design.inner_radius_mm:g} of design {design.name!r} "
                          f"for the nails to cradle the cable {cable.name!r}")


def check_cradle(inner_radius_mm: np.ndarray, cable_diameter_mm: np.ndarray) -> None:
    """Scalar pair only: raise unless D_c < 2 R_i (the cable fits the nail's cradle)."""
    if inner_radius_mm.ndim == 0 and cable_diameter_mm.ndim == 0 and not cable_diameter_mm < 2 * inner_radius_mm:
        raise DesignError(
            "cable_diameter_mm",
            float(cable_diameter_mm),
            f"must be below 2*inner_radius_mm = {2 * float(inner_radius_mm):g} for the nails to cradle the cable",
        )


def crossover_stroke_mm(inner_radius_mm, cable_diameter_mm, mu) -> np.ndarray:
    """d* (mm): above it sin(theta) > mu and the nail needs less force than a flat gripper.

    NaN where mu >= 1 (a flat gripper always needs less) or D_c >= 2 R_i (no slack window).
    """
    r_i = require_positive_array("inner_radius_mm", inner_radius_mm)
    d_c = require_positive_array("cable_diameter_mm", cable_diameter_mm)
    mu = check_mu(mu)
    check_cradle(r_i, d_c)
    with np.errstate(invalid="ignore"):
        theta_deg = np.degrees(np.arcsin(mu))  # NaN for mu > 1
    return np.where(mu < 1, stroke_for_angle_mm(r_i, d_c, theta_deg), np.nan)


@dataclass(frozen=True, eq=False)
class GraspState:
    """The model at every point of a broadcast grid; derived quantities are computed on access.

    Arrays keep their input shapes; quantities come out in the broadcast shape (contact
    geometry adds a trailing axis of 2: x, y).
    """

    stroke_mm: np.ndarray
    """Jaw-plane separation d, mm."""
    inner_radius_mm: np.ndarray
    """Inner arc radius R_i, mm."""
    cable_diameter_mm: np.ndarray
    """Cable diameter D_c, mm."""
    mu: np.ndarray
    """Friction coefficient of the flat parallel gripper compared against."""
    weight_n: np.ndarray
    """Weight m g of the lifted cable, N (NaN when not given: forces are then NaN)."""
    mode_code: np.ndarray
    """int8 index into :data:`MODES` (0 tight, 1 slack, 2 release)."""
    sin_theta: np.ndarray
    """sin(theta) in the slack mode, NaN elsewhere."""
    n_c_n: np.ndarray
    """Contact force per side, N: slack Eq. 7 (+inf at d = D_c); tight the squeeze force; NaN in release."""
    n_p_n: np.ndarray
    """Least squeeze per side of a flat parallel gripper, N (Eq. 8)."""
    tight_capped: np.ndarray
    """True where the tight squeeze force is the gripper's limit, not the cable model."""
    tight_valid: np.ndarray
    """True where the tight squeeze estimate lies inside its model's validity range."""

    @property
    def shape(self) -> tuple[int, ...]:
        return self.mode_code.shape

    @cached_property
    def mode(self) -> np.ndarray:
        """Mode names ("tight" | "slack" | "release"), broadcast shape."""
        return np.asarray(np.asarray(MODES)[self.mode_code])

    @cached_property
    def theta_rad(self) -> np.ndarray:
        """Inclination of the contact force from horizontal, rad, in [0, pi/2]; NaN outside slack.

        atan2(sin, cos) rather than arcsin(sin): well conditioned up to 90 degrees.
        """
        return np.arctan2(self.sin_theta, self.cos_theta)

    @property
    def theta_deg(self) -> np.ndarray:
        """theta in degrees."""
        return np.degrees(self.theta_rad)

    @cached_property
    def _outside(self) -> np.ndarray:
        return np.isnan(self.sin_theta)

    @cached_property
    def cos_theta(self) -> np.ndarray:
        """cos(theta) = (R_i - d/2) / (R_i - R_c) in slack, NaN elsewhere."""
        return np.broadcast_to(
            slack_cos_theta(self.stroke_mm, self.inner_radius_mm, self.cable_diameter_mm), self.shape
        )

    @cached_property
    def cable_center_mm(self) -> np.ndarray:
        """Cable centre O_c (..., 2) = (d/2, -(R_i - R_c) sin(theta)), mm; NaN outside slack."""
        center = cable_center(self.stroke_mm, self.inner_radius_mm, self.cable_diameter_mm)
        return np.broadcast_to(center, self.shape + (2,))

    @cached_property
    def contact_point_mm(self) -> np.ndarray:
        """Contact point A (..., 2) on jaw A's inner arc = (R_i (1 - cos theta), -R_i sin theta), mm."""
        point = contact_point(self.stroke_mm, self.inner_radius_mm, self.cable_diameter_mm)
        return np.broadcast_to(point, self.shape + (2,))

    @cached_property
    def ratio(self) -> np.ndarray:
        """N_c / N_p: mu / sin(theta) in slack (no weight needed); tight force / N_p in tight."""
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.array(np.broadcast_to(self.n_c_n / self.n_p_n, self.shape))
            np.copyto(ratio, self.mu / self.sin_theta, where=self.mode_code == SLACK)
        return ratio

    @cached_property
    def crossover_stroke_mm(self) -> np.ndarray:
        """d* (mm), where sin(theta) = mu; NaN for mu >= 1 or no slack window."""
        value = crossover_stroke_mm(self.inner_radius_mm, self.cable_diameter_mm, self.mu)
        return np.broadcast_to(value, self.shape)

    @cached_property
    def diverged(self) -> np.ndarray:
        """True at d = D_c in slack, where the model force is +inf (the cable hangs at the centre line)."""
        return (self.mode_code == SLACK) & (self.sin_theta == 0)

    @cached_property
    def jaw_force_n(self) -> np.ndarray:
        """Horizontal force each jaw must hold, N: N_c cos(theta) in slack, the squeeze force in tight."""
        with np.errstate(invalid="ignore"):
            force = np.asarray(self.n_c_n * self.cos_theta)
        np.copyto(force, self.n_c_n, where=self._outside)
        return force

    def record(self, index: tuple = ()) -> dict:
        """Plain-Python report of one grid point (JSON-ready): NaN and inf become None."""

        def num(array) -> float | None:
            value = float(np.broadcast_to(array, self.shape)[index])
            return value if math.isfinite(value) else None

        def pair(array) -> list[float] | None:
            x, y = (num(array[..., k]) for k in (0, 1))
            return None if x is None or y is None else [x, y]

        return {
            "mode": str(self.mode[index]),
            "stroke_mm": num(self.stroke_mm),
            "inner_radius_mm": num(self.inner_radius_mm),
            "cable_diameter_mm": num(self.cable_diameter_mm),
            "mu": num(self.mu),
            "weight_N": num(self.weight_n),
            "theta_deg": num(self.theta_deg),
            "cable_center_mm": pair(self.cable_center_mm),
            "contact_point_mm": pair(self.contact_point_mm),
            "n_c_N": num(self.n_c_n),
            "n_p_N": num(self.n_p_n),
            "ratio_nail_to_parallel": num(self.ratio),
            "crossover_stroke_mm": num(self.crossover_stroke_mm),
            "jaw_force_N": num(self.jaw_force_n),
            "diverged": bool(np.broadcast_to(self.diverged, self.shape)[index]),
            "tight_force_capped": bool(np.broadcast_to(self.tight_capped, self.shape)[index]),
            "tight_force_within_validity": bool(np.broadcast_to(self.tight_valid, self.shape)[index]),
        }


def _slack_kernel(d: np.ndarray, r_i: np.ndarray, d_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sin theta, NaN outside slack; int8 mode code) in the broadcast shape of d, R_i, D_c."""
    sin = slack_sin_theta(d, r_i, d_c)
    tight = d < d_c
    release = ((d > 2.0 * r_i) | (d_c >= 2.0 * r_i)) & ~tight
    mode_code = np.add(~tight, release, dtype=np.int8)  # tight 0 + 0, slack 1 + 0, release 1 + 1
    return sin, mode_code


def grasp_state(
    stroke_mm,
    inner_radius_mm,
    cable_diameter_mm,
    *,
    weight_n=None,
    mu=DEFAULT_MU,
    tight: TightModel | None = None,
) -> GraspState:
    """Mode, contact geometry and forces at strokes d for nails of R_i and cables of D_c.

    ``weight_n`` is the lifted cable's weight m g (N, e.g. from
    :func:`nailkit.model.force.cable_weight_n`); without it forces are NaN but theta, geometry,
    the ratio in slack and d* are still given. ``tight`` supplies the tight-mode squeeze model
    (else the tight force is NaN). All arguments broadcast.
    """
    d = require_positive_array("stroke_mm", stroke_mm)
    r_i = require_positive_array("inner_radius_mm", inner_radius_mm)
    d_c = require_positive_array("cable_diameter_mm", cable_diameter_mm)
    mu = check_mu(mu)
    weight = np.float64(np.nan) if weight_n is None else require_positive_array("weight_n", weight_n)
    check_cradle(r_i, d_c)

    shape = np.broadcast_shapes(d.shape, r_i.shape, d_c.shape, mu.shape, np.shape(weight))
    sin_theta, mode_code = _slack_kernel(d, r_i, d_c)
    sin_theta, mode_code = np.broadcast_to(sin_theta, shape), np.broadcast_to(mode_code, shape)
    with np.errstate(divide="ignore"):
        n_c = np.broadcast_to((0.5 * weight) / sin_theta, shape)
    capped = valid = np.broadcast_to(False, shape)
    if tight is not None:
        tight_mask = mode_code == TIGHT
        if tight_mask.any():
            capped, valid = np.zeros(shape, dtype=bool), np.zeros(shape, dtype=bool)
            squeeze = tight.squeeze(np.broadcast_to(d, shape)[tight_mask], np.broadcast_to(d_c, shape)[tight_mask])
            capped[tight_mask], valid[tight_mask] = squeeze.capped, squeeze.within_validity
            n_c = np.array(n_c)
            n_c[tight_mask] = squeeze.force_n
    n_p = np.broadcast_to((0.5 * weight) / mu, shape)
    return GraspState(
        stroke_mm=d,
        inner_radius_mm=r_i,
        cable_diameter_mm=d_c,
        mu=mu,
        weight_n=np.asarray(weight),
        mode_code=mode_code,
        sin_theta=sin_theta,
        n_c_n=n_c,
        n_p_n=n_p,
        tight_capped=capped,
        tight_valid=valid,
    )
