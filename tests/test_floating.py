"""The floating robot: the hand's flange on a mocap weld.

Tracking a workspace path within 2 mm, being blocked by the table and the camera at the observation
pose: ``tests/test_arm.py``, for both robots."""

from __future__ import annotations

import numpy as np

from nailkit.sim.arm import FLANGE
from nailkit.routing_world.arm_control import run_until
from nailkit.routing_world.floating import FLOATING_PREFIX, FloatingTracker, floating_scene
from nailkit.sim.health import problems
from test_arm import state_untouched_by_control
from nailkit.routing_world.ik import home_pose

PAYLOAD_KG = 1.0


def test_moves_only_through_the_mocap_target():
    model, data, kin = floating_scene()
    tracker = FloatingTracker(model, kin)
    tracker.set_target((0.2, 0.1, 0.1), 0.5)
    flange = model.body(FLOATING_PREFIX + FLANGE).id
    start = data.xpos[flange].copy()
    untouched = state_untouched_by_control(tracker)
    run_until(model, data, tracker, lambda: len(untouched) == 150, 1.0, "150 control periods")
    assert len(untouched) == 150 and all(untouched)
    assert np.linalg.norm(data.xpos[flange] - start) > 0.01  # the weld dragged it


def test_the_weld_holds_a_load_within_a_fifth_of_a_millimetre():
    model, data, kin = floating_scene(PAYLOAD_KG)  # the payload is not gravity-compensated: the weld carries it
    tracker = FloatingTracker(model, kin)
    tracker.set_target(*_home_tcp(kin))
    run_until(
        model,
        data,
        tracker,
        lambda: tracker.converged() and np.abs(tracker.joint_speed(data)).max() < 1e-3,
        5.0,
        "hold",
    )
    assert tracker.error().position_m < 2e-4
    assert problems(model, data) == []


def _home_tcp(kin) -> tuple[np.ndarray, float]:
    q = home_pose(kin)
    return kin.site_pose(q)[0], kin.tool_yaw(q)
