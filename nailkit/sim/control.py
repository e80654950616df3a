"""The one health-checked stepping loop, and a timeline of named phases built on it.

:func:`step_until` steps a model until a stop condition holds or a duration has passed,
checking every ``check_every`` steps (and at the end) that the simulation is healthy
(:mod:`nailkit.sim.health`): a NaN state or a MuJoCo warning raises
:class:`~nailkit.errors.SimulationError` naming the context and the problems.

:func:`run_phases` runs :class:`Phase` objects in order: each sets its targets before every
step (``command``) and stops after a duration or when its condition holds; a condition not met
within the phase's time-out ends the run with a :class:`PhaseFailure` naming the phase. Times
are simulated seconds on one timeline: a duration phase ends at its nominal end (start +
duration) and the next phase starts there, so step rounding does not accumulate.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco

from nailkit.checks import Validated
from nailkit.errors import DesignError
from nailkit.sim.health import ensure_healthy

CHECK_EVERY_STEPS = 10
"""Default number of steps between two health checks (and stop-condition tests)."""


@dataclass(frozen=True)
class Stepped:
    """What a :func:`step_until` call did."""

    steps: int
    """Steps taken."""
    met: bool
    """The stop condition held (False: the duration ran out first, or no condition was given)."""
    time_s: float
    """Simulated time at the end, s."""


def step_until(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    context: str,
    until: Callable[[], bool] | None = None,
    duration_s: float | None = None,
    check_every: int = CHECK_EVERY_STEPS,
    before_step: Callable[[], None] | None = None,
    after_step: Callable[[], None] | None = None,
    start_s: float | None = None,
) -> Stepped:
    """Step until ``until()`` holds or the time reaches ``start_s + duration_s`` (``start_s``: now).

    Per step: ``before_step()`` (set controls), ``mj_step``, every ``check_every`` steps the
    health check, ``after_step()`` (observe), every ``check_every`` steps ``until()``. When the time is up the health
    and ``until()`` are checked once more. At least one of ``until`` and ``duration_s`` is needed;
    without a duration the loop runs until the condition holds. Raises
    :class:`~nailkit.errors.SimulationError` naming ``context`` on NaN or a MuJoCo warning.
    """
    if until is None and duration_s is None:
        raise DesignError("step_until", context, "needs a stop condition or a duration")
    if not (isinstance(check_every, int) and check_every >= 1):
        raise DesignError("check_every", check_every, "must be an integer >= 1")
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s >= 0):
        raise DesignError("duration_s", duration_s, "must be a finite number >= 0")
    end = None if duration_s is None else (data.time if start_s is None else start_s) + duration_s
    steps = 0
    while end is None or data.time < end:
        if before_step is not None:
            before_step()
        mujoco.mj_step(model, data)
        steps += 1
        checking = steps % check_every == 0
        if checking:
            ensure_healthy(model, data, context)
        if after_step is not None:
            after_step()
        if checking and until is not None and until():
            return Stepped(steps, True, float(data.time))
    ensure_healthy(model, data, context)
    return Stepped(steps, until is not None and until(), float(data.time))


@dataclass(frozen=True)
class Phase(Validated):
    """One named phase of a timeline: what to command, and when to stop.

    Callbacks get simulated times (s): ``command(t, start)`` before every step and
    ``after_step(t, start)`` after it (``t`` now, ``start`` the phase's start), ``enter(start)``
    once when the phase begins.
    """

    name: str
    """Phase name, used in failures and the record."""
    command: Callable[[float, float], None] | None = None
    """Sets the targets before each step."""
    duration_s: float | None = None
    """The phase ends this long after it started, s (a duration phase)."""
    until: Callable[[], bool] | None = None
    """The phase ends when this holds (a condition phase; needs ``timeout_s``)."""
    timeout_s: float | None = None
    """A condition phase that has not ended this long after its start fails, s."""
    timeout_reason: str = "its stop condition was not met"
    """What a time-out means, for the failure's reason."""
    enter: Callable[[float], None] | None = None
    """Called once at the start."""
    after_step: Callable[[float, float], None] | None = None
    """Called after each step (observe, accumulate)."""
    check_every: int = CHECK_EVERY_STEPS
    """Steps between health checks and tests of ``until``."""

    def validate(self) -> "Phase":
        if (self.duration_s is None) == (self.until is None):
            raise DesignError(
                f"phase {self.name!r}", self.duration_s, "needs exactly one of a duration and a stop condition"
            )
        if self.until is not None and not (self.timeout_s is not None and self.timeout_s > 0):
            raise DesignError(
                f"phase {self.name!r} timeout_s", self.timeout_s, "a stop condition needs a time-out > 0 s"
            )
        return self


@dataclass(frozen=True)
class PhaseRecord:
    """When a phase ran."""

    name: str
    """Phase name."""
    start_s: float
    """Start on the timeline, s."""
    end_s: float
    """End on the timeline (nominal end of a duration phase; the time its condition held), s."""
    steps: int
    """Steps taken in the phase."""


@dataclass(frozen=True)
class PhaseFailure:
    """A phase whose stop condition was not met within its time-out."""

    phase: str
    """Name of the phase."""
    reason: str
    """The phase's ``timeout_reason``."""
    time_s: float
    """Simulated time of the failure, s."""

    @property
    def message(self) -> str:
        return f"phase {self.phase!r} timed out at t = {self.time_s:.4f} s: {self.reason}"


@dataclass(frozen=True)
class Timeline:
    """The outcome of :func:`run_phases`."""

    phases: tuple[PhaseRecord, ...]
    """The phases that ran (the failed one included)."""
    failure: PhaseFailure | None
    """The time-out that ended the run, or None if every phase completed."""

    @property
    def ok(self) -> bool:
        return self.failure is None


def run_phases(model: mujoco.MjModel, data: mujoco.MjData, phases: Sequence[Phase], context: str) -> Timeline:
    """Run ``phases`` in order with :func:`step_until`; stops at the first time-out.

    A NaN or MuJoCo warning raises :class:`~nailkit.errors.SimulationError` naming ``context``
    and the phase.
    """
    records: list[PhaseRecord] = []
    start = float(data.time)
    for phase in phases:
        if phase.enter is not None:
            phase.enter(start)
        phase_start = start
        before = None if phase.command is None else (lambda p=phase, s=phase_start: p.command(data.time, s))
        after = None if phase.after_step is None else (lambda p=phase, s=phase_start: p.after_step(data.time, s))
        stepped = step_until(
            model, data, f"{context}, phase {phase.name!r}", until=phase.until,
            duration_s=phase.duration_s if phase.until is None else phase.timeout_s,
            check_every=phase.check_every, before_step=before, after_step=after, start_s=phase_start,
        )
        if phase.until is None:
            start = phase_start + phase.duration_s
        else:
            start = stepped.time_s
        records.append(PhaseRecord(phase.name, phase_start, start, stepped.steps))
        if phase.until is not None and not stepped.met:
            return Timeline(tuple(records), PhaseFailure(phase.name, phase.timeout_reason, stepped.time_s))
    return Timeline(tuple(records), None)
