"""Where a trial won and lost its slots: the truth's score at the end of every phase.

A phase is what the executor's label names: a primitive (``grasp``, ``offset_2``, ``insert_2``,
``release_3``) or a move (``observe``, ``approach grasp_1``, ``retreat``, ``settle``). At the end
of each, the cable's flex vertices are scored against the slots' truth exactly as the final
cable is (:func:`~nailkit.routing.score.score`). This is scoring only: nothing here reaches the
planner or the executor's control.

:func:`blame` names the phase during which an A or B failure happened (a C failure carries its
event's): a slot without the cable inside was lost during the phase after the last one that
left it routed, or, if no phase ever did, during the primitive meant to put it in (``insert_j``,
or the baseline's ``place_j``); a fold, during the phase from which on the cable stayed folded. A
routing whose slots all hold the cable but in another order along it has no one phase to blame (None).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from nailkit.routing.score import FOLDED, MISALIGNED, Failure, ScoreSettings, score

PUTTING_IN = ("insert", "place")
"""Primitives that put the cable into slot j (named ``insert_j`` / ``place_j``)."""


@dataclass(frozen=True)
class PhaseState:
    """The truth's score at the end of one phase."""

    phase: str
    """The executor's label of the phase that ended (e.g. "offset_2")."""
    time_s: float
    """Simulated time from the trial's start to the phase's end (as the record's ``sim_time_s``), s."""
    inside_fraction: tuple[float, ...]
    """Per slot, the inside fraction of its credited stretch (as the record's ``per_slot``)."""
    routed: tuple[bool, ...]
    """Per slot, a stretch of at least the scorer's minimum inside fraction."""
    folded: bool
    """The cable folds or stacks somewhere (reason A's test)."""

    def to_dict(self) -> dict:
        return {"phase": self.phase, "time_s": self.time_s, "inside_fraction": list(self.inside_fraction),
                "routed": list(self.routed), "folded": self.folded}

    @classmethod
    def from_dict(cls, values: dict) -> "PhaseState":
        return cls(phase=str(values["phase"]), time_s=float(values["time_s"]),
                   inside_fraction=tuple(float(v) for v in values["inside_fraction"]),
                   routed=tuple(bool(v) for v in values["routed"]), folded=bool(values["folded"]))


def phase_state(phase: str, time_s: float, centreline_m: np.ndarray, truth, floors_m: Sequence[float],
                settings: ScoreSettings) -> PhaseState:
    """Score ``centreline_m`` (the flex vertices now, m) against ``truth`` (a WorldTruth's slots, D_c, fixed end)."""
    result = score(centreline_m, truth.slots, truth.cable_diameter_m, truth.fixed_end_m, floors_m, None, settings)
    return PhaseState(
        phase=phase,
        time_s=float(time_s),
        inside_fraction=tuple(float(s.inside_fraction) for s in result.slots),
        routed=tuple(bool(s.routed) for s in result.slots),
        folded=bool(result.folds),
    )


def blame(states: Sequence[PhaseState], failure: Failure | None) -> str | None:
    """The phase during which ``failure`` happened (module docstring); None when the trace cannot tell."""
    if failure is None:
        return None
    if failure.primitive is not None:
        return failure.primitive
    if not states:
        return None
    if failure.reason == FOLDED:
        return _first_of_last_run(states, lambda s: s.folded)
    if failure.reason == MISALIGNED and failure.kind == "missed_slot":
        k = int(failure.evidence["slot"]) - 1
        if not any(s.routed[k] for s in states):
            meant = {f"{name}_{k + 1}" for name in PUTTING_IN}
            return next((s.phase for s in states if s.phase in meant), None)
        return _first_of_last_run(states, lambda s: not s.routed[k])
    return None


def _first_of_last_run(states: Sequence[PhaseState], holds) -> str | None:
    """The phase that began the run of states, up to the last, for which ``holds`` is true (None if the last fails
    it)."""
    if not holds(states[-1]):
        return None
    start = len(states) - 1
    while start > 0 and holds(states[start - 1]):
        start -= 1
    return states[start].phase


def slot_story(states: Sequence[PhaseState], slot: int) -> str:
    """One line on slot ``slot`` (1-based): its best inside fraction over the (non-empty) trace and the phase that
    left it so."""
    best = max(states, key=lambda s: s.inside_fraction[slot - 1])
    return f"at best {100 * best.inside_fraction[slot - 1]:.0f} % of slot {slot} inside, after {best.phase}"
