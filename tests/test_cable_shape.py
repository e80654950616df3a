"""The insert's end pose from the clamped-beam (cubic Hermite) shape of the held cable."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nailkit.planning.cable_shape import hermite_curve, insert_pose, lateral_offsets

AXIS = (1.0, 0.0)
SLOT = dict(slot_centre_xy=(0.0, 0.0), slot_axis_xy=AXIS, slot_length_m=0.045, past_end_m=0.05,
            footprint_radius_m=0.04, max_shift_m=0.03, max_turn_rad=0.45)


def test_hermite_with_chord_tangents_is_the_straight_segment():
    curve = hermite_curve((0.0, 0.0), (1.0, 1.0), (0.2, 0.2), (1.0, 1.0))
    assert np.allclose(curve[:, 0], curve[:, 1]) and np.allclose(curve[[0, -1]], [[0, 0], [0.2, 0.2]])


def test_lateral_offsets_of_a_line():
    curve = np.column_stack([np.linspace(-0.1, 0.1, 50), np.full(50, 0.004)])
    assert np.allclose(lateral_offsets(curve, (0.0, 0.0), AXIS, np.array([-0.02, 0.0, 0.02])), 0.004)


def test_anchor_on_the_axis_keeps_the_papers_pose():
    pose = insert_pose((-0.2, 0.0), AXIS, **SLOT)
    assert pose.shift_m == pytest.approx(0.0, abs=1e-6) and pose.turn_rad == pytest.approx(0.0, abs=1e-5)
    assert pose.position_xy_m == pytest.approx((0.05, 0.0), abs=1e-6) and pose.residual_m < 1e-6


@pytest.mark.parametrize("anchor, direction, within_m", [((-0.2, -0.05), (0.9, 0.4), 0.001),
                                                         ((-0.12, 0.03), (0.6, -0.8), 0.001),
                                                         ((-0.15, 0.06), (1.0, 0.0), 0.010)])  # an S-bend: about half
def test_an_anchor_off_the_axis_is_compensated(anchor, direction, within_m):
    paper = insert_pose(anchor, direction, **{**SLOT, "max_shift_m": 0.0, "max_turn_rad": 0.0})
    pose = insert_pose(anchor, direction, **SLOT)
    # the paper's pose bends the predicted cable across the channel (> 2.5 mm off its centreline); the fit straightens
    # it
    assert paper.residual_m > 0.0025
    assert pose.residual_m < min(within_m, 0.6 * paper.residual_m)
    assert abs(pose.shift_m) <= SLOT["max_shift_m"] + 1e-9 and abs(pose.turn_rad) <= SLOT["max_turn_rad"] + 1e-9
    # the turned nails stand farther past the slot, by what the turn swings their footprint
    along = np.dot(pose.position_xy_m, AXIS)
    assert along == pytest.approx(SLOT["past_end_m"] + SLOT["footprint_radius_m"] * abs(math.sin(pose.turn_rad)))
    assert np.dot(pose.direction, AXIS) == pytest.approx(math.cos(pose.turn_rad))


def test_bounds_hold_when_the_fit_wants_more():
    pose = insert_pose((-0.1, 0.09), (0.0, 1.0), **{**SLOT, "max_shift_m": 0.005, "max_turn_rad": 0.1})
    assert abs(pose.shift_m) <= 0.005 + 1e-9 and abs(pose.turn_rad) <= 0.1 + 1e-9
