"""Execute a Plan in the routing scene through the actuators only (never a ``qpos`` write; no weld but the
floating robot's own mocap weld).

The robot follows the plan's reference through the scene's :class:`~nailkit.routing_world.tracker.Tracker`
(the arm's :class:`~nailkit.routing_world.arm_control.ArmTracker`, or the floating robot's mocap weld):
a straight segment to the first waypoint of a sequence (where the arm settles), then the
sequence's waypoints streamed once per control period, averaged over a short window
(:class:`~nailkit.routing.reference.SmoothedReference`: the controller's ramps); the stroke goes to the
jaws through :class:`~nailkit.sim.gripper.HandControl` every step (closing rate-limited by
the hand's settings). All of it runs in the one health-checked loop,
:func:`~nailkit.sim.control.step_until`.

What stops a trial early is a :class:`~nailkit.routing.score.TrialEvent` (the scorer's reason
C), raised as :class:`TrialStopped`: ``grasp_lost`` (for ``grasp_lost_s`` while the plan holds
the cable -- from the end of a grasp's closing to the start of its release -- no jaw touches it
and no stretch of it lies in the window the jaws close around,
:meth:`~nailkit.sim.gripper.HandControl.window_holds`: a slack-held cable may slide between the
plates touching nothing), ``ik_unreachable`` (the tracker's ExecutionError: unreachable target, QP
without solution, arm blocked), ``unstable`` (SimulationError: NaN or a MuJoCo warning),
``time_limit`` (more than ``time_limit_s`` of simulated time).

Measured along the way (every control period), N: the peak squeeze, the grip force of the
jaws -- the smaller of the two jaws' sums of contact normal forces on the cable, what they
press it between them with (the model's N_c per side) -- averaged over ``squeeze_window_s``
(single-step contact impulses of a faceted nail reach hundreds of N for one 4 ms step); the
peak jaw force, the larger jaw's sum in any one period (a one-sided push or drag and those
impulses included); the peak cable tension, the largest force of the flex's edge-length
equality constraints (the axial force an inextensible edge carries), also per phase
(:class:`TensionCheck`: a primitive that states a ``tension_limit_n``, the climb from a seated slot,
is checked against it, :attr:`Executor.tension_overruns`); and the grasps used.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, fields

import mujoco
import numpy as np

from nailkit.checks import Validated
from nailkit.errors import DesignError, ExecutionError, SimulationError
from nailkit.planning.plan import Sequence
from nailkit.routing.reference import SmoothedReference
from nailkit.routing.score import TrialEvent
from nailkit.routing_world.arm_control import SETTLE, TrackerSettings, settled
from nailkit.sim.cable import flex_vertices
from nailkit.sim.control import step_until
from nailkit.routing_world.routing_scene import RoutingScene
from nailkit.routing_world.world import CABLE_NAME

MOVE_SETTLE_SPEED_RAD_S = 0.02
"""A segment move has arrived once every joint is slower than this, rad/s (looser than the arm's
:data:`~nailkit.routing_world.arm_control.SETTLE`'s ``speed_rad_s``)."""

@dataclass(frozen=True)
class ExecutorSettings(Validated):
    """Time limits and thresholds of the executor (SI)."""

    tracker: TrackerSettings = field(default_factory=TrackerSettings)
    """The arm tracker's rates and limits."""
    move_timeout_s: float = 15.0
    """A segment move (to a sequence's start, the observation pose, home) must settle within this, s."""
    hold_s: float = 0.3
    """Extra time at a sequence's last waypoint, s."""
    grasp_lost_s: float = 0.3
    """No jaw contact with the cable and none of it in the jaws' window for this long while the plan holds it: grasp
    lost, s."""
    time_limit_s: float = 240.0
    """Simulated time budget of a whole trial, s."""
    settle_position_m: float = SETTLE.position_m
    """A segment move has arrived when the TCP is this close to its target, m ..."""
    stroke_tolerance_mm: float = 1.0
    """... and the jaws this close to their commanded stroke, mm."""
    squeeze_window_s: float = 0.05
    """The squeeze is the jaws' grip force averaged over this window (a force sensor's bandwidth), s."""
    reference_window_s: float = 0.2
    """The streamed reference is the plan's waypoints averaged over this window (velocity ramps instead of
    jumps, :mod:`~nailkit.routing.reference`), s; 0: the waypoints as they are."""

    def validate(self) -> "ExecutorSettings":
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, (int, float)) and not (math.isfinite(value) and value >= 0):
                raise DesignError(f.name, value, "must be a finite number >= 0")
        return self


class WindowPeak:
    """Peak of a sampled signal's running mean over its last ``samples`` values (0 until the window is full)."""

    def __init__(self, samples: int):
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise DesignError("samples", samples, "must be an integer >= 1")
        self._window: deque[float] = deque(maxlen=samples)
        self.peak = 0.0

    def add(self, value: float) -> None:
        self._window.append(float(value))
        if len(self._window) == self._window.maxlen:
            self.peak = max(self.peak, sum(self._window) / len(self._window))


@dataclass(frozen=True)
class TensionOverrun:
    """A phase whose measured peak cable tension passed the limit its primitive was planned for."""

    phase: str
    """The primitive's label (e.g. ``offset_2``)."""
    peak_n: float
    """Measured peak tension in that phase, N."""
    limit_n: float
    """The primitive's ``tension_limit_n``, N."""

    def __str__(self) -> str:
        return f"{self.phase}: peak cable tension {self.peak_n:.1f} N above its planned limit {self.limit_n:g} N"


class TensionCheck:
    """Peak cable tension per phase, checked against the limits the plan's primitives state."""

    def __init__(self):
        self.peaks_n: dict[str, float] = {}
        """Peak tension by phase label, N."""
        self.limits_n: dict[str, float] = {}
        """Planned limit by phase label, N."""

    def plan(self, primitives) -> None:
        """Take the limits of a sequence's primitives (those with a ``tension_limit_n`` that is not None)."""
        for primitive in primitives:
            limit = getattr(primitive, "tension_limit_n", None)
            if limit is not None:
                self.limits_n[primitive_label(primitive)] = float(limit)

    def add(self, phase: str, tension_n: float) -> None:
        self.peaks_n[phase] = max(self.peaks_n.get(phase, 0.0), float(tension_n))

    def overruns(self) -> tuple[TensionOverrun, ...]:
        """Phases whose peak passed their limit, in the order they ran."""
        return tuple(TensionOverrun(phase, peak, self.limits_n[phase]) for phase, peak in self.peaks_n.items()
                     if phase in self.limits_n and peak > self.limits_n[phase])


class TrialStopped(Exception):
    """A reason-C event ended the execution."""

    def __init__(self, event: TrialEvent):
        super().__init__(f"{event.kind} during {event.primitive}: {event.message}")
        self.event = event


def primitive_label(primitive) -> str:
    """``name_slot`` (e.g. ``guide_2``), or the name alone for the routing grasp."""
    return primitive.name if primitive.slot is None else f"{primitive.name}_{primitive.slot}"


def held_window_s(sequence: Sequence) -> tuple[float, float]:
    """(start, end) of the time the sequence holds the cable: end of the grasp's closing (its
    :meth:`~nailkit.planning.primitives.Grasp.closed_row`; the start for a part without a grasp, which begins
    holding) to the start of the release (the end for a part without one), s."""
    w, names = sequence.waypoints, [p.name for p in sequence.primitives]
    start, end = 0.0, w.t_s[-1]
    if "grasp" in names:
        grasp = names.index("grasp")
        start = w.t_s[sequence.primitives[grasp].closed_row(w, grasp)]
    if "release" in names:
        release_rows = [n for n, p in enumerate(w.primitive) if p == names.index("release")]
        end = w.t_s[max(release_rows[0] - 1, 0)]
    return start, end


class Executor:
    """Drives one routing scene; ``recorder`` (a VideoRecorder) captures the overview camera if given.

    ``phase_end(label, data)``, if given, is called when a phase (the label: a primitive or a move)
    ends, with the state at that moment, for scoring (:mod:`nailkit.routing.trace`): when the next
    phase starts, and for the last one at :meth:`end_phase`. The executor uses nothing it returns.
    """

    def __init__(self, scene: RoutingScene, settings: ExecutorSettings = ExecutorSettings(), recorder=None,
                 phase_end: Callable[[str, mujoco.MjData], None] | None = None):
        self.scene, self.settings, self.recorder, self.phase_end = scene, settings, recorder, phase_end
        self._phase_open = True
        model = scene.model
        self.tracker = scene.new_tracker(settings.tracker)
        self._spc = self.tracker.steps_per_control(model)
        self._steps = 0
        self.label = "start"
        """The primitive (or move) running now."""
        self.stroke_mm: float | None = None
        self._stream: Callable[[float], None] | None = None
        self._held: tuple[float, float] | None = None
        self._no_contact_since: float | None = None
        self.peak_jaw_force_n = 0.0
        self.peak_tension_n = 0.0
        self.tension = TensionCheck()
        """Peak tension per phase and the planned limits (:attr:`tension_overruns`)."""
        self._grip = WindowPeak(max(1, round(settings.squeeze_window_s / (self._spc * model.opt.timestep))))
        self.n_grasps = 0
        self.insert_checks: list[dict] = []
        """The trial's insert checks in order (:class:`~nailkit.planning.insert_check.InsertCheck` dicts), kept here
        with the other measurements so that a trial stopped midway still reports them."""
        self._is_flex_eq = model.eq_type == mujoco.mjtEq.mjEQ_FLEX
        """Per equality constraint id, whether it is the cable's flex edge constraint (its rows carry the tension)."""

    # ------------------------------------------------------------------ the loop
    def _before(self) -> None:
        data = self.scene.data
        if self._steps % self._spc == 0:
            if self._stream is not None:
                self._stream(data.time)
            self.tracker.control(self.scene.model, data)
        if self.stroke_mm is not None:
            self.scene.hand.command_stroke(data, self.stroke_mm)
        self._steps += 1

    def _after(self) -> None:
        if self._steps % self._spc:
            return
        model, data = self.scene.model, self.scene.data
        self._measure(data)
        if self.recorder is not None:
            self.recorder.maybe_capture(model, data, self.label)
        if data.time > self.settings.time_limit_s:
            raise TrialStopped(
                TrialEvent(
                    "time_limit", self.label, f"simulated time passed {self.settings.time_limit_s} s", float(data.time)
                )
            )

    def _start_phase(self, label: str) -> None:
        """Run phase ``label`` from now on; the one running until now ends here."""
        if label != self.label:
            self.end_phase()
            self.label, self._phase_open = label, True

    def end_phase(self) -> None:
        """Report the running phase as ended, once (also the last one: the trial settled, or an event stopped it)."""
        if self.phase_end is not None and self._phase_open:
            self.phase_end(self.label, self.scene.data)
        self._phase_open = False

    def _measure(self, data: mujoco.MjData) -> None:
        contacts = self.scene.contacts(data)
        per_jaw = [c.normal_sum_n for c in contacts.values()]
        self.peak_jaw_force_n = max(self.peak_jaw_force_n, max(per_jaw))
        self._grip.add(min(per_jaw))
        n = data.ne  # the equality rows come first in efc (MuJoCo's constraint order)
        if n:
            rows = self._is_flex_eq[data.efc_id[:n]]
            if rows.any():
                tension = float(np.abs(data.efc_force[:n][rows]).max())
                self.peak_tension_n = max(self.peak_tension_n, tension)
                self.tension.add(self.label, tension)
        if self._held is None:
            return
        start, end = self._held
        if not start <= data.time <= end or any(c.count for c in contacts.values()) or self._cable_in_window(data):
            self._no_contact_since = None
            return
        if self._no_contact_since is None:
            self._no_contact_since = float(data.time)
        elif data.time - self._no_contact_since > self.settings.grasp_lost_s:
            raise TrialStopped(
                TrialEvent(
                    "grasp_lost",
                    self.label,
                    f"no jaw touched the cable and none of it lay between the jaws for {self.settings.grasp_lost_s} "
                    f"s while the plan held it (since t = {self._no_contact_since:.3f} s)",
                    float(data.time),
                )
            )

    def _cable_in_window(self, data: mujoco.MjData) -> bool:
        """Whether a vertex of the cable or an edge's midpoint lies in the jaws' window (truth: for the grasp-lost
        event only, which ends the trial; it steers nothing)."""
        vertices = flex_vertices(self.scene.model, data, f"{CABLE_NAME}_flex")
        return self.scene.hand.window_holds(data, np.vstack([vertices, (vertices[1:] + vertices[:-1]) / 2]))

    def _step(self, context: str, until: Callable[[], bool] | None = None, duration_s: float | None = None) -> bool:
        """Step until ``until`` or the duration; reason-C events raise :class:`TrialStopped`."""
        try:
            stepped = step_until(self.scene.model, self.scene.data, context, until=until, duration_s=duration_s,
                                 before_step=self._before, after_step=self._after)
        except ExecutionError as exc:
            raise TrialStopped(
                TrialEvent("ik_unreachable", self.label, str(exc), float(self.scene.data.time))
            ) from None
        except SimulationError as exc:
            raise TrialStopped(TrialEvent("unstable", self.label, str(exc), float(self.scene.data.time))) from None
        return stepped.met

    @property
    def tension_overruns(self) -> tuple[TensionOverrun, ...]:
        """Phases so far whose peak cable tension passed the limit their primitive was planned for."""
        return self.tension.overruns()

    @property
    def peak_squeeze_n(self) -> float:
        """Peak grip force so far (module docstring), N."""
        return self._grip.peak

    # --------------------------------------------------------------- the moves
    def _settle_move(self, context: str) -> None:
        data, s = self.scene.data, self.settings
        def arrived_now() -> bool:
            jaws = (
                self.stroke_mm is None or abs(self.scene.hand.stroke_mm(data) - self.stroke_mm) <= s.stroke_tolerance_mm
            )
            return jaws and settled(
                self.tracker, data, s.settle_position_m, SETTLE.orientation_rad, MOVE_SETTLE_SPEED_RAD_S
            )

        arrived = self._step(context, until=arrived_now, duration_s=s.move_timeout_s)
        if not arrived:
            error = self.tracker.error()
            raise TrialStopped(
                TrialEvent(
                    "ik_unreachable",
                    self.label,
                    f"{context}: not settled after {s.move_timeout_s} s "
                    f"({error.position_m * 1e3:.1f} mm from the target)",
                    float(data.time),
                )
            )

    def _segment(self, set_target: Callable[[], None], label: str) -> None:
        self._start_phase(label)
        self._stream, self._held = None, None
        try:
            set_target()
        except ExecutionError as exc:
            raise TrialStopped(TrialEvent("ik_unreachable", label, str(exc), float(self.scene.data.time))) from None
        self._settle_move(f"moving to {label}")

    def move_to(self, position_m, yaw_rad: float, label: str) -> None:
        """Straight TCP segment to a pose (tool down), then settle there."""
        self._segment(lambda: self.tracker.set_target(position_m, yaw_rad), label)

    def move_joints(self, q, label: str) -> None:
        """Joint-space segment to ``q`` (rad), then settle there."""
        self._segment(lambda: self.tracker.set_joint_target(q), label)

    def wait(self, duration_s: float, label: str) -> None:
        """Hold the arm where it is for ``duration_s``."""
        self._start_phase(label)
        self._stream, self._held = None, None
        self._step(label, duration_s=duration_s)

    def run_sequence(self, sequence: Sequence, approach: bool = True) -> None:
        """Move to the sequence's first waypoint (unless ``approach`` is False: a part of a sequence that starts where
        the arm stands), then stream its waypoints and strokes to the end."""
        w = sequence.waypoints
        first, _ = w.at(0.0)
        self.stroke_mm = first.stroke
        if approach:
            self.move_to(first.position, first.yaw, f"approach {primitive_label(sequence.primitives[0])}")
        t0 = float(self.scene.data.time)
        reference = SmoothedReference(w, self.settings.reference_window_s)
        start, end = held_window_s(sequence)
        # the window mean reaches the closed stroke one window late and starts opening when the plan does
        self._held, self._no_contact_since = (t0 + start + reference.window_s, t0 + end), None
        self.n_grasps += sum(1 for p in sequence.primitives if p.name == "grasp")
        self.tension.plan(sequence.primitives)

        def stream(time_s: float) -> None:
            state, index = reference.at(time_s - t0)
            self._start_phase(primitive_label(sequence.primitives[index]))
            self.tracker.follow(state.position, state.yaw)
            self.stroke_mm = state.stroke

        self._stream = stream
        self._step(
            f"sequence {' '.join(p.name for p in sequence.primitives)}",
            duration_s=reference.end_s + self.settings.hold_s,
        )
        self._stream, self._held = None, None
