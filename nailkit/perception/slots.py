"""Slot detection: depth-threshold mask above the table plane, components, back-projection, PCA.

Every valid pixel higher than ``min_height_m`` above the estimated table plane that is not
cable or clamp belongs to a slot candidate; 8-connected components (joined across missing
depth) are the slots. For each, the back-projected points are projected onto the table
plane and PCA of the wall-top points gives the channel axis O_j (eigenvector of the largest
eigenvalue of the two walls' pooled scatter, see :func:`wall_axis`; the wall tops are seen
from any viewpoint, unlike the side faces and the channel floor). The footprint centre is the middle of the robust
extents along
and across the axis (the centroid would be biased by the side faces a tilted camera sees);
S_j lifts it by half the wall height. The axis sign is left to the caller (routing order).

Slots are known parts: each detection is matched to the nearest catalogue type by its outer
width, height and length (:func:`match_slot_type`). Where a retaining clip's lips hide the
channel floor, the floor cannot give the channel width, so a detection matched to a ``clip``
takes its inner width from the catalogue; an open channel keeps the measured one.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np
from scipy import ndimage

from nailkit.camera_model import CameraModel
from nailkit.errors import PerceptionError
from nailkit.perception.plane import Plane
from nailkit.perception.task_config import SlotEstimate
from nailkit.slots import SlotType, slot_catalogue
from nailkit.tolerances import TOL
from nailkit.units import m_to_mm, mm_to_m


@dataclass(frozen=True)
class SlotSettings:
    """Thresholds of slot detection."""

    min_height_m: float = 0.004
    """Pixels higher than this above the table plane are slot candidates, m."""
    top_fraction: float = 0.75
    """Points above this fraction of the slot height are its wall tops (the axis is fitted to them)."""
    min_area_px: int = 40
    """Smaller components are ignored, px. The clips show 270-310 px when whole; one a cable runs along (a near-slot
    scene) can keep under 80 px outside the cable's exclusion band (``PerceptionSettings.exclude_px``)."""
    min_length_m: float = 0.015
    """A slot is at least this long, m."""
    min_slot_height_m: float = 0.008
    """A slot is at least this tall, m."""
    border_margin_px: int = 2
    """A component this close to the image border is cut off by the field of view, px."""
    extent_percentile: float = 1.0
    """Robust extents: this percentile and its complement of the projected points, %."""
    match_tolerance_m: float = 0.005
    """A detection is a catalogue type when their (outer width, height, length) differ by less
    than this (Euclidean distance), m."""


def slot_components(heights: np.ndarray, valid: np.ndarray, exclude: np.ndarray,
                    settings: SlotSettings) -> tuple[np.ndarray, int]:
    """Label image of the slot candidates (0: none) and their count."""
    candidate = valid & (heights > settings.min_height_m) & ~exclude
    candidate = ndimage.binary_opening(candidate, structure=np.ones((2, 2)))
    # missing-depth pixels join the candidates they touch, so holes do not split a slot
    labels, count = ndimage.label(candidate | (~valid & ~exclude), structure=np.ones((3, 3)))
    labels[~candidate] = 0
    return labels, count


def _split_walls(across: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two-wall split of across coordinates (N, A), per column: 1D two-means from the mid-range.

    Returns the side of each point (N, A) and its deviation from its own wall's mean (N, A).
    """
    split = 0.5 * (across.min(axis=0) + across.max(axis=0))
    for _ in range(6):
        side = across > split
        mean_hi = np.where(side, across, 0).sum(axis=0) / np.maximum(side.sum(axis=0), 1)
        mean_lo = np.where(side, 0, across).sum(axis=0) / np.maximum((~side).sum(axis=0), 1)
        split = 0.5 * (mean_hi + mean_lo)
    side = across > split
    return side, across - np.where(side, mean_hi, mean_lo)


def _wall_scatter(points_m: np.ndarray, angles_deg: np.ndarray) -> np.ndarray:
    """Across-scatter (A,) of ``points_m`` (N, 2) about two walls, for each candidate axis angle.

    Smallest when the axis runs along both walls. Variance, unlike a histogram peak, is blind
    to the pixel lattice the points come on.
    """
    angles = np.radians(angles_deg)
    _, deviation = _split_walls(points_m @ np.stack([-np.sin(angles), np.cos(angles)]))
    return (deviation**2).sum(axis=0)


def wall_axis(tops_m: np.ndarray, step_deg: float = 0.25) -> np.ndarray:
    """Channel axis (2,) from the wall-top points (N, 2) of a U clip: two parallel strips.

    The angle minimising the walls' pooled across-scatter (:func:`_wall_scatter`: 2 deg steps,
    then ``step_deg`` around the best), refined as the largest eigenvector of the scatter about
    each wall's own mean -- the PCA of the walls. Missing chunks of a wall do not tilt it.
    """
    coarse = np.arange(0.0, 180.0, 2.0)
    best = coarse[np.argmin(_wall_scatter(tops_m, coarse))]
    fine = best + np.arange(-2.0, 2.0 + TOL.count, step_deg)
    best = np.radians(fine[np.argmin(_wall_scatter(tops_m, fine))])
    axis = np.array([np.cos(best), np.sin(best)])
    side = _split_walls((tops_m @ np.array([-axis[1], axis[0]]))[:, None])[0][:, 0]
    walls = [tops_m[side], tops_m[~side]]
    if min(len(w) for w in walls) < 2:
        return axis
    centred = np.vstack([w - w.mean(axis=0) for w in walls])
    eigenvalues, eigenvectors = np.linalg.eigh(centred.T @ centred)
    refined = eigenvectors[:, np.argmax(eigenvalues)]
    return refined if abs(refined @ axis) > np.cos(np.radians(2 * step_deg)) else axis


def measure_slot(points_m: np.ndarray, heights_m: np.ndarray, plane: Plane, settings: SlotSettings) -> SlotEstimate:
    """Pose and size of one slot from its points (N, 3) and their heights (N,); axis sign arbitrary."""
    basis = plane.basis()
    flat = points_m @ basis.T  # in-plane coordinates (N, 2)
    tops = heights_m > settings.top_fraction * np.percentile(heights_m, 98)
    height = float(np.median(heights_m[tops]))
    major = wall_axis(flat[tops])
    minor = np.array([-major[1], major[0]])
    along, across = flat @ major, flat @ minor
    p = settings.extent_percentile
    a_lo, a_hi = np.percentile(along, [p, 100 - p])
    c_lo, c_hi = np.percentile(across, [p, 100 - p])
    centre_2d = 0.5 * (a_lo + a_hi) * major + 0.5 * (c_lo + c_hi) * minor
    centre = centre_2d @ basis + (plane.offset_m + height / 2) * plane.n
    # channel floor: low points in the middle third of the length
    middle = np.abs(along - 0.5 * (a_lo + a_hi)) < 0.3 * (a_hi - a_lo)
    floor = across[middle & (heights_m < 0.5 * height)]
    inner = float(np.percentile(floor, 98) - np.percentile(floor, 2)) if len(floor) >= 10 else None
    return SlotEstimate(
        centre_m=tuple(float(v) for v in centre),
        axis=tuple(float(v) for v in major @ basis),
        length_m=float(a_hi - a_lo),
        width_m=float(c_hi - c_lo),
        height_m=height,
        inner_width_m=inner if inner is not None and inner < c_hi - c_lo else None,
    )


def match_slot_type(slot: SlotEstimate, types: Iterable[SlotType], tolerance_m: float) -> SlotType | None:
    """The catalogue type nearest to a detection by (outer width, height, length), if within ``tolerance_m``."""
    seen = np.array([slot.width_m, slot.height_m, slot.length_m])
    best, best_distance = None, tolerance_m
    for candidate in types:
        size = mm_to_m(np.array([candidate.outer_width_mm, candidate.wall_height_mm, candidate.length_mm]))
        distance = float(np.linalg.norm(seen - size))
        if distance < best_distance:
            best, best_distance = candidate, distance
    return best


def with_catalogue_channel(slot: SlotEstimate, types: Iterable[SlotType], settings: SlotSettings) -> SlotEstimate:
    """``slot`` with the catalogue's inner width when it matches a retaining clip (lips hide its floor)."""
    known = match_slot_type(slot, types, settings.match_tolerance_m)
    if known is None or known.lips is None:
        return slot
    return replace(slot, inner_width_m=mm_to_m(known.inner_width_mm))


def detect_slots(depth_m: np.ndarray, heights_m: np.ndarray, exclude: np.ndarray, camera: CameraModel,
                 plane: Plane, settings: SlotSettings = SlotSettings(),
                 types: Iterable[SlotType] | None = None) -> list[SlotEstimate]:
    """All slots in the frame (unordered, axis sign arbitrary).

    ``depth_m`` (H, W) is the z-depth (0: missing), ``heights_m`` (H, W) the pixels' heights
    above ``plane``, ``exclude`` the cable and clamp pixels; ``types`` the work cell's slot
    types (default: the shipped catalogue), see :func:`with_catalogue_channel`. Raises
    :class:`PerceptionError` if a slot is cut off by the image border.
    """
    types = tuple(slot_catalogue().values() if types is None else types)
    labels, count = slot_components(heights_m, depth_m > 0, exclude, settings)
    if count == 0:
        return []
    rows, cols = np.nonzero(labels)
    ids = labels[rows, cols]
    order = np.argsort(ids, kind="stable")
    rows, cols, ids = rows[order], cols[order], ids[order]
    splits = np.flatnonzero(np.diff(ids)) + 1
    height_px, width_px = labels.shape
    m = settings.border_margin_px
    slots = []
    for r, c in zip(np.split(rows, splits), np.split(cols, splits)):
        if len(r) < settings.min_area_px:
            continue
        h = heights_m[r, c]
        if np.percentile(h, 98) < settings.min_slot_height_m:
            continue
        if r.min() < m or c.min() < m or r.max() >= height_px - m or c.max() >= width_px - m:
            raise PerceptionError("slots", f"an object {m_to_mm(np.percentile(h, 98)):.0f} mm tall touches the image "
                                  f"border near pixel (row {int(np.median(r))}, col {int(np.median(c))}): "
                                  "a slot is partly outside the field of view")
        slot = measure_slot(camera.world_points(depth_m[r, c], r, c), h, plane, settings)
        if slot.length_m >= settings.min_length_m:
            slots.append(with_catalogue_channel(slot, types, settings))
    return slots
