"""Pickup off the table in real MuJoCo: nails (slack mode) and flat pads (closing-force search)."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from nailkit.sim.report import settable_line
from nailkit.errors import DesignError
from nailkit.model.contact import contact_angle
from nailkit.model.force import parallel_force_n, slack_force_n
from nailkit.sim import pickup
from nailkit.sim.cable import cable_mass_kg
from nailkit.cables import load_cable
from nailkit.model.contact import stroke_for_angle_mm
from nailkit.sim.pickup import PickupSettings, flat_force_search, run_pickup
from nailkit.units import mm_to_m, weight_n

RIGID = PickupSettings(cable_model="rigid", cable_length_mm=120.0, hold_s=0.5)


def _weight(cable, settings) -> float:
    return float(weight_n(cable_mass_kg(cable, mm_to_m(settings.cable_length_mm))))


def test_stroke_for_angle_inverts_the_model():
    for theta in (10.0, 45.0, 80.0):
        d = stroke_for_angle_mm(13.0, 6.0, theta)
        assert math.degrees(float(contact_angle(d, 13.0, 6.0))) == pytest.approx(theta, abs=1e-9)
    assert math.isnan(stroke_for_angle_mm(8.0, 16.0, 45.0))  # no slack window: D_c >= 2 R_i


def test_nails_lift_a_rigid_cable_and_hold_it_with_the_model_force(design):
    cable = load_cable("usb-6mm")
    result = run_pickup(design, cable, RIGID, "nails")
    assert result.success, result.reason
    assert result.lifted and result.held and abs(result.slip_mm) < 0.5
    assert result.carried_weight_n == pytest.approx(_weight(cable, RIGID), rel=1e-3)
    n_c = float(slack_force_n(result.grasp_stroke_mm, design.inner_radius_mm, cable.diameter_mm, _weight(cable, RIGID)))
    assert result.holding_normal_force_n == pytest.approx(n_c, rel=0.03)
    assert result.theta_sim_deg == pytest.approx(RIGID.grasp_theta_deg, abs=1.0)
    assert result.peak_normal_force_n >= result.holding_normal_force_n
    assert 0 < result.peak_penetration_mm < 1.0
    assert result.lifted_length_mm == pytest.approx(RIGID.cable_length_mm, rel=0.02)


def test_flat_pads_hold_above_n_p_and_drop_below_it(design):
    cable = load_cable("usb-6mm")
    n_p = float(parallel_force_n(_weight(cable, RIGID), RIGID.friction))
    holds = run_pickup(design, cable, RIGID, "flat", 2.0 * n_p)
    assert holds.success, holds.reason
    assert holds.holding_normal_force_n == pytest.approx(2.0 * n_p, rel=0.02)  # force control: squeeze = command
    drops = run_pickup(design, cable, RIGID, "flat", 0.5 * n_p)
    assert not drops.success and not drops.lifted
    assert "table" in drops.reason


@pytest.mark.slow
def test_flat_search_finds_n_p_and_nails_need_less(design):
    """The paper's claim at sin(theta) > mu: nails hold with less squeeze than flat pads' N_p."""
    cable = load_cable("usb-4mm")
    search = flat_force_search(design, cable, RIGID, rel_tolerance=0.06)
    assert math.isfinite(search.min_force_n)
    assert 0.97 <= search.ratio <= 1.15, [(r.closing_force_n, r.success) for r in search.tried]
    assert any(not r.success for r in search.tried) and any(r.success for r in search.tried)
    nails = run_pickup(design, cable, RIGID, "nails")
    assert nails.success
    mu, theta = RIGID.friction, math.radians(RIGID.grasp_theta_deg)
    assert nails.holding_normal_force_n == pytest.approx(search.n_p_n * mu / math.sin(theta), rel=0.05)
    assert nails.holding_normal_force_n < search.min_force_n
    # the physical result lies below what the gripper can set: reported against force_min_n
    gripper = design.gripper
    assert search.settable_min_n == gripper.force_min_n and search.min_force_n < gripper.force_min_n
    assert search.below_settable and search.squeeze_n == gripper.force_min_n
    assert search.squeeze_ratio == pytest.approx(gripper.force_min_n / search.n_p_n)
    line = settable_line(search)
    assert line.startswith(f"below the {gripper.display_name}'s smallest settable force {gripper.force_min_n:g} N: "
                           f"the gripper would squeeze with {gripper.force_min_n:g} N, ")
    report = search.to_dict()
    assert report["below_settable"] is True and report["squeeze_n"] == gripper.force_min_n


@pytest.mark.slow
def test_nails_pick_up_a_flexible_cable(design):
    cable = load_cable("usb-6mm")
    settings = PickupSettings(cable_model="flex", cable_length_mm=120.0, hold_s=0.5)
    result = run_pickup(design, cable, settings, "nails")
    assert result.success, result.reason
    assert result.cable_model == "flex"
    assert 0 < result.carried_weight_n <= 1.02 * _weight(cable, settings)
    assert result.holding_normal_force_n == pytest.approx(result.model_force_n, rel=0.1)
    assert result.real_time_factor > 0


def test_a_simulation_that_goes_nan_is_a_failed_pickup(design, tmp_path, monkeypatch):
    """Fault injection: the state turns NaN mid-run; the pickup must say so, not report forces."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT on a warning
    real_step = mujoco.mj_step

    def failing_step(model, data):
        real_step(model, data)
        if data.time > 0.5:
            data.qvel[:] = np.nan

    monkeypatch.setattr(pickup.mujoco, "mj_step", failing_step)
    result = run_pickup(design, load_cable("usb-6mm"), RIGID, "nails")
    assert not result.success
    assert "non-finite" in result.reason or "mjWARN" in result.reason
    assert result.to_dict()["slip_mm"] is None


def test_bad_pickup_inputs_name_the_parameter(design):
    cable = load_cable("usb-6mm")
    with pytest.raises(DesignError, match="closing_force_n"):
        run_pickup(design, cable, RIGID, "flat")
    with pytest.raises(DesignError, match="gripper"):
        run_pickup(design, cable, RIGID, "claws")
    with pytest.raises(DesignError, match="flex_damping_s"):
        run_pickup(design, cable, PickupSettings(flex_damping_s=-1.0))
    with pytest.raises(DesignError, match="closing_force_n.*flat pads only"):
        run_pickup(design, cable, RIGID, "nails", 5.0)
    with pytest.raises(DesignError, match=r"cable_length_mm = 1000000000.0: must lie in \(0, 1500\] mm"):
        PickupSettings(cable_length_mm=1e9).validate()
    with pytest.raises(DesignError, match="flex_segment_mm.*1000 flex vertices"):
        PickupSettings(cable_length_mm=1000.0, flex_segment_mm=0.5).validate()
    PickupSettings(
        cable_model="rigid", cable_length_mm=1000.0, flex_segment_mm=0.5
    ).validate()  # no flex: no vertex cap


def test_a_max_closing_speed_softens_the_closing_transient_of_the_nails(design):
    """Issue 4's note: the position-controlled close pushes far above the holding force; closing slowly pushes less."""
    cable = load_cable("usb-6mm")
    default = run_pickup(design, cable, RIGID, "nails")
    gentle_settings = dataclasses.replace(RIGID, close_s=2.5, max_closing_speed_mm_s=10.0)
    gentle = run_pickup(design, cable, gentle_settings, "nails")
    assert default.success and gentle.success, (default.reason, gentle.reason)
    assert gentle.stroke_mm == pytest.approx(default.stroke_mm, abs=0.05)  # it still reaches the grasp stroke
    assert gentle.holding_normal_force_n == pytest.approx(default.holding_normal_force_n, rel=0.03)
    assert gentle.peak_normal_force_n < 0.75 * default.peak_normal_force_n
    with pytest.raises(DesignError, match="max_closing_speed_mm_s"):
        dataclasses.replace(RIGID, max_closing_speed_mm_s=-1.0).validate()
