"""A top-view still of a routing world's final state: the slots, the cable centreline and the trial's marks.

:func:`write_top_view` draws the slots' outlines and channel walls, the final cable centreline and, given
:class:`TopViewMarks` (made from a trial's score by :func:`nailkit.routing.score.top_view_marks`), the
stretches credited to each slot, the folds and the outcome (PNG, PDF or SVG). It needs no simulator, so it
can be made from a :class:`~nailkit.routing.record.TrialRecord` alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from nailkit.figure_text import wrap_title
from nailkit.files import atomic_path
from nailkit.polyline import arc_lengths, oriented_centreline
from nailkit.slots import footprint_frame, footprint_outline_m

if TYPE_CHECKING:
    from nailkit.routing_world.world import SlotTruth

TOP_VIEW_TITLE_CHARS = 80
"""Title line width of the 7 in wide top view at 9 pt, characters."""


@dataclass(frozen=True)
class TopViewMarks:
    """What a top view marks beyond the slots and the centreline (from a trial's score)."""

    stretches: tuple[tuple[tuple[float, float], bool], ...] = ()
    """Per credited stretch: its (start, end) arc length along the centreline from the fixed end, m, and whether
    it routed its slot (drawn green) or fell short (orange)."""
    folds_m: tuple[tuple[float, float, float], ...] = ()
    """Fold points, m (world; red crosses)."""
    outcome: str = ""
    """The trial's outcome, a line added to the title (empty: none)."""


def write_top_view(path: str | Path, slots: Sequence["SlotTruth"], centreline_m, fixed_end_m=None,
                   marks: TopViewMarks | None = None, title: str = "") -> None:
    """A top view (x right, y up, mm) of the slots' walls and the final centreline, saved to ``path``,
    with ``marks`` (credited stretches, folds, outcome) if given."""
    from matplotlib.figure import Figure

    from nailkit.sim.validation_plot import figure_format

    fmt = figure_format(path)
    points = oriented_centreline(centreline_m, fixed_end_m) * 1e3
    fig = Figure(figsize=(7.0, 5.6), layout="constrained")
    ax = fig.subplots()
    for j, slot in enumerate(slots):
        _draw_slot(ax, slot, j + 1)
    ax.plot(points[:, 0], points[:, 1], "-", color="0.25", lw=1.6, label="cable centreline")
    ax.plot(points[0, 0], points[0, 1], "s", color="tab:blue", label="fixed end")
    if marks is not None:
        arc = arc_lengths(points / 1e3)
        for interval, routed in marks.stretches:
            inside = (arc >= interval[0]) & (arc <= interval[1])
            ends = [np.interp(a, arc, points[:, k]) for a in interval for k in (0, 1)]
            xy = np.vstack([ends[:2], points[inside, :2], ends[2:]])
            ax.plot(xy[:, 0], xy[:, 1], "-", lw=3.5, color="tab:green" if routed else "tab:orange")
        for fold in marks.folds_m:
            ax.plot(fold[0] * 1e3, fold[1] * 1e3, "x", color="tab:red", ms=10, mew=2)
        if marks.outcome:
            title = f"{title}\n{marks.outcome}" if title else marks.outcome
    ax.set_title(wrap_title(title, TOP_VIEW_TITLE_CHARS), fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend(loc="best", fontsize=8)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, dpi=120)


def _draw_slot(ax, slot: "SlotTruth", number: int) -> None:
    """A slot's outline and channel walls, labelled with its number."""
    centre, axis, lateral = footprint_frame(slot.centre_m, slot.axis)
    half = slot.length_m / 2
    outline = footprint_outline_m(slot.centre_m, slot.axis, slot.length_m, slot.width_m) * 1e3
    ax.plot(outline[:, 0], outline[:, 1], "-", color="0.55", lw=0.9)
    for side in (1, -1):  # the channel walls' inner faces
        wall = np.array([centre + a * half * axis + side * slot.inner_width_m / 2 * lateral for a in (1, -1)]) * 1e3
        ax.plot(wall[:, 0], wall[:, 1], "-", color="0.55", lw=0.9)
    tip = (centre + (half + 0.012) * axis) * 1e3
    ax.annotate(str(number), tip, fontsize=8, ha="center", va="center", color="0.3")
