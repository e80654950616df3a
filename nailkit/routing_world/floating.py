"""The floating robot (``--robot floating``): the hand on a free flange body pulled by a mocap weld (SI units).

For studies without the arm's dynamics and IK: it separates the arm's part in an outcome from the
rest (it is hardly faster, the cable's physics dominates a trial's cost). The flange body (:data:`FLOATING_PREFIX`
``flange``) has a free joint, gravity compensation and, as the arm's flange, a ``camera_mount``
child at the arm's mount offset, so the hand and the wrist camera sit on it exactly as on the
arm. A weld equality constraint ties it to a mocap body ``target``: :class:`FloatingTracker`
moves the mocap (straight minimum-jerk segments at the arm's tool speed limits, or a streamed
reference) and the weld drags the flange after it through the physics, so contacts push back
on the hand. Joint targets (the home and observation poses) are given as arm joint angles and
reached as the flange pose the UR10-like arm's kinematics gives them, so both robots observe
from the same pose. Nothing checks reachability: a floating hand reaches everything.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np

from nailkit.errors import ExecutionError, SimulationError
from nailkit.frames import tool_rotation
from nailkit.sim.arm import CAMERA_MOUNT, FLANGE, ArmSettings, flange_frame, payload_spec
from nailkit.routing_world.arm_control import MIN_JERK_PEAK, TrackerSettings, checked_pose, control_steps, min_jerk
from nailkit.sim.health import compile_spec
from nailkit.routing_world.ik import CAMERA_SITE, TCP_SITE, ArmKinematics, PoseError, home_pose, rotation_angle
from nailkit.sim.scene import PhysicsSettings, add_table, new_spec

FLOATING_PREFIX = "floating/"
"""Name prefix of the floating robot's bodies: ``flange`` (free), ``camera_mount``, ``target`` (mocap), ``weld``."""
TARGET = "target"
"""Name of the mocap body the flange is welded to."""
WELD_TIMECONST_S = 0.004
"""solref time constant of the weld, s (2 physics steps: as stiff as the step allows)."""
WELD_SOLIMP = (0.999, 0.9999, 0.001, 0.5, 2.0)
"""solimp of the weld: near-hard (MuJoCo's default 0.9 / 0.95 let a 1 kg load sag 5.5 mm; this, 0.11 mm)."""
FLANGE_MASS_KG = 0.5
"""Mass of the free flange body, kg (a wrist plate; the hand adds its own)."""
MAX_LAG_M = 0.02
"""Largest allowed gap between the flange and its mocap target, m (more: the hand is blocked)."""


def add_floating_flange(
    spec: mujoco.MjSpec, flange_pose: tuple[np.ndarray, np.ndarray], arm: ArmSettings = ArmSettings()
) -> mujoco.MjsBody:
    """Add the floating flange, its camera mount, the mocap target and the weld at ``flange_pose``
    (world position m, 3 x 3 rotation); returns the flange body (attach the hand at its frame)."""
    pos, rot = flange_pose
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(rot, dtype=float).ravel())
    pose = dict(pos=[float(v) for v in pos], quat=quat.tolist())
    target = spec.worldbody.add_body(name=FLOATING_PREFIX + TARGET, mocap=True, **pose)
    flange = spec.worldbody.add_body(name=FLOATING_PREFIX + FLANGE, gravcomp=1.0, **pose)
    flange.add_freejoint(name=FLOATING_PREFIX + "free")
    flange.mass = FLANGE_MASS_KG
    flange.inertia = [FLANGE_MASS_KG * 2e-3] * 3
    flange.add_body(
        name=FLOATING_PREFIX + CAMERA_MOUNT, pos=list(arm.camera_mount_pos_m), quat=list(arm.camera_mount_quat)
    )
    spec.add_equality(name=FLOATING_PREFIX + "weld", type=mujoco.mjtEq.mjEQ_WELD, name1=target.name, name2=flange.name,
                      objtype=mujoco.mjtObj.mjOBJ_BODY, solref=[WELD_TIMECONST_S, 1.0], solimp=list(WELD_SOLIMP))
    return flange


class FloatingTracker:
    """Drives the floating flange to TCP or (arm) joint targets by moving its mocap target.

    The interface of :class:`~nailkit.routing_world.arm_control.ArmTracker` that the routing executor uses:
    :meth:`set_target`, :meth:`follow`, :meth:`set_joint_target`, :meth:`control` once per
    control period, :meth:`error`, :meth:`converged`, :meth:`joint_speed`, :meth:`measured_site_pose`.
    ``kinematics`` supplies the TCP and camera offsets in the flange frame and the poses of joint targets.
    """

    def __init__(self, model: mujoco.MjModel, kinematics: ArmKinematics, settings: TrackerSettings = TrackerSettings(),
                 prefix: str = FLOATING_PREFIX):
        self.kin = kinematics
        self.settings = settings
        self.period_s = 1.0 / settings.control_rate_hz
        self._flange = model.body(prefix + FLANGE).id
        self._mocap = int(model.body_mocapid[model.body(prefix + TARGET).id])
        joint = model.joint(prefix + "free")
        self._dadr = int(joint.dofadr[0])
        self._offsets = {site: self._in_flange(site) for site in (TCP_SITE, CAMERA_SITE)}
        self.reference: tuple[np.ndarray, np.ndarray] | None = None
        """The flange pose commanded now (world position m, rotation)."""
        self.measured: tuple[np.ndarray, np.ndarray] | None = None
        """The simulated flange pose at the last control step."""
        self._time = 0.0
        self._goal: tuple[np.ndarray, np.ndarray] | None = None
        self._pending = False
        self._start: tuple | None = None
        self._start_time = 0.0
        self._duration = 0.0

    def _in_flange(self, site: str) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation) of a kinematics site in the flange frame (constant: both ride on the last link)."""
        q = np.zeros(len(self.kin.lower))
        f_pos, f_rot = self.kin.flange_pose(q)
        pos, rot = self.kin.site_pose(q, site)
        return f_rot.T @ (pos - f_pos), f_rot.T @ rot

    def _flange_for(self, pos_m, rotation, site: str = TCP_SITE) -> tuple[np.ndarray, np.ndarray]:
        """The flange pose that puts ``site`` at (``pos_m``, ``rotation``)."""
        offset, turn = self._offsets[site]
        rot = rotation @ turn.T
        return pos_m - rot @ offset, rot

    def _site(self, flange: tuple[np.ndarray, np.ndarray], site: str = TCP_SITE) -> tuple[np.ndarray, np.ndarray]:
        offset, turn = self._offsets[site]
        pos, rot = flange
        return pos + rot @ offset, rot @ turn

    # ----------------------------------------------------------------------- targets
    def set_target(self, pos_m, yaw_rad: float) -> None:
        """Move the TCP to ``pos_m`` (world, m), tool pointing down, gripper yaw ``yaw_rad``."""
        self.set_pose(pos_m, tool_rotation(yaw_rad))

    def set_pose(self, pos_m, rotation) -> None:
        """Move the TCP to the world pose along a straight line (slerp in orientation), minimum-jerk timed."""
        self._goal, self._pending = self._flange_for(*checked_pose(pos_m, rotation)), True

    def set_joint_target(self, q) -> None:
        """Move to where the arm's flange would be at joint angles ``q`` (rad), along a straight segment."""
        self._goal, self._pending = self.kin.flange_pose(np.asarray(q, dtype=float)), True

    def follow(self, pos_m, yaw_rad: float) -> None:
        """Stream a TCP reference, tool down at ``yaw_rad``: the mocap goes there at the next control step."""
        self._goal = self._flange_for(*checked_pose(pos_m, tool_rotation(yaw_rad)))
        self._pending, self._start, self._duration = False, None, 0.0

    def steps_per_control(self, model: mujoco.MjModel) -> int:
        """Physics steps per control period (the period must be a whole number of steps)."""
        return control_steps(self.settings, model)

    # ------------------------------------------------------------------ control step
    def control(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """One control period: read the flange, advance the reference, move the mocap target."""
        pos, rot = data.xpos[self._flange].copy(), data.xmat[self._flange].reshape(3, 3).copy()
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rot))):
            raise SimulationError(f"floating tracker: non-finite flange pose at t = {data.time:.4f} s")
        self.measured = (pos, rot)
        if self.reference is None:
            self.reference = (data.mocap_pos[self._mocap].copy(), _quat_to_rot(data.mocap_quat[self._mocap]))
        lag = float(np.linalg.norm(self.reference[0] - pos))
        if lag > MAX_LAG_M:
            raise ExecutionError(
                f"floating hand blocked: the flange is {lag * 1e3:.1f} mm from its target at t = {data.time:.3f} s "
                f"(limit {MAX_LAG_M * 1e3:.0f} mm)"
            )
        if self._pending:
            self._start_segment()
        self._time += self.period_s
        self.reference = self._next_reference()
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, self.reference[1].ravel())
        data.mocap_pos[self._mocap], data.mocap_quat[self._mocap] = self.reference[0], quat

    def _start_segment(self) -> None:
        self._pending = False
        pos0, rot0 = self.reference
        pos1, rot1 = self._goal
        turn = mink.SO3.from_matrix(rot0.T @ rot1).log()  # rotation vector in the start frame, the shortest turn
        s = self.settings
        self._start, self._start_time = (pos0, rot0, turn), self._time
        self._duration = max(MIN_JERK_PEAK * float(np.linalg.norm(pos1 - pos0)) / s.max_tool_speed_m_s,
                             MIN_JERK_PEAK * float(np.linalg.norm(turn)) / s.max_tool_rotation_rad_s)

    def _next_reference(self) -> tuple[np.ndarray, np.ndarray]:
        if self._goal is None:
            return self.reference
        if self._start is None:
            return self._goal
        (pos0, rot0, turn), (pos1, _) = self._start, self._goal
        s = min_jerk((self._time - self._start_time) / self._duration) if self._duration > 0 else 1.0
        return pos0 + s * (pos1 - pos0), rot0 @ mink.SO3.exp(s * turn).as_matrix()

    # ----------------------------------------------------------------------- status
    def measured_site_pose(self, site: str = TCP_SITE) -> tuple[np.ndarray, np.ndarray]:
        """World pose of a kinematics site (``"tcp"``, ``"camera"``) on the simulated flange at the last control
        step."""
        if self.measured is None:
            raise ExecutionError("floating tracker: measured_site_pose() before the first control()")
        return self._site(self.measured, site)

    def error(self) -> PoseError:
        """Error of the simulated TCP to the current target."""
        if self._goal is None:
            raise ExecutionError("floating tracker: no target set")
        pos, rot = self.measured_site_pose()
        goal_pos, goal_rot = self._site(self._goal)
        return PoseError(float(np.linalg.norm(pos - goal_pos)), rotation_angle(rot, goal_rot))

    @property
    def segment_done(self) -> bool:
        """True once the current segment's interpolation has ended."""
        return not self._pending and self._time >= self._start_time + self._duration

    def converged(self) -> bool:
        """True if the segment has ended (the mocap then stands at the target)."""
        return self.segment_done

    def joint_speed(self, data: mujoco.MjData) -> np.ndarray:
        """The free joint's velocity (linear m/s, angular rad/s)."""
        return data.qvel[self._dadr:self._dadr + 6].copy()


def _quat_to_rot(quat) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.asarray(quat, dtype=float))
    return rot.reshape(3, 3)


def floating_scene(payload_kg: float = 0.0, physics: PhysicsSettings = PhysicsSettings(integrator="discrete"),
                   kinematics: ArmKinematics | None = None) -> tuple[mujoco.MjModel, mujoco.MjData, ArmKinematics]:
    """A table and the floating flange (with a ``payload_kg`` box hanging from it, if any) at the arm's home flange
    pose; the kinematics whose poses it takes (the arm's, default TCP offset, unless given)."""
    kin = ArmKinematics() if kinematics is None else kinematics
    spec = new_spec(physics, model_name="floating_scene")
    add_table(spec)
    add_floating_flange(spec, kin.flange_pose(home_pose(kin)), kin.settings)
    if payload_kg:
        spec.attach(payload_spec(payload_kg), frame=flange_frame(spec, FLOATING_PREFIX), prefix="payload/")
    model = compile_spec(spec, "floating scene")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data, kin
