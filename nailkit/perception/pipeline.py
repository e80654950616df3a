"""One RGB-D frame -> :class:`TaskConfig`, seeing only the images and the camera model.

Besides the frame and the calibrated camera (intrinsics; pose from the arm's kinematics),
perception knows only what a user would: the cable segmenter (for the colour segmenter, the
cable's nominal colour from the catalogue) and the colour of the work cell's fixed-end clamp
(the caller's: the routing world exposes its own as ``RoutingWorld.clamp_rgb``). It never sees
simulator state.

Stages (each timed): the table plane (RANSAC on back-projected depth), segmentation (the
cable by the given segmenter, the clamp marker by its colour), the cable node chain
(:mod:`nailkit.perception.cable`), then the slots (:mod:`nailkit.perception.slots`) ordered by
their distance from the fixed end (paper assumption 3), axes along the routing direction.
What the frame does not show raises :class:`PerceptionError`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from nailkit.perception.cable import CableEstimate, CableSettings, estimate_cable
from nailkit.camera_model import CameraModel
from nailkit.errors import PerceptionError
from nailkit.perception.plane import Plane, fit_table_plane
from nailkit.perception.segmentation import ColourContrastSegmenter, Segmenter
from nailkit.perception.slots import SlotSettings, detect_slots
from nailkit.perception.task_config import SlotEstimate, TaskConfig, orient_along_route
from nailkit.units import s_to_ms

FIXED_END_STAGE = "fixed end"
"""The :class:`~nailkit.errors.PerceptionError` stage of a fixed-end clamp marker not seen (or without depth)."""


@dataclass(frozen=True)
class PerceptionSettings:
    """All perception parameters."""

    cable: CableSettings = field(default_factory=CableSettings)
    """Cable chain parameters (Q, filters, clustering)."""
    slots: SlotSettings = field(default_factory=SlotSettings)
    """Slot detection thresholds."""
    plane_threshold_m: float = 0.004
    """RANSAC inlier distance of the table plane, m."""
    plane_stride_px: int = 4
    """Every this many pixels (both ways) feed the plane fit."""
    marker_min_area_px: int = 20
    """A smaller marker is not visible, px."""
    exclude_px: int = 3
    """Cable and marker pixels are grown by this before slot detection, px."""


@dataclass(frozen=True)
class Perception:
    """The result of :func:`perceive`."""

    config: TaskConfig
    """The task configuration (what the planner consumes)."""
    timing_ms: dict[str, float]
    """Wall time per stage and in total, ms."""
    cable: CableEstimate
    """Details of the cable estimate (for overlays and diagnostics)."""
    plane: Plane
    """The estimated table plane."""


def _check_frame(rgb: np.ndarray, depth_m: np.ndarray, camera: CameraModel) -> None:
    shape = camera.shape
    if np.shape(rgb) != (*shape, 3):
        raise PerceptionError("input", f"rgb shape {np.shape(rgb)} does not match the camera's {(*shape, 3)}")
    if np.shape(depth_m) != shape:
        raise PerceptionError("input", f"depth shape {np.shape(depth_m)} does not match the camera's {shape}")


def marker_mask(rgb: np.ndarray, clamp_rgb, settings: PerceptionSettings) -> np.ndarray:
    """The largest component of the clamp colour ``clamp_rgb``; raises if the marker is not visible."""
    mask = ColourContrastSegmenter(tuple(clamp_rgb), min_area_px=settings.marker_min_area_px).segment(rgb)
    labels, count = ndimage.label(mask, structure=np.ones((3, 3)))
    if count == 0:
        raise PerceptionError(FIXED_END_STAGE, "the fixed-end clamp marker is not visible")
    return labels == np.bincount(labels.ravel())[1:].argmax() + 1


def marker_footprint(marker: np.ndarray, depth_m: np.ndarray, heights_m: np.ndarray, camera: CameraModel,
                     plane: Plane) -> np.ndarray:
    """The marker's footprint on the table (N, 3): its surface points dropped onto the plane.

    The clamp is a block with vertical sides, so every point of it seen lies above its footprint.
    """
    rows, cols = np.nonzero(marker & (depth_m > 0))
    if len(rows) < 10:
        raise PerceptionError(FIXED_END_STAGE, "the fixed-end marker has no depth")
    points = camera.world_points(depth_m[rows, cols], rows, cols)
    return points - np.outer(heights_m[rows, cols], plane.n)


def order_slots(slots: list[SlotEstimate], fixed_end_m: np.ndarray) -> tuple[SlotEstimate, ...]:
    """Slots by increasing horizontal distance from the fixed end, axes along the route."""
    if not slots:
        return ()
    centres = np.array([s.centre_m for s in slots])
    order = np.argsort(np.linalg.norm((centres - fixed_end_m)[:, :2], axis=1))
    ordered = [slots[i] for i in order]
    axes = orient_along_route([s.axis for s in ordered], fixed_end_m, centres[order])
    return tuple(
        SlotEstimate(s.centre_m, tuple(float(v) for v in a), s.length_m, s.width_m, s.height_m, s.inner_width_m)
        for s, a in zip(ordered, axes)
    )


def perceive(rgb: np.ndarray, depth_m: np.ndarray, camera: CameraModel, cable_segmenter: Segmenter,
             clamp_rgb: tuple[float, float, float], n_slots: int | None = None,
             settings: PerceptionSettings = PerceptionSettings(),
             known_slots: tuple[SlotEstimate, ...] | None = None, cut_at_view_edge: bool = False) -> Perception:
    """Task configuration of one RGB-D frame (depth: metric z-depth, 0 = missing).

    ``clamp_rgb``: colour of the work cell's fixed-end clamp (the marker), RGB in [0, 1].

    ``n_slots``: when given, a different number of detected slots raises :class:`PerceptionError`.

    ``known_slots``: the slots of an earlier frame of the same work cell (slots are fixtures: they
    do not move). When given, only the table and the cable are estimated from this frame, so a
    cable lying over a slot or a gripper in the view cannot hide one.

    ``cut_at_view_edge``: a cable running out of the image gives the chain of the stretch in view
    (``TaskConfig.free_end_seen`` False) instead of a :class:`PerceptionError`.
    """
    _check_frame(rgb, depth_m, camera)
    timing = {}
    start = clock = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timing[name] = s_to_ms(now - clock)
        clock = now

    depth = np.asarray(depth_m, dtype=np.float64)
    valid = depth > 0
    stride = settings.plane_stride_px
    rows, cols = np.nonzero(valid[::stride, ::stride])
    rows, cols = rows * stride, cols * stride
    sample = camera.world_points(depth[rows, cols], rows, cols)
    plane = fit_table_plane(sample, camera.t, threshold_m=settings.plane_threshold_m)
    heights = np.where(valid, camera.heights(depth, plane.normal, plane.offset_m), 0.0)
    lap("plane")

    cable_mask = np.asarray(cable_segmenter.segment(rgb), dtype=bool)
    marker = marker_mask(rgb, clamp_rgb, settings)
    lap("segmentation")

    footprint = marker_footprint(marker, depth, heights, camera, plane)
    cable = estimate_cable(cable_mask & ~marker, depth, camera, plane, footprint, settings.cable, known_slots or (),
                           cut_at_view_edge)
    lap("cable")

    if known_slots is None:
        exclude = np.zeros(valid.shape, dtype=bool)
        exclude[cable.pixels] = True
        exclude = ndimage.binary_dilation(exclude | marker, iterations=settings.exclude_px)
        detected = detect_slots(depth, heights, exclude, camera, plane, settings.slots)
    else:
        detected = list(known_slots)
    slots = order_slots(detected, cable.fixed_end_m)
    if not slots:
        raise PerceptionError("slots", "no slot visible")
    if n_slots is not None and len(slots) != n_slots:
        raise PerceptionError("slots", f"{len(slots)} slots visible, {n_slots} expected")
    lap("slots")

    config = TaskConfig.build(slots, cable.fixed_end_m, cable.nodes_m, cable.length_m, cable.diameter_m,
                              plane.normal, plane.offset_m, cable.leaves_view_m is None)
    timing["total"] = s_to_ms(time.perf_counter() - start)
    return Perception(config=config, timing_ms=timing, cable=cable, plane=plane)
