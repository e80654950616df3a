"""The report's distribution and sweep figures from trial records (matplotlib, no pyplot, no simulator).

* :func:`distribution_figure`: one strategy's peak squeeze, peak jaw force and peak tension per
  trial as histograms (successes and failures stacked), on bins shared by every strategy
  (:func:`shared_bins`) so that the strategies' figures compare at a glance;
* :func:`sweep_figure`: success rate and the rate of inserts that went in against the anchor angle, two
  lines per strategy, one panel per cable group (:func:`~nailkit.routing.tables.sweep_points`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from nailkit.routing.record import TrialRecord
from nailkit.routing.tables import STRATEGY_COLOURS, SweepPoint

METRICS = (("peak_squeeze_N", "peak squeeze [N]"), ("peak_jaw_force_N", "peak jaw force [N]"),
           ("peak_tension_N", "peak cable tension [N]"))
"""(record attribute, axis label) of the distribution figures' panels."""
MARKERS = ("o-", "s--", "^-.", "v:")
"""Line and marker style per strategy of the sweep figure (equal rates stay visible: another shape and dash)."""
BINS = 12
"""Histogram bins per panel."""


def _values(records: Sequence[TrialRecord], key: str) -> np.ndarray:
    values = np.asarray([getattr(r, key) for r in records], dtype=float)
    return values[np.isfinite(values)]


def shared_bins(records: Sequence[TrialRecord], bins: int = BINS) -> dict[str, np.ndarray]:
    """Per metric, bin edges (N) over every record's finite value, from 0 (one bin [0, 1] when none is measured)."""
    out = {}
    for key, _ in METRICS:
        values = _values(records, key)
        top = float(values.max()) if len(values) else 1.0
        out[key] = np.linspace(0.0, top * 1.05 if top > 0 else 1.0, bins + 1)
    return out


def distribution_figure(records: Sequence[TrialRecord], strategy: str, colour_index: int = 0,
                        bins: Mapping[str, np.ndarray] | None = None):
    """Histograms of one strategy's peak squeeze, jaw force and tension per trial (filled: success, hatched:
    failure); ``bins`` from :func:`shared_bins` (default: over these records)."""
    from matplotlib.figure import Figure

    mine = [r for r in records if r.strategy == strategy]
    bins = shared_bins(records) if bins is None else bins
    colour = STRATEGY_COLOURS[colour_index % len(STRATEGY_COLOURS)]
    fig = Figure(figsize=(11.0, 3.4), layout="constrained")
    axes = fig.subplots(1, len(METRICS))
    handles = None
    for ax, (key, label) in zip(axes, METRICS):
        ok, failed = (_values([r for r in mine if r.success == s], key) for s in (True, False))
        if len(ok) + len(failed):
            *_, patches = ax.hist([ok, failed], bins=bins[key], stacked=True, color=[colour, "white"],
                                  edgecolor=colour, hatch=[None, "///"])
            handles = handles or [patches[0][0], patches[1][0]]
        else:
            ax.text(0.5, 0.5, "no trial measured it", transform=ax.transAxes, ha="center", va="center", fontsize=8)
        ax.set_xlim(bins[key][0], bins[key][-1])
        ax.set_xlabel(label, fontsize=8)
        ax.set_ylabel("trials", fontsize=8)
        ax.yaxis.get_major_locator().set_params(integer=True)
        ax.tick_params(labelsize=7)
    successes = sum(r.success for r in mine)
    if handles is not None:  # one legend for the three panels, above them (never over a bar)
        fig.legend(handles, [f"success ({successes})", f"failure ({len(mine) - successes})"], loc="outside upper right",
                   ncols=2, fontsize=8)
    fig.suptitle(f"{strategy}: peak forces per trial ({_trials(len(mine))}; crashed trials measured none)",
                 fontsize=10)
    return fig


def _trials(n: int) -> str:
    return f"{n} trial" if n == 1 else f"{n} trials"


def sweep_figure(points: Sequence[SweepPoint], strategies: Sequence[str]):
    """Success rate (solid) and inserts that went in (dotted) against the anchor angle: one panel per cable group,
    two lines per strategy."""
    from matplotlib.figure import Figure

    groups = list(dict.fromkeys(p.cables for p in points))
    fig = Figure(figsize=(max(5.0, 4.6 * len(groups)), 3.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, max(len(groups), 1), sharey=True))
    for ax, group in zip(axes, groups):
        for k, strategy in enumerate(strategies):
            mine = sorted((p for p in points if p.cables == group and p.strategy == strategy),
                          key=lambda p: p.anchor_angle_deg)
            if not mine:
                continue
            rates = [p.tally.success / p.tally.trials if p.tally.trials else math.nan for p in mine]
            trials = sum(p.tally.trials for p in mine)
            angles = [p.anchor_angle_deg for p in mine]
            colour = STRATEGY_COLOURS[k % len(STRATEGY_COLOURS)]
            ax.plot(angles, rates, MARKERS[k % len(MARKERS)], color=colour, ms=7 - 2 * (k % 2),
                    label=f"{strategy} ({_trials(trials)})")
            inserts = [p.inserts_seated / p.inserts_tried if p.inserts_tried else math.nan for p in mine]
            ax.plot(angles, inserts, ":", color=colour, marker="x", ms=5, label=f"{strategy}: inserts went in")
        ax.set_title(group, fontsize=9)
        ax.set_xlabel("anchor angle [deg]", fontsize=8)
        ax.set_ylim(-0.05, 1.05)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[0].set_ylabel("success rate", fontsize=8)
    fig.suptitle("Routing success against the anchor angle", fontsize=10)
    return fig
