"""The grasp model (paper Eqs. 1-8), its tight mode and the nail strength estimate."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from nailkit.errors import DesignError
from nailkit.geometry.profile import Profile
from nailkit.model.contact import cable_center, contact_angle, contact_point
from nailkit.model.force import cable_weight_n, parallel_force_n, slack_force_n
from nailkit.model.grasp import crossover_stroke_mm, grasp_state
from nailkit.model.strength import envelope_stress, grasp_load_n, nail_stress, thickness_along_arc
from nailkit.model.tight import MAX_RELATIVE_COMPRESSION, TightModel, compression_mm, line_load_n_per_mm
from nailkit.units import GRAVITY

GOLDEN = json.loads((Path(__file__).parent / "data" / "model_golden.json").read_text())
RTOL = 1e-10

# a nail radius, a cable that fits (fraction of 2 R_i) and a stroke inside the slack window (fraction)
radius = st.floats(0.5, 200.0)
fit = st.floats(0.02, 0.98)
inside = st.floats(1e-6, 1.0)


def slack_point(r_i: float, fit_frac: float, d_frac: float) -> tuple[float, float, float]:
    d_c = 2 * r_i * fit_frac
    return min(d_c + (2 * r_i - d_c) * d_frac, 2 * r_i), r_i, d_c


# --- golden values -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "case", GOLDEN["cases"], ids=lambda c: f"{c['cable']}-R{c['inner_radius_mm']:g}-{c['mode']}-d{c['stroke_mm']:.4g}"
)
def test_grasp_state_reproduces_the_golden_cases(case):
    assert GOLDEN["gravity_m_s2"] == GRAVITY
    weight = cable_weight_n(
        linear_density_g_per_m=case["linear_density_g_per_m"], lifted_length_mm=case["lifted_length_mm"]
    )
    tight = None
    if case["mode"] == "tight":
        tight = TightModel(case["youngs_modulus_mpa"], case["poisson"], case["gripped_length_mm"], case["force_max_n"],
                           case["construction"], case.get("bore_mm"), case.get("packing_fraction"))
    state = grasp_state(
        case["stroke_mm"],
        case["inner_radius_mm"],
        case["cable_diameter_mm"],
        weight_n=weight,
        mu=case["mu"],
        tight=tight,
    )
    record = state.record()
    assert record["mode"] == case["mode"]
    if case["mode"] == "tight":
        assert record["tight_force_capped"] == case["tight_force_capped"]
        assert record["n_c_N"] == pytest.approx(case["n_c_N"], rel=1e-9)
        assert record["theta_deg"] is None and record["cable_center_mm"] is None
        return
    for key in ("theta_deg", "n_c_N", "n_p_N", "ratio_nail_to_parallel", "crossover_stroke_mm"):
        assert record[key] == pytest.approx(case[key], rel=RTOL), key
    for key in ("cable_center_mm", "contact_point_mm"):
        np.testing.assert_allclose(record[key], case[key], rtol=RTOL, atol=1e-12)


def test_golden_covers_both_modes_and_both_window_ends():
    modes = {c["mode"] for c in GOLDEN["cases"]}
    assert modes == {"slack", "tight"}
    assert any(c["stroke_mm"] == 2 * c["inner_radius_mm"] for c in GOLDEN["cases"])
    assert any(c["mode"] == "tight" and c["tight_force_capped"] for c in GOLDEN["cases"])
    assert any(c["mode"] == "tight" and not c["tight_force_capped"] for c in GOLDEN["cases"])


# --- the paper's identities ----------------------------------------------------------------------


@given(radius, fit, inside, st.floats(1e-3, 1e3))
def test_vertical_equilibrium_identity(r_i, fit_frac, d_frac, weight):
    d, r_i, d_c = slack_point(r_i, fit_frac, d_frac)
    state = grasp_state(d, r_i, d_c, weight_n=weight)
    assert state.mode == "slack"
    assert 2 * state.n_c_n * np.sin(state.theta_rad) == pytest.approx(weight, rel=1e-9)


@given(radius, fit, st.floats(1e-3, 1e3))
def test_half_weight_at_the_release_edge(r_i, fit_frac, weight):
    state = grasp_state(2 * r_i, r_i, 2 * r_i * fit_frac, weight_n=weight)
    assert state.mode == "slack"
    assert state.n_c_n == pytest.approx(weight / 2, rel=1e-12)
    assert state.theta_deg == pytest.approx(90.0)
    np.testing.assert_allclose(state.contact_point_mm, [r_i, -r_i], rtol=1e-12)


@given(radius, fit)
def test_force_strictly_decreasing_over_the_slack_window(r_i, fit_frac):
    d_c = 2 * r_i * fit_frac
    strokes = np.minimum(d_c + (2 * r_i - d_c) * np.linspace(1e-6, 1.0, 2001), 2 * r_i)
    force = grasp_state(strokes, r_i, d_c, weight_n=1.0).n_c_n
    assert np.all(np.isfinite(force))
    assert np.all(np.diff(force) < 0)


def test_divergence_at_the_cable_diameter():
    r_i, d_c, weight = 13.0, 6.0, 1.0
    at = grasp_state(d_c, r_i, d_c, weight_n=weight)
    assert at.mode == "slack" and bool(at.diverged)
    assert at.n_c_n == math.inf and at.record()["n_c_N"] is None and at.record()["diverged"] is True
    # just above D_c: finite, huge, and accurate (no cancellation): N_c ~ W (R_i - R_c) / (2 sqrt(eps (R_i - R_c)))
    strokes = d_c + np.array([1e-3, 1e-6, 1e-9, 1e-12])
    eps = strokes - d_c  # exact (Sterbenz): the offsets actually passed
    near = grasp_state(strokes, r_i, d_c, weight_n=weight)
    g = r_i - d_c / 2
    expected = weight * g / (2 * np.sqrt((eps / 2) * (2 * g - eps / 2)))
    np.testing.assert_allclose(near.n_c_n, expected, rtol=1e-9)
    assert not near.diverged.any() and np.all(np.diff(near.n_c_n) > 0)
    assert near.n_c_n[-1] > 1e5


@given(radius, fit, inside, st.integers(-12, 12))
def test_scale_invariance_exact(r_i, fit_frac, d_frac, n):
    """Scaling every length by 2**n (exact in floating point) leaves theta and N_c unchanged."""
    d, r_i, d_c = slack_point(r_i, fit_frac, d_frac)
    k = 2.0**n
    base = grasp_state(d, r_i, d_c, weight_n=1.0)
    scaled = grasp_state(k * d, k * r_i, k * d_c, weight_n=1.0)
    assert scaled.mode == base.mode
    assert scaled.theta_rad == pytest.approx(base.theta_rad, rel=1e-13, abs=1e-300)
    assert scaled.n_c_n == pytest.approx(base.n_c_n, rel=1e-13)
    np.testing.assert_allclose(scaled.contact_point_mm, k * base.contact_point_mm, rtol=1e-13)


@given(radius, fit, st.floats(1e-3, 1.0), st.floats(0.01, 100.0))
def test_scale_invariance_any_factor(r_i, fit_frac, d_frac, k):
    """Any factor: equal up to the rounding of the scaled inputs (the gap d - D_c is the sensitive part)."""
    d, r_i, d_c = slack_point(r_i, fit_frac, d_frac)
    base = grasp_state(d, r_i, d_c)
    scaled = grasp_state(k * d, k * r_i, k * d_c)
    assert scaled.theta_rad == pytest.approx(base.theta_rad, rel=1e-9)


def test_modes_switch_at_the_cable_diameter_and_twice_the_inner_radius():
    r_i, d_c = 13.0, 6.0
    strokes = np.array([0.1, np.nextafter(d_c, 0), d_c, 15.0, 2 * r_i, np.nextafter(2 * r_i, 99), 60.0])
    state = grasp_state(strokes, r_i, d_c, weight_n=1.0)
    assert state.mode.tolist() == ["tight", "tight", "slack", "slack", "slack", "release", "release"]
    assert np.isnan(state.theta_rad[[0, 1, 5, 6]]).all() and np.isfinite(state.theta_rad[2:5]).all()
    assert np.isnan(state.n_c_n[[0, 1, 5, 6]]).all()  # no tight model given: tight force undefined
    assert np.isnan(state.cable_center_mm[[0, 1, 5, 6]]).all()


def test_no_slack_window_when_the_cable_does_not_fit():
    strokes = np.array([5.0, 20.0, 29.9, 30.0, 40.0])
    state = grasp_state(strokes, 13.0, np.array([30.0]), weight_n=1.0)  # arrays may cross D_c >= 2 R_i
    assert state.mode.tolist() == ["tight", "tight", "tight", "release", "release"]
    assert np.isnan(state.crossover_stroke_mm).all()
    edge = grasp_state(np.array([26.0, 27.0]), np.array([13.0]), 26.0)
    assert edge.mode.tolist() == ["release", "release"]


def test_arrays_broadcast_over_every_argument():
    state = grasp_state(np.linspace(1, 30, 7)[:, None, None, None], np.array([10.0, 13.0])[:, None, None],
                        np.array([4.0, 6.0, 8.0])[:, None], mu=np.array([0.3, 0.5]), weight_n=1.0)
    assert state.shape == (7, 2, 3, 2)
    for name in ("mode", "theta_rad", "n_c_n", "n_p_n", "ratio", "crossover_stroke_mm", "diverged", "jaw_force_n"):
        assert getattr(state, name).shape == (7, 2, 3, 2), name
    assert state.cable_center_mm.shape == state.contact_point_mm.shape == (7, 2, 3, 2, 2)


# --- geometry cross-checks -----------------------------------------------------------------------


@given(radius, fit, st.floats(0.01, 1.0))
def test_agrees_with_the_raw_closed_forms(r_i, fit_frac, d_frac):
    d, r_i, d_c = slack_point(r_i, fit_frac, d_frac)
    state = grasp_state(d, r_i, d_c, weight_n=2.0, mu=0.4)
    np.testing.assert_allclose(state.cable_center_mm, cable_center(d, r_i, d_c), rtol=1e-7, atol=1e-9 * r_i)
    np.testing.assert_allclose(state.contact_point_mm, contact_point(d, r_i, d_c), rtol=1e-7, atol=1e-9 * r_i)
    assert state.theta_rad == pytest.approx(contact_angle(d, r_i, d_c), rel=1e-6, abs=1e-9)
    assert state.n_c_n == pytest.approx(slack_force_n(d, r_i, d_c, 2.0), rel=1e-6)
    assert state.n_p_n == pytest.approx(parallel_force_n(2.0, 0.4))


@given(radius, fit, inside)
def test_contact_geometry_is_an_internal_tangency_on_the_profile_arc(r_i, fit_frac, d_frac):
    d, r_i, d_c = slack_point(r_i, fit_frac, d_frac)
    state = grasp_state(d, r_i, d_c)
    centre, point = state.cable_center_mm, state.contact_point_mm
    arc_centre = np.array([r_i, 0.0])
    assert np.linalg.norm(centre - arc_centre) == pytest.approx(r_i - d_c / 2, rel=1e-9, abs=1e-9 * r_i)
    assert np.linalg.norm(point - centre) == pytest.approx(d_c / 2, rel=1e-9, abs=1e-9 * r_i)
    profile_point = Profile(r_i, 3 * r_i, 0.1 * r_i).inner_arc(np.array([math.pi + float(state.theta_rad)]))[0]
    np.testing.assert_allclose(point, profile_point, atol=1e-7 * r_i)  # arcsin near 90 deg: ~sqrt(eps)
    assert centre[0] == pytest.approx(d / 2) and centre[1] <= 0


@given(radius, fit, st.floats(0.01, 0.99))
def test_crossover_stroke_is_where_sin_theta_equals_mu_and_the_ratio_crosses_1(r_i, fit_frac, mu):
    d_c = 2 * r_i * fit_frac
    d_star = float(crossover_stroke_mm(r_i, d_c, mu))
    assert d_c < d_star < 2 * r_i
    at = grasp_state(d_star, r_i, d_c, mu=mu)
    assert float(at.sin_theta) == pytest.approx(mu, rel=1e-6)
    below = grasp_state(d_c + 0.5 * (d_star - d_c), r_i, d_c, mu=mu)
    above = grasp_state(d_star + 0.5 * (2 * r_i - d_star), r_i, d_c, mu=mu)
    assert below.ratio > 1 > above.ratio


def test_no_crossover_when_friction_is_high():
    assert np.isnan(crossover_stroke_mm(13.0, 6.0, [1.0, 1.2, 1.5])).all()
    assert grasp_state(20.0, 13.0, 6.0, mu=1.2).ratio > 1


def test_grasp_record_is_strict_json_with_every_key():
    record = grasp_state(3.0, 13.0, 6.0, weight_n=1.0).record()
    json.dumps(record, allow_nan=False)
    assert record["mode"] == "tight" and record["theta_deg"] is None and record["n_p_N"] == pytest.approx(1.0)
    for key in ("mode", "theta_deg", "cable_center_mm", "contact_point_mm", "n_c_N", "n_p_N",
                "ratio_nail_to_parallel", "crossover_stroke_mm"):
        assert key in record


def test_ratio_without_a_weight():
    state = grasp_state(20.0, 13.0, 6.0, mu=0.5)
    assert np.isnan(state.n_c_n) and np.isnan(state.n_p_n)
    assert state.ratio == pytest.approx(0.5 / float(state.sin_theta))


# --- bad input -----------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
@pytest.mark.parametrize("parameter", ["stroke_mm", "inner_radius_mm", "cable_diameter_mm", "weight_n"])
def test_bad_sizes_name_the_parameter(parameter, bad):
    args = dict(stroke_mm=20.0, inner_radius_mm=13.0, cable_diameter_mm=6.0, weight_n=1.0)
    args[parameter] = bad
    with pytest.raises(DesignError) as info:
        grasp_state(args["stroke_mm"], args["inner_radius_mm"], args["cable_diameter_mm"], weight_n=args["weight_n"])
    assert info.value.parameter == parameter and "> 0" in str(info.value)


def test_bad_sizes_in_arrays_raise_too():
    with pytest.raises(DesignError, match="stroke_mm = -2.0"):
        grasp_state(np.array([1.0, -2.0, 3.0]), 13.0, 6.0)


@pytest.mark.parametrize("d_c", [26.0, 30.0])
def test_cable_that_does_not_fit_is_an_error_for_a_scalar_call(d_c):
    with pytest.raises(DesignError) as info:
        grasp_state(20.0, 13.0, d_c)
    assert info.value.parameter == "cable_diameter_mm" and "2*inner_radius_mm = 26" in str(info.value)
    with pytest.raises(DesignError):
        crossover_stroke_mm(13.0, d_c, 0.5)


@pytest.mark.parametrize("mu", [0.0, -0.1, 1.5000001, 2.0, math.nan])
def test_friction_outside_0_to_1_5_names_mu(mu):
    with pytest.raises(DesignError) as info:
        grasp_state(20.0, 13.0, 6.0, mu=mu)
    assert info.value.parameter == "mu" and "(0, 1.5]" in str(info.value)


def test_friction_limits_are_inclusive_at_1_5():
    assert grasp_state(20.0, 13.0, 6.0, mu=1.5).mode == "slack"


def test_cable_weight_from_density_or_mass_and_not_both():
    assert cable_weight_n(linear_density_g_per_m=38.0, lifted_length_mm=300.0) == pytest.approx(0.0114 * GRAVITY)
    assert cable_weight_n(mass_g=11.4) == pytest.approx(0.0114 * GRAVITY)
    with pytest.raises(DesignError, match="lifted_length_mm"):
        cable_weight_n(linear_density_g_per_m=38.0)
    with pytest.raises(DesignError, match="mass_g"):
        cable_weight_n(mass_g=-1.0)
    with pytest.raises(DesignError, match="not both"):
        cable_weight_n(mass_g=1.0, linear_density_g_per_m=2.0)


# --- tight mode ------------------------------------------------------------------------------------


@given(st.floats(0.5, 50.0), st.floats(1e-4, 0.999), st.floats(0.1, 5000.0), st.floats(0.0, 0.49))
def test_hertz_inverse_round_trip(d_c, frac, e_mod, nu):
    delta = frac * MAX_RELATIVE_COMPRESSION * d_c
    load = line_load_n_per_mm(delta, d_c, e_mod, nu)
    assert load > 0
    assert compression_mm(load, d_c, e_mod, nu) == pytest.approx(delta, rel=1e-9)


def test_squeeze_force_grows_with_compression_and_is_capped():
    model = TightModel(youngs_modulus_mpa=40.0, poisson=0.4, gripped_length_mm=26.0, force_max_n=125.0)
    strokes = np.linspace(0.5, 6.0, 200)
    force, capped = model.squeeze_force_n(strokes, 6.0)
    assert force[-1] == 0 and not capped[-1]
    assert np.all(np.diff(force) <= 0) and np.all(force <= 125.0)
    assert capped[0] and force[0] == 125.0 and (force[capped] == 125.0).all()
    beyond, beyond_capped = model.squeeze_force_n(1.0, 6.0)  # past the model's range: the gripper limit
    assert beyond == 125.0 and beyond_capped
    loose, loose_capped = model.squeeze_force_n(7.0, 6.0)
    assert np.isnan(loose) and not loose_capped


def test_tight_force_scales_with_modulus_and_length_below_the_cap():
    soft = TightModel(10.0, 0.4, 20.0, 1e6).squeeze_force_n(5.9, 6.0)[0]
    assert TightModel(20.0, 0.4, 20.0, 1e6).squeeze_force_n(5.9, 6.0)[0] == pytest.approx(2 * soft)
    assert TightModel(10.0, 0.4, 40.0, 1e6).squeeze_force_n(5.9, 6.0)[0] == pytest.approx(2 * soft)


def test_grasp_state_uses_the_tight_model():
    model = TightModel(40.0, 0.4, 26.0, 125.0)
    state = grasp_state(np.array([5.99, 3.0, 20.0]), 13.0, 6.0, weight_n=1.0, tight=model)
    assert state.mode.tolist() == ["tight", "tight", "slack"]
    assert 0 < state.n_c_n[0] < 125.0 and state.n_c_n[1] == 125.0
    assert state.tight_capped.tolist() == [False, True, False]
    assert state.ratio[1] == pytest.approx(125.0 / state.n_p_n[1])


@pytest.mark.parametrize(
    "field,value",
    [("youngs_modulus_mpa", 0.0), ("gripped_length_mm", -1.0), ("force_max_n", math.inf), ("poisson", 0.5)],
)
def test_tight_model_validation(field, value):
    args = dict(youngs_modulus_mpa=40.0, poisson=0.4, gripped_length_mm=26.0, force_max_n=125.0)
    args[field] = value
    with pytest.raises(DesignError) as info:
        TightModel(**args)
    assert info.value.parameter == field


# --- strength ------------------------------------------------------------------------------------


PROFILE = Profile(13.0, 30.0, 1.6)


def test_thickness_along_arc_runs_from_root_to_tip():
    phi, thickness = thickness_along_arc(PROFILE, 1.0)
    assert phi[0] == 0 and phi[-1] == 90
    assert thickness[-1] == pytest.approx(1.6)
    assert np.all(np.diff(thickness) < 0)


def test_root_stress_matches_hand_formulas():
    h, w, f = PROFILE.root_depth_mm, 8.0, 100.0
    stress = nail_stress(PROFILE, w, np.array([math.pi / 2, 0.0]), f)
    # tip load (vertical): moment f R_i about the root centroid, no axial part
    assert stress.root_stress_mpa[0] == pytest.approx(6 * f * 13.0 / (w * h**2))
    # load at O (horizontal): moment f h / 2 plus the axial f / (w h)
    assert stress.root_stress_mpa[1] == pytest.approx(6 * f * (h / 2) / (w * h**2) + f / (w * h))
    assert np.all(stress.max_stress_mpa >= stress.root_stress_mpa)
    assert stress.safety_factor(45.0)[1] == pytest.approx(45.0 / stress.max_stress_mpa[1])


def test_tip_loads_stress_the_thin_arc_more_than_the_root():
    stress = nail_stress(PROFILE, 8.0, math.pi / 2, 100.0)
    assert stress.max_stress_mpa > stress.root_stress_mpa and 0 < stress.critical_arc_deg < 90


def test_stress_is_linear_in_force_and_thicker_nails_are_safer():
    one = nail_stress(PROFILE, 8.0, 0.7, 10.0).max_stress_mpa
    assert nail_stress(PROFILE, 8.0, 0.7, 30.0).max_stress_mpa == pytest.approx(3 * one)
    thick = nail_stress(Profile(13.0, 30.0, 3.0), 8.0, 0.7, 10.0).max_stress_mpa
    assert thick < one


def test_envelope_stress_covers_the_root_stress_and_grows_with_force():
    assert grasp_load_n(0.0, 1.0, 125.0) == pytest.approx(125.0)
    assert grasp_load_n(math.pi / 2, 1.0, 125.0) == pytest.approx(0.5)
    envelope = envelope_stress(PROFILE, 8.0, 1.0, 125.0)
    worst_root = nail_stress(PROFILE, 8.0, 0.0, 125.0).max_stress_mpa
    assert envelope.max_stress_mpa >= worst_root
    assert envelope_stress(PROFILE, 8.0, 1.0, 250.0).max_stress_mpa > envelope.max_stress_mpa
