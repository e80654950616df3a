"""The executor's streamed reference: the plan's waypoints averaged over a sliding window."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nailkit.errors import DesignError
from nailkit.planning.primitives import Waypoints
from nailkit.routing.reference import SmoothedReference
from nailkit.routing_world.arm_control import ArmTracker, arm_scene, run_until


def _move_and_stop(start, end, yaw0: float, yaw1: float, move_s: float, hold_s: float) -> Waypoints:
    """A straight move at constant speed (turning from yaw0 to yaw1), then a hold while the stroke changes."""
    return Waypoints(t_s=(0.0, move_s, move_s + hold_s), position_m=(tuple(start), tuple(end), tuple(end)),
                     yaw_rad=(yaw0, yaw1, yaw1), stroke_mm=(12.0, 12.0, 7.0), primitive=(0, 0, 1))


def test_the_window_mean_ramps_the_velocity_and_lags_half_a_window():
    w = _move_and_stop((0.0, 0.0, 0.1), (0.1, 0.0, 0.1), 0.0, 1.0, 1.0, 1.0)
    ref = SmoothedReference(w, 0.2)
    x = lambda t: ref.at(t)[0].position[0]  # noqa: E731
    assert ref.at(0.0)[0].position == pytest.approx([0.0, 0.0, 0.1])  # starts where the plan starts
    assert x(0.5) == pytest.approx(0.04, abs=1e-12)  # 0.1 m/s, half a window (0.1 s) behind
    assert ref.at(0.5)[0].yaw == pytest.approx(0.4, abs=1e-12)
    assert x(1.1) == pytest.approx((0.1 * (1.0 - 0.81) / 2 + 0.01) / 0.2, abs=1e-12)  # exact integral over the stop
    times = np.linspace(0.0, 2.4, 2401)
    velocity = np.gradient([x(t) for t in times], times)
    assert np.abs(np.diff(velocity)).max() < 1.01 * 0.1 / 0.2 * 0.001  # no jump: acceleration at most dv / window
    assert velocity[(times > 0.21) & (times < 0.99)] == pytest.approx(
        0.1, rel=1e-6
    )  # the plan's speed between the ramps
    assert velocity[(times > 1.21) & (times < 1.9)] == pytest.approx(0.0, abs=1e-9)
    state, index = ref.at(ref.end_s)
    assert ref.end_s == pytest.approx(2.2)
    assert (
        state.position == pytest.approx([0.1, 0.0, 0.1])
        and state.yaw == pytest.approx(1.0)
        and state.stroke == pytest.approx(7.0)
    )
    assert index == 1 and ref.at(1.05)[1] == 0  # the primitive of the plan half a window back


def test_a_zero_window_streams_the_waypoints_themselves():
    w = _move_and_stop((0.0, 0.0, 0.1), (0.1, 0.0, 0.1), 0.0, 1.0, 1.0, 1.0)
    ref = SmoothedReference(w, 0.0)
    for t in (0.0, 0.37, 1.0, 1.6, 3.0):
        assert ref.at(t)[0].position == pytest.approx(w.at(t)[0].position)
        assert ref.at(t)[1] == w.at(t)[1]
    assert ref.end_s == 2.0


@pytest.mark.parametrize("window", [-0.1, math.nan, True])
def test_a_bad_window_names_the_parameter(window):
    w = _move_and_stop((0.0, 0.0, 0.1), (0.1, 0.0, 0.1), 0.0, 1.0, 1.0, 1.0)
    with pytest.raises(DesignError, match="window_s"):
        SmoothedReference(w, window)


def test_the_arm_stops_a_fast_turning_move_without_overshoot():
    """A guide-like move (0.1 m/s, yaw at 1 rad/s) that stops dead: the streamed waypoints themselves
    make the arm run about 11 mm past the end and swing back; the window mean stops within 1 mm."""
    model, data, kin = arm_scene(1.0)
    tracker = ArmTracker(model, kin)
    start, end = np.array([0.0, 0.25, 0.06]), np.array([0.17, 0.25, 0.06])
    tracker.set_target(start, 0.0)
    run_until(
        model, data, tracker, lambda: tracker.segment_done and tracker.error().position_m < 2e-3, 15.0, "to the start"
    )
    ref = SmoothedReference(_move_and_stop(start, end, 0.0, 1.7, 1.7, 0.8), 0.2)
    t0, tcp = data.time, []

    def stream() -> bool:
        t = data.time - t0
        state, _ = ref.at(t)
        tracker.follow(state.position, state.yaw)
        tcp.append((t, kin.site_pose(tracker.q_measured)[0]))
        return t > ref.end_s + 1.0

    run_until(model, data, tracker, stream, 10.0, "streamed move")
    after = np.array([p for t, p in tcp if t >= 1.7])
    assert ((after - end) @ np.array([1.0, 0.0, 0.0])).max() < 0.001  # never past the end along the move
    assert np.linalg.norm(after[:, 1:] - end[1:], axis=1).max() < 0.001
    assert np.linalg.norm(tcp[-1][1] - end) < 0.001
