"""URScript export: a well-formed program whose poses are the plan's, in the base frame."""

from __future__ import annotations

import math
import re

import numpy as np
from scipy.spatial.transform import Rotation
from test_planning_tasks import line_task

from nailkit.cables import load_cable
from nailkit.frames import tool_rotation
from nailkit.planning.single_grasp import plan_single_grasp
from nailkit.planning.urscript import UrScriptSettings, plan_urscript, robotiq_position

NUMBER = r"-?\d+(?:\.\d+)?(?:e-?\d+)?"
MOVEL = re.compile(rf"^  movel\(p\[({NUMBER}(?:, {NUMBER}){{5}})\], a={NUMBER}, v=({NUMBER})\)$")
GRIPPER = re.compile(r"^  rq_move_and_wait\((\d+)\)  # stroke [\d.]+ mm$")


def _moving(waypoints) -> list[int]:
    """Indices of the waypoints that move the tool (not a stroke change in place)."""
    keep = [0]
    for n in range(1, len(waypoints)):
        if waypoints.position_m[n] != waypoints.position_m[n - 1] or waypoints.yaw_rad[n] != waypoints.yaw_rad[n - 1]:
            keep.append(n)
    return keep


def test_program_is_well_formed_and_its_poses_are_the_plan_in_the_base_frame(design):
    plan = plan_single_grasp(line_task(), design, load_cable("usb-6mm"))
    yaw = math.radians(30)
    base = np.eye(4)
    base[:3, :3] = Rotation.from_euler("z", yaw).as_matrix()
    base[:3, 3] = (0.5, -0.2, 0.1)
    text = plan_urscript(plan, design, UrScriptSettings(base_from_world=tuple(map(tuple, base))))
    lines = text.splitlines()
    assert lines[0].startswith("# nailkit plan") and "UNTESTED ON HARDWARE" in lines[1]
    assert lines[2] == "def nailkit_plan():" and lines[-2:] == ["end", "nailkit_plan()"]
    body = lines[3:-2]
    poses, commands = [], []
    for line in body:
        if (m := MOVEL.match(line)):
            poses.append([float(x) for x in m.group(1).split(", ")])
            assert float(m.group(2)) > 0
        elif (m := GRIPPER.match(line)):
            commands.append(int(m.group(1)))
        else:
            assert re.match(r"^  (set_tcp\(p\[.*\]\)|rq_set_force_norm\(\d+\)|# routing)$", line), line
    w = plan.routing.waypoints
    keep = _moving(w)
    assert len(poses) == len(keep)
    poses = np.array(poses)
    expected = w.positions()[keep] @ base[:3, :3].T + base[:3, 3]
    np.testing.assert_allclose(poses[:, :3], expected, atol=1e-6)
    for pose, n in zip(poses, keep):
        rotation = Rotation.from_rotvec(pose[3:]).as_matrix()
        np.testing.assert_allclose(rotation, base[:3, :3] @ tool_rotation(w.yaw_rad[n]), atol=1e-5)
    strokes = [w.stroke_mm[0]] + [s for a, s in zip(w.stroke_mm, w.stroke_mm[1:]) if s != a]
    assert commands == [robotiq_position(s, design) for s in strokes]


def test_robotiq_mapping_is_linear_in_the_pad_opening(design):
    # Opening = stroke + 2 x 6 mm mounts; 2F-140: 0 = 140 mm open, 255 = closed.
    assert robotiq_position(128.0, design) == 0
    assert robotiq_position(58.0, design) == round(255 * (1 - 70 / 140))
    assert robotiq_position(0.0, design) == round(255 * (1 - 12 / 140))


def test_the_force_setting_is_the_tight_squeeze_or_the_grippers_largest_force(design):
    from nailkit.planning.hand import grip_force_n
    from nailkit.planning.settings import PlannerSettings

    cable, gripper = load_cable("usb-6mm"), design.gripper
    tight = plan_single_grasp(line_task(), design, cable, PlannerSettings(grip_force="tight"))
    held = plan_single_grasp(line_task(), design, cable)  # the default: the gripper's maximum
    assert grip_force_n(tight, gripper) == tight.hand.tight_force_n < gripper.force_max_n
    assert grip_force_n(held, gripper) == gripper.force_max_n
    share = round(100 * (tight.hand.tight_force_n - gripper.force_min_n) / (gripper.force_max_n - gripper.force_min_n))
    assert f"  rq_set_force_norm({share})" in plan_urscript(tight, design).splitlines()
    assert "  rq_set_force_norm(100)" in plan_urscript(held, design).splitlines()
    # the baseline's flat pads are set to their pinch whatever the (inherited) grip_force says
    from nailkit.planning.pick_and_place import plan_pick_and_place

    pinch = plan_pick_and_place(line_task(), design, cable, 1)
    assert pinch.settings.grip_force == "max" and grip_force_n(pinch, gripper) == pinch.hand.tight_force_n
