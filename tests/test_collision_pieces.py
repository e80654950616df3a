"""The simulation collision boxes lie inside the CAD nail solid and cover its inner contact surface."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from nailkit.geometry import cad
from nailkit.geometry.clearance import to_manifold
from nailkit.geometry.collision import CollisionBox, collision_boxes
from nailkit.geometry.profile import Profile

TOL_MM = 1e-4
"""Allowed poke-out of a box beyond the CAD solid besides its chord's sagitta, mm."""


def _sagitta(radius_mm: float, facet_deg: float) -> float:
    """How far a chord spanning ``facet_deg`` of an arc lies inside it, mm."""
    return radius_mm * (1 - math.cos(math.radians(facet_deg) / 2))


@functools.lru_cache(maxsize=None)
def _part(design):
    """Jaw A's CAD part (nails, roots, plate) as a manifold, built once per design."""
    return to_manifold(*cad.tessellate(cad.jaw_part(design, "A"), 0.01, 5.0))


def _box_manifold(box: CollisionBox):
    import manifold3d

    return manifold3d.Manifold.hull_points(box.corners_mm())


def _inner_faces(boxes: list[CollisionBox]) -> tuple[np.ndarray, np.ndarray]:
    """End points (N, 2) and (N, 2) of every box's inner (contact) face in the x-y plane."""
    a = np.array([b.angle_rad for b in boxes])
    centre = np.array([b.center_mm[:2] for b in boxes])
    hx = np.array([b.half_size_mm[0] for b in boxes])
    hy = np.array([b.half_size_mm[1] for b in boxes])
    inward = np.array([b.inner_face_normal() for b in boxes])
    along = np.stack([np.cos(a), np.sin(a)], axis=1)
    mid = centre + inward * hy[:, None]
    return mid - along * hx[:, None], mid + along * hx[:, None]


@pytest.mark.parametrize("facet_deg", [0.4, 3.0])
def test_every_box_lies_inside_the_cad_nail(shipped_design, facet_deg):
    design = shipped_design
    part = _part(design)
    boxes = collision_boxes(Profile.from_design(design), design.width_mm, facet_deg, design.mount_thickness_mm)
    # A box's inner face is a chord of the inner arc: it may stand its sagitta into the cable space.
    tol = _sagitta(design.inner_radius_mm, facet_deg) + TOL_MM
    for k, box in enumerate(boxes):
        solid = _box_manifold(box)
        outside = (solid - part).volume()
        face_area = 4 * box.half_size_mm[0] * box.half_size_mm[2]
        assert outside <= tol * face_area, f"box {k} pokes {outside / face_area:.2e} mm out of the nail"
        assert solid.volume() > 0


def test_a_box_moved_into_the_cable_space_is_caught(design):
    part = _part(design)
    box = collision_boxes(Profile.from_design(design), design.width_mm, 0.4, design.mount_thickness_mm)[100]
    shift = 0.05 * box.inner_face_normal()
    moved = CollisionBox(
        (box.center_mm[0] + shift[0], box.center_mm[1] + shift[1], box.center_mm[2]), box.angle_rad, box.half_size_mm
    )
    face_area = 4 * box.half_size_mm[0] * box.half_size_mm[2]
    assert (_box_manifold(moved) - part).volume() > 0.04 * face_area


@pytest.mark.parametrize("facet_deg", [0.4, 3.0])
def test_boxes_cover_the_inner_contact_surface(shipped_design, facet_deg):
    design = shipped_design
    profile = Profile.from_design(design)
    boxes = collision_boxes(profile, design.width_mm, facet_deg, design.mount_thickness_mm)
    r_i = design.inner_radius_mm
    tol = _sagitta(r_i, facet_deg) + 1e-6
    samples = profile.inner_arc(np.linspace(math.pi, 1.5 * math.pi, 20001))
    start, end = _inner_faces(boxes)
    seg = end - start
    length2 = np.sum(seg**2, axis=1)
    rel = samples[:, None, :] - start[None, :, :]
    u = np.sum(rel * seg[None], axis=2) / length2[None]
    foot = start[None] + np.clip(u, 0, 1)[..., None] * seg[None]
    dist = np.linalg.norm(samples[:, None, :] - foot, axis=2)
    within = (u >= -1e-9) & (u <= 1 + 1e-9) & (dist <= tol)
    assert within.any(axis=1).all(), f"{(~within.any(axis=1)).sum()} arc samples on no box face"
    # Along the cable axis every box spans the whole nail width.
    for box in boxes:
        assert box.center_mm[2] - box.half_size_mm[2] == pytest.approx(0.0, abs=1e-9)
        assert box.center_mm[2] + box.half_size_mm[2] == pytest.approx(design.width_mm)
    # The facet bound holds: neighbouring contact normals differ by at most the facet angle.
    angles = np.array([b.angle_rad for b in boxes])
    assert np.max(np.abs(np.diff(angles))) <= math.radians(facet_deg) + 1e-9
