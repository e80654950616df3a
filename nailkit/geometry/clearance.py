"""d_min: the smallest stroke from which the two jaw parts never intersect (manifold3d booleans).

Stroke d is the jaw-plane separation (mm); jaw B's part is placed with
:func:`nailkit.geometry.cad.assembly_transform`. Closing from the largest stroke, the parts
first overlap at d_min. The search scans strokes from the maximum down to the physical full
close (pads touching, d = -2 * mount thickness) in steps of ``scan_step_mm``, then bisects
between the last free and the first overlapping stroke to ``tolerance_mm``. Overlap means an
intersection volume above ``volume_tolerance_mm3``. Every scanned stroke above d_min is free,
which is the check "no intersection from d_min up to the maximum stroke" at the scan's
resolution. A design whose smallest cable is not above d_min cannot reach the tight grasp
mode for that cable and is rejected with :class:`~nailkit.errors.DesignError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nailkit.errors import DesignError, GeometryError
from nailkit.geometry.cad import assembly_transform
from nailkit.geometry.design import NailDesign


@dataclass(frozen=True)
class ClearanceSettings:
    """Resolution of the d_min search (mm, mm^3)."""

    scan_step_mm: float = 0.5
    """Stroke step of the downward scan."""
    tolerance_mm: float = 0.01
    """Bisection tolerance on d_min."""
    volume_tolerance_mm3: float = 1e-3
    """Intersection volumes up to this count as touching, not overlapping."""


@dataclass(frozen=True)
class Clearance:
    """Result of :func:`clearance`."""

    d_min_mm: float
    """Smallest stroke from which the parts never intersect (within tolerance), mm."""
    max_stroke_mm: float
    """Largest stroke checked (the design's usable stroke), mm."""
    strokes_checked: int
    """Number of strokes at which the intersection volume was computed."""
    free_strokes_mm: tuple[float, ...]
    """Scanned strokes at or above d_min, all free of intersection, mm."""
    settings: ClearanceSettings
    """Search settings used."""


def to_manifold(vertices: np.ndarray, faces: np.ndarray):
    """A manifold3d.Manifold of a closed triangle mesh (mm); raises :class:`GeometryError` if it is not 2-manifold."""
    import manifold3d

    mesh = manifold3d.Mesh64(
        vert_properties=np.ascontiguousarray(vertices, dtype=np.float64),
        tri_verts=np.ascontiguousarray(faces, dtype=np.uint64),
    )
    try:
        solid = manifold3d.Manifold(mesh)
    except manifold3d.ManifoldError as exc:  # manifold3d >= 4 raises where 3.x set a status
        raise GeometryError(f"mesh is not a closed 2-manifold: {exc}") from None
    if solid.status() != manifold3d.Error.NoError or solid.is_empty():
        raise GeometryError(f"mesh is not a closed 2-manifold: {solid.status()}")
    return solid


def intersection_volume(part_a, part_b, stroke_mm: float, span_mm: float) -> float:
    """Volume (mm^3) shared by jaw A's and jaw B's manifolds (part frames) at stroke d."""
    placed_b = part_b.transform(assembly_transform("B", stroke_mm, span_mm)[:3, :])
    a_box, b_box = np.array(part_a.bounding_box()), np.array(placed_b.bounding_box())
    if np.any(a_box[3:] <= b_box[:3]) or np.any(b_box[3:] <= a_box[:3]):
        return 0.0  # bounding boxes apart (or just touching)
    return float((part_a ^ placed_b).volume())


def find_d_min(
    part_a,
    part_b,
    span_mm: float,
    max_stroke_mm: float,
    min_stroke_mm: float,
    settings: ClearanceSettings = ClearanceSettings(),
) -> Clearance:
    """Scan strokes from ``max_stroke_mm`` down to ``min_stroke_mm``, then bisect to d_min (see module doc)."""
    checked = 0

    def overlaps(d: float) -> bool:
        nonlocal checked
        checked += 1
        return intersection_volume(part_a, part_b, d, span_mm) > settings.volume_tolerance_mm3

    if overlaps(max_stroke_mm):
        raise DesignError("max_stroke_mm", max_stroke_mm, "the jaw parts intersect even at the largest stroke")
    n = max(1, math.ceil((max_stroke_mm - min_stroke_mm) / settings.scan_step_mm))
    scan = np.linspace(max_stroke_mm, min_stroke_mm, n + 1)
    free, hit = max_stroke_mm, None
    for d in scan[1:]:
        if overlaps(float(d)):
            hit = float(d)
            break
        free = float(d)
    if hit is None:
        d_min = min_stroke_mm
    else:
        while free - hit > settings.tolerance_mm:
            mid = 0.5 * (free + hit)
            if overlaps(mid):
                hit = mid
            else:
                free = mid
        d_min = free
    return Clearance(
        d_min_mm=d_min,
        max_stroke_mm=max_stroke_mm,
        strokes_checked=checked,
        free_strokes_mm=tuple(float(d) for d in scan if d >= d_min),
        settings=settings,
    )


def clearance(design: NailDesign, part_a, part_b, settings: ClearanceSettings = ClearanceSettings()) -> Clearance:
    """d_min of a design's jaw-part manifolds; DesignError if the smallest cable is not above it.

    The scan runs from the usable stroke down to the full close (pads touching).
    """
    result = find_d_min(
        part_a, part_b, design.span_mm, design.max_stroke_mm, -2.0 * design.mount_thickness_mm, settings
    )
    d_lo = design.cable_diameter_range_mm[0]
    if d_lo <= result.d_min_mm:
        raise DesignError(
            "cable_diameter_range_mm[0]",
            d_lo,
            f"must exceed d_min = {result.d_min_mm:.2f} mm, the smallest stroke at which the jaw parts do not "
            "intersect",
        )
    return result
