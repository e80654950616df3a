"""Verify and retry of single-grasp inserts: the check's verdict, the correction, the sequence in parts, and a real
trial whose wrist camera sees a missed insert and tries it again."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nailkit.errors import DesignError, PlanningError
from nailkit.perception.task_config import SlotEstimate
from nailkit.planning.cable_shape import FIT_POINTS, insert_pose
from nailkit.planning.insert_check import CheckSettings, check_insert, insert_correction
from nailkit.planning.plan import Sequence, sequence_part
from nailkit.planning.primitives import Guide, Insert, Offset, Release, Retract, timed_waypoints
from nailkit.planning.settings import PlannerSettings
from nailkit.routing.executor import held_window_s

D = 0.006  # cable diameter, m
SLOT = SlotEstimate(centre_m=(0.0, 0.0, 0.011), axis=(1.0, 0.0, 0.0), length_m=0.04, width_m=0.02,
                    height_m=0.022, inner_width_m=0.008)
STATIONS = np.linspace(-0.5, 0.5, FIT_POINTS) * SLOT.length_m


def _cable(lateral_m: float, top_m: float, along=(-0.02, 0.02), n: int = 400):
    """Seen points of a straight cable stretch along the slot axis, ``lateral_m`` off it, its top at ``top_m``."""
    x = np.linspace(*along, n)
    points = np.column_stack([x, np.full(n, lateral_m), np.full(n, top_m)])
    return points, points[:, 2].copy()


def _check(points, heights, settings=CheckSettings()):
    return check_insert(points, heights, SLOT, 1, 0, D, STATIONS, True, settings)


def test_a_cable_out_of_sight_between_the_walls_counts_as_seated():
    check = _check(np.empty((0, 3)), np.empty(0))
    assert check.seated and all(v is None for v in check.lateral_m)


def test_a_cable_resting_in_the_channel_is_seated_one_on_the_wall_tops_or_beside_is_missed():
    assert _check(*_cable(0.0005, 0.021)).seated  # on the lips: its axis below the wall tops
    assert _check(*_cable(0.0005, SLOT.height_m + D / 2)).seated  # its axis at the wall tops: in, as scored
    assert not _check(*_cable(0.0005, SLOT.height_m + D / 2 + 0.001)).seated  # 1 mm above them: out
    on_walls = _check(*_cable(0.006, SLOT.height_m + D))
    assert not on_walls.seated and all(on_walls.missed)
    assert on_walls.lateral_m[3] == pytest.approx(0.006)
    beside = _check(*_cable(-0.015, D))
    assert not beside.seated and beside.height_m[0] == pytest.approx(D)
    few = _check(*_cable(0.006, SLOT.height_m + D, n=FIT_POINTS * 5))  # 5 points a station: unseen
    assert few.seated


def _pose():
    return insert_pose((-0.2, 0.0), (1.0, 0.0), (0.0, 0.0), (1.0, 0.0), SLOT.length_m, 0.054, 0.04, 0.015, 0.25)


def _correction(check, settings=CheckSettings()):
    return insert_correction(check, _pose(), SLOT, D, 0.25, settings)


def test_the_correction_shifts_the_insert_end_against_the_seen_offset_within_its_bound():
    left = _check(*_cable(0.006, SLOT.height_m + D))
    shift, turn, along = _correction(left)
    assert -0.012 <= shift < -0.003 and turn == 0.0 and along == 0.0
    far = _check(*_cable(0.025, D))  # beside, 25 mm off: the step is bounded
    assert _correction(far)[0] == pytest.approx(-0.012)
    assert _correction(_check(np.empty((0, 3)), np.empty(0))) == (0.0, 0.0, 0.0)
    assert abs(_correction(left, CheckSettings(max_turn_step_rad=0.15))[1]) <= 0.15


def test_a_stretch_seen_bowing_up_moves_the_next_try_farther_along_the_axis():
    bowed = _check(*_cable(0.0, 0.05))  # 22 mm above a cable lying on the walls
    along = _correction(bowed)[2]
    assert along == pytest.approx(min(np.pi**2 * (0.05 - D) ** 2 / (4 * 0.25), 0.015))
    assert _correction(_check(*_cable(0.006, SLOT.height_m + D)))[2] == 0.0  # lying on the walls: no bow
    hovering = _check(*_cable(0.0, SLOT.height_m + D))  # over the channel, its axis above the walls
    assert _correction(hovering)[2] == pytest.approx(np.pi**2 * SLOT.height_m**2 / (4 * 0.25))


def test_corrected_insert_pose_adds_the_correction_to_the_fit():
    args = ((-0.2, 0.01), (1.0, 0.0), (0.0, 0.0), (1.0, 0.0), SLOT.length_m, 0.054, 0.04, 0.015, 0.25)
    fitted, corrected = insert_pose(*args), insert_pose(*args, correction=(-0.004, 0.02, 0.01))
    assert corrected.shift_m == pytest.approx(fitted.shift_m - 0.004)
    assert corrected.turn_rad == pytest.approx(fitted.turn_rad + 0.02) and corrected.along_m == 0.01
    moved = np.subtract(corrected.position_xy_m, insert_pose(*args, correction=(-0.004, 0.02)).position_xy_m)
    assert moved @ np.array([1.0, 0.0]) == pytest.approx(0.01)


def test_check_settings_name_the_field_they_refuse():
    with pytest.raises(DesignError, match="retries"):
        CheckSettings(retries=9).validate()
    with pytest.raises(DesignError, match="retries"):
        CheckSettings(retries=True).validate()
    with pytest.raises(DesignError, match="max_turn_step_rad"):
        CheckSettings(max_turn_step_rad=-0.1).validate()
    with pytest.raises(DesignError, match="band_m"):
        CheckSettings(band_m=0.0).validate()


def _sequence() -> Sequence:
    primitives = (
        Guide(slot=1, stroke_mm=40.0, end_m=(0.1, 0.0, 0.06), yaw_rad=0.0),
        Insert(slot=1, stroke_mm=20.0, centre_m=(0.0, 0.0, 0.03), start_m=(0.1, 0.0, 0.06), end_height_m=0.035,
               arc_step_deg=5.0),
        Offset(slot=2, stroke_mm=40.0, via_m=((0.12, 0.0, 0.06), (0.2, 0.05, 0.06))),
        Release(slot=2, stroke_mm=128.0, lift_to_m=0.1),
    )
    return Sequence(primitives, timed_waypoints(primitives, PlannerSettings()))


def test_a_sequence_part_starts_where_the_part_before_it_ended_and_is_timed_from_zero():
    whole = _sequence()
    first, rest = sequence_part(whole, 0, 1), sequence_part(whole, 2, 3)
    assert first.waypoints.t_s[0] == 0.0 and rest.waypoints.t_s[0] == 0.0
    assert rest.waypoints.position_m[0] == first.waypoints.position_m[-1]
    assert [p.name for p in rest.primitives] == ["offset", "release"] and set(rest.waypoints.primitive) == {0, 1}
    assert first.duration_s + rest.duration_s == pytest.approx(whole.duration_s)
    assert held_window_s(rest)[0] == 0.0 and held_window_s(first) == (0.0, first.duration_s)
    with pytest.raises(PlanningError, match="sequence part"):
        sequence_part(whole, 2, 9)


def test_a_retract_lifts_back_along_the_arc_then_turns_to_the_next_try():
    arc = _sequence().primitives[1].arc_points()
    retract = Retract(slot=1, stroke_mm=20.0, via_m=tuple(map(tuple, arc[::-1])), yaw_rad=0.0,
                      end_m=(0.1, 0.004, 0.06), end_yaw_rad=0.1)
    targets = retract.targets(None)
    assert np.allclose(targets[0][0], arc[-1]) and np.allclose(targets[-2][0], arc[0])
    assert targets[-1][1] == 0.1 and all(t[2] == 20.0 for t in targets)


@pytest.mark.slow
def test_a_trial_with_retries_checks_every_insert_and_retries_the_ones_it_saw_missed():
    """Measured at mujoco 4.1.0 (usb-6mm, seed 4, 3 slots, paper layout): the first insert lands on the wall
    tops, the camera sees it 6-8 mm to the right, and the tries after it latch it; slot 1 then stays in its clip
    through the climb to slot 2 (the pin of the first slot's story: re-pin it in the commit that moves it)."""
    from nailkit.routing.settings import load_routing_settings
    from nailkit.routing.trial import TrialConfig, run_trial

    record = run_trial(TrialConfig(seed=4, cable="usb-6mm", n_slots=3, settings=load_routing_settings("retry")))
    first = [c for c in record.insert_checks if c["slot"] == 1]
    assert any(first[0]["missed"]) and first[0]["correction"][0] > 0  # seen to the right: shifted left
    assert not any(first[-1]["missed"]) and len(first) >= 2
    phases = [p.phase for p in record.phase_trace]
    assert phases.count("retract_1") == len(first) - 1
    slot_1 = {p.phase: p.inside_fraction[0] for p in record.phase_trace}
    assert slot_1["offset_2"] >= 0.6 and {c["slot"] for c in record.insert_checks} >= {1, 2}
    assert math.isfinite(record.peak_tension_N)


def test_the_retries_flag_renames_a_variant_it_changes_and_refuses_counts_out_of_range():
    from nailkit.flags import retries
    from nailkit.routing.settings import chosen_settings

    changed = chosen_settings(None, 2)
    assert changed.variant == "default.retries-2" and changed.check.retries == 2
    assert chosen_settings("retry", 3).variant == "retry" and chosen_settings(None, None).check.retries == 0
    assert retries("3") == 3
    with pytest.raises(Exception, match="0..3"):
        retries("4")
