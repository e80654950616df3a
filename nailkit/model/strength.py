"""Nail thickness along the arc and a simple bending-stress estimate, giving a safety factor.

Load case: the cable pushes the nail at the contact point A (theta below the centre line, as in
:mod:`nailkit.model.grasp`) along the outward arc normal, F = f (-cos theta, -sin theta), with f
the contact force N_c (slack) or the squeeze force (tight, theta = 0). In the 2+1 layout jaw B's
single nail carries its side's whole force, so one nail of width w takes all of f.

Sections checked, each a straight beam section of depth t and width w (Euler-Bernoulli):

* the root: the jaw plane x = 0, depth ``Profile.root_depth_mm``, centroid (0, -t/2), axis x;
* along the arc: the normal section from the inner-arc point at arc angle phi (0 at O, 90 deg at
  the tip) outward over ``Profile.thickness_along_normal``, for every phi < theta whose section
  lies wholly in x >= 0 (nearer the root the normals run into the mount, which the root covers).

For a section with centroid C and axis tau, M = (A - C) x F and

    sigma = 6 |M| / (w t^2) + |F . tau| / (w t)      (MPa with N and mm)

The estimate is the largest sigma over the sections; safety factor = yield strength / sigma.
:func:`envelope_stress` is the design check: the worst case over theta of the largest force a
gripper can put on the nail while holding a cable (:func:`grasp_load_n`).

Limits: no curved-beam correction (the inner fibre of a deeply curved section sees more), no
stress concentration at the root fillet, FDM strength along the layers: ask for a factor >= 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nailkit.checks import require_positive_array
from nailkit.geometry.profile import Profile

ARC_STEP_DEG = 0.5
"""Spacing of the normal sections along the arc, degrees."""


def thickness_along_arc(profile: Profile, max_step_deg: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(arc angle phi in degrees from O (0) to the tip (90), nail thickness along the normal in mm)."""
    angles = profile.inner_angles(max_step_deg)
    return np.degrees(angles - math.pi), profile.thickness_along_normal(angles)


@dataclass(frozen=True)
class NailStress:
    """Bending-stress estimate of one nail under a contact force (arrays broadcast over the load)."""

    max_stress_mpa: np.ndarray
    """Largest section stress, MPa."""
    root_stress_mpa: np.ndarray
    """Stress in the root section (jaw plane), MPa."""
    critical_arc_deg: np.ndarray
    """Arc angle phi (deg) of the most stressed section; NaN when it is the root."""

    def safety_factor(self, yield_strength_mpa: float) -> np.ndarray:
        """Yield strength over the largest stress (inf without load)."""
        with np.errstate(divide="ignore"):
            return float(require_positive_array("yield_strength_mpa", yield_strength_mpa)) / self.max_stress_mpa


def _section_stress(a_x, a_y, f_x, f_y, c_x, c_y, tau_x, tau_y, depth, width):
    moment = (a_x - c_x) * f_y - (a_y - c_y) * f_x
    return 6.0 * np.abs(moment) / (width * depth**2) + np.abs(f_x * tau_x + f_y * tau_y) / (width * depth)


def nail_stress(profile: Profile, width_mm: float, theta_rad, force_n) -> NailStress:
    """Stress estimate for a force ``force_n`` (N) at contact angle ``theta_rad`` in [0, pi/2].

    Broadcasts over theta and force; NaN inputs (e.g. no contact) give NaN stress.
    """
    width = float(require_positive_array("width_mm", width_mm))
    theta, force = np.broadcast_arrays(np.asarray(theta_rad, dtype=float), np.asarray(force_n, dtype=float))
    theta, force = theta[..., None], force[..., None]
    r_i, h_root = profile.inner_radius_mm, profile.root_depth_mm
    a_x, a_y = r_i * (1 - np.cos(theta)), -r_i * np.sin(theta)
    f_x, f_y = -force * np.cos(theta), -force * np.sin(theta)
    root = _section_stress(a_x, a_y, f_x, f_y, 0.0, -h_root / 2, 1.0, 0.0, h_root, width)[..., 0]

    phi = np.linspace(0.0, math.pi / 2, int(round(90 / ARC_STEP_DEG)) + 1)
    depth = profile.thickness_along_normal(phi + math.pi)
    n_x, n_y = -np.cos(phi), -np.sin(phi)
    p_x, p_y = r_i * (1 - np.cos(phi)), -r_i * np.sin(phi)
    inside = p_x + depth * n_x >= 0
    phi, depth, n_x, n_y, p_x, p_y = (v[inside] for v in (phi, depth, n_x, n_y, p_x, p_y))
    arc = _section_stress(a_x, a_y, f_x, f_y, p_x + depth * n_x / 2, p_y + depth * n_y / 2, -n_y, n_x, depth, width)
    arc = np.where(phi < theta, arc, 0.0)
    k = np.argmax(arc, axis=-1)  # the tip section (phi = 90 deg) always lies in x >= 0
    arc_max = np.take_along_axis(arc, k[..., None], axis=-1)[..., 0]
    root_critical = ~(arc_max > root)
    return NailStress(
        max_stress_mpa=np.where(root_critical, root, arc_max),
        root_stress_mpa=root,
        critical_arc_deg=np.where(root_critical, np.nan, np.degrees(phi[k])),
    )


def grasp_load_n(theta_rad, weight_n: float, force_max_n: float) -> np.ndarray:
    """Largest contact force (N) the nail can see at contact angle theta while holding a cable.

    Slack: N_c = W / (2 sin theta), but the jaw must hold its horizontal part N_c cos theta, so a
    gripper of limit F_max cannot keep a stroke needing more: the force is at most
    F_max / cos theta. Tight (theta = 0): the squeeze force, at most F_max. Hence
    min(W / (2 sin theta), F_max / cos theta); theta = 0 gives F_max.
    """
    w = float(require_positive_array("weight_n", weight_n))
    f_max = float(require_positive_array("force_max_n", force_max_n))
    theta = np.asarray(theta_rad, dtype=float)
    with np.errstate(divide="ignore"):
        return np.minimum(w / (2 * np.sin(theta)), f_max / np.cos(theta))


def envelope_stress(
    profile: Profile, width_mm: float, weight_n: float, force_max_n: float, n_angles: int = 181
) -> NailStress:
    """Worst :func:`nail_stress` over contact angles 0..90 deg under :func:`grasp_load_n`.

    ``weight_n`` is the heaviest lifted cable's weight (multiply it by a load factor for
    accelerations, or to cover a snagged cable pulling down); ``force_max_n`` the gripper's limit.
    """
    theta = np.linspace(0.0, math.pi / 2, n_angles)
    stress = nail_stress(profile, width_mm, theta, grasp_load_n(theta, weight_n, force_max_n))
    worst = int(np.nanargmax(stress.max_stress_mpa))
    fields = ("max_stress_mpa", "root_stress_mpa", "critical_arc_deg")
    return NailStress(*(np.asarray(getattr(stress, name)[worst]) for name in fields))
