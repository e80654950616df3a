"""The interval a sequence holds the cable (the executor's grasp-lost watch): from the grasp's closed waypoint, named by
the grasp itself, to the start of the release, whatever rows the timing dropped and whatever the jaws are commanded."""

from __future__ import annotations

import pytest

from nailkit.errors import DesignError
from nailkit.planning.plan import Sequence
from nailkit.planning.primitives import Grasp, Offset, Release, timed_waypoints
from nailkit.planning.settings import PlannerSettings
from nailkit.routing.executor import held_window_s
from nailkit.routing.trial import pinch_sequence

CLOSED_MM, OPEN_MM = 20.0, 60.0


def _sequence(lift_m: float, approach_height_m: float = 0.05) -> Sequence:
    primitives = (
        Grasp(slot=None, stroke_mm=CLOSED_MM, node=5, position_m=(0.3, 0.1, 0.01), yaw_rad=0.2,
              open_stroke_mm=OPEN_MM, approach_height_m=approach_height_m, lift_m=lift_m),
        Offset(slot=1, stroke_mm=CLOSED_MM, via_m=((0.35, 0.1, 0.06), (0.4, 0.15, 0.06))),
        Release(slot=1, stroke_mm=OPEN_MM, lift_to_m=0.1),
    )
    return Sequence(primitives, timed_waypoints(primitives, PlannerSettings()))


def _closing_end_s(sequence: Sequence) -> float:
    """When the commanded stroke first reaches the grasp's closed stroke (the end of its closing), s."""
    w = sequence.waypoints
    return next(t for t, s, p in zip(w.t_s, w.stroke_mm, w.primitive) if p == 0 and s == CLOSED_MM)


@pytest.mark.parametrize("lift_m", [0.03, 0.0])  # 0: the lift target is dropped (it equals the closed one)
def test_the_hold_starts_where_the_grasp_has_closed(lift_m):
    sequence = _sequence(lift_m)
    rows = [n for n, p in enumerate(sequence.waypoints.primitive) if p == 0]
    assert len(rows) == (4 if lift_m else 3)
    start, end = held_window_s(sequence)
    assert start == _closing_end_s(sequence) > 0.0
    w = sequence.waypoints
    release_first = w.primitive.index(2)
    assert end == w.t_s[release_first - 1] and w.stroke_mm[release_first] == OPEN_MM  # the opening starts at end


def test_the_closed_row_is_found_when_the_pinch_is_commanded_below_the_planned_stroke():
    sequence = _sequence(0.03)
    commanded = pinch_sequence(sequence, CLOSED_MM, CLOSED_MM - 5.0)  # the strokes no longer match the plan's
    assert held_window_s(commanded) == held_window_s(sequence)
    grasp = sequence.primitives[0]
    assert grasp.closed_row(commanded.waypoints, 0) == 2


def test_a_grasp_refuses_an_index_that_is_not_its_own():
    sequence = _sequence(0.03)
    with pytest.raises(DesignError, match="grasp index"):
        sequence.primitives[0].closed_row(sequence.waypoints, 7)
