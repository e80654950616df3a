"""Top view of a plan: slots, collision circles, nodes coloured by vote, G_j and the tool paths.

A pick-and-place plan gets its own figure: the top view (anchor, the cable laid, grasp node,
place point, tool path) beside the heights over time (TCP, pad bottoms, wall tops, table).
Matplotlib :class:`~matplotlib.figure.Figure` objects (no pyplot, no global state), in millimetres.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nailkit.figure_text import wrap_title
from nailkit.planning.pick_and_place import chain
from nailkit.planning.plan import PICK_AND_PLACE
from nailkit.polyline import arc_lengths
from nailkit.slots import footprint_frame, footprint_outline_m, slot_radius_m
from nailkit.units import m_to_mm

PATH_COLOURS = {"grasp": "tab:blue", "offset": "tab:olive", "guide": "tab:green", "insert": "tab:red",
                "adjust": "tab:purple", "place": "tab:orange", "release": "tab:gray"}
"""Line colour of each primitive's path."""
TITLE_CHARS = 85
"""Title line width of the top views (10-11 in wide, legend beside, 10 pt), characters."""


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
    _draw_task(ax, task)
    for j, (slot, radius) in enumerate(zip(task.slots, plan.preprocessing.collision_radius_m), start=1):
        ax.add_patch(_circle(m_to_mm(slot.centre_m[:2]), m_to_mm(radius), j == 1))
    nodes = m_to_mm(task.node_array)
    votes = np.zeros(len(nodes))
    votes[np.array(plan.vote.candidates) - 1] = plan.vote.votes
    candidate = np.zeros(len(nodes), dtype=bool)
    candidate[np.array(plan.vote.candidates) - 1] = True
    ax.scatter(nodes[~candidate, 0], nodes[~candidate, 1], s=14, color="0.6", zorder=3, label="node")
    points = ax.scatter(nodes[candidate, 0], nodes[candidate, 1], s=40, c=votes[candidate], cmap="viridis",
                        vmin=0, vmax=50, ec="k", lw=0.5, zorder=4, label="candidate (colour: votes)")
    fig.colorbar(points, ax=ax, shrink=0.5, location="bottom", label="votes of 50 (candidates)")
    for n in np.flatnonzero(votes > 0):
        ax.annotate(
            f"{int(votes[n])}", nodes[n, :2], textcoords="offset points", xytext=(4, 6), fontsize=7, color="0.15"
        )
    chosen = nodes[plan.vote.node_index - 1]
    ax.scatter(*chosen[:2], marker="*", s=260, color="gold", ec="k", zorder=5, label=f"grasp N{plan.vote.node_index}")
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
    ax.set_title(wrap_title(f"plan: {plan.design}, {plan.cable}; grasp N{plan.vote.node_index}; {state}",
                            TITLE_CHARS), fontsize=10)
    _finish_top_view(ax)
    return fig


def _draw_task(ax, task) -> None:
    """Slots (footprint, name, axis arrow), the node chain and the fixed end."""
    for j, slot in enumerate(task.slots, start=1):
        outline = m_to_mm(footprint_outline_m(slot.centre_m, slot.axis, slot.length_m, slot.width_m))
        ax.fill(outline[:, 0], outline[:, 1], color="0.75", ec="0.3", lw=1.0, label="slot" if j == 1 else None)
        cx, cy = m_to_mm(slot.centre_m[:2])
        ax.annotate(f"S{j}", (cx, cy), textcoords="offset points", xytext=(6, -12), fontsize=9)
        ax.annotate(
            "",
            (cx + 25 * slot.axis[0], cy + 25 * slot.axis[1]),
            (cx, cy),
            arrowprops=dict(arrowstyle="->", color="0.1", lw=1.2),
        )
    nodes = m_to_mm(task.node_array)
    ax.plot(nodes[:, 0], nodes[:, 1], "-", color="0.55", lw=1.0, zorder=1)
    fixed = m_to_mm(task.fixed_end_m)
    ax.scatter(fixed[0], fixed[1], marker="s", s=60, color="k", zorder=5, label="fixed end")


def _finish_top_view(ax) -> None:
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)


def pick_and_place_figure(plan, task):
    """Top view and heights over time of a :class:`~nailkit.planning.plan.PickAndPlacePlan` over its ``task``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 8.5), dpi=110, layout="constrained")
    top, side = fig.subplots(2, 1, height_ratios=(3, 1.3))
    _draw_task(top, task)
    for j, slot in enumerate(task.slots, start=1):  # the circles the grasp node keeps out of
        top.add_patch(
            _circle(
                m_to_mm(slot.centre_m[:2]),
                m_to_mm(slot_radius_m(slot.length_m, slot.width_m) + plan.hand.r_g_m),
                j == 1,
            )
        )
    nodes = m_to_mm(task.node_array)
    top.scatter(nodes[:, 0], nodes[:, 1], s=14, color="0.6", zorder=3, label="node")
    node = plan.node_index - 1
    anchor = m_to_mm(plan.anchor_m)
    cable = chain(task)
    arcs = arc_lengths(cable)
    start = [np.interp(plan.anchor_arc_m, arcs, m_to_mm(cable[:, k])) for k in range(2)]
    arcs = arcs[1:]
    laid = nodes[(np.arange(len(nodes)) <= node) & (arcs > plan.anchor_arc_m), :2]
    top.plot(*np.vstack([start, laid]).T, "-", color="tab:cyan", lw=3, alpha=0.6, zorder=2,
             label=f"cable to place ({m_to_mm(plan.node_arc_m - plan.anchor_arc_m):.0f} mm)")
    top.scatter(*anchor[:2], marker="D", s=50, color="tab:cyan", ec="k", zorder=5, label="anchor A_j")
    top.scatter(*nodes[node, :2], marker="*", s=260, color="gold", ec="k", zorder=6, label=f"grasp N{plan.node_index}")
    slot = task.slots[plan.slot - 1]
    _, axis, _ = footprint_frame(slot.centre_m, slot.axis)
    place = m_to_mm(np.array(plan.place_point_m))
    entry = m_to_mm(np.array(slot.centre_m[:2]) - slot.length_m / 2 * axis)
    top.plot([entry[0], place[0]], [entry[1], place[1]], ":", color="tab:orange", lw=2, label="cable as placed (axis)")
    top.scatter(*place[:2], marker="P", s=90, color="tab:orange", ec="k", zorder=6, label="place point P")
    half_along = plan.hand.jaw_length_m / 2
    jaws = footprint_outline_m(
        plan.place_point_m, axis, 2 * half_along, 2 * np.sqrt(plan.hand.r_g_m**2 - half_along**2)
    )
    top.plot(*m_to_mm(jaws).T, "-", color="tab:orange", lw=1.0, label="open jaws at the release")
    _draw_paths(top, plan.routing, "-", set())
    inside = "" if plan.grasp_clear else " (inside a circle)"
    top.set_title(wrap_title(f"pick-and-place plan: {plan.design} (flat pads), {plan.cable}; slot {plan.slot} of "
                             f"{plan.n_slots}: grasp N{plan.node_index}{inside}, "
                             f"place {m_to_mm(plan.beyond_m):.1f} mm beyond S{plan.slot}", TITLE_CHARS), fontsize=10)
    _finish_top_view(top)
    w = plan.routing.waypoints
    t, z = np.array(w.t_s), m_to_mm(w.positions()[:, 2])
    table = m_to_mm(plan.table_height_m)
    side.plot(t, z, "-o", ms=3, color="tab:blue", label="TCP")
    side.plot(t, z - m_to_mm(plan.hand.pad_depth_m), "-", color="tab:brown", label="pad bottoms")
    side.axhline(table + m_to_mm(plan.h_s_m), color="0.4", ls="--", lw=1, label=f"S{plan.slot} wall tops")
    side.axhline(table, color="k", lw=1.2, label="table")
    side.set_xlabel("t (s)")
    side.set_ylabel("z (mm)")
    side.grid(True, lw=0.3)
    side.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig





def _circle(centre, radius: float, labelled: bool):
    from matplotlib.patches import Circle

    return Circle(
        centre, radius, fill=False, ls="--", ec="goldenrod", lw=1.2, label="collision circle" if labelled else None
    )


def write_plan_plot(path: str | Path, plan, task) -> Path:
    """Write the top view as a PNG (whole or not at all); returns the path."""
    from nailkit.files import atomic_path

    figure = pick_and_place_figure(plan, task) if plan.strategy == PICK_AND_PLACE else plan_figure(plan, task)
    with atomic_path(path) as tmp:
        figure.savefig(tmp, format="png")
    return Path(path)
