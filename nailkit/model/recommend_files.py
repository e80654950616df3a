"""The files of ``nailkit recommend``: design TOML, printable set, figure, JSON and a short report.

Everything is built first and written into a temporary folder that moves into the output
folder only when every file succeeded (:func:`nailkit.files.staged_folder`). Files:

* ``<name>.toml``: the recommended (or compromise) design, a valid ``nailkit design`` input;
* its printable set as ``nailkit design`` writes it (``jaw_a.*``, ``jaw_b.*``, ``manifest.json``, ...);
* ``recommendation.png`` / ``.svg``: robust margin vs nail height, per-cable margins, strength;
* ``recommendation.json``: the search, the choice and, with ``--verify``, the pickups;
* ``recommendation.txt``: the short report that ``nailkit recommend`` prints.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from nailkit.files import atomic_write, json_safe, staged_folder
from nailkit.model import figures
from nailkit.model.recommend import Recommendation, cable_fits, heaviest_weight_n, printable_outer_radius_mm

JSON_NAME = "recommendation.json"
REPORT_NAME = "recommendation.txt"
FIGURE_STEM = "recommendation"


def _toml_value(value) -> str:
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(float(value))


def design_toml_text(table: dict, header: list[str]) -> str:
    """A design table as TOML: ``header`` comment lines, top-level keys, then one [section] per sub-table."""
    lines = [f"# {line}" for line in header]
    lines += [f"{key} = {_toml_value(value)}" for key, value in table.items() if not isinstance(value, dict)]
    for key, value in table.items():
        if isinstance(value, dict):
            lines += ["", f"[{key}]"] + [f"{k} = {_toml_value(v)}" for k, v in value.items()]
    return "\n".join(lines) + "\n"


def shipped_marks(rec: Recommendation) -> list[figures.NailMark]:
    """The shipped designs for the recommendation's gripper, with their robust margin for its cables."""
    from nailkit.geometry.design import design_names, load_design

    marks = []
    for name in design_names():
        design = load_design(name)
        if design.gripper.name != rec.gripper.name:
            continue
        fits = cable_fits(design.inner_radius_mm, rec.cables, rec.step_mm, rec.max_stroke_mm, rec.settings)
        marks.append(figures.NailMark(f"shipped {name}", design.inner_radius_mm, design.tip_thickness_mm,
                                      min(f.half_window_steps for f in fits)))
    return marks


def report_lines(rec: Recommendation, name: str, verify_lines: list[str] | None = None) -> list[str]:
    """The short human report."""
    s = rec.settings
    lines = [
        f"{rec.gripper.display_name}: usable stroke {rec.max_stroke_mm:g} mm, position step {rec.step_mm:.3g} mm; "
        f"{len(rec.cables)} cables; band sin(theta) >= {s.mu + s.sin_margin:g} and theta <= "
        f"{s.max_contact_angle_deg:g} deg "
        f"over +-{s.stroke_steps:g} step and D +-{100 * s.diameter_tolerance:g} %; approach error "
        f"{s.positioning_error_mm:g} mm; "
        f"safety factor >= {s.min_safety_factor:g}",
    ]
    best = rec.best
    if best is None:
        return lines + rec.why_none()
    verdict = "recommended" if rec.choice is not None else "no nail serves every cable; best compromise"
    lines.append(
        f"{verdict} ({name}): R_i {best.inner_radius_mm:g} mm, R_o {best.outer_radius_mm:g} mm, "
        f"t_tip {best.tip_thickness_mm:g} mm, nail height h_g {best.nail_height_mm:g} mm, "
        f"safety factor {best.safety_factor:.2f}, worst robust half-window {best.worst_half_window_steps:.2f} steps"
    )
    lines.append(
        f"{'cable':<17}{'set point':>10}{'theta':>7}{'band (mm)':>17}{'+-steps':>9}{'slack steps':>12}{'approach':>10}"
    )
    for f in best.fits:
        band = f"{f.window_mm[0]:.2f}-{f.window_mm[1]:.2f}"
        theta = f"{f.theta_deg:.1f}" if math.isfinite(f.theta_deg) else "-"
        lines.append(f"{f.cable:<17}{f.set_point_mm:>8.2f}mm{theta:>7}{band:>17}{f.half_window_steps:>9.2f}"
                     f"{f.slack_window_steps:>12.1f}{f.approach_clearance_mm:>8.1f}mm" + ("" if f.ok else "  FAILS"))
    lines += rec.why_none() + (best.problems(s) if rec.choice is None else [])
    return lines + (verify_lines or [])


def write_recommendation(rec: Recommendation, out_dir: str | Path, name: str, *, description: str = "",
                         verify_rows=None, verify_lines: list[str] | None = None, export_options=None) -> list[Path]:
    """Write every file of the module docstring into ``out_dir`` (all or nothing); returns their paths."""
    from nailkit.geometry.export import ExportOptions, build_nail_set
    from nailkit.model.sweep import inclusive_range, strength_map

    from nailkit.checks import require_file_stem

    require_file_stem("name", name)  # the TOML's stem: it must stay inside out_dir
    best = rec.best
    if best is None:
        from nailkit.errors import DesignError

        raise DesignError("cables", [c.name for c in rec.cables], "; ".join(rec.why_none()) or "no nail candidate")
    table = rec.toml_table(best, description)
    design = rec.design(name, best, description)
    marks = shipped_marks(rec)
    step = rec.settings.outer_radius_step_mm
    tips = sorted({round(n * design.nozzle_mm, 6) for n in rec.settings.tip_nozzles})
    strength = strength_map(
        best.inner_radius_mm,
        best.inner_radius_mm + min(tips) + inclusive_range(step, rec.settings.outer_offset_max_mm, step),
        tips,
        width_mm=design.width_mm,
        weight_n=heaviest_weight_n(rec.cables, rec.settings),
        force_max_n=rec.gripper.force_max_n,
        yield_strength_mpa=design.material.yield_strength_mpa,
    )
    header = [f"Written by nailkit recommend for the {rec.gripper.display_name} and the cables "
              + ", ".join(c.name for c in rec.cables) + ".",
              "Criterion: docs/model.md, \"The recommender's criterion\"; the search is in recommendation.json."]
    document = {"design": name, **rec.as_dict(),
                "verify": [row.as_dict() for row in verify_rows] if verify_rows is not None else None}
    out = Path(out_dir)
    with staged_folder(out) as stage:
        toml_path = stage / f"{name}.toml"
        atomic_write(toml_path, design_toml_text(table, header))
        nail_set = build_nail_set(design, export_options or ExportOptions(), design_toml=toml_path)
        for file_name, data in nail_set.files.items():
            atomic_write(stage / file_name, data)
        figures.plot_recommendation(rec, marks=marks, strength=strength, stem=stage / FIGURE_STEM,
                                    printable_outer_mm=printable_outer_radius_mm(best.inner_radius_mm))
        atomic_write(stage / JSON_NAME, json.dumps(json_safe(document), indent=2, allow_nan=False) + "\n")
        atomic_write(stage / REPORT_NAME, "\n".join(report_lines(rec, name, verify_lines)) + "\n")
        names = sorted(p.name for p in stage.iterdir())
    return [out / n for n in names]
