"""Where a carry has arrived above its place point (the end of the carry the pick-and-place slip probe measures):
named by the place primitive itself, whatever rows the timing dropped and whatever the jaws are commanded."""

from __future__ import annotations

import numpy as np
import pytest
from test_planning_pnp import straight_task

from nailkit.cables import load_cable
from nailkit.errors import DesignError
from nailkit.planning.pick_and_place import plan_pick_and_place
from nailkit.planning.plan import Sequence
from nailkit.planning.primitives import Grasp, Place, Release, timed_waypoints
from nailkit.planning.settings import PickAndPlaceSettings
from nailkit.routing.trial import pinch_sequence

PINCH_MM, OPEN_MM, CARRY_M = 20.0, 60.0, 0.08


def _sequence(place_z_m: float, lift_m: float = 0.03) -> Sequence:
    primitives = (
        Grasp(slot=1, stroke_mm=PINCH_MM, node=5, position_m=(0.3, 0.1, 0.01), yaw_rad=0.2, open_stroke_mm=OPEN_MM,
              approach_height_m=0.05, lift_m=lift_m, mode="tight"),
        Place(slot=1, stroke_mm=PINCH_MM, carry_height_m=CARRY_M, position_m=(0.1, 0.25, place_z_m), yaw_rad=1.0),
        Release(slot=1, stroke_mm=OPEN_MM, lift_to_m=0.12),
    )
    return Sequence(primitives, timed_waypoints(primitives, PickAndPlaceSettings()))


def _above(sequence: Sequence, row: int) -> bool:
    place = sequence.primitives[1]
    return np.allclose(sequence.waypoints.position_m[row], (*place.position_m[:2], CARRY_M), rtol=0.0, atol=1e-12)


def test_the_carry_arrives_at_the_row_before_the_descent():
    sequence = _sequence(0.02)
    rows = [n for n, p in enumerate(sequence.waypoints.primitive) if p == 1]
    assert len(rows) == 3  # rise, travel, descent
    row = sequence.primitives[1].above_row(sequence.waypoints, 1)
    assert row == rows[-2] and _above(sequence, row)  # the row carry.py took by position in the list until now
    assert sequence.waypoints.position_m[rows[-1]][2] == 0.02


def test_the_arrival_is_found_when_the_descent_is_dropped():
    sequence = _sequence(CARRY_M)  # placed at the carry height: the descent target equals the travel's, dropped
    rows = [n for n, p in enumerate(sequence.waypoints.primitive) if p == 1]
    assert len(rows) == 2
    row = sequence.primitives[1].above_row(sequence.waypoints, 1)
    assert row == rows[-1] and _above(sequence, row) and not _above(sequence, rows[-2])


def test_the_arrival_is_the_start_when_the_place_begins_above_its_point():
    primitives = (
        Grasp(slot=1, stroke_mm=PINCH_MM, node=5, position_m=(0.1, 0.25, 0.01), yaw_rad=1.0, open_stroke_mm=OPEN_MM,
              approach_height_m=0.05, lift_m=CARRY_M - 0.01, mode="tight"),  # lifted to the carry height there
        Place(slot=1, stroke_mm=PINCH_MM, carry_height_m=CARRY_M, position_m=(0.1, 0.25, 0.02), yaw_rad=1.0),
    )
    sequence = Sequence(primitives, timed_waypoints(primitives, PickAndPlaceSettings()))
    rows = [n for n, p in enumerate(sequence.waypoints.primitive) if p == 1]
    assert len(rows) == 1  # only the descent is left
    assert primitives[1].above_row(sequence.waypoints, 1) == rows[0] - 1 and _above(sequence, rows[0] - 1)


def test_a_planned_pick_and_place_carry_ends_above_its_place_point_whatever_the_jaws_are_commanded(design):
    plan = plan_pick_and_place(straight_task(), design, load_cable("usb-6mm"), 1)
    commanded = pinch_sequence(plan.routing, plan.hand.tight_stroke_mm, plan.hand.tight_stroke_mm - 3.0)
    index = [p.name for p in plan.routing.primitives].index("place")
    place = plan.routing.primitives[index]
    row = place.above_row(plan.routing.waypoints, index)
    assert place.above_row(commanded.waypoints, index) == row
    assert row == [n for n, p in enumerate(commanded.waypoints.primitive) if p == index][-2]  # carry.py's row till now
    np.testing.assert_allclose(plan.routing.waypoints.position_m[row], (*place.position_m[:2], place.carry_height_m),
                               rtol=0.0, atol=1e-12)


def test_a_place_refuses_an_index_that_is_not_its_own():
    sequence = _sequence(0.02)
    with pytest.raises(DesignError, match="place index"):
        sequence.primitives[1].above_row(sequence.waypoints, 7)
