"""What the executor measures: the squeeze as a window-averaged grip force."""

from __future__ import annotations

import pytest

from nailkit.errors import DesignError
from nailkit.routing.executor import WindowPeak


def test_a_one_sample_impulse_counts_for_its_share_of_the_window():
    peak = WindowPeak(12)
    for value in [5.0] * 20 + [215.0] + [5.0] * 20:  # a 4 ms contact impulse on a 5 N grip, 12 x 4 ms window
        peak.add(value)
    assert peak.peak == pytest.approx(5.0 + 210.0 / 12)


def test_a_held_grip_is_its_own_peak_and_a_short_trial_reads_zero():
    held = WindowPeak(3)
    for value in (0.0, 10.0, 10.0, 10.0, 0.0):
        held.add(value)
    assert held.peak == pytest.approx(10.0)
    short = WindowPeak(3)
    short.add(50.0)
    assert short.peak == 0.0


@pytest.mark.parametrize("samples", [0, -2, 2.5, True])
def test_a_bad_window_names_the_parameter(samples):
    with pytest.raises(DesignError, match="samples"):
        WindowPeak(samples)


def test_tension_check_reports_the_phases_above_their_planned_limit():
    from test_planning_tasks import line_task

    from nailkit.cables import load_cable
    from nailkit.geometry.design import default_design
    from nailkit.planning.settings import PlannerSettings
    from nailkit.planning.single_grasp import plan_single_grasp
    from nailkit.routing.executor import TensionCheck, TensionOverrun

    plan = plan_single_grasp(
        line_task(), default_design(), load_cable("usb-6mm"), PlannerSettings(climb_tension_limit_n=12.0)
    )
    check = TensionCheck()
    check.plan(plan.routing.primitives)
    assert check.limits_n == {"offset_2": 12.0, "offset_3": 12.0}  # the climbs from a seated slot
    for phase, tension in [("offset_1", 30.0), ("offset_2", 5.0), ("offset_2", 12.5), ("insert_2", 40.0),
                           ("offset_3", 11.9)]:
        check.add(phase, tension)
    assert check.peaks_n["offset_2"] == 12.5
    assert check.overruns() == (TensionOverrun("offset_2", 12.5, 12.0),)
    assert str(check.overruns()[0]) == "offset_2: peak cable tension 12.5 N above its planned limit 12 N"
