"""The hand (jaws, tcp site, jaw actuators) attached on a plain body and on the lift mount, in real MuJoCo."""

from __future__ import annotations

import warnings

import mujoco
import numpy as np
import pytest

from nailkit.errors import DesignError
from nailkit.sim.control import step_until
from nailkit.sim.gripper import (
    HAND_PREFIX,
    TCP_SITE,
    HandControl,
    HandSettings,
    hand_spec,
    lift_mount_spec,
    tcp_depth_m,
)
from nailkit.sim.health import problems
from nailkit.sim.scene import new_spec
from nailkit.units import m_to_mm, mm_to_m

BASE_QUAT = [np.cos(np.pi / 6), 0.0, np.sin(np.pi / 6), 0.0]
"""The plain body is turned 60 deg about y, so tool z is not a world axis."""


def _hand_on_a_body(design, pads="nails", settings=HandSettings(), block_half_width_mm=None):
    """A static body ``base`` (tilted) with the hand attached on an identity frame, optionally a block between the
    jaws."""
    spec = new_spec()
    spec.option.gravity = [0.0, 0.0, -9.81]
    base = spec.worldbody.add_body(name="base", pos=[0.1, -0.2, 0.5], quat=BASE_QUAT)
    if block_half_width_mm is not None:
        depth = tcp_depth_m(design, settings)
        base.add_geom(name="block", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0.0, 0.0, depth - 0.012],
                      size=[mm_to_m(block_half_width_mm), 0.01, 0.004])
    spec.attach(hand_spec(design, pads, settings=settings), frame=base.add_frame(), prefix="hand/")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = spec.compile()
    return model, mujoco.MjData(model)


@pytest.mark.parametrize("pads", ["nails", "flat"])
def test_hand_on_a_plain_body_compiles_cleanly_with_the_tool_frame_at_the_tcp(design, pads):
    model, data = _hand_on_a_body(design, pads)
    hand = HandControl(model, design, "hand/")
    hand.place_open(data, 60.0)
    mujoco.mj_forward(model, data)
    base = model.body("base").id
    tcp = model.site("hand/" + TCP_SITE).id
    base_axes, tool_axes = data.xmat[base].reshape(3, 3), data.site_xmat[tcp].reshape(3, 3)
    np.testing.assert_allclose(tool_axes, base_axes, atol=1e-12)  # tool z continues the body's z
    np.testing.assert_allclose(data.site_xpos[tcp], data.xpos[base] + tcp_depth_m(design) * base_axes[:, 2], atol=1e-12)
    # jaw A on -x, jaw B on +x of the tool frame; the TCP midway; the points O at the TCP's height along z
    offsets = [tool_axes.T @ (data.xpos[model.body(f"hand/jaw_{j}/jaw").id] - data.site_xpos[tcp]) for j in "ab"]
    np.testing.assert_allclose(offsets[0], [-0.03, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(offsets[1], [0.03, 0.0, 0.0], atol=1e-12)
    assert hand.stroke_mm(data) == pytest.approx(60.0)
    assert problems(model, data) == []


def test_jaws_reach_a_commanded_stroke_with_the_force_in_the_gripper_range(design):
    model, data = _hand_on_a_body(design)
    hand = HandControl(model, design, "hand/")
    hand.place_open(data, 100.0)
    mujoco.mj_forward(model, data)
    peak = []
    step_until(model, data, "closing the hand", duration_s=0.8,
               before_step=lambda: hand.command_stroke(data, 50.0),
               after_step=lambda: peak.append(np.abs(data.actuator_force[list(hand.actuators)]).max()))
    assert hand.stroke_mm(data) == pytest.approx(50.0, abs=0.1)
    assert max(peak) <= design.gripper.force_max_n + 1e-9
    assert problems(model, data) == []


def test_closing_on_a_block_squeezes_with_the_set_force_limit(design):
    settings = HandSettings(jaw_force_limit_n=40.0)
    model, data = _hand_on_a_body(design, "flat", settings, block_half_width_mm=15.0)
    hand = HandControl(model, design, "hand/", settings)
    hand.place_open(data, 40.0)
    mujoco.mj_forward(model, data)
    step_until(model, data, "squeezing the block", duration_s=0.5, before_step=lambda: hand.command_stroke(data, 10.0))
    assert 27.0 < hand.stroke_mm(data) < 30.0  # stopped by the 30 mm block (soft contact), far from the 10 mm target
    np.testing.assert_allclose(np.abs(data.actuator_force[list(hand.actuators)]), 40.0, rtol=1e-9)


def test_a_max_closing_speed_closes_gently(design):
    fast_model, fast_data = _hand_on_a_body(design)
    settings = HandSettings(max_closing_speed_mm_s=20.0)
    model, data = _hand_on_a_body(design, settings=settings)
    runs = []
    for m, d, s in ((fast_model, fast_data, HandSettings()), (model, data, settings)):
        hand = HandControl(m, design, "hand/", s)
        hand.place_open(d, 100.0)
        mujoco.mj_forward(m, d)
        speeds = []
        step_until(m, d, "closing", duration_s=1.0, before_step=lambda h=hand, d=d: h.command_stroke(d, 50.0),
                   after_step=lambda h=hand, d=d: speeds.append(float(m_to_mm(d.qvel[h.qpos[0]] - d.qvel[h.qpos[1]]))))
        runs.append((hand.stroke_mm(d), max(speeds)))
    (fast_stroke, fast_speed), (gentle_stroke, gentle_speed) = runs
    assert fast_stroke == pytest.approx(50.0, abs=0.1) and fast_speed > 100.0
    assert gentle_stroke == pytest.approx(80.0, abs=0.5)  # 1 s at 20 mm/s from 100 mm
    assert gentle_speed <= 20.0 * 1.02


def test_force_limit_outside_the_gripper_range_is_refused(design):
    low, high = design.gripper.force_min_n, design.gripper.force_max_n
    for value in (0.5 * low, 2 * high):
        with pytest.raises(DesignError, match=rf"jaw_force_limit_n.*\[{low:g}, {high:g}\] N"):
            hand_spec(design, settings=HandSettings(jaw_force_limit_n=value))
    with pytest.raises(DesignError, match="max_closing_speed_mm_s"):
        HandSettings(max_closing_speed_mm_s=0.0).validate()


def test_lift_mount_puts_the_tcp_at_the_carriage_origin_tool_z_down(design):
    spec = new_spec()
    spec.attach(lift_mount_spec(design), frame=spec.worldbody.add_frame(pos=[0.0, 0.0, 0.2]), prefix="gripper/")
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    tcp = model.site("gripper/" + HAND_PREFIX + TCP_SITE).id
    np.testing.assert_allclose(data.site_xpos[tcp], [0.0, 0.0, 0.2], atol=1e-15)
    np.testing.assert_allclose(data.site_xmat[tcp].reshape(3, 3), np.diag([1.0, -1.0, -1.0]), atol=1e-15)
    for jaw in "ab":  # the jaw bodies keep world-aligned frames (their geometry is that of the fixture)
        body = model.body(f"gripper/{HAND_PREFIX}jaw_{jaw}/jaw").id
        np.testing.assert_array_equal(model.body_quat[body], [1.0, 0.0, 0.0, 0.0])
        np.testing.assert_array_equal(model.body_pos[body], [0.0, 0.0, 0.0])
