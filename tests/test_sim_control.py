"""The one stepping loop (step_until) and the phase runner, in real MuJoCo."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from nailkit.errors import DesignError, SimulationError
from nailkit.sim.control import Phase, run_phases, step_until

FALLING_BOX = """
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="box" pos="0 0 0.5">
      <joint name="z" type="slide" axis="0 0 1"/>
      <geom type="box" size="0.05 0.05 0.05" mass="1"/>
    </body>
  </worldbody>
  <actuator><motor name="push" joint="z"/></actuator>
</mujoco>
"""


@pytest.fixture
def box():
    model = mujoco.MjModel.from_xml_string(FALLING_BOX)
    return model, mujoco.MjData(model)


def test_step_until_stops_when_the_condition_holds(box):
    model, data = box
    result = step_until(model, data, "falling box", until=lambda: data.ncon > 0, duration_s=2.0, check_every=1)
    assert result.met and data.ncon > 0
    # free fall from 0.45 m of clearance: t = sqrt(2 h / g), within a step
    assert result.time_s == pytest.approx(np.sqrt(2 * 0.45 / 9.81), abs=0.01)
    assert result.steps == round(result.time_s / model.opt.timestep)


def test_step_until_runs_a_duration_to_the_step(box):
    model, data = box
    result = step_until(model, data, "falling box", duration_s=0.6)
    assert not result.met and result.steps == 300 and data.time == pytest.approx(0.6)


def test_step_until_reports_an_unmet_condition_at_the_end_of_its_duration(box):
    model, data = box
    result = step_until(model, data, "falling box", until=lambda: data.qpos[0] > 1.0, duration_s=0.1)
    assert not result.met and result.steps == 50


def test_step_until_raises_naming_the_context_on_nan(box, tmp_path, monkeypatch):
    model, data = box

    def poison():
        if data.time > 0.05:
            data.ctrl[0] = np.nan

    with pytest.raises(
        SimulationError, match=r"dropping the test box: simulation failed at t = .*(non-finite|mjWARN)"
    ) as info:
        step_until(model, data, "dropping the test box", duration_s=1.0, check_every=5, before_step=poison)
    assert info.value.problems
    assert data.time < 0.1  # caught within a few checks, not at the end


def test_step_until_needs_a_stop(box):
    model, data = box
    with pytest.raises(DesignError, match="stop condition or a duration"):
        step_until(model, data, "no stop")
    with pytest.raises(DesignError, match="check_every"):
        step_until(model, data, "bad rate", duration_s=0.1, check_every=0)


def test_phases_run_in_order_on_one_timeline(box):
    model, data = box
    log = []
    phases = [
        Phase("hold up", command=lambda t, start: data.ctrl.__setitem__(0, 9.81), duration_s=0.1,
              enter=lambda start: log.append(("hold up", start))),
        Phase("drop", until=lambda: data.ncon > 0, timeout_s=1.0, check_every=1,
              enter=lambda start: log.append(("drop", start)), command=lambda t, start: data.ctrl.__setitem__(0, 0.0)),
        Phase("rest", duration_s=0.05, after_step=lambda t, start: log.append(("rest step", t))),
    ]
    timeline = run_phases(model, data, phases, "box timeline")
    assert timeline.ok and [r.name for r in timeline.phases] == ["hold up", "drop", "rest"]
    assert log[0] == ("hold up", 0.0) and log[1] == ("drop", pytest.approx(0.1))
    hold, drop, rest = timeline.phases
    assert hold.end_s == 0.1 and drop.start_s == hold.end_s  # a duration phase ends at its nominal end
    assert rest.start_s == drop.end_s and rest.end_s == pytest.approx(drop.end_s + 0.05)
    assert hold.steps == 50 and rest.steps == len([e for e in log if e[0] == "rest step"])


def test_a_phase_that_times_out_is_a_failure_naming_the_phase(box):
    model, data = box
    phases = [
        Phase("approach", duration_s=0.02),
        Phase("wait for lift-off", until=lambda: data.qpos[0] > 0.1, timeout_s=0.2,
              timeout_reason="the box never rose"),
        Phase("never reached", duration_s=1.0),
    ]
    timeline = run_phases(model, data, phases, "box timeline")
    assert not timeline.ok
    failure = timeline.failure
    assert failure.phase == "wait for lift-off" and failure.reason == "the box never rose"
    assert "wait for lift-off" in failure.message and "the box never rose" in failure.message
    assert failure.time_s == pytest.approx(0.22, abs=0.003)
    assert [r.name for r in timeline.phases] == ["approach", "wait for lift-off"]


def test_a_health_failure_in_a_phase_names_the_phase(box, tmp_path, monkeypatch):
    model, data = box
    phases = [Phase("poisoned", command=lambda t, start: data.ctrl.__setitem__(0, np.nan), duration_s=0.5)]
    with pytest.raises(SimulationError, match="box timeline, phase 'poisoned'"):
        run_phases(model, data, phases, "box timeline")


@pytest.mark.parametrize("kwargs, message", [
    (dict(), "exactly one of a duration and a stop condition"),
    (dict(duration_s=1.0, until=lambda: True), "exactly one of a duration and a stop condition"),
    (dict(until=lambda: True), "needs a time-out"),
])
def test_a_phase_needs_one_stop_and_a_time_out(box, kwargs, message):
    model, data = box
    with pytest.raises(DesignError, match=message):
        run_phases(model, data, [Phase("odd", **kwargs)], "box timeline")
