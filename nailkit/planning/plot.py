"""Top view of a plan: slots, collision circles, nodes coloured by vote, G_j and the tool paths.

A matplotlib :class:`~matplotlib.figure.Figure` (no pyplot, no global state), in millimetres.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nailkit.units import m_to_mm

PATH_COLOURS = {"grasp": "tab:blue", "offset": "tab:olive", "guide": "tab:green", "insert": "tab:red",
                "adjust": "tab:purple", "release": "tab:gray"}
"""Line colour of each primitive's path."""


def _slot_outline(slot) -> np.ndarray:
    """Footprint corners (5, 2) of a slot, closed, m."""
    axis = np.array(slot.axis[:2]) / np.hypot(*slot.axis[:2])
    across = np.array([-axis[1], axis[0]])
    centre = np.array(slot.centre_m[:2])
    half_l, half_w = slot.length_m / 2, slot.width_m / 2
    corners = [centre + sl * half_l * axis + sw * half_w * across for sl, sw in ((1, 1), (-1, 1), (-1, -1), (1, -1), (1, 1))]
    return np.array(corners)


def _draw_paths(ax, sequence, style: str, labelled: set) -> None:
    points = m_to_mm(sequence.waypoints.positions())
    index = np.array(sequence.waypoints.primitive)
    for n, primitive in enumerate(sequence.primitives):
        rows = np.flatnonzero(index == n)
        if rows.size == 0:
            continue
        rows = np.concatenate([[rows[0] - 1], rows]) if rows[0] > 0 else rows  # join to the previous waypoint
        label = None if primitive.name in labelled else primitive.name
        labelled.add(primitive.name)
        ax.plot(points[rows, 0], points[rows, 1], style, color=PATH_COLOURS[primitive.name], lw=1.6, label=label)


def plan_figure(plan, task):
    """The top-view :class:`~matplotlib.figure.Figure` of ``plan`` over the ``task`` it was made from."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 7.5), dpi=110, layout="constrained")
    ax = fig.add_subplot()
    for j, (slot, radius) in enumerate(zip(task.slots, plan.preprocessing.collision_radius_m), start=1):
        outline = m_to_mm(_slot_outline(slot))
        ax.fill(outline[:, 0], outline[:, 1], color="0.75", ec="0.3", lw=1.0, label="slot" if j == 1 else None)
        cx, cy = m_to_mm(slot.centre_m[:2])
        ax.add_patch(_circle((cx, cy), m_to_mm(radius), j == 1))
        ax.annotate(f"S{j}", (cx, cy), textcoords="offset points", xytext=(6, -12), fontsize=9)
        ax.annotate("", (cx + 25 * slot.axis[0], cy + 25 * slot.axis[1]), (cx, cy), arrowprops=dict(arrowstyle="->", color="0.1", lw=1.2))
    nodes = m_to_mm(task.node_array)
    ax.plot(nodes[:, 0], nodes[:, 1], "-", color="0.55", lw=1.0, zorder=1)
    votes = np.zeros(len(nodes))
    votes[np.array(plan.vote.candidates) - 1] = plan.vote.votes
    candidate = np.zeros(len(nodes), dtype=bool)
    candidate[np.array(plan.vote.candidates) - 1] = True
    ax.scatter(nodes[~candidate, 0], nodes[~candidate, 1], s=14, color="0.6", zorder=3, label="node")
    points = ax.scatter(nodes[candidate, 0], nodes[candidate, 1], s=40, c=votes[candidate], cmap="viridis",
                        vmin=0, vmax=50, ec="k", lw=0.5, zorder=4, label="candidate (colour: votes)")
    fig.colorbar(points, ax=ax, shrink=0.5, location="bottom", label="votes of 50 (candidates)")
    for n in np.flatnonzero(votes > 0):
        ax.annotate(f"{int(votes[n])}", nodes[n, :2], textcoords="offset points", xytext=(4, 6), fontsize=7, color="0.15")
    chosen = nodes[plan.vote.node_index - 1]
    ax.scatter(*chosen[:2], marker="*", s=260, color="gold", ec="k", zorder=5, label=f"grasp N{plan.vote.node_index}")
    fixed = m_to_mm(task.fixed_end_m)
    ax.scatter(fixed[0], fixed[1], marker="s", s=60, color="k", zorder=5, label="fixed end")
    g = m_to_mm(np.array(plan.g_m))[1:]
    ax.scatter(g[:, 0], g[:, 1], marker="x", s=60, color="tab:red", zorder=6, label="G_j")
    ends = m_to_mm(np.array([p.arc_points()[-1] for p in plan.routing.primitives if p.name == "insert"]))
    ax.scatter(ends[:, 0], ends[:, 1], marker="v", s=30, color="tab:red", zorder=6, label="insert end")
    labelled: set = set()
    for step in plan.adjust_steps:
        _draw_paths(ax, step, "--", labelled)
    _draw_paths(ax, plan.routing, "-", labelled)
    for a in plan.preprocessing.adjustments:
        start = nodes[a.closest_node - 1]
        dx, dy = m_to_mm(a.translation_m[:2])
        ax.annotate("", (start[0] + dx, start[1] + dy), (start[0], start[1]),
                    arrowprops=dict(arrowstyle="->", color="tab:purple", lw=1.5))
    state = "clear" if plan.clear else f"{len(plan.preprocessing.inside)} node(s) inside circles"
    ax.set_title(f"plan: {plan.design}, {plan.cable}; grasp N{plan.vote.node_index}; {state}", fontsize=10)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


def _circle(centre, radius: float, labelled: bool):
    from matplotlib.patches import Circle

    return Circle(centre, radius, fill=False, ls="--", ec="goldenrod", lw=1.2, label="collision circle" if labelled else None)


def write_plan_plot(path: str | Path, plan, task) -> Path:
    """Write the top view as a PNG (whole or not at all); returns the path."""
    from nailkit.files import atomic_path

    figure = plan_figure(plan, task)
    with atomic_path(path) as tmp:
        figure.savefig(tmp, format="png")
    return Path(path)
