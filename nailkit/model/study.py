"""The ``nailkit sweep`` run: grid, maps, strength, recommendation, written as CSV, JSON and figures.

Outputs in the output folder (every file written whole or not at all):

* ``grid.csv``    the model at every R_i x D_c x d x mu point; forces per newton of lifted weight
  (the grid's diameters are not catalogue cables, so no tight-mode force there);
* ``maps.csv``    per R_i x D_c x mu: slack and advantage window widths, best ratio, d*, clearance;
* ``cables.csv``  per cable of the set, at the design's R_i: weight, slack window, d*, advantage
  window, N_p, the least N_c (best set point), approach clearance;
* ``strength.csv`` root depth, mid-arc thickness and envelope safety factor over R_o x t_tip;
* ``recommendation.json`` the nail of :mod:`nailkit.model.recommend` for the design's gripper
  and the cable set (as ``nailkit recommend`` gives it), the base design's own robust margin
  and the settings used;
* figures 1-5 of :mod:`nailkit.model.figures`, PNG and SVG.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import re
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nailkit.checks import Validated, require_positive_array
from nailkit.errors import DesignError
from nailkit.files import atomic_path, json_safe, staged_folder
from nailkit.limits import MAX_SWEEP_GRID_ROWS, check_count
from nailkit.model import figures, sweep
from nailkit.model.domain import check_mu
from nailkit.model.force import DEFAULT_LIFTED_LENGTH_MM, cable_weight_n
from nailkit.model.grasp import MODES, SLACK, TIGHT, crossover_stroke_mm, grasp_state
from nailkit.model.recommend import Recommendation, RecommendSettings, cable_fits, recommend
from nailkit.model.tight import TightModel


def design_cables(design, cables) -> tuple:
    """The cables whose diameter lies in the design's ``cable_diameter_range_mm``, in the given order."""
    low, high = design.cable_diameter_range_mm
    return tuple(c for c in cables if low <= c.diameter_mm <= high)


def _axis(start: float, stop: float, step: float) -> tuple[float, ...]:
    return tuple(float(v) for v in sweep.inclusive_range(start, stop, step))


@dataclass(frozen=True)
class SweepConfig(Validated):
    """What ``nailkit sweep`` sweeps (lengths mm)."""

    design: object
    """Base :class:`~nailkit.geometry.design.NailDesign`: gripper, stroke range, R_i of figure 1, strength shape."""
    cables: tuple
    """The cable set (:class:`~nailkit.cables.CableType`): figure 1 and the recommendation."""
    inner_radii_mm: tuple[float, ...] = _axis(4.0, 60.0, 1.0)
    """R_i axis."""
    cable_diameters_mm: tuple[float, ...] = _axis(2.0, 30.0, 1.0)
    """D_c axis."""
    stroke_step_mm: float = 2.0
    """Stroke spacing of ``grid.csv``, from one step up to the largest stroke."""
    mus: tuple[float, ...] = (0.3, 0.5, 0.7)
    """Friction values; the recommendation takes the worst (largest)."""
    lifted_length_mm: float = DEFAULT_LIFTED_LENGTH_MM
    """Lifted cable length L of figure 1, the strength check and cables.csv (the paper gives none)."""
    set_point_margin_mm: float = 1.0
    """How far inside the release edge 2 R_i a stroke set point must stay (best-ratio map)."""
    recommend: RecommendSettings = RecommendSettings()
    """The recommendation's criterion; its friction is replaced by the largest of ``mus``."""
    tip_thicknesses_mm: tuple[float, ...] = (0.8, 1.2, 1.6, 2.4, 3.2)
    """t_tip values of figure 5."""
    outer_radius_span_mm: tuple[float, float] = (2.0, 40.0)
    """Figure 5 R_o axis: from R_i + this[0] to R_i + this[1], 1 mm apart."""

    def validate(self) -> "SweepConfig":
        for name in ("inner_radii_mm", "cable_diameters_mm", "tip_thicknesses_mm", "outer_radius_span_mm"):
            if not getattr(self, name):
                raise DesignError(name, list(getattr(self, name)), "needs at least one value")
            require_positive_array(name, getattr(self, name))
        require_positive_array("stroke_step_mm", self.stroke_step_mm)
        if self.stroke_step_mm > self.strokes.max_mm:
            raise DesignError(
                "stroke_step_mm", self.stroke_step_mm, f"must not exceed the largest stroke {self.strokes.max_mm:g} mm"
            )
        require_positive_array("lifted_length_mm", self.lifted_length_mm)
        low, high = (list(self.outer_radius_span_mm) + [None, None])[:2]
        if len(self.outer_radius_span_mm) != 2 or not low <= high:
            raise DesignError("outer_radius_span_mm", list(self.outer_radius_span_mm), "needs [smallest, largest]")
        check_mu(self.mus)
        if not self.mus:
            raise DesignError("mus", [], "needs at least one value")
        if not self.cables:
            raise DesignError("cables", [], "needs at least one cable")
        self.criterion.validate()
        if not self.set_point_margin_mm >= 0:
            raise DesignError("set_point_margin_mm", self.set_point_margin_mm, "must be >= 0")
        strokes = math.floor(self.strokes.max_mm / self.stroke_step_mm + 1e-9)
        rows = len(self.inner_radii_mm) * len(self.cable_diameters_mm) * strokes * len(self.mus)
        check_count("grid rows", rows, MAX_SWEEP_GRID_ROWS, "MAX_SWEEP_GRID_ROWS", "R_i x D_c x strokes x mu")
        return self

    @property
    def criterion(self) -> RecommendSettings:
        """:attr:`recommend` with the largest friction of the sweep and its lifted length."""
        return dataclasses.replace(self.recommend, mu=max(self.mus), lifted_length_mm=self.lifted_length_mm)

    @property
    def strokes(self) -> sweep.StrokeRange:
        return sweep.StrokeRange.of_design(self.design)

    def weight_n(self, cable) -> float:
        """Weight of ``lifted_length_mm`` of ``cable``, N."""
        return cable_weight_n(
            linear_density_g_per_m=cable.linear_density_g_per_m, lifted_length_mm=self.lifted_length_mm
        )


@dataclass(frozen=True)
class SweepResult:
    """What a sweep produced."""

    recommendation: Recommendation | None
    """The :func:`~nailkit.model.recommend.recommend` answer (None: the gripper gives no stroke resolution)."""
    paths: list[Path] = field(default_factory=list)
    """Files written."""
    design_margin_steps: float = float("nan")
    """Robust margin of the base design's own R_i: the worst cable's half-window, position steps."""
    report: dict = field(default_factory=dict)
    """The content of ``recommendation.json``."""


_NAN_FIELD = re.compile(r"(?<![^,\n])nan(?![^,\n])")


def write_csv(path: Path, header: Sequence[str], rows: Iterable[Sequence], *, text_columns: Sequence[int] = ()) -> Path:
    """Write a CSV atomically: numbers with 6 significant digits (inf as "inf"), NaN as an empty field.

    ``text_columns`` are the indices of string columns.
    """
    line = ",".join("%s" if k in text_columns else "%.6g" for k in range(len(header))) + "\n"
    rows = iter(rows)
    with atomic_path(path) as tmp, tmp.open("w", newline="") as handle:
        handle.write(",".join(header) + "\n")
        while chunk := list(itertools.islice(rows, 65536)):
            handle.write(_NAN_FIELD.sub("", "".join([line % tuple(row) for row in chunk])))
    return path


def _grid_rows(config: SweepConfig, progress: bool):
    from tqdm import tqdm

    strokes = sweep.inclusive_range(
        config.stroke_step_mm, config.strokes.max_mm, config.stroke_step_mm, "stroke_step_mm"
    )
    d_c = np.asarray(config.cable_diameters_mm)[:, None, None]
    d = strokes[None, :, None]
    mu = np.asarray(config.mus)[None, None, :]
    modes = np.asarray(MODES)
    for r_i in tqdm(config.inner_radii_mm, desc="sweep", unit="R_i", disable=not progress, file=sys.stderr):
        state = grasp_state(d, r_i, d_c, mu=mu, weight_n=1.0)
        shape = state.shape
        columns = [
            np.broadcast_to(r_i, shape), np.broadcast_to(d_c, shape), np.broadcast_to(d, shape),
            np.broadcast_to(mu, shape), modes[state.mode_code], state.theta_deg, state.n_c_n, state.n_p_n,
            state.ratio, state.crossover_stroke_mm,
        ]
        yield from zip(*(c.ravel().tolist() for c in columns))


GRID_HEADER = ("inner_radius_mm", "cable_diameter_mm", "stroke_mm", "mu", "mode", "theta_deg",
               "n_c_per_weight", "n_p_per_weight", "ratio_nail_to_parallel", "crossover_stroke_mm")


def _maps(config: SweepConfig) -> dict[str, np.ndarray]:
    r_i = np.asarray(config.inner_radii_mm)[:, None, None]
    d_c = np.asarray(config.cable_diameters_mm)[None, :, None]
    mu = np.asarray(config.mus)[None, None, :]
    strokes = config.strokes
    shape = (r_i.size, d_c.size, mu.size)
    return {
        "slack_window_mm": np.broadcast_to(sweep.slack_window_width_mm(r_i, d_c, strokes), shape),
        "advantage_window_mm": np.broadcast_to(sweep.advantage_window_width_mm(r_i, d_c, mu, strokes), shape),
        "best_ratio": sweep.best_ratio(r_i, d_c, mu, strokes, config.set_point_margin_mm),
        "crossover_stroke_mm": np.broadcast_to(sweep.crossover_map_mm(r_i, d_c, mu, strokes), shape),
        "approach_clearance_mm": np.broadcast_to(sweep.approach_clearance_mm(r_i, d_c, strokes), shape),
    }


CABLE_HEADER = ("cable", "cable_diameter_mm", "weight_N", "slack_window_from_mm", "slack_window_to_mm",
                "crossover_stroke_mm", "advantage_window_mm", "n_p_N", "best_n_c_N", "approach_clearance_mm")


def _cable_rows(config: SweepConfig, mu: float) -> list[list]:
    """cables.csv: each cable at the design's R_i; best_n_c_N at the best set point of the slack window."""
    design, strokes = config.design, config.strokes
    r_i = design.inner_radius_mm
    rows = []
    for cable in config.cables:
        weight, d_c = config.weight_n(cable), cable.diameter_mm
        fits = d_c < 2 * r_i
        ratio = float(sweep.best_ratio(r_i, np.array([d_c]), mu, strokes, config.set_point_margin_mm)[0])
        n_p = weight / (2 * mu)
        rows.append([
            cable.name, d_c, weight, d_c if fits else math.nan, 2 * r_i if fits else math.nan,
            float(crossover_stroke_mm(r_i, np.array([d_c]), mu)[0]),
            float(sweep.advantage_window_width_mm(r_i, np.array([d_c]), mu, strokes)[0]), n_p, ratio * n_p,
            float(sweep.approach_clearance_mm(r_i, d_c, strokes)),
        ])
    return rows


def _force_curves(config: SweepConfig, mu: float) -> list[figures.ForceCurve]:
    """Figure 1 data: each cable that fits the design's cradle, tight and slack modes."""
    design = config.design
    r_i = design.inner_radius_mm
    curves = []
    for cable in config.cables:
        weight, d_c = config.weight_n(cable), cable.diameter_mm
        if d_c >= 2 * r_i:
            continue
        strokes = np.unique(np.concatenate([
            np.linspace(0.05 * d_c, 2 * r_i, 1200), d_c + np.geomspace(1e-9, 2 * r_i - d_c, 400),
        ]))
        tight = TightModel.for_cable(cable, design.span_mm, design.gripper.force_max_n)
        state = grasp_state(strokes, r_i, d_c, mu=mu, weight_n=weight, tight=tight)
        curves.append(figures.ForceCurve(
            label=f"{cable.name} ({d_c:g} mm, {weight:.2g} N)",
            cable_diameter_mm=d_c,
            strokes_mm=strokes,
            slack_force_n=np.where(state.mode_code == SLACK, state.n_c_n, np.nan),
            tight_force_n=np.where(state.mode_code == TIGHT, state.n_c_n, np.nan),
            parallel_force_n=float(state.n_p_n.flat[0]),
        ))
    return curves


def run_sweep(config: SweepConfig, out_dir: str | Path, *, progress: bool = False) -> SweepResult:
    """Compute the sweep and write every output into ``out_dir`` (created if missing), all or nothing.

    The files are written into a temporary folder and moved into ``out_dir`` only once every
    one succeeded; on an error ``out_dir`` is left as it was. ``SweepResult.paths`` name the
    files in ``out_dir``.
    """
    out = Path(out_dir)
    with staged_folder(out) as stage:
        result = _write_sweep(config, stage, progress)
    return dataclasses.replace(result, paths=[out / path.name for path in result.paths])


def _write_sweep(config: SweepConfig, out: Path, progress: bool) -> SweepResult:
    """Compute the sweep and write every output into the folder ``out``."""
    design = config.design
    strokes = config.strokes
    paths: list[Path] = []
    mu_design = max(config.mus)

    paths.append(write_csv(out / "grid.csv", GRID_HEADER, _grid_rows(config, progress), text_columns=(4,)))

    maps = _maps(config)
    r_grid, d_grid, mu_grid = np.meshgrid(config.inner_radii_mm, config.cable_diameters_mm, config.mus, indexing="ij")
    map_columns = [r_grid, d_grid, mu_grid, *maps.values()]
    paths.append(write_csv(out / "maps.csv", ("inner_radius_mm", "cable_diameter_mm", "mu", *maps),
                           zip(*(c.ravel().tolist() for c in map_columns))))

    curves = _force_curves(config, mu_design)
    paths.append(write_csv(out / "cables.csv", CABLE_HEADER, _cable_rows(config, mu_design), text_columns=(0,)))

    heaviest = max(config.weight_n(c) for c in config.cables)
    r_o_axis = design.inner_radius_mm + sweep.inclusive_range(*config.outer_radius_span_mm, 1.0, "outer_radius_span_mm")
    strength = sweep.strength_map(
        design.inner_radius_mm, r_o_axis, config.tip_thicknesses_mm, width_mm=design.width_mm, weight_n=heaviest,
        force_max_n=design.gripper.force_max_n, yield_strength_mpa=design.material.yield_strength_mpa,
    )
    t_grid, o_grid = np.meshgrid(strength.tip_thicknesses_mm, strength.outer_radii_mm)
    paths.append(write_csv(out / "strength.csv", ("outer_radius_mm", "tip_thickness_mm", "root_depth_mm",
                                                   "mid_arc_thickness_mm", "safety_factor"),
                           zip(*(c.ravel().tolist() for c in (o_grid, t_grid, strength.root_depth_mm,
                                                               strength.mid_thickness_mm, strength.safety_factor)))))

    diameters = sorted({c.diameter_mm for c in config.cables})
    rec, own = _recommendation(config)
    report = {
        "design": design.name,
        "gripper": design.gripper.name,
        "stroke_range_mm": [strokes.min_mm, strokes.max_mm],
        "cables": [c.name for c in config.cables],
        "cable_diameters_mm": diameters,
        "mus": list(config.mus),
        "lifted_length_mm": config.lifted_length_mm,
        "margin_definition": "robust margin: the worst cable's half-window of the contact-angle band, in gripper "
                             "position steps (nailkit.model.recommend)",
        "design_inner_radius_mm": design.inner_radius_mm,
        "design_margin_steps": own if math.isfinite(own) else None,
        "recommendation": rec.as_dict() if rec is not None else None,
    }
    with atomic_path(out / "recommendation.json") as tmp:
        tmp.write_text(json.dumps(json_safe(report), indent=2, allow_nan=False) + "\n")
    paths.append(out / "recommendation.json")

    marks = {"cables": diameters, "radii": [(design.inner_radius_mm, "design")]
             + ([(rec.best.inner_radius_mm, "recommended")] if rec and rec.best else [])}
    where = f"{design.gripper.display_name}, strokes {strokes.min_mm:g}-{strokes.max_mm:g} mm"
    paths += figures.plot_force_curves(
        curves,
        release_stroke_mm=2 * design.inner_radius_mm,
        force_max_n=design.gripper.force_max_n,
        stem=out / "fig1_force_curves",
        title=f"{design.name}: R_i = {design.inner_radius_mm:g} mm, lifted length L = {config.lifted_length_mm:g} mm, "
        f"mu = {mu_design:g}",
    )
    r_axis, d_axis = np.asarray(config.inner_radii_mm), np.asarray(config.cable_diameters_mm)
    paths += figures.plot_slack_window(r_axis, d_axis, maps["slack_window_mm"][..., 0], title=f"Slack window, {where}",
                                       marks=marks, stem=out / "fig2_slack_window")
    paths += figures.plot_per_mu(r_axis, d_axis, config.mus, maps["best_ratio"], label="best N_c / N_p",
                                 title=f"Least nail-to-flat-gripper force ratio in the slack window (set point >= "
                                       f"{config.set_point_margin_mm:g} mm inside 2 R_i), {where}",
                                 marks=marks, stem=out / "fig3_best_ratio", cmap="magma_r", log=True,
                                 contour=1.0)
    paths += figures.plot_per_mu(
        r_axis,
        d_axis,
        config.mus,
        maps["crossover_stroke_mm"],
        label="crossover stroke d* (mm)",
        title=f"Crossover stroke d* (sin theta = mu): above it the nail needs less force, {where}",
        marks=marks,
        stem=out / "fig4_crossover",
        cmap="cividis",
    )
    paths += figures.plot_strength(
        strength,
        min_safety_factor=config.recommend.min_safety_factor,
        design_point=(design.outer_radius_mm, design.tip_thickness_mm),
        title=f"{design.name}: R_i = {design.inner_radius_mm:g} mm, {design.material.name}, "
        f"width {design.width_mm:g} mm, "
        f"gripper limit {design.gripper.force_max_n:g} N, heaviest cable {heaviest:.2g} N",
        stem=out / "fig5_strength",
    )
    return SweepResult(recommendation=rec, paths=paths, design_margin_steps=own, report=report)


def _recommendation(config: SweepConfig) -> tuple[Recommendation | None, float]:
    """The recommender's answer for the design's gripper and the cable set, and the design's own margin."""
    design = config.design
    if design.gripper.stroke_resolution_mm is None:
        return None, math.nan
    rec = recommend(design.gripper, config.cables, config.criterion, design.material.name)
    fits = cable_fits(design.inner_radius_mm, config.cables, rec.step_mm, design.max_stroke_mm, config.criterion)
    return rec, min(f.half_window_steps for f in fits)
