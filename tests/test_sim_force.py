"""Force validation in real MuJoCo: the fixture's geometry, N_c(d) and theta against the model."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nailkit.errors import DesignError
from nailkit.geometry.design import design_names, load_design
from nailkit.geometry.layout import jaw_slots
from nailkit.model.contact import contact_angle
from nailkit.sim.force_validation import (
    BANDS,
    THETA_TOLERANCE_DEG,
    ValidationSettings,
    band_of,
    cable_for_diameter,
    slack_strokes_mm,
    validate_force,
)
from nailkit.sim.gripper import fixture_spec, jaw_geom_ids
from nailkit.model.contact import stroke_for_angle_mm

ISSUE_ROW_KEYS = {"stroke_mm", "theta_model_deg", "theta_sim_deg", "n_model_N", "n_sim_a_N", "n_sim_b_N", "rel_err"}
ACCEPTANCE_THETAS_DEG = (12.3, 17.8, 21.7, 38.9, 61.4, 79.2, 86.6)
"""Model contact angles probed per (design, cable): both tolerance bands, off the 0.4 deg facet grid."""


def _inner_face_corners_mm(model: mujoco.MjModel, data: mujoco.MjData, geom: int) -> np.ndarray:
    """World corners (4, 3) of a nail box's contact face (its local -z face), mm."""
    half = model.geom_size[geom]
    local = np.array([[sx * half[0], sy * half[1], -half[2]] for sx in (-1, 1) for sy in (-1, 1)])
    return 1e3 * (data.geom_xpos[geom] + local @ data.geom_xmat[geom].reshape(3, 3).T)


@pytest.mark.parametrize("stroke_mm", [9.0, 20.0])
def test_fixture_nails_lie_on_the_inner_arcs_in_the_world_frame(shipped_design, stroke_mm):
    """Profile (x, y, z) -> world (x, z, y): contact faces are chords of the arc about (R_i, 0) / (d - R_i, 0)."""
    design = shipped_design
    model = fixture_spec(design, stroke_mm).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert model.body("hand/jaw_a/jaw").pos[0] == 0.0
    assert model.body("hand/jaw_b/jaw").pos[0] == pytest.approx(stroke_mm / 1000)
    r_i, span = design.inner_radius_mm, design.span_mm
    for jaw, centre_x in (("A", r_i), ("B", stroke_mm - r_i)):
        nails = [g for g in jaw_geom_ids(model)[jaw] if model.geom(g).name.split("/")[-1].startswith("nail")]
        corners = np.concatenate([_inner_face_corners_mm(model, data, g) for g in nails])
        radius = np.hypot(corners[:, 0] - centre_x, corners[:, 2])
        np.testing.assert_allclose(radius, r_i, atol=1e-6)
        assert corners[:, 2].max() == pytest.approx(0.0, abs=1e-9)  # O at height 0
        assert corners[:, 2].min() == pytest.approx(-r_i, abs=1e-6)  # the tip's inner point
        plane_x = 0.0 if jaw == "A" else stroke_mm
        assert np.abs(corners[:, 0] - plane_x).min() < 1e-9  # tangent to the jaw plane at O
        slabs = {
            (round(s.z0_mm - span / 2, 6), round(s.z1_mm - span / 2, 6))
            for s in jaw_slots(design.width_mm, design.clearance_mm, jaw)
        }
        found = {(round(lo, 6), round(hi, 6)) for lo, hi in zip(corners[::4, 1], corners[3::4, 1])}
        assert {tuple(sorted(f)) for f in found} == slabs  # cable axis along y, span centred on y = 0


def _acceptance_cases():
    for name in design_names():
        design = load_design(name)
        for diameter in (4.0, 6.0, 14.0):
            if diameter < 2 * design.inner_radius_mm:
                yield pytest.param(name, diameter, id=f"{name}-D{diameter:g}")


@pytest.mark.parametrize("design_name, diameter_mm", list(_acceptance_cases()))
def test_rigid_frictionless_cable_meets_the_issue_tolerances(design_name, diameter_mm):
    design = load_design(design_name)
    strokes = [stroke_for_angle_mm(design.inner_radius_mm, diameter_mm, t) for t in ACCEPTANCE_THETAS_DEG]
    result = validate_force(design, cable_for_diameter(diameter_mm), strokes_mm=strokes)
    for row in result.rows:
        assert row.ok, row.reason
        tolerance = 0.01 if row.theta_model_deg >= 20 else 0.03
        assert abs(row.rel_err_a) <= tolerance and abs(row.rel_err_b) <= tolerance, row
        assert abs(row.theta_err_deg) <= THETA_TOLERANCE_DEG, row
        assert row.within_tolerance is True
        assert row.vertical_sum_N == pytest.approx(row.weight_N, rel=1e-4)  # statics: the jaws carry the weight
        assert row.penetration_mm < 1e-3


def test_rows_carry_the_issue_fields_and_json_is_clean(design):
    result = validate_force(design, cable_for_diameter(6.0), count=2)
    data = result.to_dict()
    assert {"settings", "rows", "summary"} <= set(data)
    assert data["settings"]["cable_model"] == "rigid" and data["settings"]["condim"] == 1
    assert data["settings"]["facet_angle_deg"] == design.facet_angle_deg
    for row in data["rows"]:
        assert ISSUE_ROW_KEYS <= set(row)
        assert row["n_model_N"] > 0 and row["n_sim_a_N"] > 0 and row["n_sim_b_N"] > 0
    theta = np.degrees(contact_angle(np.array([r["stroke_mm"] for r in data["rows"]]), design.inner_radius_mm, 6.0))
    np.testing.assert_allclose([r["theta_model_deg"] for r in data["rows"]], theta)


def test_unstable_simulation_is_a_failed_row_with_the_warning(design, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes MUJOCO_LOG.TXT into the working directory on a warning
    result = validate_force(design, cable_for_diameter(6.0), count=2, settings=ValidationSettings(drag_per_s=1e6))
    for row in result.rows:
        assert not row.ok and row.within_tolerance is False
        assert "mjWARN" in row.reason or "non-finite" in row.reason
        assert math.isnan(row.n_sim_a_N) and math.isnan(row.rel_err)
    assert result.to_dict()["summary"]["failed"] == [r.stroke_mm for r in result.rows]
    assert result.to_dict()["rows"][0]["rel_err"] is None  # NaN becomes JSON null


def test_a_cable_that_does_not_settle_is_a_failed_row(design):
    result = validate_force(design, cable_for_diameter(6.0), count=1, settings=ValidationSettings(settle_max_s=0.005))
    assert not result.rows[0].ok and "not at rest" in result.rows[0].reason


def test_friction_keeps_statics_but_not_the_model_split():
    """With friction the rest state depends on the history; the jaws still carry the weight.

    On the compact set (R_i 13 mm): on the default (R_i 14.5 mm) the frictional contact of the
    6 mm cable at the 11.75 mm stroke chatters (x speed 1.8 mm/s after 1 s, never at rest).
    """
    design = load_design("robotiq-2f140-compact")
    result = validate_force(design, cable_for_diameter(6.0), count=3, settings=ValidationSettings(friction=0.5))
    for row in result.rows:
        assert row.ok, row.reason
        assert row.vertical_sum_N == pytest.approx(row.weight_N, rel=1e-3)
        assert abs(row.rel_err) < 0.5


def test_flex_cable_runs_and_stays_close_for_a_short_stiff_cable(design):
    settings = ValidationSettings(cable_model="flex", cable_length_mm=60.0, settle_max_s=2.0)
    result = validate_force(design, cable_for_diameter(6.0), count=2, settings=settings)
    for row in result.rows:
        assert row.ok, row.reason
        assert abs(row.rel_err) < 0.05
        assert row.vertical_sum_N == pytest.approx(row.weight_N, rel=2e-2)


def test_strokes_bands_and_cable_lookup():
    strokes = slack_strokes_mm(13.0, 6.0, 4)
    assert strokes[0] > 6.0 and strokes[-1] < 26.0 and np.all(np.diff(strokes) > 0)
    assert [band_of(t)[1] for t in (5.0, 10.0, 19.9, 20.0, 80.0)] == [None, 0.03, 0.03, 0.01, 0.01]
    assert {b[0] for b in BANDS} == {"theta>=20", "10<=theta<20", "theta<10"}
    assert cable_for_diameter(6.0).name == "usb-6mm"
    scaled = cable_for_diameter(5.0)
    assert scaled.diameter_mm == 5.0 and scaled.linear_density_g_per_m == pytest.approx(
        cable_for_diameter(4.0).linear_density_g_per_m * (5 / 4) ** 2
    )


def test_bad_inputs_name_the_parameter(design):
    with pytest.raises(DesignError, match="cable_diameter_mm"):
        validate_force(design, cable_for_diameter(2 * design.inner_radius_mm), count=1)
    with pytest.raises(DesignError, match="friction"):
        validate_force(design, cable_for_diameter(6.0), count=1, settings=ValidationSettings(friction=-1))
    with pytest.raises(DesignError, match="stroke_mm"):
        fixture_spec(design, -1.0)
    with pytest.raises(DesignError, match=r"cable_length_mm.*\(0, 1500\] mm"):
        ValidationSettings(cable_length_mm=2000.0).validate()
    with pytest.raises(DesignError, match="flex_segment_mm.*flex vertices"):
        ValidationSettings(cable_model="flex", flex_segment_mm=1e-6).validate()
