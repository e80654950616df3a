"""The robust-window recommender: criterion, closed-form limits, infeasible sets, files."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from nailkit.cables import cable_catalogue
from nailkit.cli import main
from nailkit.errors import DesignError
from nailkit.geometry.design import design_from_dict, load_design, load_gripper
from nailkit.model.contact import contact_angle
from nailkit.model.recommend import RecommendSettings, cable_fits, recommend
from nailkit.model.recommend_files import design_toml_text, report_lines

PAPER_CABLES = tuple(cable_catalogue().values())  # the paper's 9 cables


@pytest.fixture(scope="module")
def rec140():
    return recommend(load_gripper("robotiq-2f140"), PAPER_CABLES)


def test_2f140_gets_a_small_nail_with_a_robust_window_for_every_cable(rec140):
    pick = rec140.choice
    assert pick is not None and pick.meets_all
    assert pick.nail_height_mm < 20.0 < 35.0  # far below the old sweep answer R_i = 35 mm
    for fit in pick.fits:
        assert fit.half_window_steps >= 1.0 and fit.slack_window_steps >= 5.0  # several stroke steps of slack
    # the least R_i on the grid above the closed-form limit of the 24 mm rope
    limit = float(np.max(rec140.window_radius_mm))
    assert limit <= pick.inner_radius_mm < limit + rec140.settings.inner_radius_step_mm
    smaller = [c for c in rec140.candidates if c.inner_radius_mm < pick.inner_radius_mm]
    assert smaller and not any(c.meets_all for c in smaller)


def test_the_set_point_keeps_the_angle_in_band_over_one_step_and_the_diameter_tolerance(rec140):
    s, step = rec140.settings, rec140.step_mm
    r_i = rec140.choice.inner_radius_mm
    low = math.degrees(math.asin(s.mu + s.sin_margin))
    for fit in rec140.choice.fits:
        d = fit.set_point_mm + np.array([-1, 1]) * s.stroke_steps * step
        d_c = fit.diameter_mm * (1 + np.array([-1, 1])[:, None] * s.diameter_tolerance)
        theta = np.degrees(contact_angle(d[None, :], r_i, d_c))
        assert np.all(theta >= low - 1e-9) and np.all(theta <= s.max_contact_angle_deg + 1e-9), fit.cable


def test_old_shipped_radius_has_no_robust_window_for_the_24mm_rope(rec140):
    fits = {f.cable: f for f in cable_fits(13.0, PAPER_CABLES, rec140.step_mm, rec140.max_stroke_mm, rec140.settings)}
    assert not fits["nylon-rope-24mm"].window_ok and fits["usb-6mm"].window_ok


def test_outer_radius_prints_without_support_and_passes_the_strength_check(rec140):
    pick = rec140.choice
    assert pick.outer_radius_mm >= math.sqrt(2) * pick.inner_radius_mm
    assert pick.safety_factor >= rec140.settings.min_safety_factor
    assert pick.tip_thickness_mm == pytest.approx(3 * 0.4)


@pytest.mark.parametrize("gripper", ["robotiq-2f85", "franka-hand"])
def test_other_grippers_get_an_answer(gripper):
    rec = recommend(load_gripper(gripper), PAPER_CABLES)
    assert rec.choice is not None or rec.why_none()
    design = rec.design("x")
    assert design.gripper.name == gripper and design.inner_radius_mm == rec.best.inner_radius_mm


def test_no_nail_fits_names_the_cables_and_the_constraints():
    settings = RecommendSettings(positioning_error_mm=20.0)
    rec = recommend(load_gripper("robotiq-2f85"), PAPER_CABLES, settings)
    assert rec.choice is None and rec.compromise is not None
    why = " ".join(rec.why_none())
    assert "no nail fits" in why and "nylon-rope-24mm" in why and "approach clearance" in why
    problems = rec.compromise.problems(settings)
    assert problems and all("approach clearance" in p or "robust window" in p for p in problems)
    assert rec.compromise.served == max(c.served for c in rec.candidates) < len(PAPER_CABLES)
    assert rec.as_dict()["found"] is False and rec.as_dict()["problems"]


def test_a_strength_minimum_no_nail_reaches_is_reported():
    rec = recommend(load_gripper("robotiq-2f140"), PAPER_CABLES[:2], RecommendSettings(min_safety_factor=1e4))
    assert rec.choice is None and "strength" in " ".join(rec.why_none())
    assert any(p.startswith("strength") for p in rec.compromise.problems(rec.settings))


def test_settings_and_gripper_need_their_figures():
    with pytest.raises(DesignError, match="diameter_tolerance"):
        RecommendSettings(diameter_tolerance=-0.1).validate()
    with pytest.raises(DesignError, match="mu"):
        RecommendSettings(mu=0.99).validate()
    blind = dataclasses.replace(load_gripper("robotiq-2f140"), stroke_resolution_mm=None)
    with pytest.raises(DesignError, match="position_counts or stroke_resolution_mm"):
        recommend(blind, PAPER_CABLES)


def test_resolution_comes_from_the_gripper_profile():
    assert load_gripper("robotiq-2f140").stroke_resolution_mm == pytest.approx(140 / 255)
    assert load_gripper("robotiq-2f85").stroke_resolution_mm == pytest.approx(85 / 255)
    coarse = dataclasses.replace(load_gripper("robotiq-2f140"), stroke_resolution_mm=2.0)
    assert (
        recommend(coarse, PAPER_CABLES).choice.inner_radius_mm
        > recommend(load_gripper("robotiq-2f140"), PAPER_CABLES).choice.inner_radius_mm
    )


def test_the_written_toml_is_a_valid_design_of_the_choice(rec140, tmp_path):
    table = rec140.toml_table(description="test")
    path = tmp_path / "x.toml"
    path.write_text(design_toml_text(table, ["a comment"]))
    design = load_design(path)
    assert design == design_from_dict("x", table) == rec140.design("x", description="test")
    assert design.inner_radius_mm == rec140.choice.inner_radius_mm and design.max_stroke_mm == rec140.max_stroke_mm


def test_report_names_every_cable_and_the_json_is_strict(rec140):
    text = "\n".join(report_lines(rec140, "x"))
    assert "recommended (x)" in text and all(c.name in text for c in PAPER_CABLES)
    json.dumps(rec140.as_dict(), allow_nan=False)


def test_shipped_default_is_the_recommendation(rec140):
    shipped = load_design("robotiq-2f140-default")
    pick = rec140.choice
    assert (shipped.inner_radius_mm, shipped.outer_radius_mm, shipped.tip_thickness_mm) == (
        pick.inner_radius_mm, pick.outer_radius_mm, pick.tip_thickness_mm)


def test_figure_is_written(rec140, tmp_path):
    from nailkit.model import figures

    paths = figures.plot_recommendation(rec140, marks=[figures.NailMark("old", 13.0, 1.6, 0.0)], strength=None,
                                        stem=tmp_path / "fig")
    assert [p.suffix for p in paths] == [".png", ".svg"] and paths[0].read_bytes()[:4] == b"\x89PNG"


def test_cli_bad_input_is_one_line_exit_2(tmp_path, capsys):
    for argv, needle in (
        (["--gripper", "nope", "--cables", "usb-4mm"], "known"),
        (["--gripper", "robotiq-2f140", "--cables", "usb-4mm,nope"], "known"),
        (["--gripper", "robotiq-2f140", "--cables", ","], "cables"),
        (["--gripper", "robotiq-2f140", "--cables", "usb-4mm", "--diameter-tolerance", "0.7"], "diameter_tolerance"),
    ):
        assert main(["recommend", *argv, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and needle in err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_cli_writes_design_set_figure_and_report(tmp_path, capsys):
    out = tmp_path / "rec"
    cables = ",".join(c.name for c in PAPER_CABLES)
    assert main(["recommend", "--gripper", "robotiq-2f140", "--cables", cables, "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "recommended (robotiq-2f140-recommended)" in text
    names = {p.name for p in out.iterdir()}
    assert {"robotiq-2f140-recommended.toml", "jaw_a.stl", "jaw_b.step", "manifest.json", "recommendation.png",
            "recommendation.svg", "recommendation.json", "recommendation.txt"} <= names
    assert load_design(out / "robotiq-2f140-recommended.toml").inner_radius_mm == 14.5
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["design"]["name"] == "robotiq-2f140-recommended"
    assert json.loads((out / "recommendation.json").read_text())["found"] is True
