"""The :class:`Tracker` protocol: what drives a robot's tool centre point in the routing world.

Both robots implement it: the arm (:class:`~nailkit.routing_world.arm_control.ArmTracker`, differential IK to
the joint actuators) and the floating flange (:class:`~nailkit.routing_world.floating.FloatingTracker`, a mocap
weld). The routing scene builds the one that fits its robot (:meth:`RoutingScene.new_tracker
<nailkit.routing_world.routing_scene.RoutingScene.new_tracker>`), so that the executor never asks which robot
it drives. Units: m, rad, s; the tool frame is :func:`nailkit.frames.tool_rotation`'s.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import mujoco
import numpy as np

from nailkit.routing_world.ik import TCP_SITE, ArmKinematics, PoseError


@runtime_checkable
class Tracker(Protocol):
    """Drives a robot's TCP to targets, stepped by the caller's loop: :meth:`control` once per control period."""

    kin: ArmKinematics
    """The arm's kinematics: TCP and camera offsets, and the poses that joint targets stand for."""

    def set_target(self, pos_m, yaw_rad: float) -> None:
        """Move the TCP to ``pos_m`` (world, m), tool down at gripper yaw ``yaw_rad``, along a straight segment."""

    def set_joint_target(self, q) -> None:
        """Move to the pose the arm has at joint angles ``q`` (rad)."""

    def follow(self, pos_m, yaw_rad: float) -> None:
        """Stream a TCP reference (tool down at ``yaw_rad``), once per control period."""

    def steps_per_control(self, model: mujoco.MjModel) -> int:
        """Physics steps per control period."""

    def control(self, model: mujoco.MjModel, data: mujoco.MjData) -> object:
        """One control period: read the robot, advance the reference, write the actuators (or the mocap)."""

    def measured_site_pose(self, site: str = TCP_SITE) -> tuple[np.ndarray, np.ndarray]:
        """World pose (position m, 3 x 3 rotation) of a kinematics site (``"tcp"``, ``"camera"``) as last measured."""

    def error(self) -> PoseError:
        """Error of the measured TCP to the current target."""

    def converged(self) -> bool:
        """True once the current segment has ended and the reference stands at its target."""

    def joint_speed(self, data: mujoco.MjData) -> np.ndarray:
        """The robot's joint speeds (the floating flange's: linear m/s and angular rad/s)."""
