"""The observation after a carry follows the cable: the fixed pose re-centred on the expected (perceived) chain."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from nailkit.errors import DesignError
from nailkit.planning.settings import PickAndPlaceSettings, PlannerSettings
from nailkit.routing.trial import _Observer
from nailkit.routing.view import (LOOK_STEP, LOOK_ZOOM, carried_chain, expected_points, look_again_towards,
                                  looked_towards, observation_pose, recentred_pose, sees_all)
from nailkit.sim.camera import CameraPose, observation_camera

MARGIN_PX = 20.0
"""A margin inside the image border, px."""
SHIFT_M = PickAndPlaceSettings().observe_max_shift_m


def _dragged_chain() -> np.ndarray:
    """A cable from the fixed end at (-0.3, 0.15) running to (0.25, 0.445), m: the extent (y = 152..445 mm) a
    14 mm rope had after two carries of the baseline (docs/experiments/rubber-pads.md), on a 3 mm-high table line."""
    t = np.linspace(0.0, 1.0, 60)
    return np.column_stack([-0.3 + 0.55 * t, 0.15 + 0.295 * np.sin(t * math.pi / 2), np.full_like(t, 0.007)])


def test_the_fixed_pose_cuts_the_dragged_cable_and_the_recentred_pose_sees_it_whole():
    chain, fixed = _dragged_chain(), CameraPose()
    assert not sees_all(observation_camera(fixed), chain, MARGIN_PX)
    pose = observation_pose(fixed, chain, SHIFT_M)
    assert pose != fixed and pose.eye_m[2] == fixed.eye_m[2]  # the same height, shifted across the table
    assert np.subtract(pose.eye_m, pose.target_m) == pytest.approx(np.subtract(fixed.eye_m, fixed.target_m))
    assert sees_all(observation_camera(pose), chain, MARGIN_PX)


def test_the_first_observation_keeps_the_fixed_pose_and_a_centred_cable_keeps_it_too():
    assert observation_pose(CameraPose(), None, SHIFT_M) == CameraPose()
    centred = np.array([[-0.2, -0.1, 0.003], [0.2, 0.1, 0.003]])  # bounding box centred on the fixed target
    assert observation_pose(CameraPose(), centred, SHIFT_M) == CameraPose()


def test_the_expected_cable_is_the_perceived_chain_and_its_carried_copy():
    chain = _dragged_chain()
    carried = carried_chain(chain, 30, chain[30, :2], 0.0, chain[30, :2] + [0.0, -0.4], 0.0)
    points = expected_points(chain, carried)
    assert points.shape == (2 * len(chain), 3)
    pose = observation_pose(CameraPose(), points, SHIFT_M)
    assert sees_all(observation_camera(pose), points, MARGIN_PX)  # both: where it lay and where the carry drags it
    assert not sees_all(observation_camera(CameraPose()), points, MARGIN_PX)


def test_the_shift_is_clipped_to_the_reach():
    far = np.array([[2.0, 0.0, 0.0], [2.2, 0.0, 0.0]])
    pose = recentred_pose(CameraPose(), far, 0.3)
    assert np.linalg.norm(np.subtract(pose.target_m, CameraPose().target_m)) == pytest.approx(0.3)
    assert pose.target_m[1] == pytest.approx(0.0)
    with pytest.raises(DesignError, match="max_shift_m"):
        recentred_pose(CameraPose(), far, 0.0)


def test_carried_chain_moves_the_nodes_past_the_grasp_with_the_pinch():
    chain = np.column_stack([np.arange(5) * 0.1, np.zeros(5), np.full(5, 0.003)])  # fixed end, nodes 1..4
    moved = carried_chain(chain, 2, (0.2, 0.0), 0.0, (0.2, 0.3), math.pi / 2)  # node 2 picked, turned by 90 deg
    np.testing.assert_allclose(moved[:3], chain[:3])  # up to the grasped node: as perceived
    np.testing.assert_allclose(moved[3:, :2], [[0.2, 0.4], [0.2, 0.5]], atol=1e-12)  # turned with the wrist, moved
    np.testing.assert_allclose(moved[:, 2], chain[:, 2])


@pytest.mark.parametrize("direction", [(1, 0), (-1, 0), (0, 1), (0, -1)])
def test_the_arm_reaches_the_observation_pose_shifted_by_the_largest_shift(direction):
    """The UR10-like arm on its default base puts the wrist camera at the fixed pose shifted by the baseline's
    observe_max_shift_m in each direction (the trial's IK, from the fixed pose's joints)."""
    from nailkit.routing_world.ik import CAMERA_SITE, ArmKinematics, camera_pose_joints, rotation_angle

    kin, shift = ArmKinematics(), SHIFT_M
    fixed = CameraPose()
    target = np.add(fixed.target_m, [shift * direction[0], shift * direction[1], 0.0])
    pose = recentred_pose(fixed, np.array([target, target]), shift)
    camera = observation_camera(pose)
    q = camera_pose_joints(kin, camera, camera_pose_joints(kin, observation_camera(fixed)))
    pos, rot = kin.site_pose(q, CAMERA_SITE)
    assert np.linalg.norm(pos - camera.t) < 1e-4 and rotation_angle(rot, camera.R) < 1e-3


def test_a_real_render_from_the_recentred_pose_is_taken_where_the_view_asked():
    """The routing scene's arm at the IK joints of a re-centred pose: MuJoCo's wrist camera renders from that pose
    (within 1 mm, 0.1 deg), and its depth image sees the table around the new target."""
    from nailkit.geometry.design import default_design
    from nailkit.sim.arm import set_joint_state
    from nailkit.sim.camera import RgbdRenderer
    from nailkit.routing_world.ik import camera_pose_joints, rotation_angle, wrist_camera_model
    from nailkit.routing_world.routing_scene import WRIST_CAMERA, SceneSettings, build_routing_scene
    from nailkit.routing_world.scenario import scenario_set

    scene = build_routing_scene(scenario_set("routing-smoke")[0], default_design(), SceneSettings(pads="flat"))
    expected = np.array([[0.05, 0.05, 0.003], [0.35, 0.25, 0.003]])  # bounding box centred at (0.2, 0.15)
    pose = observation_pose(CameraPose(), expected, SHIFT_M)
    camera = observation_camera(pose, scene.intrinsics)
    q = camera_pose_joints(scene.kinematics, camera, camera_pose_joints(scene.kinematics, observation_camera()))
    set_joint_state(scene.model, scene.data, q)
    with RgbdRenderer(scene.model, wrist_camera_model(scene.kinematics, q, scene.intrinsics), WRIST_CAMERA) as renderer:
        frame = renderer.render(scene.data)
    assert np.linalg.norm(frame.camera.t - camera.t) < 1e-3
    assert rotation_angle(frame.camera.R, camera.R) < math.radians(0.1)
    centre = frame.depth_m[200:280, 280:360]
    along = np.linalg.norm(np.subtract(pose.eye_m, pose.target_m))
    assert np.median(centre) == pytest.approx(along, abs=0.03)  # the table (top at z = 0) at the new target


def test_a_look_again_moves_the_target_part_way_towards_where_the_cable_left_within_the_reach():
    fixed = CameraPose()
    leaves = np.add(fixed.target_m, (0.12, -0.04, 0.0))
    pose = looked_towards(fixed, fixed, leaves, SHIFT_M)
    assert np.subtract(pose.target_m, fixed.target_m)[:2] == pytest.approx(LOOK_STEP * np.array([0.12, -0.04]))
    # backed off along the same viewing direction: a wider view
    assert np.subtract(pose.eye_m, pose.target_m) == pytest.approx(LOOK_ZOOM * np.subtract(fixed.eye_m, fixed.target_m))
    # a second look goes on from the first; the shift from the fixed pose never passes the reach
    again = looked_towards(fixed, pose, np.add(fixed.target_m, (2.0, 0.0, 0.0)), SHIFT_M)
    assert np.linalg.norm(np.subtract(again.target_m, fixed.target_m)) == pytest.approx(SHIFT_M)
    with pytest.raises(DesignError, match="observe_looks"):
        PickAndPlaceSettings(observe_looks=4)


def test_a_look_again_goes_where_the_cable_left_or_where_the_clamp_was_last_seen():
    from nailkit.errors import PerceptionError
    from nailkit.perception.pipeline import FIXED_END_STAGE

    left = PerceptionError("cable", "the cable runs out of the field of view", leaves_view_at_m=(0.3, 0.1, 0.01))
    assert look_again_towards(left, (-0.3, 0.0, 0.005)) == (0.3, 0.1, 0.01)
    marker = PerceptionError(FIXED_END_STAGE, "the fixed-end clamp marker is not visible")
    assert look_again_towards(marker, np.array([-0.3, 0.0, 0.005])) == (-0.3, 0.0, 0.005)
    assert look_again_towards(marker, None) is None  # the first observation: nothing seen before
    assert look_again_towards(PerceptionError("slots", "2 slots visible, 3 expected"), (-0.3, 0.0, 0.005)) is None


class _StillCheck:
    """A stand-in observer for ``_Observer.observe_at_rest``: each look perceives the next of ``shifts_m`` (a chain
    moved that far along x since the look before); the executor's waits are counted."""

    observe_at_rest = _Observer.observe_at_rest

    def __init__(self, shifts_m, counts=None):
        self.shifts, self.x, self.looks, self.waits = list(shifts_m), 0.0, 0, []
        self.counts = list(counts) if counts is not None else [20] * len(self.shifts)  # nodes per look
        self.executor = self

    def wait(self, duration_s, label):
        self.waits.append((duration_s, label))

    def observe(self, expected_m=None, settings=None, stretch_in_view=False):
        self.x += self.shifts[self.looks]
        n = self.counts[self.looks]
        self.looks += 1
        nodes = np.column_stack([np.linspace(0.0, 0.3, n) + self.x, np.zeros(n), np.full(n, 0.003)])
        return SimpleNamespace(config=SimpleNamespace(node_array=nodes))


@pytest.mark.parametrize("shifts_mm, looks", [((0, 50, 20, 2), 4), ((0, 5), 2), ((0, 50, 50, 50, 50), 4)])
def test_after_a_carry_the_cable_is_looked_at_until_it_is_at_rest(shifts_mm, looks):
    """Looks again while the chain moved more than observe_still_m (10 mm) since the look before, at most
    observe_still_looks (here 3) times, with the wait between looks; the last look is the one planned from."""
    settings = PickAndPlaceSettings(observe_still_looks=3).validate()
    check = _StillCheck(np.array(shifts_mm) / 1000)
    perception = check.observe_at_rest(None, settings)
    assert check.looks == looks and check.waits == [(settings.observe_still_wait_s, "observe")] * (looks - 1)
    assert perception.config.node_array[0, 0] == pytest.approx(sum(shifts_mm[:looks]) / 1000)
    assert _StillCheck([0.0, 0.05]).observe_at_rest(None, PickAndPlaceSettings(observe_still_looks=0)) is not None


def test_a_look_that_perceives_another_node_count_counts_as_moved():
    settings = PickAndPlaceSettings(observe_still_looks=3).validate()
    check = _StillCheck([0.0, 0.0, 0.0], counts=[20, 21, 21])  # the chain grew by a node, then stayed
    check.observe_at_rest(None, settings)
    assert check.looks == 3


class _OutOfView:
    """A stand-in observer for ``_Observer.observe`` whose every frame shows the cable running out of the image;
    records whether each perception was asked to cut the chain at the image's edge."""

    observe = _Observer.observe

    def __init__(self):
        self.executor, self.last, self.cuts = self, None, []

    def pose(self, expected_m, settings):
        return CameraPose()

    def pose_joints(self, pose):
        return "q"

    def move_joints(self, q, label):
        pass

    def _perceive(self):
        from nailkit.errors import PerceptionError

        self.cuts.append(False)
        raise PerceptionError("cable", "the cable runs out of the field of view", leaves_view_at_m=(0.3, 0.1, 0.01))

    def _perceive_frame(self, cut_at_view_edge=False):
        self.cuts.append(cut_at_view_edge)
        return "the stretch in view"


def test_after_the_last_look_the_stretch_in_view_is_perceived_only_when_asked():
    from nailkit.errors import PerceptionError

    settings = PickAndPlaceSettings(observe_looks=2).validate()
    observer = _OutOfView()
    assert observer.observe(None, settings, stretch_in_view=True) == "the stretch in view"
    assert observer.cuts == [False, False, False, True]  # the first look and two looks again, then the same frame cut
    observer = _OutOfView()
    with pytest.raises(PerceptionError, match="out of the field of view"):
        observer.observe(None, settings)
    assert observer.cuts == [False, False, False]
    observer = _OutOfView()
    observer.pose_joints = lambda pose: None if pose != CameraPose() else "q"  # no look again within the arm's reach
    assert observer.observe(None, settings, stretch_in_view=True) == "the stretch in view"
    assert observer.cuts == [False, True]
    assert PickAndPlaceSettings().plan_from_stretch_in_view  # the baseline's default; the single grasp has none
    assert not hasattr(PlannerSettings(), "plan_from_stretch_in_view")


def test_still_looks_are_bounded():
    with pytest.raises(DesignError, match="observe_still_looks"):
        PickAndPlaceSettings(observe_still_looks=4).validate()
