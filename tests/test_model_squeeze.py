"""Tight-mode squeeze estimates per cable construction, against hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from nailkit.cables import CableType, load_cable
from nailkit.errors import DesignError
from nailkit.model.point import ForceQuery, force_report
from nailkit.model.tight import CLOSE_PACKING, TightModel

SPAN = 26.0  # the 2F-140 sets' gripped length, 3 * 8 + 2 * 1 mm


def hose_force(d_o, d_i, e_eff, delta, length=SPAN):
    """By hand: Roark's ring, E_w from the solid-section bending modulus, I = t^3/12, R = mean radius."""
    e_wall = e_eff * d_o**4 / (d_o**4 - d_i**4)
    t, r_m = (d_o - d_i) / 2, (d_o + d_i) / 4
    return delta * e_wall * t**3 / 12 / (0.1488 * r_m**3) * length


def test_hollow_hose_matches_the_ring_formula_and_the_issue_estimate():
    model = TightModel.for_cable(load_cable("pvc-hose-14mm"), SPAN, 125.0)
    squeeze = model.squeeze(13.0, 14.0)
    # 8 MPa * 14^4 / (14^4 - 10^4) = 10.815 MPa; t = 2, I = 0.6667; R_m = 6: P = 0.2243 N/mm; F = 5.83 N
    assert float(squeeze.force_n) == pytest.approx(5.833, rel=1e-3)
    assert float(squeeze.force_n) == pytest.approx(6.0, rel=0.10)  # the issue's "about 6 N"
    assert squeeze.within_validity and not squeeze.capped
    wide = TightModel.for_cable(load_cable("pvc-hose-20mm"), SPAN, 125.0)
    assert float(wide.squeeze(19.0, 20.0).force_n) == pytest.approx(hose_force(20.0, 15.0, 12.0, 1.0), rel=1e-9)
    assert hose_force(20.0, 15.0, 12.0, 1.0) == pytest.approx(5.96, rel=0.01)


def test_hollow_hose_is_linear_then_flagged_then_capped_when_the_bore_closes():
    model = TightModel.for_cable(load_cable("pvc-hose-14mm"), SPAN, 125.0)
    strokes = np.array([13.5, 13.0, 12.0, 11.0, 5.0, 3.9])
    squeeze = model.squeeze(strokes, 14.0)
    assert squeeze.force_n[1] == pytest.approx(2 * squeeze.force_n[0]) and squeeze.force_n[2] == pytest.approx(
        4 * squeeze.force_n[0]
    )
    # validity: delta <= 10 % of the mean diameter 12 mm
    assert squeeze.within_validity.tolist() == [True, True, False, False, False, False]
    assert squeeze.capped.tolist() == [False, False, False, False, False, True]  # delta 10.1 > bore 10: walls meet
    assert squeeze.force_n[-1] == 125.0


def test_solid_hertz_on_the_hose_overestimates_the_ring_by_an_order_of_magnitude():
    hose = load_cable("pvc-hose-14mm")
    solid = TightModel(hose.youngs_modulus_mpa, hose.poisson, SPAN, 1e6)  # the old model: a solid cylinder
    hertz = float(solid.squeeze(13.0, 14.0).force_n)
    assert 70 < hertz < 110  # the issue's "about 90 N"
    assert hertz > 10 * float(TightModel.for_cable(hose, SPAN, 1e6).squeeze(13.0, 14.0).force_n)


def test_braided_rope_follows_the_elastic_foundation_estimate_and_caps_when_packed():
    rope = load_cable("nylon-rope-14mm")
    model = TightModel.for_cable(rope, SPAN, 125.0)
    # (2/3) E delta^1.5 / sqrt(R) = (2/3) 3 / sqrt(7) = 0.7559 N/mm, times 26 mm
    assert float(model.squeeze(13.0, 14.0).force_n) == pytest.approx(2 / math.sqrt(7) * SPAN, rel=1e-9)
    small, double = (float(model.squeeze(14.0 - delta, 14.0).force_n) for delta in (0.5, 1.0))
    assert double / small == pytest.approx(2**1.5)
    packed = 14.0 * (1 - 0.65 / CLOSE_PACKING)  # about 3.97 mm
    inside, beyond = (
        TightModel.for_cable(rope, SPAN, 1e6)
        .squeeze(np.array([14.0 - 0.99 * packed, 14.0 - 1.01 * packed]), 14.0)
        .capped
    )
    assert not inside and beyond


def test_solid_hertz_validity_ends_at_a_contact_width_of_0_3_r():
    model = TightModel.for_cable(load_cable("usb-6mm"), SPAN, 1e6)
    squeeze = model.squeeze(np.array([5.9, 5.7, 5.3]), 6.0)  # about 2, 5 and 12 % compression
    assert squeeze.within_validity.tolist() == [True, True, False]
    assert not squeeze.capped.any()


@pytest.mark.parametrize(
    "construction,field,value",
    [("hollow", "bore_mm", None), ("braided", "packing_fraction", 0.95), ("woven", "construction", "woven")],
)
def test_construction_needs_its_figures(construction, field, value):
    kwargs = {"bore_mm": 10.0, "packing_fraction": 0.6, field: value, "construction": construction}
    with pytest.raises(DesignError) as info:
        TightModel(8.0, 0.45, SPAN, 125.0, **kwargs)
    assert info.value.parameter == field


def test_catalogue_cables_need_their_construction_figures():
    base = load_cable("pvc-hose-14mm")
    with pytest.raises(DesignError, match="bore_mm"):
        CableType(**{**base.__dict__, "bore_mm": 20.0}).validate()  # wider than the hose
    with pytest.raises(DesignError, match="packing_fraction"):
        CableType(**{**base.__dict__, "construction": "braided"}).validate()


def test_force_report_names_the_model_and_says_estimate_and_capped():
    from nailkit.geometry.design import default_design

    design = default_design()
    report = force_report(ForceQuery(stroke_mm=13.0, design=design, cable=load_cable("pvc-hose-14mm")))
    assert report["squeeze"]["construction"] == "hollow" and report["squeeze"]["estimate"] is True
    assert "ring" in report["squeeze"]["model"] and not report["squeeze"]["capped_by_gripper"]
    assert any("estimate" in note for note in report["notes"])
    capped = force_report(ForceQuery(stroke_mm=2.0, design=design, cable=load_cable("usb-6mm")))
    assert capped["squeeze"]["capped_by_gripper"] and capped["n_c_N"] == design.gripper.force_max_n
    assert any("capped at the gripper's force limit" in note for note in capped["notes"])
    slack = force_report(ForceQuery(stroke_mm=20.0, design=design, cable=load_cable("usb-6mm")))
    assert slack["squeeze"] is None


@pytest.mark.parametrize("name", ["usb-6mm", "pvc-hose-14mm", "nylon-rope-14mm"])
def test_compression_for_a_force_inverts_the_squeeze(name):
    cable = load_cable(name)
    model = TightModel.for_cable(cable, SPAN, 1e6)
    for force in (2.0, 10.0, 40.0):
        delta = float(model.compression_for_force_mm(force, cable.diameter_mm))
        assert float(model.squeeze(cable.diameter_mm - delta, cable.diameter_mm).force_n) == pytest.approx(
            force, rel=1e-9
        )
