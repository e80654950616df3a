"""Track TCP targets with the simulated arm: mink differential IK at a fixed control rate,
joint targets sent to the arm's position actuators (never ``qpos`` writes).

:class:`ArmTracker` plugs into any stepping loop: call :meth:`ArmTracker.control` once per
control period (``steps_per_control(model)`` physics steps). Each call reads the simulated
arm's joint angles, advances a reference configuration with one mink step on the arm-only
:class:`~nailkit.routing_world.ik.ArmKinematics` model (``FrameTask`` on the TCP, a regularising
``PostureTask``, ``ConfigurationLimit``, ``VelocityLimit`` at the joint speed limits, an
:class:`AccelerationLimit`, ``solve_ik(..., "daqp")``) and writes ``data.ctrl``. A new target
(:meth:`ArmTracker.set_target`) starts a straight-line, minimum-jerk segment from the
reference's current pose, timed by the tool speed limits and by the joint speed and acceleration
bounds at its end pose (solved up front), so the TCP moves along a line (slerp in orientation)
instead of the QP's own path. A streamed reference (:meth:`ArmTracker.follow`, e.g. a plan's
``Waypoints.at(t)`` every control period) is chased directly, without a segment.

The actuator set point is the reference plus the velocity feed-forward ``(kv + damping)/kp
* v``: a position servo ``kp (ctrl - q) - kv qdot`` then tracks a moving reference without lag.
A target the IK cannot reach (residual not shrinking after the segment ends, e.g. at a joint
limit or out of reach), a QP without solution, or an arm that falls far behind its reference
(blocked) raises :class:`ExecutionError` saying which.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import mink
import mujoco
import numpy as np

from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError, ExecutionError, SimulationError
from nailkit.sim.arm import (
    ARM_PREFIX, FLANGE, JOINT_NAMES, BasePlacement, add_arm, flange_frame, payload_spec, set_joint_state,
)
from nailkit.sim.control import step_until
from nailkit.sim.health import compile_spec
from nailkit.frames import tool_rotation
from nailkit.routing_world.ik import TCP_SITE, ArmKinematics, PoseError, home_pose
from nailkit.routing_world.tracker import Tracker
from nailkit.sim.scene import PhysicsSettings, add_table, new_spec


@dataclass(frozen=True)
class SettleTolerance:
    """When the arm has arrived: the TCP this close to its target and every joint slower than this."""

    position_m: float = 0.002
    """TCP position error, m."""
    orientation_rad: float = math.radians(1.0)
    """TCP orientation error, rad."""
    speed_rad_s: float = 0.01
    """Fastest joint, rad/s."""


SETTLE = SettleTolerance()
"""The arm's settle tolerances (:func:`settled`, :func:`track`; the executor's moves take their pose tolerances)."""


@dataclass(frozen=True)
class TrackerSettings(Validated):
    """Rates, speed limits and failure thresholds of the arm tracker (SI)."""

    control_rate_hz: float = 250.0
    """IK and actuator update rate, Hz (its period must be a whole number of physics steps)."""
    max_tool_speed_m_s: float = 0.25
    """Peak TCP speed along a segment, m/s (UR's default tool speed)."""
    max_tool_rotation_rad_s: float = math.radians(90.0)
    """Peak TCP rotation rate along a segment, rad/s."""
    max_joint_acceleration_rad_s2: float = 10.0
    """Joint acceleration bound of the reference, rad/s^2 (the shoulder's 330 N m accelerates the
    stretched arm with 1 kg at about 20 rad/s^2)."""
    joint_speed_fraction: float = 0.6
    """Segments are timed so that no joint needs more than this fraction of its speed limit (the
    VelocityLimit still caps the rest, where a straight TCP line bends in joint space)."""
    converged_position_m: float = 1e-4
    """The reference has reached its target when its TCP is this close, m ..."""
    converged_orientation_rad: float = math.radians(0.05)
    """... and this close in orientation, rad."""
    stall_time_s: float = 0.5
    """After a segment ends, a reference error that stops shrinking for this long is a failure, s."""
    follow_position_m: float = 0.005
    """A streamed reference (:meth:`ArmTracker.follow`) the IK stays farther behind than this ..."""
    follow_orientation_rad: float = math.radians(2.0)
    """... or this, for ``stall_time_s``, is unreachable, m / rad."""
    max_lag_rad: float = 0.05
    """Largest allowed gap between a simulated joint and its reference, rad (more: the arm is blocked;
    free tracking stays below about 0.01 rad)."""

    def validate(self) -> "TrackerSettings":
        for name in (
            "control_rate_hz", "max_tool_speed_m_s", "max_joint_acceleration_rad_s2", "max_tool_rotation_rad_s",
            "converged_position_m", "converged_orientation_rad", "stall_time_s", "follow_position_m",
            "follow_orientation_rad", "max_lag_rad",
        ):
            require_positive(name, getattr(self, name))
        if not 0 < self.joint_speed_fraction <= 1:
            raise DesignError("joint_speed_fraction", self.joint_speed_fraction, "must be in (0, 1]")
        return self


def min_jerk(tau: float) -> float:
    """Minimum-jerk progress 10 t^3 - 15 t^4 + 6 t^5 at normalised time ``tau`` in [0, 1] (peak slope 1.875)."""
    tau = min(1.0, max(0.0, tau))
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def checked_pose(pos_m, rotation) -> tuple[np.ndarray, np.ndarray]:
    """A target pose as (position (3,), rotation (3, 3)) arrays; ExecutionError if not finite."""
    pos, rot = np.asarray(pos_m, dtype=float).reshape(3), np.asarray(rotation, dtype=float).reshape(3, 3)
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rot))):
        raise ExecutionError(f"arm target {pos.tolist()} is not finite")
    return pos, rot


def control_steps(settings: TrackerSettings, model: mujoco.MjModel) -> int:
    """Physics steps per control period of ``settings``; the period must be a whole number of steps."""
    steps = 1.0 / (settings.control_rate_hz * model.opt.timestep)
    if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
        raise DesignError("control_rate_hz", settings.control_rate_hz,
                          f"its period must be a whole number of physics steps of {model.opt.timestep} s")
    return int(round(steps))


MIN_JERK_PEAK = 1.875
"""Peak of d(min_jerk)/d(tau): a segment of length L at peak speed v lasts 1.875 L / v."""
MIN_JERK_ACCEL_PEAK = 10.0 / math.sqrt(3.0)
"""Peak of d2(min_jerk)/d(tau)^2: a segment of length L and duration T peaks at 5.77 L / T^2."""
POSITION_PER_ANGLE_M = 0.1
"""Length that weighs one radian of orientation error against position error in the stall test, m/rad."""


class AccelerationLimit(mink.Limit):
    """mink limit ``|dq / dt - v_prev| <= a_max dt`` on every joint (``v_prev``: the last step's velocity)."""

    def __init__(self, model: mujoco.MjModel, max_acceleration_rad_s2: float):
        self.max_acceleration = max_acceleration_rad_s2
        self.previous_velocity = np.zeros(model.nv)
        self._eye = np.eye(model.nv)

    def compute_qp_inequalities(self, configuration: mink.Configuration, dt: float) -> mink.Constraint:
        del configuration
        reach = self.max_acceleration * dt * dt
        step = self.previous_velocity * dt
        return mink.Constraint(G=np.vstack([self._eye, -self._eye]), h=np.concatenate([step + reach, reach - step]))


class ArmTracker:
    """Drives the simulated arm (attached with ``prefix``) to TCP or joint targets through its actuators."""

    def __init__(
        self,
        model: mujoco.MjModel,
        kinematics: ArmKinematics,
        settings: TrackerSettings = TrackerSettings(),
        prefix: str = ARM_PREFIX,
    ):
        self.kin = kinematics
        self.settings = settings
        self.prefix = prefix
        self.period_s = 1.0 / settings.control_rate_hz
        joints = [model.joint(prefix + n).id for n in JOINT_NAMES]
        self._qadr = model.jnt_qposadr[joints]
        self._dadr = model.jnt_dofadr[joints]
        self._act = np.array([model.actuator(prefix + n).id for n in JOINT_NAMES])
        kp = model.actuator_gainprm[self._act, 0]
        kv = -model.actuator_biasprm[self._act, 2]
        self._feedforward_s = (kv + model.dof_damping[self._dadr]) / kp
        self._flange = model.body(prefix + FLANGE).id
        ik_joints = [ARM_PREFIX + n for n in JOINT_NAMES]
        self.configuration = mink.Configuration(kinematics.model)
        self.frame_task = kinematics.frame_task()
        self.posture_task = kinematics.posture_task()
        self.acceleration_limit = AccelerationLimit(kinematics.model, settings.max_joint_acceleration_rad_s2)
        self.limits = [
            mink.ConfigurationLimit(kinematics.model),
            mink.VelocityLimit(kinematics.model, dict(zip(ik_joints, kinematics.max_speed_rad_s))),
            self.acceleration_limit,
        ]
        self.q_ref: np.ndarray | None = None
        self.q_measured: np.ndarray | None = None
        self.ctrl = np.zeros(len(JOINT_NAMES))
        self.lag_rad = np.zeros(len(JOINT_NAMES))
        """|reference - simulated| joint angles at the last control step, rad."""
        self._time = 0.0
        self._goal: tuple[np.ndarray, np.ndarray] | None = None
        self._joint_goal: np.ndarray | None = None
        self._pending = False
        self._following = False
        self._behind_since: float | None = None
        self._start: tuple | None = None
        self._start_time = 0.0
        self._duration = 0.0
        self._best = math.inf
        self._last_progress = 0.0

    # ----------------------------------------------------------------------- targets
    def set_target(self, pos_m, yaw_rad: float) -> None:
        """Move the TCP to ``pos_m`` (world, m), tool pointing down, gripper yaw ``yaw_rad``."""
        self.set_pose(pos_m, tool_rotation(yaw_rad))

    def set_pose(self, pos_m, rotation) -> None:
        """Move the TCP to the world pose (``pos_m``, 3 x 3 ``rotation``) along a straight line.

        The segment starts from rest at the reference's pose: set the next target once the
        previous segment is done (:attr:`segment_done`), not while the arm is moving fast.
        """
        self._goal, self._joint_goal, self._pending, self._following = checked_pose(pos_m, rotation), None, True, False

    def follow(self, pos_m, yaw_rad: float) -> None:
        """Stream a TCP reference, tool down at ``yaw_rad`` (see :meth:`follow_pose`)."""
        self.follow_pose(pos_m, tool_rotation(yaw_rad))

    def follow_pose(self, pos_m, rotation) -> None:
        """Stream a TCP reference pose, once per control period (e.g. a plan's ``Waypoints.at(t)``).

        The IK steps straight towards it under the joint speed limits, without a segment of its
        own; a reference that stays more than ``follow_position_m`` / ``follow_orientation_rad``
        ahead of the IK for ``stall_time_s`` raises :class:`ExecutionError` (unreachable). Stream a
        reference without velocity jumps (e.g. :class:`nailkit.routing.reference.SmoothedReference`):
        the IK does not plan its braking under the acceleration bound, so a reference that stops
        dead at 0.1 m/s and 1 rad/s is overshot by about 11 mm and swung back.
        """
        pos, rot = checked_pose(pos_m, rotation)
        if not self._following:
            self._behind_since = None
        self._goal, self._joint_goal, self._pending, self._following = (pos, rot), None, False, True
        self._start, self._start_time, self._duration = (pos, rot, np.zeros(3)), self._time, 0.0

    def set_joint_target(self, q) -> None:
        """Move to the joint angles ``q`` (rad) along a joint-space minimum-jerk segment."""
        q = np.asarray(q, dtype=float).reshape(len(JOINT_NAMES))
        outside = [n for n, v, lo, hi in zip(JOINT_NAMES, q, self.kin.lower, self.kin.upper) if not lo <= v <= hi]
        if outside:
            raise ExecutionError(f"arm joint target outside the joint ranges at {', '.join(outside)}")
        self._joint_goal, self._goal, self._pending, self._following = q, None, True, False

    def steps_per_control(self, model: mujoco.MjModel) -> int:
        """Physics steps per control period; the period must be a whole number of steps."""
        return control_steps(self.settings, model)

    # ------------------------------------------------------------------ control step
    def control(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """One control period: read the arm, step the reference, write and return the joint set points."""
        q = data.qpos[self._qadr].copy()
        if not np.all(np.isfinite(q)):
            raise SimulationError(f"arm tracker: non-finite joint angles at t = {data.time:.4f} s")
        self.q_measured = q
        if self.q_ref is None:
            self._check_model(data, q)
            self.q_ref = q.copy()
        lag = np.abs(self.q_ref - q)
        self.lag_rad = lag
        if lag.max() > self.settings.max_lag_rad:
            joint = JOINT_NAMES[int(np.argmax(lag))]
            raise ExecutionError(f"arm blocked or overloaded: {joint} is {lag.max():.3f} rad behind its reference "
                                 f"at t = {data.time:.3f} s (limit {self.settings.max_lag_rad} rad)")
        if self._pending:
            self._start_segment()
        q_next = self._next_reference()
        velocity = (q_next - self.q_ref) / self.period_s
        self.acceleration_limit.previous_velocity = velocity
        self.ctrl = (self.q_ref + q_next) / 2 + self._feedforward_s * velocity
        data.ctrl[self._act] = self.ctrl
        self.q_ref = q_next
        self._time += self.period_s
        self._check_progress()
        return self.ctrl

    def _check_model(self, data: mujoco.MjData, q: np.ndarray) -> None:
        self.configuration.update(q)
        kin_flange = self.configuration.data.xpos[self.kin.model.body(ARM_PREFIX + FLANGE).id]
        gap = float(np.linalg.norm(kin_flange - data.xpos[self._flange]))
        if gap > 1e-6:
            raise SimulationError(
                f"arm tracker: the IK model's flange is {gap:.2e} m from the simulated one "
                "(different base placement or arm settings; call mj_forward before the first control)"
            )

    def _start_segment(self) -> None:
        self._pending = False
        self._start_time, self._best, self._last_progress = self._time, math.inf, self._time
        if self._joint_goal is not None:
            self._start = (self.q_ref.copy(),)
            self._duration = self._joint_duration(self._joint_goal)
            return
        pos0, rot0 = self.kin.site_pose(self.q_ref)
        pos1, rot1 = self._goal
        turn = self._turn(rot0, rot1)
        self._start = (pos0, rot0, turn)
        seed = self.q_ref.copy()
        seed[5] += turn[2]
        # Solving the end pose up front times the segment within the joint speeds and reports an
        # unreachable target at once, before the arm moves.
        q_goal = self.kin.solve(pos1, rot1, seed, context="arm tracker")
        s = self.settings
        self._duration = max(MIN_JERK_PEAK * float(np.linalg.norm(pos1 - pos0)) / s.max_tool_speed_m_s,
                             MIN_JERK_PEAK * float(np.linalg.norm(turn)) / s.max_tool_rotation_rad_s,
                             self._joint_duration(q_goal))

    def _joint_duration(self, q_goal: np.ndarray) -> float:
        """Minimum-jerk duration keeping every joint within its speed share and the acceleration bound."""
        distance = np.abs(q_goal - self.q_ref)
        speed = self.settings.joint_speed_fraction * self.kin.max_speed_rad_s
        accel = self.settings.joint_speed_fraction * self.settings.max_joint_acceleration_rad_s2
        return float(
            max(MIN_JERK_PEAK * np.max(distance / speed), math.sqrt(MIN_JERK_ACCEL_PEAK * np.max(distance) / accel))
        )

    def _turn(self, rot0: np.ndarray, rot1: np.ndarray) -> np.ndarray:
        """Rotation vector (in the start TCP frame) of the segment: the shortest turn, or the same
        turn the long way round if the shortest would drive wrist 3 (about the TCP z axis) out of its range."""
        turn = mink.SO3.from_matrix(rot0.T @ rot1).log()
        angle = float(np.linalg.norm(turn))
        wrist_3 = self.q_ref[5] + turn[2]  # wrist 3 turns the tool about its own z axis
        if angle > 1e-9 and not self.kin.lower[5] + math.pi / 2 <= wrist_3 <= self.kin.upper[5] - math.pi / 2:
            turn = turn * (angle - 2 * math.pi) / angle
        return turn

    def _progress(self, time_s: float) -> float:
        return min_jerk((time_s - self._start_time) / self._duration) if self._duration > 0 else 1.0

    def _next_reference(self) -> np.ndarray:
        s = self._progress(self._time + self.period_s)
        if self._joint_goal is not None:
            (q0,) = self._start
            return q0 + s * (self._joint_goal - q0)
        if self._goal is None:
            return self.q_ref.copy()
        (pos0, rot0, turn), (pos1, _) = self._start, self._goal
        rotation = rot0 @ mink.SO3.exp(s * turn).as_matrix()
        target = mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rotation), pos0 + s * (pos1 - pos0))
        self.frame_task.set_target(target)
        self.configuration.update(self.q_ref)
        self.posture_task.set_target(self.q_ref)
        try:
            velocity = mink.solve_ik(self.configuration, [self.frame_task, self.posture_task], self.period_s,
                                     self.kin.ik.solver, limits=self.limits)
        except mink.NoSolutionFound as exc:
            raise ExecutionError(f"arm IK: the QP has no solution at t = {self._time:.3f} s ({exc})") from None
        return self.configuration.integrate(velocity, self.period_s)

    def _check_progress(self) -> None:
        if self._following:
            self._check_following()
            return
        if self._goal is None or self._time < self._start_time + self._duration:
            return
        error = self.reference_error()
        if error.within(self.settings.converged_position_m, self.settings.converged_orientation_rad):
            return
        score = error.position_m + POSITION_PER_ANGLE_M * error.orientation_rad
        if score < 0.99 * self._best:
            self._best, self._last_progress = score, self._time
        elif self._time - self._last_progress > self.settings.stall_time_s:
            raise self._unreachable("target", "the IK residual stalled at", error)

    def _check_following(self) -> None:
        error = self.reference_error()
        if error.within(self.settings.follow_position_m, self.settings.follow_orientation_rad):
            self._behind_since = None
        elif self._behind_since is None:
            self._behind_since = self._time
        elif self._time - self._behind_since > self.settings.stall_time_s:
            raise self._unreachable("reference", "the IK stayed behind by", error)

    def _unreachable(self, what: str, how: str, error: PoseError) -> ExecutionError:
        limited = self.kin.at_limits(self.q_ref, 1e-2)
        return ExecutionError(
            f"arm {what} at {np.round(self._goal[0], 4).tolist()} m unreachable: {how} {error.position_m * 1e3:.2f} "
            "mm, "
            f"{math.degrees(error.orientation_rad):.2f} deg for {self.settings.stall_time_s} s; "
            f"joints at limits: {', '.join(limited) or 'none'}"
        )

    # ----------------------------------------------------------------------- status
    def _goal_pose(self) -> tuple[np.ndarray, np.ndarray]:
        if self._joint_goal is not None:
            return self.kin.site_pose(self._joint_goal)
        if self._goal is None:
            raise ExecutionError("arm tracker: no target set")
        return self._goal

    def measured_site_pose(self, site: str = TCP_SITE) -> tuple[np.ndarray, np.ndarray]:
        """World pose of a kinematics site (``"tcp"``, ``"camera"``) at the last measured joint angles."""
        if self.q_measured is None:
            raise ExecutionError("arm tracker: measured_site_pose() before the first control()")
        return self.kin.site_pose(self.q_measured, site)

    def error(self) -> PoseError:
        """Error of the simulated TCP (from the last measured joint angles) to the current target."""
        if self.q_measured is None:
            raise ExecutionError("arm tracker: error() before the first control()")
        return self.kin.pose_error(self.q_measured, *self._goal_pose())

    def reference_error(self) -> PoseError:
        """Error of the IK reference's TCP to the current target."""
        return self.kin.pose_error(self.q_ref, *self._goal_pose())

    @property
    def segment_done(self) -> bool:
        """True once the current segment's interpolation has ended (the reference may still be converging)."""
        return not self._pending and self._time >= self._start_time + self._duration

    def converged(self) -> bool:
        """True if the segment has ended and the reference is at its target."""
        return self.segment_done and self.reference_error().within(
            self.settings.converged_position_m, self.settings.converged_orientation_rad)

    def joint_speed(self, data: mujoco.MjData) -> np.ndarray:
        """The simulated arm's joint speeds, rad/s."""
        return data.qvel[self._dadr].copy()


def run_until(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    tracker: Tracker,
    until: Callable[[], bool],
    timeout_s: float,
    context: str,
    on_step: Callable[[], None] | None = None,
) -> float:
    """Step physics in the one loop (:func:`~nailkit.sim.control.step_until`) with ``tracker.control`` at the start
    of every control period, until ``until()`` holds; returns the time taken, s.

    ``until`` is evaluated (and the health checked) after every control period, ``on_step`` after every physics
    step. Raises :class:`ExecutionError` on timeout and :class:`SimulationError` on NaN or a MuJoCo warning.
    """
    period = tracker.steps_per_control(model)
    steps = 0

    def control() -> None:
        nonlocal steps
        if steps % period == 0:
            tracker.control(model, data)
        steps += 1

    start = data.time
    stepped = step_until(model, data, context, until=until, duration_s=timeout_s, check_every=period,
                         before_step=control, after_step=on_step)
    if not stepped.met:
        raise ExecutionError(f"{context}: not done after {timeout_s} s")
    return data.time - start


def settled(
    tracker: Tracker,
    data: mujoco.MjData,
    position_m: float = SETTLE.position_m,
    orientation_rad: float = SETTLE.orientation_rad,
    speed_rad_s: float = SETTLE.speed_rad_s,
) -> bool:
    """True if the reference has converged and the simulated TCP is within tolerance and at rest."""
    return (tracker.converged() and tracker.error().within(position_m, orientation_rad)
            and float(np.max(np.abs(tracker.joint_speed(data)))) < speed_rad_s)


def track(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    tracker: Tracker,
    waypoints: Sequence[tuple[Sequence[float], float]],
    position_m: float = SETTLE.position_m,
    orientation_rad: float = SETTLE.orientation_rad,
    speed_rad_s: float = SETTLE.speed_rad_s,
    timeout_s: float = 10.0,
) -> list[PoseError]:
    """Visit each (TCP position m, yaw rad) waypoint in turn, settling at each; returns the settled errors."""
    errors = []
    for k, (pos, yaw) in enumerate(waypoints):
        tracker.set_target(pos, yaw)
        run_until(model, data, tracker, lambda: settled(tracker, data, position_m, orientation_rad, speed_rad_s),
                  timeout_s, f"arm waypoint {k} at {np.round(pos, 4).tolist()} m")
        errors.append(tracker.error())
    return errors


def arm_scene(
    payload_kg: float = 0.0,
    physics: PhysicsSettings = PhysicsSettings(integrator="discrete"),
    placement: BasePlacement = BasePlacement(),
) -> tuple[mujoco.MjModel, mujoco.MjData, ArmKinematics]:
    """A table and the arm (with a ``payload_kg`` box at the flange, if any) at its home pose; the IK model to match."""
    spec = new_spec(physics, model_name="arm_scene")
    add_table(spec)
    add_arm(spec, placement=placement)
    if payload_kg:
        spec.attach(payload_spec(payload_kg), frame=flange_frame(spec), prefix="payload/")
    model = compile_spec(spec, "arm scene")
    data = mujoco.MjData(model)
    kin = ArmKinematics(placement=placement)
    set_joint_state(model, data, home_pose(kin))
    return model, data, kin
