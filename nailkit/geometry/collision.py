"""Convex collision pieces for simulation: thin boxes along the inner arc.

MuJoCo collides a mesh as its convex hull, so the concave nail is given as boxes. Box k's
inner face is the chord of the inner arc between two polar angles at most ``facet_angle_deg``
apart, so the contact normal on it is tilted by at most facet/2 from the true arc normal
(a force error of about cot(theta) * facet/2). Each box reaches outward along the facet's
normal until a corner would leave the nail body (outer circle, or the back of the mount
behind the jaw plane), less ``margin_mm``. All in the profile frame, mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nailkit.limits import check_facet_angle
from nailkit.geometry.profile import Profile


@dataclass(frozen=True)
class CollisionBox:
    """A box in the profile frame: centre (x, y, z) mm, rotation about z (rad), half-sizes mm.

    Box-local x runs along the facet chord, local y along the outward facet normal, local z
    along the cable axis.
    """

    center_mm: tuple[float, float, float]
    angle_rad: float
    half_size_mm: tuple[float, float, float]

    def corners_mm(self) -> np.ndarray:
        """The 8 corners (8, 3) in the profile frame, mm."""
        c, s = math.cos(self.angle_rad), math.sin(self.angle_rad)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)
        return np.asarray(self.center_mm) + (signs * np.asarray(self.half_size_mm)) @ rot.T

    def inner_face_normal(self) -> np.ndarray:
        """Unit normal (2,) of the contact face, pointing into the empty inner circle."""
        return np.array([math.sin(self.angle_rad), -math.cos(self.angle_rad)])


def _exit_distance(profile: Profile, start: np.ndarray, direction: np.ndarray, back_x_mm: float) -> np.ndarray:
    """Distance from inner-arc points along ``direction`` to the outer circle or the mount back x = back_x."""
    rel = start - profile.outer_center
    b = np.sum(rel * direction, axis=-1)
    c = np.sum(rel * rel, axis=-1) - profile.outer_radius_mm**2
    to_outer = -b + np.sqrt(b * b - c)
    with np.errstate(divide="ignore"):
        to_back = np.where(direction[..., 0] < 0, (back_x_mm - start[..., 0]) / direction[..., 0], np.inf)
    return np.minimum(to_outer, to_back)


def collision_boxes(
    profile: Profile,
    width_mm: float,
    facet_angle_deg: float,
    mount_thickness_mm: float,
    margin_mm: float = 0.02,
) -> list[CollisionBox]:
    """Boxes covering the inner contact surface of one nail spanning z in [0, width_mm].

    ``facet_angle_deg`` and ``mount_thickness_mm`` are the design's (``NailDesign.facet_angle_deg``,
    ``NailDesign.mount_thickness_mm``).
    """
    check_facet_angle("facet_angle_deg", facet_angle_deg)
    angles = profile.inner_angles(facet_angle_deg)
    points = profile.inner_arc(angles)
    start, end = points[:-1], points[1:]
    mid_angle = 0.5 * (angles[:-1] + angles[1:])
    normal = np.stack([np.cos(mid_angle), np.sin(mid_angle)], axis=-1)  # outward, into the nail
    depth = np.minimum(
        _exit_distance(profile, start, normal, -mount_thickness_mm),
        _exit_distance(profile, end, normal, -mount_thickness_mm),
    ) - margin_mm
    chord = np.linalg.norm(end - start, axis=-1)
    centers = 0.5 * (start + end) + normal * depth[:, None] / 2
    tangent_angle = np.arctan2(normal[:, 1], normal[:, 0]) - 0.5 * math.pi  # local y = outward normal
    return [
        CollisionBox(
            center_mm=(float(cx), float(cy), 0.5 * width_mm),
            angle_rad=float(a),
            half_size_mm=(0.5 * float(length), 0.5 * float(h), 0.5 * width_mm),
        )
        for (cx, cy), a, length, h in zip(centers, tangent_angle, chord, depth)
    ]
