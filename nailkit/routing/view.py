"""Where the wrist camera looks for the next observation: the fixed observation pose, or that pose re-centred
on where the cable is expected to lie (world frame, m).

The expected cable is perception's and the plan's, never the simulator's: the previously perceived node chain (fixed
end first) together with that chain as the plan carried it, the nodes beyond the grasped one moved rigidly with the
pinch from its grasp pose to its place pose (:func:`carried_chain`: the carry drags the free end; the real free end,
rubbing on the table, lies somewhere between the two). The camera keeps its height and viewing direction and is
shifted across the table so that its target lies at the centre of the expected points' bounding box
(:func:`recentred_pose`), by at most ``max_shift_m`` (``PlannerSettings.observe_max_shift_m``, within the
arm's reach; the caller falls back to the fixed pose when the IK fails). The first observation, with nothing
expected yet, is the fixed pose.

When perception finds the cable running out of the image after a carry, the camera looks again
(``PlannerSettings.observe_looks`` times at most) from a pose shifted towards where the cable left it
(:func:`looked_towards`), as a robot moves its wrist camera: the point where it left is brought
:data:`LOOK_STEP` of the way to the image centre, within the same ``max_shift_m`` of the fixed pose, and the
camera backs off along its optical axis by :data:`LOOK_ZOOM` (a wider view that keeps the fixed end in it). A
fixed-end marker not seen is looked for likewise, towards where the previous observation saw the clamp
(:func:`look_again_towards`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from nailkit.errors import DesignError
from nailkit.perception.pipeline import FIXED_END_STAGE


LOOK_STEP = 0.5
"""Fraction of the way from the camera's target to the point where the cable left the image that a look again
moves the target (dimensionless)."""
LOOK_ZOOM = 1.25
"""Factor by which a look again moves the camera away from its target along its optical axis, from the previous
look's distance (dimensionless)."""


def carried_chain(chain_m, grasp_node: int, grasp_xy, grasp_yaw_rad: float, place_xy,
                  place_yaw_rad: float) -> np.ndarray:
    """``chain_m`` (N, 3; row 0 the fixed end, row k node k) with the rows past ``grasp_node`` (1-based node index)
    turned about the grasp point by the wrist turn and moved with it onto the place point (x, y only), m."""
    chain = np.array(chain_m, dtype=float)
    turn = float(place_yaw_rad) - float(grasp_yaw_rad)
    c, s = math.cos(turn), math.sin(turn)
    rest = chain[grasp_node + 1:, :2] - np.asarray(grasp_xy, dtype=float)[None, :]
    chain[grasp_node + 1:, :2] = rest @ np.array([[c, s], [-s, c]]) + np.asarray(place_xy, dtype=float)[None, :]
    return chain


def sees_all(camera, points_m, margin_px: float) -> bool:
    """True if every point (N, 3) lies in front of ``camera`` and at least ``margin_px`` inside its image."""
    points = np.asarray(points_m, dtype=float)
    if not np.all(camera.to_camera(points)[:, 2] > 0):
        return False
    uv = camera.project(points)
    k = camera.intrinsics
    return bool(np.all((uv[:, 0] >= margin_px) & (uv[:, 0] <= k.width - 1 - margin_px)
                       & (uv[:, 1] >= margin_px) & (uv[:, 1] <= k.height - 1 - margin_px)))


def shifted_pose(pose, target_xy, max_shift_m: float):
    """``pose`` (a :class:`~nailkit.sim.camera.CameraPose`) shifted horizontally so that its target lies at
    ``target_xy`` (m), the shift clipped to ``max_shift_m`` (m)."""
    if not (math.isfinite(max_shift_m) and max_shift_m > 0):
        raise DesignError("max_shift_m", max_shift_m, "must be a finite number > 0")
    shift = np.asarray(target_xy, dtype=float) - np.asarray(pose.target_m[:2], dtype=float)
    norm = float(np.linalg.norm(shift))
    if norm > max_shift_m:
        shift *= max_shift_m / norm
    move = np.array([shift[0], shift[1], 0.0])
    return replace(pose, eye_m=tuple((np.asarray(pose.eye_m) + move).tolist()),
                   target_m=tuple((np.asarray(pose.target_m) + move).tolist()))


def recentred_pose(pose, points_m, max_shift_m: float):
    """``pose`` shifted horizontally so that its target lies at the centre of the points' (N, 3) xy bounding box,
    the shift clipped to ``max_shift_m`` (m)."""
    xy = np.asarray(points_m, dtype=float)[:, :2]
    return shifted_pose(pose, (xy.min(axis=0) + xy.max(axis=0)) / 2, max_shift_m)


def looked_towards(fixed, looked, leaves_m, max_shift_m: float):
    """The pose of a look again: ``looked``'s target moved :data:`LOOK_STEP` of the way towards ``leaves_m`` (where
    the cable left the image, world, m), the shift from the ``fixed`` pose clipped to ``max_shift_m`` (m), and the
    eye :data:`LOOK_ZOOM` times ``looked``'s distance from the target, along the same viewing direction."""
    target = np.asarray(looked.target_m[:2], dtype=float)
    shifted = shifted_pose(fixed, target + LOOK_STEP * (np.asarray(leaves_m[:2], dtype=float) - target), max_shift_m)
    back = LOOK_ZOOM * (np.asarray(looked.eye_m, dtype=float) - np.asarray(looked.target_m, dtype=float))
    return replace(shifted, eye_m=tuple((np.asarray(shifted.target_m) + back).tolist()))


def look_again_towards(error, last_fixed_end_m=None):
    """Where a look again after the :class:`~nailkit.errors.PerceptionError` ``error`` goes (world, m): where the
    cable ran out of the image; for a fixed-end marker not seen, where the last observation saw it
    (``last_fixed_end_m``: the clamp is a fixture); None where no look again helps."""
    if error.leaves_view_at_m is not None:
        return error.leaves_view_at_m
    if error.stage == FIXED_END_STAGE and last_fixed_end_m is not None:
        return tuple(float(v) for v in last_fixed_end_m)
    return None


def expected_points(chain_m, carried_m) -> np.ndarray:
    """Where the next observation expects the cable: the perceived chain and its carried copy, (2N, 3), m."""
    return np.vstack([np.asarray(chain_m, dtype=float), np.asarray(carried_m, dtype=float)])


def observation_pose(pose, points_m, max_shift_m: float):
    """The pose to observe from: ``pose`` with nothing expected (None or no points), else :func:`recentred_pose`."""
    if points_m is None or len(points_m) == 0:
        return pose
    return recentred_pose(pose, points_m, max_shift_m)
