"""The UR10-like arm: kinematics against the DH table, reach of the workspace, and actuator-driven TCP tracking
(the tracking and blocking tests also for the floating robot's mocap-welded flange)."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import mujoco
import numpy as np
import pytest

from nailkit.errors import DesignError, ExecutionError, SimulationError
from nailkit.sim.arm import (
    ARM_PREFIX,
    CAMERA_MOUNT,
    FLANGE,
    LINK_NAMES,
    MUJOCO_CAMERA_QUAT_IN_MOUNT,
    ArmSettings,
    BasePlacement,
    add_arm,
    dh_flange_pose,
    flange_frame,
    payload_spec,
)
from nailkit.routing_world.arm_control import ArmTracker, TrackerSettings, arm_scene, run_until, track
from nailkit.sim.camera import observation_camera
from nailkit.sim.control import step_until
from nailkit.routing_world.floating import FloatingTracker, floating_scene
from nailkit.sim.health import problems
from nailkit.routing_world.ik import (
    CAMERA_SITE, ArmKinematics, camera_pose_joints, check_reach, home_pose, place_base, rotation_angle, site_in_flange,
    workspace_targets, wrist_camera_model,
)
from nailkit.routing_world.robots import FLOATING, ROBOTS, UR10
from nailkit.routing_world.routing_scene import MOUNTS
from nailkit.routing_world.tracker import Tracker
from nailkit.routing_world.scenario import Workspace
from nailkit.sim.scene import PhysicsSettings

PAYLOAD_KG = 1.0
"""Dummy payload at the flange, kg (the order of a Robotiq 2F-140), not gravity-compensated."""


def _arm_world(payload_kg: float = 0.0, placement: BasePlacement = BasePlacement()):
    """Table + arm (+ payload), the routing world's physics (discrete, 2 ms); compiling must not warn."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return arm_scene(payload_kg, placement=placement)


@pytest.fixture(scope="module")
def kin():
    return ArmKinematics()


def test_arm_compiles_and_holds_home_without_warnings():
    model, data, kin = _arm_world(PAYLOAD_KG)
    assert model.nu == 6 and model.nq == 6
    q0 = data.qpos.copy()
    tracker = ArmTracker(model, kin)
    tracker.set_joint_target(q0)
    run_until(model, data, tracker, lambda: data.time > 0.5, 1.0, "holding home")
    assert problems(model, data) == []
    assert np.abs(data.qpos - q0).max() < 2e-3  # the servos hold the payload, no drift


def test_masses_and_limits_are_the_published_ur10_values():
    model = add_arm_only()
    masses = [model.body(ARM_PREFIX + n).mass[0] for n in LINK_NAMES]
    masses[5] += model.body(ARM_PREFIX + FLANGE).mass[0]  # the flange disc is part of wrist 3
    assert masses == pytest.approx([7.1, 12.7, 4.27, 2.0, 2.0, 0.365], abs=1e-9)
    assert model.jnt_range[:, 1] == pytest.approx([2 * math.pi] * 2 + [math.pi] + [2 * math.pi] * 3)
    assert np.all(model.body_gravcomp[[model.body(ARM_PREFIX + n).id for n in LINK_NAMES]] == 1.0)


def add_arm_only() -> mujoco.MjModel:
    spec = mujoco.MjSpec()
    add_arm(spec)
    return spec.compile()


def test_forward_kinematics_matches_the_dh_table():
    settings, placement = ArmSettings(), BasePlacement()
    model = add_arm_only()
    data = mujoco.MjData(model)
    flange = model.body(ARM_PREFIX + FLANGE).id
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = rng.uniform(model.jnt_range[:, 0], model.jnt_range[:, 1])
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        expected = placement.transform() @ dh_flange_pose(settings, q)
        assert np.abs(data.xpos[flange] - expected[:3, 3]).max() < 1e-6
        assert np.abs(data.xmat[flange].reshape(3, 3) - expected[:3, :3]).max() < 1e-9


def test_default_base_reaches_the_workspace_and_the_observation_pose(kin):
    checks = check_reach(kin)
    assert len(checks) == len(workspace_targets(Workspace(), (0.02, 0.3))) * 4
    assert all(c.reachable for c in checks), [c.detail for c in checks if not c.reachable]
    assert min(c.min_singular_value for c in checks) > 0.1  # away from singularities
    camera = observation_camera()
    q = camera_pose_joints(kin, camera)
    pos, rot = kin.site_pose(q, CAMERA_SITE)
    assert np.linalg.norm(pos - camera.t) < 1e-4 and rotation_angle(rot, camera.R) < 1e-3
    wrist = wrist_camera_model(kin, q, camera.intrinsics)
    assert wrist.intrinsics == camera.intrinsics and np.allclose(wrist.t, camera.t, atol=1e-4)


def test_default_base_is_the_one_place_base_chooses():
    placement, checks = place_base()
    assert placement == BasePlacement()
    assert all(c.reachable for c in checks)


def test_an_arm_too_far_away_cannot_reach_the_far_corners():
    far = ArmKinematics(placement=BasePlacement(pos_m=(0.0, -1.5, 0.0)))
    checks = check_reach(far, heights_m=(0.02,), yaws_rad=(0.0,))
    assert not all(c.reachable for c in checks)
    assert all("unreachable" in c.detail for c in checks if not c.reachable)


def _workspace_path() -> list[tuple[tuple[float, float, float], float]]:
    yaws = np.radians([0.0, 90.0, -45.0, 170.0, -120.0])
    return [
        (target, float(yaws[k % len(yaws)])) for k, target in enumerate(workspace_targets(Workspace(), (0.03, 0.3)))
    ]


def _robot_world(robot: str, payload_kg: float):
    """(model, data, tracker) of the arm, or of the floating flange, with a payload; the tracker is the one the
    routing scene's mount builds for that robot."""
    model, data, kin = _arm_world(payload_kg) if robot == UR10 else floating_scene(payload_kg)
    return model, data, MOUNTS[robot].tracker(model, kin, TrackerSettings())


def test_every_robot_has_a_mount_that_builds_its_tracker():
    assert sorted(MOUNTS) == sorted(ROBOTS)
    for robot, kind in ((UR10, ArmTracker), (FLOATING, FloatingTracker)):
        _, _, tracker = _robot_world(robot, 0.0)
        assert type(tracker) is kind and isinstance(tracker, Tracker)


@pytest.mark.parametrize("robot", ROBOTS)
def test_tracks_a_workspace_path_through_the_actuators_with_a_payload(robot):
    model, data, tracker = _robot_world(robot, PAYLOAD_KG)
    path = _workspace_path()
    errors = track(model, data, tracker, path)
    assert len(errors) == len(path) == 10
    for error in errors:
        assert error.position_m <= 0.002 and error.orientation_rad <= math.radians(1.0)
    assert problems(model, data) == [] and np.all(np.isfinite(data.qpos))


def test_a_control_step_writes_only_the_actuator_set_points():
    model, data, kin = _arm_world()
    tracker = ArmTracker(model, kin)
    tracker.set_target((0.2, 0.1, 0.1), 0.5)
    ctrl = data.ctrl.copy()
    untouched = state_untouched_by_control(tracker)
    run_until(model, data, tracker, lambda: len(untouched) == 20, 1.0, "twenty control periods")
    assert len(untouched) == 20 and all(untouched)
    assert not np.array_equal(data.ctrl, ctrl)


def state_untouched_by_control(tracker) -> list[bool]:
    """Wrap ``tracker.control`` so that each call appends whether it left ``qpos`` and ``qvel`` as they were."""
    control, untouched = tracker.control, []

    def checked(model, data):
        qpos, qvel = data.qpos.copy(), data.qvel.copy()
        control(model, data)
        untouched.append(np.array_equal(data.qpos, qpos) and np.array_equal(data.qvel, qvel))

    tracker.control = checked
    return untouched


def test_joint_speed_limits_hold_during_a_long_fast_move():
    model, data, kin = _arm_world(PAYLOAD_KG)
    # Tool speed limits far above what the joints allow, so the joint timing and VelocityLimit govern.
    tracker = ArmTracker(model, kin, TrackerSettings(max_tool_speed_m_s=10.0, max_tool_rotation_rad_s=30.0,
                                                     joint_speed_fraction=1.0))
    limit = np.array(ArmSettings().max_speed_rad_s)
    peak = np.zeros(6)
    dofs = tracker._dadr
    ws = Workspace()
    path = [((ws.x_range_m[0], ws.y_range_m[1], 0.03), math.radians(-90.0)),
            ((ws.x_range_m[1], ws.y_range_m[0], 0.3), math.radians(90.0))]
    for pos, yaw in path:
        tracker.set_target(pos, yaw)
        run_until(model, data, tracker, lambda: tracker.converged() and np.abs(data.qvel[dofs]).max() < 0.01, 10.0,
                  "fast move", on_step=lambda: np.maximum(peak, np.abs(data.qvel[dofs]), out=peak))
        assert tracker.error().within(0.002, math.radians(1.0))
    assert peak.max() / limit[np.argmax(peak / limit)] > 0.8  # the move really ran near a limit
    assert np.all(peak <= 1.03 * limit), peak / limit
    assert problems(model, data) == []


@pytest.mark.parametrize("robot", ROBOTS)
def test_observation_pose_by_joint_move_puts_the_wrist_camera_there(robot):
    model, data, tracker = _robot_world(robot, 0.0)
    camera = observation_camera()
    tracker.set_joint_target(camera_pose_joints(tracker.kin, camera))
    run_until(model, data, tracker, lambda: tracker.segment_done and tracker.error().position_m < 1e-3, 10.0, "observe")
    run_until(model, data, tracker, lambda: np.abs(data.qvel).max() < 0.01, 5.0, "settle")
    mount = model.body(MOUNTS[robot].prefix + CAMERA_MOUNT).id
    mount_rot = data.xmat[mount].reshape(3, 3)
    assert np.linalg.norm(data.xpos[mount] - camera.t) < 0.002
    assert rotation_angle(mount_rot, camera.R) < math.radians(1.0)
    # what the trial builds its camera model from: the measured state (read at the last control step, at rest since)
    pos, rot = tracker.measured_site_pose(CAMERA_SITE)
    assert np.linalg.norm(pos - data.xpos[mount]) < 1e-5 and rotation_angle(rot, mount_rot) < 1e-4


def test_unreachable_target_is_an_execution_error(kin):
    model, data, kin = _arm_world()
    tracker = ArmTracker(model, kin)
    tracker.set_target((0.0, 1.2, 0.3), 0.0)
    with pytest.raises(ExecutionError, match="unreachable"):
        run_until(model, data, tracker, lambda: False, 2.0, "unreachable target")


@pytest.mark.parametrize("robot", ROBOTS)
def test_blocked_arm_is_an_execution_error(robot):
    model, data, tracker = _robot_world(robot, PAYLOAD_KG)
    # The IK model has no table: the payload (0.2 m long below the TCP's default offset) is pushed into it.
    tracker.set_target((0.0, 0.0, -0.15), 0.0)
    with pytest.raises(ExecutionError, match="blocked"):
        run_until(model, data, tracker, tracker.converged, 5.0, "pushing into the table")


def test_tracker_refuses_a_mismatched_ik_model_and_bad_rates():
    model, data, _ = _arm_world()
    elsewhere = ArmKinematics(placement=BasePlacement(pos_m=(0.1, -0.6, 0.0)))
    tracker = ArmTracker(model, elsewhere)
    with pytest.raises(SimulationError, match="flange"):
        tracker.control(model, data)
    with pytest.raises(DesignError, match="control_rate_hz"):
        ArmTracker(model, elsewhere, TrackerSettings(control_rate_hz=300.0)).steps_per_control(model)


def test_a_site_on_an_attached_tool_becomes_the_ik_models_tcp():
    spec = mujoco.MjSpec()
    add_arm(spec)
    tool = payload_spec(0.5)
    tool.body("payload").add_site(name="tcp", pos=[0.01, -0.02, 0.25], quat=[0.0, 0.0, 0.0, 1.0])
    spec.attach(tool, frame=flange_frame(spec, pos_m=(0.0, 0.0, 0.01)), prefix="tool/")
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = np.radians([10, -80, 70, -80, -90, 20])
    mujoco.mj_forward(model, data)
    pos, quat = site_in_flange(model, data, "tool/tcp")
    assert pos == pytest.approx([0.01, -0.02, 0.26], abs=1e-9)
    kin = ArmKinematics(tcp_offset_m=pos, tcp_quat=quat)
    kin_pos, kin_rot = kin.site_pose(data.qpos)
    sid = model.site("tool/tcp").id
    assert np.abs(kin_pos - data.site_xpos[sid]).max() < 1e-9
    assert rotation_angle(kin_rot, data.site_xmat[sid].reshape(3, 3)) < 1e-6


@pytest.mark.parametrize("rate_hz, step_s", [(100.0, 0.002), (500.0, 0.001)])
def test_tracking_holds_at_other_control_rates_and_steps(rate_hz, step_s):
    model, data, kin = arm_scene(PAYLOAD_KG, PhysicsSettings(integrator="discrete", timestep_s=step_s))
    tracker = ArmTracker(model, kin, TrackerSettings(control_rate_hz=rate_hz))
    assert tracker.steps_per_control(model) == round(1 / (rate_hz * step_s))
    (error,) = track(model, data, tracker, [((0.3, 0.25, 0.03), 1.0)])
    assert error.within(0.002, math.radians(1.0))
    assert problems(model, data) == []


def test_bad_arm_settings_name_the_parameter():
    with pytest.raises(DesignError, match="link_mass_kg"):
        add_arm(mujoco.MjSpec(), replace(ArmSettings(), link_mass_kg=(7.1, 12.7, 4.27, 2.0, 2.0, -0.365)))
    with pytest.raises(DesignError, match="kp_n_m_per_rad"):
        replace(ArmSettings(), kp_n_m_per_rad=(1.0, 2.0)).validate()
    with pytest.raises(DesignError, match="max_tool_speed_m_s"):
        TrackerSettings(max_tool_speed_m_s=0.0).validate()


def test_a_mujoco_camera_on_the_mount_looks_along_the_optical_axis():
    spec = mujoco.MjSpec()
    add_arm(spec)
    spec.body(ARM_PREFIX + CAMERA_MOUNT).add_camera(name="wrist", quat=list(MUJOCO_CAMERA_QUAT_IN_MOUNT))
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = np.radians([-20, -100, 110, -95, -90, 30])
    mujoco.mj_forward(model, data)
    mount = data.xmat[model.body(ARM_PREFIX + CAMERA_MOUNT).id].reshape(3, 3)  # OpenCV axes: x right, y down, z forward
    cam = data.cam_xmat[model.camera("wrist").id].reshape(3, 3)  # MuJoCo axes: x right, y up, looking along -z
    assert np.allclose(cam, mount @ np.diag([1.0, -1.0, -1.0]), atol=1e-12)


def test_the_home_keyframe_starts_the_arm_at_rest_at_home(kin):
    home = home_pose(kin)
    spec = mujoco.MjSpec()
    add_arm(spec, q_home=home)
    spec.attach(payload_spec(PAYLOAD_KG), frame=flange_frame(spec), prefix="payload/")
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(ARM_PREFIX + "home").id)
    assert np.allclose(data.qpos, home) and np.allclose(data.ctrl, home)
    step_until(model, data, "resting at the home keyframe", duration_s=0.5)
    assert np.abs(data.qpos - home).max() < 2e-3 and problems(model, data) == []


def test_a_streamed_reference_line_is_followed_within_2_mm():
    model, data, kin = _arm_world(PAYLOAD_KG)
    tracker = ArmTracker(model, kin)
    start, _ = kin.site_pose(home_pose(kin))
    end = np.array([0.3, 0.25, 0.03])
    duration = float(np.linalg.norm(end - start)) / 0.1  # 0.1 m/s, a plan's travel speed order
    worst, streamed = [], [start]

    def step_reference() -> bool:  # called once per control period, after the physics steps
        worst.append(float(np.linalg.norm(kin.site_pose(data.qpos)[0] - streamed[-1])))
        s = min(1.0, data.time / duration)
        streamed.append(start + s * (end - start))
        tracker.follow(streamed[-1], 0.3 * s)
        return data.time > duration + 0.5

    tracker.follow(start, 0.0)
    run_until(model, data, tracker, step_reference, duration + 2.0, "streamed line")
    assert max(worst) < 0.002
    assert tracker.error().within(0.002, math.radians(1.0))


def test_a_streamed_reference_out_of_reach_is_an_execution_error():
    model, data, kin = _arm_world()
    tracker = ArmTracker(model, kin, TrackerSettings(stall_time_s=0.2))
    tracker.follow((0.0, 1.5, 0.3), 0.0)
    with pytest.raises(ExecutionError, match="unreachable"):
        run_until(model, data, tracker, lambda: False, 10.0, "streamed target out of reach")
