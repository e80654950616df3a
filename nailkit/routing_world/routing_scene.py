"""The routing world with a robot: the UR10-like arm on its base (or the floating flange of
:mod:`nailkit.routing_world.floating`), the nailed hand on its flange, the wrist camera on the flange's
``camera_mount`` and the fixed overview camera.

:func:`build_routing_scene` composes the parts into :func:`~nailkit.routing_world.world.build_world`:
the arm (with a ``home`` keyframe, so that it starts above the table, not stretched over it
at q = 0; the floating flange starts where the arm's flange is at home), the hand
(:func:`~nailkit.sim.gripper.hand_spec`, the design's nails at the ``facet_angle_deg`` of
:class:`SceneSettings`, or flat pads for the pick-and-place baseline) attached at the flange, a camera ``wrist`` with
the L515 intrinsics whose frame is the mount's optical frame, and the overview camera. The
world starts at the home keyframe with the jaws open and only then lets the cable settle, so
the settled cable never met a moving arm. The IK model (:class:`~nailkit.routing_world.ik.ArmKinematics`)
gets the hand's TCP offset from the compiled model (:func:`~nailkit.routing_world.ik.site_in_flange`).

What differs between the robots (the bodies the hand rides on, how the robot is added and reset, its tracker) is
its :class:`RobotMount` in :data:`MOUNTS`: the scene's one look-up by robot name. :meth:`RoutingScene.new_tracker`
hands the executor the robot's :class:`~nailkit.routing_world.tracker.Tracker`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from nailkit.camera_model import CameraModel, Intrinsics
from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError
from nailkit.geometry.design import NailDesign
from nailkit.sim.arm import ARM_PREFIX, CAMERA_MOUNT, FLANGE, LINK_NAMES, BasePlacement, add_arm, flange_frame
from nailkit.sim.camera import add_camera, l515_intrinsics
from nailkit.sim.cable import ROUTING_EDGE_M, ContactSettings
from nailkit.sim.contacts import CableContactReader
from nailkit.routing_world.arm_control import ArmTracker, TrackerSettings
from nailkit.routing_world.floating import FLOATING_PREFIX, FloatingTracker, add_floating_flange
from nailkit.sim.gripper import JAW_PREFIX, TCP_SITE, HandControl, HandSettings, PadSettings, hand_spec
from nailkit.routing_world.ik import ArmKinematics, home_pose, site_in_flange
from nailkit.routing_world.robots import FLOATING, ROBOTS, UR10
from nailkit.routing_world.scenario import Scenario
from nailkit.routing_world.tracker import Tracker
from nailkit.sim.video import add_overview_camera
from nailkit.routing_world.world import RoutingWorld, build_world
from nailkit.units import m_to_mm, mm_to_m

HAND = "hand/"
"""Name prefix of the hand attached at the flange."""
WRIST_CAMERA = "wrist"
"""Name of the wrist camera (on the arm's camera mount)."""
HOME_KEY = ARM_PREFIX + "home"
"""Keyframe the arm's scene starts from."""


@dataclass(frozen=True)
class SceneSettings(Validated):
    """How the robot is put into the routing world."""

    palm_length_mm: float = 165.0
    """Flange face to the top of the jaws, mm: the Robotiq 2F-140's body (not modelled as geometry), so
    that the TCP lies 0.23 m below the flange, as the wrist camera's mount assumes."""
    facet_angle_deg: float = 1.0
    """Nail collision facet angle, deg (coarser than the design's 0.4 deg for speed; its effect on
    N_c: docs/experiments/facet-angle.md)."""
    max_closing_speed_mm_s: float | None = None
    """Rate limit of the jaws' closing, mm/s (None: no limit). A trial sets the plan's ``gripper_speed_mm_s``
    here (:func:`nailkit.routing.trial.scene_settings`), so the hand closes as fast as the plan's timing assumes,
    and gently."""
    jaw_force_limit_n: float | None = None
    """Jaw actuator force limit, N, inside the gripper's force range (None: its maximum)."""
    pads: str = "nails"
    """The jaws' pads: "nails" (the design's 2+1 nails) or "flat" (flat pads over the span: the
    pick-and-place baseline's hand)."""
    pad: PadSettings = PadSettings()
    """The flat pads' pieces and contact (``pads="flat"`` only; the nails keep the default contact their N_c
    is validated with)."""
    placement: BasePlacement = BasePlacement()
    """Base of the arm in the world (the floating flange's poses are the arm's flange poses)."""
    robot: str = UR10
    """One of :data:`~nailkit.routing_world.robots.ROBOTS`."""
    contact: ContactSettings = ContactSettings()
    """Contact parameters of the hand's nails or pads (friction, solref, solimp)."""
    cable_edge_mm: float = m_to_mm(ROUTING_EDGE_M)
    """Longest edge of the flex cable, mm (finer than the layout's polyline: a spline through it,
    :func:`~nailkit.routing_world.world.cable_vertices`)."""

    def validate(self) -> "SceneSettings":
        require_positive("palm_length_mm", self.palm_length_mm)
        require_positive("facet_angle_deg", self.facet_angle_deg)
        if not (isinstance(self.cable_edge_mm, (int, float)) and 2.0 <= self.cable_edge_mm <= m_to_mm(ROUTING_EDGE_M)):
            raise DesignError("cable_edge_mm", self.cable_edge_mm,
                              f"must be 2-{m_to_mm(ROUTING_EDGE_M):g} mm (the layout's polyline spacing)")
        for name in ("max_closing_speed_mm_s", "jaw_force_limit_n"):
            if getattr(self, name) is not None:
                require_positive(name, getattr(self, name))
        if self.robot not in ROBOTS:
            raise DesignError("robot", self.robot, f"must be one of {', '.join(ROBOTS)}")
        if self.contact.condim not in (1, 3, 4, 6):
            raise DesignError("contact.condim", self.contact.condim, "must be 1, 3, 4 or 6")
        if not (math.isfinite(self.contact.friction) and self.contact.friction >= 0):
            raise DesignError("contact.friction", self.contact.friction, "must be a finite number >= 0")
        return self


@dataclass
class RoutingScene:
    """A settled routing world with the arm, the hand and the cameras, and what drives them."""

    world: RoutingWorld
    """The compiled world (its ``truth`` is the settled start, for scoring only)."""
    kinematics: ArmKinematics
    """The arm-only IK model with the hand's TCP."""
    hand: HandControl
    """The hand's jaws."""
    contacts: CableContactReader
    """Per-jaw contact forces on the cable."""
    intrinsics: Intrinsics
    """The wrist camera's intrinsics (its pose comes from the arm)."""
    q_home: np.ndarray
    """The arm's home joint angles (its keyframe), rad."""
    robot: str = UR10
    """The robot in the scene, one of :data:`~nailkit.routing_world.robots.ROBOTS`."""

    @property
    def model(self) -> mujoco.MjModel:
        return self.world.model

    @property
    def data(self) -> mujoco.MjData:
        return self.world.data

    def new_tracker(self, settings: TrackerSettings = TrackerSettings()) -> Tracker:
        """A tracker for the scene's robot (the arm's, or the floating flange's) with the hand's TCP."""
        return MOUNTS[self.robot].tracker(self.model, self.kinematics, settings)

    def set_jaw_force_limit(self, force_n: float) -> None:
        """Set both jaw actuators' force limit, N, inside the gripper's settable range (as on the real gripper)."""
        design = self.hand.design
        replace(self.hand.settings, jaw_force_limit_n=force_n).validate(design)
        for actuator in self.hand.actuators:
            self.model.actuator_forcerange[actuator] = (-force_n, force_n)


def _add_arm(spec: mujoco.MjSpec, settings: SceneSettings, kinematics: ArmKinematics, q_home: np.ndarray) -> None:
    add_arm(spec, placement=settings.placement, q_home=q_home)


def _add_floating(spec: mujoco.MjSpec, settings: SceneSettings, kinematics: ArmKinematics, q_home: np.ndarray) -> None:
    add_floating_flange(spec, kinematics.flange_pose(q_home), kinematics.settings)


def _reset_arm(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    mujoco.mj_resetDataKeyframe(model, data, model.key(HOME_KEY).id)


def _reset_floating(model: mujoco.MjModel, data: mujoco.MjData) -> None:
    mujoco.mj_resetData(model, data)  # the floating flange and its target start at the home flange pose


@dataclass(frozen=True)
class RobotMount:
    """How one robot of :data:`~nailkit.routing_world.robots.ROBOTS` enters the scene, and what drives it."""

    prefix: str
    """Name prefix of its bodies ``flange`` and ``camera_mount``, which the hand and the wrist camera ride on."""
    add: Callable[[mujoco.MjSpec, SceneSettings, ArmKinematics, np.ndarray], None]
    """Adds the robot to a spec at its home pose (the arm's home joint angles, rad)."""
    reset: Callable[[mujoco.MjModel, mujoco.MjData], None]
    """Puts the state at the home pose, at rest."""
    tracker: Callable[[mujoco.MjModel, ArmKinematics, TrackerSettings], Tracker]
    """Builds its tracker."""
    mounting_face: tuple[str, ...] = ()
    """Its bodies (without prefix) the hand's mounting face lies on: no contacts between them and the jaws."""


MOUNTS = {
    UR10: RobotMount(ARM_PREFIX, _add_arm, _reset_arm, ArmTracker, (FLANGE, LINK_NAMES[-1])),
    FLOATING: RobotMount(FLOATING_PREFIX, _add_floating, _reset_floating, FloatingTracker),
}
"""Each robot's mount, by name."""


def _robot_part(design: NailDesign, hand: HandSettings, settings: SceneSettings, kinematics: ArmKinematics,
                q_home: np.ndarray, intrinsics: Intrinsics):
    mount = MOUNTS[settings.robot]

    def part(spec: mujoco.MjSpec) -> None:
        mount.add(spec, settings, kinematics, q_home)
        spec.attach(hand_spec(design, pads=settings.pads, contact=settings.contact, settings=hand,
                              facet_angle_deg=settings.facet_angle_deg, pad=settings.pad),
                    frame=flange_frame(spec, mount.prefix), prefix=HAND)
        for jaw in JAW_PREFIX.values():
            for body in mount.mounting_face:
                spec.add_exclude(bodyname1=mount.prefix + body, bodyname2=HAND + jaw + "jaw")
        optical = CameraModel(intrinsics, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)), (0.0, 0.0, 0.0))
        add_camera(spec, optical, WRIST_CAMERA, body=spec.body(mount.prefix + CAMERA_MOUNT))
        add_overview_camera(spec)
    return part


def build_routing_scene(
    scenario: Scenario, design: NailDesign, settings: SceneSettings = SceneSettings()
) -> RoutingScene:
    """The routing world of ``scenario`` with the robot at home, the jaws open, the cable settled."""
    hand_settings = HandSettings(
        palm_length_mm=settings.palm_length_mm,
        max_closing_speed_mm_s=settings.max_closing_speed_mm_s,
        jaw_force_limit_n=settings.jaw_force_limit_n,
    ).validate(design)
    if settings.robot not in ROBOTS:
        raise DesignError("robot", settings.robot, f"must be one of {', '.join(ROBOTS)}")
    rough = ArmKinematics(placement=settings.placement)
    q_home = home_pose(rough)
    intrinsics = l515_intrinsics()
    part = _robot_part(design, hand_settings, settings, rough, q_home, intrinsics)

    def start(model: mujoco.MjModel, data: mujoco.MjData) -> None:
        MOUNTS[settings.robot].reset(model, data)
        HandControl(model, design, HAND, hand_settings).place_open(data, design.max_stroke_mm)
        mujoco.mj_forward(model, data)

    world = build_world(scenario, parts=[part], initial_state=start, cable_edge_m=mm_to_m(settings.cable_edge_mm))
    model, data = world.model, world.data
    offset, quat = site_in_flange(model, data, HAND + TCP_SITE, MOUNTS[settings.robot].prefix)
    kinematics = ArmKinematics(placement=settings.placement, tcp_offset_m=offset, tcp_quat=quat)
    hand = HandControl(model, design, HAND, hand_settings)
    return RoutingScene(world=world, kinematics=kinematics, hand=hand, contacts=CableContactReader(model, hand.geoms),
                        intrinsics=intrinsics, q_home=q_home, robot=settings.robot)
