"""Sweeps: closed-form maps against the grid model, the design margin and recommendation, outputs."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from nailkit.errors import DesignError
from nailkit.files import json_safe
from nailkit.geometry.design import default_design
from nailkit.model import sweep
from nailkit.model.grasp import grasp_state
from nailkit.model.study import GRID_HEADER, SweepConfig, run_sweep
from nailkit.cables import load_cable

STROKES = sweep.StrokeRange(0.0, 130.0)


def window_from_grid(r_i, d_c, mu, strokes, step=1e-3):
    """Advantage-window width measured on a fine stroke grid of the model itself."""
    d = np.arange(max(strokes.min_mm, step), strokes.max_mm + step / 2, step)
    state = grasp_state(d, np.array([r_i]), d_c, mu=mu)
    return step * np.count_nonzero((state.mode_code == 1) & (state.ratio < 1))


@pytest.mark.parametrize("r_i,d_c,mu", [(13.0, 6.0, 0.5), (13.0, 24.0, 0.7), (40.0, 4.0, 0.3), (70.0, 20.0, 0.5)])
def test_advantage_window_matches_the_model_on_a_grid(r_i, d_c, mu):
    width = float(sweep.advantage_window_width_mm(r_i, d_c, mu, STROKES))
    assert width == pytest.approx(window_from_grid(r_i, d_c, mu, STROKES), abs=2e-3)
    if 2 * r_i <= STROKES.max_mm:
        assert width == pytest.approx((2 * r_i - d_c) * math.sqrt(1 - mu**2))


def test_slack_window_width_and_approach_clearance_follow_the_stroke_range():
    widths = sweep.slack_window_width_mm(13.0, np.array([4.0, 25.0, 26.0, 30.0]), STROKES)
    np.testing.assert_allclose(widths, [22.0, 1.0, 0.0, 0.0])
    assert sweep.slack_window_width_mm(80.0, 20.0, STROKES) == pytest.approx(110.0)  # capped by the stroke
    assert sweep.slack_window_width_mm(13.0, 4.0, sweep.StrokeRange(10.0, 20.0)) == pytest.approx(10.0)
    assert sweep.approach_clearance_mm(13.0, 24.0, STROKES) == pytest.approx(130.0 - 26.0 - 24.0)


def test_best_ratio_is_taken_at_the_set_point_margin():
    ratio = float(sweep.best_ratio(13.0, np.array([6.0]), 0.5, STROKES, 1.0)[0])
    assert ratio == pytest.approx(grasp_state(25.0, 13.0, 6.0, mu=0.5).ratio)
    assert sweep.best_ratio(13.0, np.array([6.0]), 0.5, STROKES, 0.0) == pytest.approx(0.5)
    assert np.isnan(sweep.best_ratio(13.0, np.array([25.5, 27.0]), 0.5, STROKES, 1.0)).all()
    grid = grasp_state(np.linspace(6.0, 25.0, 20001), 13.0, 6.0, mu=0.5).ratio
    assert ratio == pytest.approx(np.nanmin(grid), rel=1e-9)


def test_crossover_map_masks_strokes_out_of_range():
    values = sweep.crossover_map_mm(60.0, np.array([4.0]), np.array([0.3, 0.9]), sweep.StrokeRange(0.0, 40.0))
    assert 0 < values[0] < 40 and np.isnan(values[1])  # d* = 9.3 and 69.4 mm
    inside = sweep.crossover_map_mm(13.0, np.array([6.0]), 0.5, STROKES)
    assert 6.0 < float(inside[0]) < 26.0


def test_sweep_recommends_what_nailkit_recommend_gives(tmp_path):
    from nailkit.model.recommend import recommend

    config = small_config()
    result = run_sweep(config, tmp_path / "out")
    direct = recommend(config.design.gripper, config.cables, config.criterion, config.design.material.name)
    assert result.recommendation.best.inner_radius_mm == direct.best.inner_radius_mm
    assert config.criterion.mu == max(config.mus)
    assert result.report["recommendation"]["recommendation"]["inner_radius_mm"] == direct.best.inner_radius_mm
    assert result.design_margin_steps == pytest.approx(result.report["design_margin_steps"])


def test_strength_map_skips_nails_that_do_not_fit_and_deeper_roots_are_safer():
    smap = sweep.strength_map(13.0, [14.0, 20.0, 30.0], [0.8, 1.6], width_mm=8.0, weight_n=1.0, force_max_n=125.0,
                              yield_strength_mpa=45.0)
    assert np.isfinite(smap.safety_factor[0, 0]) and np.isnan(smap.safety_factor[0, 1])  # 14 <= 13 + 1.6
    assert np.all(np.diff(smap.root_depth_mm[1:], axis=0) > 0) and np.all(np.diff(smap.safety_factor[1:], axis=1) > 0)


def test_inclusive_range_keeps_both_ends_and_rejects_reversed_bounds():
    np.testing.assert_allclose(sweep.inclusive_range(4.0, 6.0, 0.5), [4.0, 4.5, 5.0, 5.5, 6.0])
    np.testing.assert_allclose(sweep.inclusive_range(0.1, 0.3, 0.1), [0.1, 0.2, 0.3])
    with pytest.raises(DesignError):
        sweep.inclusive_range(6.0, 4.0, 1.0)
    with pytest.raises(DesignError):
        sweep.StrokeRange(10.0, 5.0)


def small_config(**overrides) -> SweepConfig:
    values = dict(
        design=default_design(),
        cables=(load_cable("usb-6mm"), load_cable("pvc-hose-20mm")),
        inner_radii_mm=(10.0, 13.0, 20.0, 36.0),
        cable_diameters_mm=(4.0, 6.0, 20.0, 30.0),
        stroke_step_mm=10.0,
        mus=(0.3, 0.5),
        tip_thicknesses_mm=(1.2, 1.6),
        outer_radius_span_mm=(2.0, 6.0),
    )
    values.update(overrides)
    return SweepConfig(**values)


@pytest.mark.slow
def test_run_sweep_writes_every_output(tmp_path, capsys):
    config = small_config()
    result = run_sweep(config, tmp_path / "out", progress=True)
    assert "sweep" in capsys.readouterr().err  # the progress bar
    names = sorted(p.name for p in result.paths)
    for stem in ("fig1_force_curves", "fig2_slack_window", "fig3_best_ratio", "fig4_crossover", "fig5_strength"):
        assert f"{stem}.png" in names and f"{stem}.svg" in names
        assert (tmp_path / "out" / f"{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert b"<svg" in (tmp_path / "out" / f"{stem}.svg").read_bytes()[:500]
    with (tmp_path / "out" / "grid.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert tuple(rows[0]) == GRID_HEADER
    strokes = sweep.inclusive_range(10.0, config.strokes.max_mm, 10.0)  # 10 mm steps up to the design's max stroke
    assert len(rows) - 1 == 4 * 4 * len(strokes) * 2  # R_i x D_c x d x mu
    assert float(rows[-1][2]) == strokes[-1]
    modes = {row[4] for row in rows[1:]}
    assert modes == {"tight", "slack", "release"}
    report = json.loads((tmp_path / "out" / "recommendation.json").read_text())
    assert report["recommendation"]["found"] is True
    assert report["recommendation"]["recommendation"]["inner_radius_mm"] == result.recommendation.best.inner_radius_mm
    assert report == json.loads(json.dumps(json_safe(result.report)))
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp files left


@pytest.mark.slow
def test_grid_csv_rows_match_the_model(tmp_path):
    run_sweep(small_config(), tmp_path / "out")
    with (tmp_path / "out" / "grid.csv").open() as handle:
        for row in csv.DictReader(handle):
            if row["mode"] == "slack" and row["theta_deg"]:
                state = grasp_state(float(row["stroke_mm"]), float(row["inner_radius_mm"]),
                                    float(row["cable_diameter_mm"]), mu=float(row["mu"]), weight_n=1.0)
                assert float(row["theta_deg"]) == pytest.approx(float(state.theta_deg), rel=1e-5)
                assert float(row["ratio_nail_to_parallel"]) == pytest.approx(float(state.ratio), rel=1e-5)


def test_sweep_config_validation_names_the_bad_field():
    with pytest.raises(DesignError, match="mu"):
        small_config(mus=(0.5, 2.0)).validate()
    with pytest.raises(DesignError, match="cables"):
        small_config(cables=()).validate()
    with pytest.raises(DesignError, match="inner_radii_mm"):
        small_config(inner_radii_mm=(-1.0,)).validate()
    with pytest.raises(DesignError, match=r"^stroke_step_mm = 500.0: must not exceed the largest stroke 128 mm$"):
        small_config(stroke_step_mm=500.0).validate()
    with pytest.raises(DesignError, match=r"outer_radius_span_mm = \[6.0, 2.0\]: needs \[smallest, largest\]"):
        small_config(outer_radius_span_mm=(6.0, 2.0)).validate()


@pytest.mark.slow
def test_a_failed_sweep_leaves_the_folder_as_it_was(tmp_path, monkeypatch):
    from nailkit.model import figures

    out = tmp_path / "out"
    first = run_sweep(small_config(), out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert sorted(before) == sorted(p.name for p in first.paths)

    def broken(*args, **kwargs):
        raise RuntimeError("figure failed")

    monkeypatch.setattr(figures, "plot_strength", broken)  # the last output: the CSVs are already written
    with pytest.raises(RuntimeError, match="figure failed"):
        run_sweep(small_config(mus=(0.4,)), out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # no new CSV, no temporary folder
    fresh = tmp_path / "fresh" / "deeper"
    with pytest.raises(RuntimeError, match="figure failed"):
        run_sweep(small_config(), fresh)
    assert list(tmp_path.iterdir()) == [out]  # the folders it would have created are gone
