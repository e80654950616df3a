"""The sweep figures (matplotlib, Agg canvas, no pyplot global state), each saved as PNG and SVG.

1. ``force_curves``    N_c(d) per cable with its N_p line: the figure a user reads first;
2. ``slack_window``    slack-window width over (R_i, D_c) within the gripper's stroke range;
3. ``best_ratio``      least N_c / N_p in that window, one panel per mu;
4. ``crossover``       crossover stroke d* over (R_i, D_c), one panel per mu;
5. ``strength``        nail thickness and envelope safety factor vs R_o and t_tip;

and for ``nailkit recommend`` the robust margin against nail height (:func:`plot_recommendation`).

matplotlib is imported inside the functions so importing this module stays cheap.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nailkit.files import atomic_path

FORMATS = ("png", "svg")


@dataclass(frozen=True)
class ForceCurve:
    """One cable's model forces along a stroke axis (figure 1)."""

    label: str
    """Legend text, e.g. "usb-6mm (6 mm, 0.11 N)"."""
    cable_diameter_mm: float
    strokes_mm: np.ndarray
    """Jaw-plane separations, mm."""
    slack_force_n: np.ndarray
    """N_c per side in the slack mode (NaN elsewhere), N."""
    tight_force_n: np.ndarray
    """Squeeze force per side in the tight mode (NaN elsewhere or unknown), N."""
    parallel_force_n: float
    """N_p per side of a flat gripper, N."""


def _figure(width_in: float, height_in: float):
    from matplotlib.figure import Figure

    return Figure(figsize=(width_in, height_in), layout="constrained")


def save(fig, stem: Path) -> list[Path]:
    """Write ``stem.png`` (150 dpi) and ``stem.svg`` atomically; return the paths."""
    paths = []
    for fmt in FORMATS:
        path = stem.with_suffix(f".{fmt}")
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=150)
        fig.set_layout_engine("none")  # laid out by the first save; the second reuses it
        paths.append(path)
    return paths


def plot_force_curves(
    curves: list[ForceCurve], *, title: str, release_stroke_mm: float, force_max_n: float | None, stem: Path
) -> list[Path]:
    """Figure 1: N_c(d) (solid, slack), squeeze force (dotted, tight) and N_p (dashed) per cable."""
    from matplotlib.lines import Line2D

    fig = _figure(9.5, 5.6)
    ax = fig.add_subplot()
    colours = [f"C{k % 10}" for k in range(len(curves))]
    finite = []
    for curve, colour in zip(curves, colours):
        ax.plot(curve.strokes_mm, curve.slack_force_n, color=colour, lw=1.8, label=curve.label)
        ax.plot(curve.strokes_mm, curve.tight_force_n, color=colour, lw=1.2, ls=":")
        ax.axhline(curve.parallel_force_n, color=colour, lw=1.0, ls="--", alpha=0.8)
        ax.axvline(curve.cable_diameter_mm, color=colour, lw=0.6, alpha=0.35)
        values = curve.slack_force_n[np.isfinite(curve.slack_force_n)]
        finite.extend([values.min() if values.size else np.nan, curve.parallel_force_n])
    ax.axvline(release_stroke_mm, color="0.3", lw=1.2)
    ax.annotate("release (d = 2 R_i)", (release_stroke_mm, 0.98), xycoords=("data", "axes fraction"),
                rotation=90, ha="right", va="top", fontsize=8, color="0.3", xytext=(-2, 0), textcoords="offset points",
                bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.7))
    if force_max_n is not None:
        ax.axhline(force_max_n, color="k", lw=1.0, ls="-.")
        ax.annotate(f"gripper limit {force_max_n:g} N", (0.01, force_max_n), xycoords=("axes fraction", "data"),
                    va="bottom", fontsize=8)
    low = np.nanmin(finite) if finite else 1e-3
    high = force_max_n * 3 if force_max_n else np.nanmax(finite) * 100
    ax.set_yscale("log")
    ax.set_ylim(low / 3, high)
    ax.set_xlim(0, release_stroke_mm * 1.04)
    ax.set_xlabel("stroke d: jaw-plane separation (mm)")
    ax.set_ylabel("contact force per side (N)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.25)
    styles = [
        Line2D([], [], color="0.2", lw=1.8, label="N_c, slack mode (Eq. 7)"),
        Line2D([], [], color="0.2", lw=1.2, ls=":", label="squeeze force, tight mode"),
        Line2D([], [], color="0.2", lw=1.0, ls="--", label="N_p, flat gripper (Eq. 8)"),
    ]
    first = ax.legend(handles=styles, loc="lower left", fontsize=8, framealpha=0.9)
    ax.add_artist(first)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, title="cable (D_c, weight)", title_fontsize=8)
    return save(fig, stem)


def _radius_marks(radii) -> list[tuple[float, str, str]]:
    """(R_i, label, side) per marked (R_i mm, name): names at one R_i joined ("design = recommended 14.5"), and
    the largest radius labelled right of its line, the others left, so that two close labels never overlap."""
    joined: dict[float, list[str]] = {}
    for r_i, name in radii:
        joined.setdefault(float(r_i), []).append(name)
    marks = sorted(joined.items())
    return [(r_i, " = ".join(words) + f" {r_i:g}", "left" if k == len(marks) - 1 and k else "right")
            for k, (r_i, words) in enumerate(marks)]


def _map_axes(ax, inner_radii, diameters, values, *, label: str, cmap: str, norm=None, marks=None):
    mesh = ax.pcolormesh(inner_radii, diameters, values.T, shading="nearest", cmap=cmap, norm=norm, rasterized=True)
    r = np.asarray(inner_radii)
    ax.plot(r, 2 * r, color="k", lw=1.0, ls="--")
    ax.set_ylim(diameters[0], diameters[-1])
    ax.set_xlabel("inner radius R_i (mm)")
    ax.set_ylabel("cable diameter D_c (mm)")
    for d_c in (marks or {}).get("cables", ()):
        ax.axhline(d_c, color="0.55", lw=0.6, ls=":")
    for r_i, text, side in _radius_marks((marks or {}).get("radii", ())):
        ax.axvline(r_i, color="tab:red", lw=1.0)
        ax.annotate(text, (r_i, 0.02), xycoords=("data", "axes fraction"), rotation=90, ha=side, va="bottom",
                    fontsize=7, color="tab:red", xytext=(-2 if side == "right" else 2, 0), textcoords="offset points",
                    bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.7))
    ax.figure.colorbar(mesh, ax=ax, label=label)


def plot_slack_window(inner_radii, diameters, width_mm, *, title: str, marks: dict, stem: Path) -> list[Path]:
    """Figure 2: slack-window width (mm), values (R_i, D_c)."""
    fig = _figure(7.0, 5.0)
    ax = fig.add_subplot()
    _map_axes(ax, inner_radii, diameters, np.where(width_mm > 0, width_mm, np.nan),
              label="slack-window width (mm)", cmap="viridis", marks=marks)
    ax.set_title(title + "\nblank: no slack window (above the dashed line D_c = 2 R_i, or outside the stroke)"
                 "\ndotted: the cable set", fontsize=9)
    return save(fig, stem)


def plot_per_mu(inner_radii, diameters, mus, values, *, label: str, title: str, marks: dict, stem: Path, cmap: str,
                log: bool = False, contour: float | None = None) -> list[Path]:
    """Figures 3 and 4: one (R_i, D_c) map per friction value (own colour scale); values (R_i, D_c, mu).

    ``contour`` draws that level as a cyan line where a panel crosses it (e.g. ratio 1: nail and flat gripper
    equal); the panel's title says whether it is drawn, or that the whole panel lies below or above it.
    """
    from matplotlib.colors import LogNorm

    fig = _figure(5.2 * len(mus), 4.6)
    for j, mu in enumerate(mus):
        ax = fig.add_subplot(1, len(mus), j + 1)
        panel = values[..., j]
        finite = panel[np.isfinite(panel)]
        norm = LogNorm(vmin=finite.min(), vmax=min(finite.max(), 3 * finite.min())) if log and finite.size else None
        _map_axes(ax, inner_radii, diameters, panel, label=label, cmap=cmap, norm=norm, marks=marks)
        note = ""
        if contour is not None and finite.size:
            if finite.min() < contour < finite.max():
                ax.contour(inner_radii, diameters, panel.T, levels=[contour], colors="c", linewidths=1.2)
                note = f"; cyan line: {label} = {contour:g}"
            else:
                note = f"; {label} {'below' if finite.max() <= contour else 'above'} {contour:g} everywhere"
        ax.set_title(f"mu = {mu:g}{note}", fontsize=10)
    fig.suptitle(title, fontsize=10)
    return save(fig, stem)


def plot_strength(
    strength, *, title: str, min_safety_factor: float, design_point: tuple[float, float], stem: Path
) -> list[Path]:
    """Figure 5: root depth and envelope safety factor vs R_o, one line per t_tip."""
    fig = _figure(11.0, 4.6)
    depth_ax, sf_ax = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for j, tip in enumerate(strength.tip_thicknesses_mm):
        colour = f"C{j % 10}"
        depth_ax.plot(strength.outer_radii_mm, strength.root_depth_mm[:, j], color=colour, label=f"t_tip = {tip:g} mm")
        depth_ax.plot(strength.outer_radii_mm, strength.mid_thickness_mm[:, j], color=colour, ls="--")
        sf_ax.plot(strength.outer_radii_mm, strength.safety_factor[:, j], color=colour, label=f"t_tip = {tip:g} mm")
    for ax in (depth_ax, sf_ax):
        ax.axvline(design_point[0], color="0.4", lw=0.8, ls=":")
        ax.set_xlabel("outer radius R_o (mm)")
        ax.grid(True, alpha=0.3)
    depth_ax.set_ylabel("nail thickness (mm)")
    depth_ax.set_title("solid: root depth in the jaw plane; dashed: thickness at 45 deg of arc", fontsize=9)
    sf_ax.axhline(1.0, color="r", lw=1.0)
    sf_ax.axhline(min_safety_factor, color="k", lw=1.0, ls="--", label=f"minimum {min_safety_factor:g}")
    sf_ax.set_yscale("log")
    sf_ax.set_ylabel("safety factor (yield / envelope stress)")
    sf_ax.set_title("envelope load: gripper limit near the root, cable weight at the tip", fontsize=9)
    depth_ax.legend(fontsize=8)
    sf_ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    return save(fig, stem)


@dataclass(frozen=True)
class NailMark:
    """A nail to mark on the recommendation figure (mm)."""

    label: str
    inner_radius_mm: float
    tip_thickness_mm: float
    worst_half_window_steps: float
    """Its robust margin for the cable set, position steps."""


def plot_recommendation(
    rec, *, marks: list[NailMark], strength, stem: Path, printable_outer_mm: float | None = None
) -> list[Path]:
    """Robust margin vs nail height (the Pareto view), per-cable margins vs R_i, strength vs R_o and t_tip.

    ``rec`` is a :class:`~nailkit.model.recommend.Recommendation`; ``strength`` the
    :class:`~nailkit.model.sweep.StrengthMap` at the recommended R_i (or None);
    ``printable_outer_mm`` the least R_o that prints without support (shaded below it).
    Margins <= 0 (no robust window) are drawn at 0.05 steps.
    """
    settings, need = rec.settings, rec.settings.stroke_steps
    fig = _figure(15.0, 5.0)
    pareto, per_cable, sf_ax = (fig.add_subplot(1, 3, k) for k in (1, 2, 3))
    heights = np.array([c.nail_height_mm for c in rec.candidates])
    margins = np.array([c.worst_half_window_steps for c in rec.candidates])
    groups = {
        "serves every cable": [c.meets_all for c in rec.candidates],
        "a robust window too narrow": [not all(f.window_ok for f in c.fits) for c in rec.candidates],
        "approach clearance too small": [not all(f.approach_ok for f in c.fits) for c in rec.candidates],
        "too weak": [not c.strength_ok for c in rec.candidates],
    }
    for (label, mask), colour, marker in zip(groups.items(), ("tab:green", "tab:orange", "tab:red", "0.5"), "o^sx"):
        mask = np.asarray(mask, bool)
        if mask.any():
            pareto.scatter(
                heights[mask], np.maximum(margins[mask], 0.05), s=14, color=colour, marker=marker, label=label, zorder=2
            )
    pareto.plot(heights, np.maximum(margins, 0.05), color="0.7", lw=0.8, zorder=1)
    pareto.axhline(need, color="k", ls="--", lw=1.0, label=f"required: +-{need:g} step")
    best = rec.best
    if best is not None:
        pareto.scatter(
            [best.nail_height_mm],
            [best.worst_half_window_steps],
            s=160,
            marker="*",
            color="tab:blue",
            zorder=3,
            label=("recommended" if rec.choice is not None else "best compromise") + f" R_i {best.inner_radius_mm:g}",
        )
    for k, mark in enumerate(marks):
        pareto.scatter([mark.inner_radius_mm + mark.tip_thickness_mm], [max(mark.worst_half_window_steps, 0.05)], s=70,
                       marker="D", facecolor="none", edgecolor=f"C{(k + 4) % 10}", lw=1.5, zorder=3,
                       label=f"{mark.label} (R_i {mark.inner_radius_mm:g})")
    pareto.set_yscale("log")
    pareto.set_xlabel("nail height h_g = R_i + t_tip (mm)")
    pareto.set_ylabel("robust margin: worst cable's half-window (position steps)")
    pareto.set_title(
        "smaller nail (left) vs robust set point (up); the first green point is the pick\n"
        "a larger nail adds margin it does not need and costs h_g (routing offsets, R_g, mass)",
        fontsize=9,
    )
    pareto.grid(True, which="both", alpha=0.25)
    pareto.legend(fontsize=7, loc="lower right")

    radii = np.array([c.inner_radius_mm for c in rec.candidates])
    by_diameter: dict[float, list[str]] = {}
    for cable in rec.cables:
        by_diameter.setdefault(cable.diameter_mm, []).append(cable.name)
    for k, (diameter, names) in enumerate(sorted(by_diameter.items())):
        index = [c.name for c in rec.cables].index(names[0])
        values = np.array([c.fits[index].half_window_steps for c in rec.candidates])
        per_cable.plot(radii, np.where(values > 0, values, np.nan), color=f"C{k % 10}", lw=1.4,
                       label=f"{diameter:g} mm: " + ", ".join(names))
    per_cable.axhline(need, color="k", ls="--", lw=1.0)
    limit = float(np.min(rec.approach_radius_mm))
    per_cable.axvspan(limit, max(radii.max(), limit) + 1, color="tab:red", alpha=0.12,
                      label=f"approach clearance fails (R_i > {limit:.1f})")
    if best is not None:
        per_cable.axvline(best.inner_radius_mm, color="tab:blue", lw=1.0)
    per_cable.set_yscale("log")
    per_cable.set_xlabel("inner radius R_i (mm)")
    per_cable.set_ylabel("half-window (position steps)")
    per_cable.set_title(
        f"per cable: band sin(theta) >= {settings.mu + settings.sin_margin:g}, theta <= "
        f"{settings.max_contact_angle_deg:g} deg, D +-{100 * settings.diameter_tolerance:g} %",
        fontsize=9,
    )
    per_cable.grid(True, which="both", alpha=0.25)
    per_cable.legend(fontsize=7, loc="lower right")

    if strength is not None and best is not None:
        for j, tip in enumerate(strength.tip_thicknesses_mm):
            sf_ax.plot(
                strength.outer_radii_mm, strength.safety_factor[:, j], color=f"C{j % 10}", label=f"t_tip = {tip:g} mm"
            )
        sf_ax.axhline(
            settings.min_safety_factor, color="k", ls="--", lw=1.0, label=f"minimum {settings.min_safety_factor:g}"
        )
        if printable_outer_mm is not None:
            sf_ax.axvspan(strength.outer_radii_mm[0], printable_outer_mm, color="tab:red", alpha=0.12,
                          label=f"needs support nails-up (R_o < {printable_outer_mm:.1f})")
        sf_ax.scatter([best.outer_radius_mm], [best.safety_factor], s=120, marker="*", color="tab:blue", zorder=3)
        sf_ax.set_yscale("log")
        sf_ax.set_title(f"strength at R_i = {best.inner_radius_mm:g} mm: R_o and t_tip only matter here", fontsize=9)
        sf_ax.legend(fontsize=7)
    sf_ax.set_xlabel("outer radius R_o (mm)")
    sf_ax.set_ylabel("envelope safety factor")
    sf_ax.grid(True, which="both", alpha=0.25)
    fig.suptitle(
        f"{rec.gripper.display_name}: usable stroke {rec.max_stroke_mm:g} mm, position step {rec.step_mm:.3g} mm, "
        f"{len(rec.cables)} cables",
        fontsize=10,
    )
    return save(fig, stem)
