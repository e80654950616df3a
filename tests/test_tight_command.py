"""How the tight mode's jaws are commanded (``PlannerSettings.tight_command``): at the model's stroke, or below the
cable by the servos' deflection at the force limit, so that they squeeze with the plan's force."""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import pytest

from nailkit.errors import DesignError
from nailkit.planning.plan import Sequence
from nailkit.planning.primitives import Grasp, Offset, Release, timed_waypoints
from nailkit.planning.settings import PlannerSettings
from nailkit.routing.trial import SQUEEZE_MARGIN_MM, tight_commanded

TIGHT_MM, SLACK_MM, OPEN_MM = 5.96, 12.0, 60.0
KP_N_PER_M, FORCE_N = 5000.0, 10.0


def _sequence() -> Sequence:
    primitives = (
        Grasp(slot=None, stroke_mm=SLACK_MM, node=5, position_m=(0.3, 0.1, 0.01), yaw_rad=0.2,
              open_stroke_mm=OPEN_MM, approach_height_m=0.05, lift_m=0.03),
        Offset(slot=1, stroke_mm=TIGHT_MM, via_m=((0.40, 0.1, 0.02),)),
        Release(slot=1, stroke_mm=OPEN_MM, lift_to_m=0.1),
    )
    return Sequence(primitives, timed_waypoints(primitives, PlannerSettings()))


PLAN = SimpleNamespace(hand=SimpleNamespace(tight_stroke_mm=TIGHT_MM, tight_force_n=FORCE_N))
SCENE = SimpleNamespace(hand=SimpleNamespace(settings=SimpleNamespace(jaw_kp_n_per_m=KP_N_PER_M),
                                             design=SimpleNamespace(gripper=SimpleNamespace(stroke_resolution_mm=0.55))))


def test_stroke_commands_the_planned_tight_stroke():
    sequence = _sequence()
    assert tight_commanded(sequence, PLAN, SCENE, PlannerSettings()) == sequence


def test_force_commands_the_tight_stroke_below_the_cable_by_the_servo_deflection_and_leaves_the_rest():
    sequence = _sequence()
    commanded = tight_commanded(sequence, PLAN, SCENE, replace(PlannerSettings(), tight_command="force"))
    expected = TIGHT_MM - 2 * FORCE_N / KP_N_PER_M * 1e3 - SQUEEZE_MARGIN_MM  # both jaws deflect F / kp
    planned, strokes = sequence.waypoints.stroke_mm, commanded.waypoints.stroke_mm
    assert any(s == TIGHT_MM for s in planned)
    for before, after in zip(planned, strokes):
        assert after == (pytest.approx(expected) if before == TIGHT_MM else before)
    assert commanded.waypoints.t_s == sequence.waypoints.t_s


@pytest.mark.parametrize("name", ["tight_command", "grip_force"])
def test_an_unknown_tight_command_or_force_setting_is_refused_by_name(name):
    with pytest.raises(DesignError, match=name):
        replace(PlannerSettings(), **{name: "squeeze"}).validate()
