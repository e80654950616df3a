"""Inverse kinematics of the UR10-like arm with mink, on a small arm-only model (SI units).

The IK never runs on the simulated world (whose flex cable has hundreds of DoFs): it runs on
:class:`ArmKinematics`, the arm alone, placed as in the world, with a ``tcp`` site at the
tool centre point (an offset in the flange frame, given by the attached hand) and a
``camera`` site at the wrist camera's optical frame. Tool axes (the project's convention): z
down, y along the grasped cable; the gripper yaw is the angle of tool y about world z.

Offline solves (:meth:`ArmKinematics.solve`) iterate mink's differential IK (a ``FrameTask``,
a weak ``PostureTask`` towards the seed, ``ConfigurationLimit``, a per-iteration step bound,
``solve_ik(..., "daqp")``) to convergence: joint poses for the home and observation poses, and
the reachability check behind the base placement (:func:`check_reach`, :func:`place_base`).
:func:`site_in_flange` reads an attached hand's ``tcp`` site as the TCP offset;
:func:`wrist_camera_model` gives the wrist camera's pose at a joint configuration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import mink
import mujoco
import numpy as np

from nailkit.camera_model import CameraModel, Intrinsics
from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError, ExecutionError
from nailkit.frames import tool_rotation
from nailkit.sim.arm import ARM_PREFIX, CAMERA_MOUNT, FLANGE, JOINT_NAMES, ArmSettings, BasePlacement, add_arm
from nailkit.sim.health import compile_spec
from nailkit.routing_world.scenario import Workspace

TCP_SITE = "tcp"
"""Site of the tool centre point in the IK model."""
CAMERA_SITE = "camera"
"""Site of the wrist camera's optical frame (x right, y down, z forward) in the IK model."""
TCP_OFFSET_M = (0.0, 0.0, 0.23)
"""Default TCP in the flange frame, m: on the flange axis, about a Robotiq 2F-140 with nails below the flange."""
HOME_SEED_RAD = (0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0)
"""Elbow-up, wrist-down joint seed (UR's classic "home" family), rad."""


def site_in_flange(
    model: mujoco.MjModel, data: mujoco.MjData, site: str, prefix: str = ARM_PREFIX
) -> tuple[np.ndarray, np.ndarray]:
    """Position (m) and quaternion (w, x, y, z) of a compiled model's ``site`` in the arm's flange frame.

    For an attached hand: ``ArmKinematics(tcp_offset_m=pos, tcp_quat=quat)`` with its ``tcp`` site
    (``data`` must be after ``mj_forward``).
    """
    flange = model.body(prefix + FLANGE).id
    rot_f = data.xmat[flange].reshape(3, 3)
    sid = model.site(site).id
    pos = rot_f.T @ (data.site_xpos[sid] - data.xpos[flange])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, (rot_f.T @ data.site_xmat[sid].reshape(3, 3)).ravel())
    return pos, quat


def rotation_angle(r_a: np.ndarray, r_b: np.ndarray) -> float:
    """Angle of the rotation between two rotation matrices, rad."""
    cos = (np.trace(r_a.T @ r_b) - 1.0) / 2.0
    return float(math.acos(min(1.0, max(-1.0, cos))))


@dataclass(frozen=True)
class IkSettings(Validated):
    """mink costs, solver and convergence limits of the arm IK (dimensionless costs are per m and per rad)."""

    position_cost: float = 1.0
    """FrameTask position cost, 1/m."""
    orientation_cost: float = 0.5
    """FrameTask orientation cost, 1/rad."""
    posture_cost: float = 1e-3
    """PostureTask cost, 1/rad (weak: it only picks the arm's configuration family)."""
    lm_damping: float = 1e-3
    """Levenberg-Marquardt damping of the frame task (regularises near singularities)."""
    solver: str = "daqp"
    """QP solver passed to mink.solve_ik."""
    position_tolerance_m: float = 1e-5
    """Converged when the position error is below this, m."""
    orientation_tolerance_rad: float = 1e-4
    """... and the orientation error below this, rad."""
    max_iterations: int = 300
    """Iteration budget of an offline solve."""
    max_step_rad: float = 0.3
    """Largest joint change per offline iteration, rad."""
    limit_margin_rad: float = 0.05
    """Offline solutions keep this far inside the joint ranges, rad."""

    def validate(self) -> "IkSettings":
        for name in (
            "position_cost", "orientation_cost", "position_tolerance_m", "orientation_tolerance_rad", "max_step_rad",
        ):
            require_positive(name, getattr(self, name))
        if self.max_iterations < 1:
            raise DesignError("max_iterations", self.max_iterations, "must be >= 1")
        return self


@dataclass(frozen=True)
class PoseError:
    """Distance between a frame and its target."""

    position_m: float
    """Position error, m."""
    orientation_rad: float
    """Orientation error (angle of the relative rotation), rad."""

    def within(self, position_m: float, orientation_rad: float) -> bool:
        return self.position_m <= position_m and self.orientation_rad <= orientation_rad


class ArmKinematics:
    """The arm-only model used for IK: the arm at ``placement`` with ``tcp`` and ``camera`` sites."""

    def __init__(
        self,
        settings: ArmSettings = ArmSettings(),
        placement: BasePlacement = BasePlacement(),
        tcp_offset_m: Sequence[float] = TCP_OFFSET_M,
        tcp_quat: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
        ik: IkSettings = IkSettings(),
    ):
        self.settings = settings
        self.placement = placement
        self.tcp_offset_m = tuple(float(v) for v in tcp_offset_m)
        self.ik = ik
        spec = mujoco.MjSpec()
        spec.modelname = "arm_ik"
        flange = add_arm(spec, settings, placement, ARM_PREFIX)
        flange.add_site(name=TCP_SITE, pos=list(self.tcp_offset_m), quat=list(tcp_quat))
        spec.body(ARM_PREFIX + CAMERA_MOUNT).add_site(name=CAMERA_SITE)
        self.model = compile_spec(spec, "arm IK model")
        self._data = mujoco.MjData(self.model)
        self.max_speed_rad_s = np.array(settings.max_speed_rad_s)
        self.lower = self.model.jnt_range[:, 0].copy()
        self.upper = self.model.jnt_range[:, 1].copy()

    def site_pose(self, q, site: str = TCP_SITE) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation (3, 3) of ``site`` at joint angles ``q``."""
        self._data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self._data)
        sid = self.model.site(site).id
        return self._data.site_xpos[sid].copy(), self._data.site_xmat[sid].reshape(3, 3).copy()

    def flange_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation (3, 3) of the flange at joint angles ``q``."""
        self._data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self._data)
        body = self.model.body(ARM_PREFIX + FLANGE).id
        return self._data.xpos[body].copy(), self._data.xmat[body].reshape(3, 3).copy()

    def pose_error(self, q, pos_m, rotation, site: str = TCP_SITE) -> PoseError:
        """How far ``site`` at ``q`` is from the target pose."""
        pos, rot = self.site_pose(q, site)
        return PoseError(float(np.linalg.norm(pos - np.asarray(pos_m))), rotation_angle(rot, np.asarray(rotation)))

    def at_limits(self, q, margin_rad: float = 1e-3) -> list[str]:
        """Names of the joints within ``margin_rad`` of a range end at ``q``."""
        q = np.asarray(q)
        return [
            name
            for name, v, lo, hi in zip(JOINT_NAMES, q, self.lower, self.upper)
            if v <= lo + margin_rad or v >= hi - margin_rad
        ]

    def frame_task(self, site: str = TCP_SITE) -> mink.FrameTask:
        return mink.FrameTask(site, "site", position_cost=self.ik.position_cost,
                              orientation_cost=self.ik.orientation_cost, lm_damping=self.ik.lm_damping)

    def posture_task(self) -> mink.PostureTask:
        return mink.PostureTask(self.model, cost=self.ik.posture_cost)

    def solve(self, pos_m, rotation, q_seed=HOME_SEED_RAD, site: str = TCP_SITE, context: str = "arm IK") -> np.ndarray:
        """Joint angles (6,) putting ``site`` at ``pos_m`` with ``rotation``, iterated from ``q_seed``.

        Raises :class:`ExecutionError` naming the residual and any joints at their limits if the
        IK does not converge within the iteration budget.
        """
        ik = self.ik
        configuration = mink.Configuration(self.model, np.asarray(q_seed, dtype=float))
        task = self.frame_task(site)
        task.set_target(
            mink.SE3.from_rotation_and_translation(
                mink.SO3.from_matrix(np.asarray(rotation)), np.asarray(pos_m, dtype=float)
            )
        )
        posture = self.posture_task()
        limits = [mink.ConfigurationLimit(self.model, min_distance_from_limits=ik.limit_margin_rad),
                  mink.VelocityLimit(self.model, {ARM_PREFIX + n: ik.max_step_rad for n in JOINT_NAMES})]
        error = self.pose_error(configuration.q, pos_m, rotation, site)
        for _ in range(ik.max_iterations):
            if error.within(ik.position_tolerance_m, ik.orientation_tolerance_rad):
                return configuration.q.copy()
            posture.set_target(configuration.q)  # a pure regulariser: no pull away from the exact solution
            try:
                velocity = mink.solve_ik(configuration, [task, posture], 1.0, ik.solver, limits=limits)
            except mink.NoSolutionFound as exc:
                raise ExecutionError(f"{context}: the IK QP has no solution ({exc})") from None
            configuration.integrate_inplace(velocity, 1.0)
            error = self.pose_error(configuration.q, pos_m, rotation, site)
        if error.within(ik.position_tolerance_m, ik.orientation_tolerance_rad):
            return configuration.q.copy()
        limited = self.at_limits(configuration.q, ik.limit_margin_rad + 1e-3)
        raise ExecutionError(
            f"{context}: target at {np.round(np.asarray(pos_m, dtype=float), 4).tolist()} m unreachable: residual "
            f"{error.position_m * 1e3:.2f} mm, {math.degrees(error.orientation_rad):.2f} deg after {ik.max_iterations} "
            f"iterations; joints at limits: {', '.join(limited) or 'none'}"
        )

    def solve_tool(self, pos_m, yaw_rad: float, q_seed=HOME_SEED_RAD, context: str = "arm IK") -> np.ndarray:
        """Joint angles with the TCP at ``pos_m``, tool pointing down, tool y at ``yaw_rad``."""
        return self.solve(pos_m, tool_rotation(yaw_rad), self.with_yaw(q_seed, yaw_rad), TCP_SITE, context)

    def tool_yaw(self, q) -> float:
        """Gripper yaw (angle of tool y about world z) at ``q``, rad."""
        rot = self.site_pose(q)[1]
        return math.atan2(rot[1, 1], rot[0, 1])

    def with_yaw(self, q, yaw_rad: float) -> np.ndarray:
        """``q`` with wrist 3 turned so that a tool pointing down has yaw ``yaw_rad`` (a seed free of half-turn
        ambiguity)."""
        turn = math.remainder(yaw_rad - self.tool_yaw(q), 2 * math.pi)
        sign = -1.0 if self.site_pose(q)[1][2, 2] < 0 else 1.0  # wrist 3 turns the tool about its z axis
        q = np.array(q, dtype=float)
        q[5] += sign * turn
        if not self.lower[5] <= q[5] <= self.upper[5]:
            q[5] -= math.copysign(2 * math.pi, q[5])
        return q

    def jacobian_min_singular_value(self, q, site: str = TCP_SITE) -> float:
        """Smallest singular value of the site's 6 x 6 Jacobian at ``q`` (0 at a singularity; m and rad rows)."""
        self._data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self._data)
        mujoco.mj_comPos(self.model, self._data)
        jac = np.zeros((6, self.model.nv))
        mujoco.mj_jacSite(self.model, self._data, jac[:3], jac[3:], self.model.site(site).id)
        return float(np.linalg.svd(jac, compute_uv=False)[-1])


def home_pose(
    kin: ArmKinematics, workspace: Workspace = Workspace(), height_m: float = 0.3, yaw_rad: float = 0.0
) -> np.ndarray:
    """Joint angles with the TCP ``height_m`` above the workspace centre, tool down at ``yaw_rad``."""
    centre = (np.mean(workspace.x_range_m), np.mean(workspace.y_range_m), height_m)
    return kin.solve_tool(centre, yaw_rad, HOME_SEED_RAD, context="arm home pose")


def camera_pose_joints(kin: ArmKinematics, camera: CameraModel, q_seed=None) -> np.ndarray:
    """Joint angles putting the wrist camera's optical frame at ``camera``'s world pose (e.g. the observation pose)."""
    seed = home_pose(kin) if q_seed is None else q_seed
    return kin.solve(camera.t, camera.R, seed, CAMERA_SITE, context="arm observation pose")


def wrist_camera_model(kin: ArmKinematics, q, intrinsics: Intrinsics) -> CameraModel:
    """The wrist camera's :class:`CameraModel` (pose from the arm's kinematics) at joint angles ``q``."""
    pos, rot = kin.site_pose(q, CAMERA_SITE)
    return CameraModel.at_pose(intrinsics, pos, rot)


@dataclass(frozen=True)
class ReachCheck:
    """One target of a reachability check."""

    target_m: tuple[float, float, float]
    """TCP target, m (world)."""
    yaw_rad: float
    """Gripper yaw, rad."""
    reachable: bool
    """True if the IK converged inside the joint ranges."""
    min_singular_value: float
    """Smallest Jacobian singular value at the solution (0 if unreachable); small = near a singularity."""
    detail: str = ""
    """Why it is unreachable (empty if reachable)."""


def workspace_targets(workspace: Workspace, heights_m: Sequence[float]) -> list[tuple[float, float, float]]:
    """The workspace's four corners and centre at each height, m."""
    (x0, x1), (y0, y1) = workspace.x_range_m, workspace.y_range_m
    xy = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), ((x0 + x1) / 2, (y0 + y1) / 2)]
    return [(x, y, h) for h in heights_m for x, y in xy]


REACH_HEIGHTS_M = (0.02, 0.3)
"""TCP heights of the reachability check, m: grasping just above the table, and the transfer height."""
REACH_YAWS_RAD = (-math.pi / 2, 0.0, math.pi / 2, math.pi)
"""Gripper yaws of the reachability check, rad."""


def check_reach(
    kin: ArmKinematics,
    workspace: Workspace = Workspace(),
    heights_m: Sequence[float] = REACH_HEIGHTS_M,
    yaws_rad: Sequence[float] = REACH_YAWS_RAD,
) -> list[ReachCheck]:
    """IK to every workspace corner and the centre, at each height and yaw, tool down, from the home pose."""
    checks = []
    try:
        home = home_pose(kin, workspace)
    except ExecutionError:
        home = np.array(HOME_SEED_RAD)
    for target in workspace_targets(workspace, heights_m):
        for yaw in yaws_rad:
            try:
                q = kin.solve_tool(target, yaw, home)
            except ExecutionError as exc:
                checks.append(ReachCheck(target, yaw, False, 0.0, str(exc)))
                continue
            checks.append(ReachCheck(target, yaw, True, kin.jacobian_min_singular_value(q)))
    return checks


STANDOFFS_M = (0.35, 0.4, 0.45, 0.5, 0.55, 0.6)
"""Candidate distances of the base axis behind the workspace's near (-y) edge, m (from 0.35 m the
0.09 m base clears the -y edge of the default 1.0 m deep table at y = -0.5 m)."""


def place_base(
    workspace: Workspace = Workspace(),
    settings: ArmSettings = ArmSettings(),
    tcp_offset_m: Sequence[float] = TCP_OFFSET_M,
    standoffs_m: Sequence[float] = STANDOFFS_M,
    base_height_m: float = 0.0,
) -> tuple[BasePlacement, list[ReachCheck]]:
    """The base behind the workspace's -y edge (on its centre line, facing +y) that reaches it best.

    Every candidate standoff is checked with :func:`check_reach`; among those that reach all
    targets, the one whose worst target is farthest from a singularity (largest smallest
    Jacobian singular value) wins. Raises :class:`ExecutionError` if none reaches everything.
    """
    best = None
    for standoff in standoffs_m:
        placement = BasePlacement(
            pos_m=(float(np.mean(workspace.x_range_m)), workspace.y_range_m[0] - float(standoff), base_height_m)
        )
        checks = check_reach(ArmKinematics(settings, placement, tcp_offset_m), workspace)
        if all(c.reachable for c in checks):
            score = min(c.min_singular_value for c in checks)
            if best is None or score > best[0]:
                best = (score, placement, checks)
    if best is None:
        raise ExecutionError(f"arm base placement: no standoff in {list(standoffs_m)} m reaches the whole workspace")
    return best[1], best[2]
