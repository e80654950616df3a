"""The single-grasp planner (paper, "Single-Grasp Manipulation Planning"): TaskConfig -> Plan.

Offsets per slot j (O_j the unit slot axis along the route, e_z up):

    d^h_Sj = (w_g / 2 + w_s / 2 + delta) O_j,      d^v_Sj = (h_g / 2 + h_s / 2 + delta) e_z

Guide targets G_j = S_j + d^v_Sj + d^h_Sj (G_0 = the fixed end); insert arc centres
C_1 = the fixed end, C_j = S_(j-1) + d^h_S(j-1) for j >= 2 (where the gripper leaves slot j-1
along O_(j-1)). The paper places the gripper's centre at these points: the middle of the
nails, so the TCP (the points O, at the top of the nails) stands h_g / 2 above each of them.

Deviation (:func:`shaped_guide_points`): the held cable is a stiff beam clamped by the tight
nails and by its anchor (the fixed end's clamp, then the channel of the slot before), so at the
paper's pose it bends across slot j whenever the anchor lies off slot j's axis. Each insert
instead ends where the predicted cable shape runs along the channel
(:func:`nailkit.planning.cable_shape.insert_pose`: shift across the axis and turn, bounded by
``insert_max_shift_m`` / ``insert_max_turn_rad``; both 0 give the paper's points), G_j lies on
the ray from C_j through that end and C_(j+1) is that end.

Sequence: **grasp** N_final (slack); per slot j: **offset** (slack; for j = 1 up to the height
of G_j; from j = 2 on, from C_j where the previous insert ended, a climb to the height of G_j
while moving 2 |C_j - S_(j-1)| on along the held cable's direction there: a vertical rise at C_j
would lift the cable out of slot j-1; deviation: no steeper than a cantilever from slot j-1's channel
to the nails bends under ``climb_tension_limit_n``, :func:`climb_points`: a stiff cable lifted close
to the slot's exit was torn out of the slack nails), **guide** (slack, straight to G_j, turning the yaw onto
the insert's direction), **insert** (tight, the arc about C_j of radius |G_j - C_j|
down to the tips ``insert_tip_clearance_m`` above the table: the gripper stands d^h past the
slot's end, so the nails clear its walls, and the held cable goes as deep into the channel as
the tips allow; deviation: the paper stops with the middle of the nails at S_j's height, which
left the cable higher in the channel (16 against 17 of 45 slots routed, benchmark in README);
deviation: the radius grows along the arc by ``insert_growth_scale`` x the held stretch's predicted
excess length, :func:`held_stretch_excess_m`: the tight nails keep the length of the S the stretch hangs
in at G_j, and a stiff cable takes up what a circle does not give back by bowing up over the slot);
finally **release**
to the gripper's full usable stroke: the taut cable pulls sideways against one jaw as the jaws
open, and at the open stroke that jaw's nail still carries it up on the lift.
The planner reads only the TaskConfig, the design and the catalogue cable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nailkit.errors import DesignError, PlanningError
from nailkit.frames import line_yaw, nearest_line_yaw
from nailkit.planning.cable_shape import hermite_curve, insert_pose
from nailkit.planning.hand import hand_parameters
from nailkit.planning.inputs import check_cable_fits, check_task
from nailkit.planning.plan import Plan, Sequence
from nailkit.planning.preprocess import clamp_keep_out_m, collision_radii_m, nodes_inside, preprocess
from nailkit.slots import slot_radius_m
from nailkit.planning.primitives import Adjust, Grasp, Guide, Insert, Offset, Release, timed_waypoints
from nailkit.planning.settings import PlannerSettings
from nailkit.planning.voting import vote_grasp_node
from nailkit.units import mm_to_m

E_Z = np.array([0.0, 0.0, 1.0])
CLIMB_SAMPLES = 12
"""Points of a climb from a seated slot (:func:`climb_points`)."""
CLIMB_MIN_STEP_M = 1e-6
"""Shortest step between two points of a climb, m: nearer points are one (their move would take no time)."""


def table_axes(task) -> np.ndarray:
    """Slot axes O_j projected onto the table plane, unit (K, 3): d^h is a horizontal offset."""
    axes = task.slot_axes * (1.0, 1.0, 0.0)
    return axes / np.linalg.norm(axes, axis=1, keepdims=True)


def past_end_m(w_g_m: float, w_s_m, delta_m: float):
    """|d^h| = w_g / 2 + w_s / 2 + delta: how far past a slot's centre along its axis the TCP ends its insert, m
    (scalar or per slot)."""
    return w_g_m / 2 + np.asarray(w_s_m) / 2 + delta_m


def slot_offsets(task, w_g_m: float, h_g_m: float, delta_m: float) -> tuple[np.ndarray, np.ndarray]:
    """(d^h, d^v), each (K, 3), m; d^h along the slot axes O_j."""
    w_s = np.array([s.length_m for s in task.slots])
    h_s = np.array([s.height_m for s in task.slots])
    d_h = past_end_m(w_g_m, w_s, delta_m)[:, None] * table_axes(task)
    d_v = (h_g_m / 2 + h_s / 2 + delta_m)[:, None] * E_Z
    return d_h, d_v


def guide_points(task, d_h: np.ndarray, d_v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(G (K + 1, 3) with G_0 the fixed end, arc centres C (K, 3)), m."""
    centres = task.slot_centres
    fixed = np.asarray(task.fixed_end_m, dtype=float)
    g = np.vstack([fixed, centres + d_v + d_h])
    arc_centres = np.vstack([fixed, (centres + d_h)[:-1]])
    return g, arc_centres


def shaped_guide_points(task, d_h: np.ndarray, d_v: np.ndarray, footprint_radius_m: float, tcp_above_g: float,
                        end_z: float, settings, corrections=()) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    """(G (K + 1, 3), arc centres C (K, 3), held-cable directions (K, 3), the inserts' end poses (K
    :class:`~nailkit.planning.cable_shape.InsertPose`, empty for the paper's points)) with each insert ending where
    the predicted cable lies along its slot (:func:`nailkit.planning.cable_shape.insert_pose`), m; ``corrections``
    (shift m, turn rad, farther along m) per slot, as many as given, are added to the fitted ends
    (:mod:`insert_check`).

    The anchor of slot 1 is the fixed end (the cable's perceived direction there), of slot j >= 2 the
    exit of slot j-1 (its axis); C_j is where the insert before ended (C_1 the fixed end); G_j lies at
    the paper's height on the ray from C_j through the insert's end, so that the arc about C_j ends there.
    With both bounds of the fit 0 these are the paper's points (:func:`guide_points`).
    """
    axes = table_axes(task)
    g, arc_centres = guide_points(task, d_h, d_v)
    directions = axes.copy()
    if settings.insert_max_shift_m == 0 and settings.insert_max_turn_rad == 0 and not any(map(any, corrections)):
        return g, arc_centres, directions, []  # the paper's G_j = S_j + d^v + d^h
    poses = []
    anchor, anchor_dir = np.asarray(task.fixed_end_m, dtype=float), task.direction_array[0] * (1.0, 1.0, 0.0)
    for j, (slot, centre, axis) in enumerate(zip(task.slots, task.slot_centres, axes)):
        pose = insert_pose(
            anchor[:2],
            anchor_dir[:2],
            centre[:2],
            axis[:2],
            slot.length_m,
            float(np.linalg.norm(d_h[j])),
            footprint_radius_m,
            settings.insert_max_shift_m,
            settings.insert_max_turn_rad,
            correction=corrections[j] if j < len(corrections) else (0.0, 0.0, 0.0),
        )
        poses.append(pose)
        directions[j] = (*pose.direction, 0.0)
        c = arc_centres[j] + tcp_above_g * E_Z
        end = np.array([*pose.position_xy_m, end_z])
        g_z = g[j + 1][2] + tcp_above_g
        ray = end[:2] - c[:2]
        reach = float(np.linalg.norm(ray))
        horizontal_sq = reach**2 + (end_z - c[2]) ** 2 - (g_z - c[2]) ** 2
        horizontal = math.sqrt(horizontal_sq) if horizontal_sq > 0 else 0.0
        g[j + 1, :2] = c[:2] + ray / reach * horizontal if reach > 0 else end[:2]
        if j + 1 < len(task.slots):
            arc_centres[j + 1, :2] = end[:2]
        anchor, anchor_dir = centre + slot.length_m / 2 * axis, axis
    return g, arc_centres, directions, poses


def insert_end_height_m(table_z: float, hand, settings) -> float:
    """TCP height where every insert ends: the nail tips ``insert_tip_clearance_m`` above the table, m."""
    return table_z + hand.h_g_m + settings.insert_tip_clearance_m


def _grasp(node: int, slot, task, hand, grasp_z: float, settings) -> Grasp:
    point = task.node_array[node - 1]
    yaw = line_yaw(task.direction_array[node - 1])
    return Grasp(
        slot=slot,
        stroke_mm=hand.slack_stroke_mm,
        node=node,
        position_m=(float(point[0]), float(point[1]), grasp_z),
        yaw_rad=yaw,
        open_stroke_mm=hand.open_stroke_mm,
        approach_height_m=settings.approach_height_m,
        lift_m=settings.lift_m,
    )


def held_stretch_excess_m(span_m: float, height_m: float) -> float:
    """Length of the held stretch's predicted S beyond its span, m: the cable clamped level at its anchor and
    at the nails ``height_m`` higher and ``span_m`` farther (:func:`nailkit.planning.cable_shape.hermite_curve`),
    about 0.6 h^2 / L (a half-cosine S: pi^2 h^2 / 16 L); 0 for a level stretch.

    The tight nails keep this length while the insert lowers the cable into the channel, where it has to lie
    straight; the radius of a circular arc does not make room for it.
    """
    if span_m <= 0:
        raise PlanningError(f"held stretch: span {span_m} m must be positive")
    curve = hermite_curve((0.0, 0.0), (1.0, 0.0), (span_m, height_m), (1.0, 0.0))
    return float(np.linalg.norm(np.diff(curve, axis=0), axis=1).sum()) - span_m


def _insert(j: int, centre: np.ndarray, start: np.ndarray, end_z: float, hand, settings) -> Insert:
    horizontal = float(np.linalg.norm(start[:2] - centre[:2]))
    growth = settings.insert_growth_scale * held_stretch_excess_m(horizontal, float(start[2] - centre[2])) \
        if horizontal > 0 else 0.0
    radius = float(np.linalg.norm(start - centre)) + growth
    if horizontal == 0.0 or not end_z < start[2] or abs(end_z - centre[2]) > radius:
        raise PlanningError(
            f"slot {j}: no insert arc from G_{j} at height {start[2]:.4f} m about its centre at height {centre[2]:.4f} "
            "m "
            f"(radius {radius:.4f} m, horizontal {horizontal:.4f} m) down to {end_z:.4f} m"
        )
    return Insert(
        slot=j,
        stroke_mm=hand.tight_stroke_mm,
        centre_m=tuple(centre.tolist()),
        start_m=tuple(start.tolist()),
        end_height_m=end_z,
        arc_step_deg=settings.arc_step_deg,
        radius_growth_m=growth,
    )


def climb_length_m(start, direction, slot_centre, wanted_m: float, keep_out_m: float) -> float:
    """Longest run, at most ``wanted_m``, from ``start`` along the unit ``direction`` (table plane) whose points all
    stay ``keep_out_m`` or farther from ``slot_centre``; 0 when even the start is nearer, m."""
    rel = (np.asarray(slot_centre, dtype=float) - np.asarray(start, dtype=float))[:2]
    u = np.asarray(direction, dtype=float)[:2]
    along = float(rel @ u)
    lateral_sq = float(rel @ rel) - along**2
    if float(rel @ rel) < keep_out_m**2:
        return 0.0
    if along <= 0 or lateral_sq >= keep_out_m**2:
        return wanted_m  # the run moves away from the slot, or passes it wide enough
    return float(min(wanted_m, max(0.0, along - math.sqrt(keep_out_m**2 - lateral_sq))))


def footprint_run_m(start, direction, yaw_rad: float, half_along_m: float, half_across_m: float, slot,
                    slot_centre, slot_axis, margin_m: float) -> float:
    """Longest run from ``start`` along the unit ``direction`` (table plane) over which the hand's rectangular
    footprint (``half_along_m`` along ``yaw_rad``, ``half_across_m`` across) keeps ``margin_m`` clear of ``slot``'s
    footprint rectangle about ``slot_centre`` along ``slot_axis`` (the slot grown by the margin on every side); 0 when
    the start is nearer, ``math.inf`` when the run never meets it, m. Separating axes of the moving rectangle."""
    hand_axes = np.array([[math.cos(yaw_rad), math.sin(yaw_rad)], [-math.sin(yaw_rad), math.cos(yaw_rad)]])
    along = np.asarray(slot_axis, dtype=float)[:2] / np.linalg.norm(np.asarray(slot_axis, dtype=float)[:2])
    slot_axes = np.array([along, [-along[1], along[0]]])
    hand_half = np.array([half_along_m, half_across_m])
    slot_half = np.array([slot.length_m / 2, slot.width_m / 2]) + margin_m
    rel = np.asarray(slot_centre, dtype=float)[:2] - np.asarray(start, dtype=float)[:2]
    u = np.asarray(direction, dtype=float)[:2]
    enter, leave = -math.inf, math.inf  # the runs r over which the rectangles overlap on every axis
    for k in (*hand_axes, *slot_axes):
        reach = float(np.abs(hand_axes @ k) @ hand_half + np.abs(slot_axes @ k) @ slot_half)
        gap, speed = float(rel @ k), float(u @ k)  # the slot's centre ahead of the hand's on k, and r's rate
        if abs(speed) < 1e-12:
            if abs(gap) >= reach:
                return math.inf  # separated on k for every r
            continue
        lo, hi = sorted(((gap - reach) / speed, (gap + reach) / speed))
        enter, leave = max(enter, lo), min(leave, hi)
    if enter >= leave or leave <= 0:
        return math.inf
    return max(0.0, enter)


def climb_points(start, direction, exit_xy, top_z: float, line_run_m: float, allowed_run_m: float, nail_half_m: float,
                 bending_stiffness_nm2: float, force_limit_n: float, samples: int = CLIMB_SAMPLES) -> list[np.ndarray]:
    """TCP points of the climb from a seated slot (``start``, just past its exit ``exit_xy``) on along the table-plane
    unit ``direction`` up to ``top_z``, m.

    The held stretch is a cantilever clamped in the slot's channel and loaded at the nails' near edge, a free span
    s = (p - exit) . direction - ``nail_half_m`` from it: lifting it by dz there takes F = 3 EI dz / s^3. The climb
    rises no faster than ``force_limit_n`` allows (dz = F s^3 / 3 EI: late, where the span is long) and no faster
    than the straight line up to ``top_z`` over ``line_run_m`` (the paper-like slope that keeps a limp cable in its
    channel); both runs end where the next slot's keep-out begins (``allowed_run_m``), where a climb still below
    ``top_z`` rises the rest vertically, beyond the limit. A limp cable follows the straight line alone.
    """
    start, u = np.asarray(start, dtype=float), np.asarray(direction, dtype=float)
    rise, line_run = top_z - start[2], min(line_run_m, allowed_run_m)
    if rise <= 0 or line_run <= 0:
        return [np.array([*start[:2], max(top_z, start[2])])]
    span0 = float((start[:2] - np.asarray(exit_xy, dtype=float)) @ u[:2]) - nail_half_m
    needed = (3 * bending_stiffness_nm2 * rise / force_limit_n) ** (1 / 3) - span0
    runs = np.linspace(0.0, min(max(line_run, needed), allowed_run_m), samples + 1)[1:]
    span = np.maximum(span0 + runs, 0.0)
    z = start[2] + np.minimum.reduce([force_limit_n * span**3 / (3 * bending_stiffness_nm2), rise * runs / line_run,
                                      np.full_like(runs, rise)])
    points = [np.array([*(start[:2] + r * u[:2]), h]) for r, h in zip(runs, z)]
    if points[-1][2] < top_z:
        points.append(np.array([*points[-1][:2], top_z]))
    kept = []  # no zero-length step (a timed waypoint needs time to reach): points apart from their predecessor
    for point in points:
        if np.linalg.norm(point - (kept[-1] if kept else start)) > CLIMB_MIN_STEP_M:
            kept.append(point)
    return kept or [np.array([*start[:2], top_z])]


def routing_primitives(task, vote, hand, g, arc_centres, directions, tcp_above_g: float, table_z: float, settings,
                       release_stroke_mm: float, bending_stiffness_nm2: float) -> list:
    """Grasp, offset / guide / insert per slot, release to ``release_stroke_mm`` (module docstring)."""
    grasp_z = table_z + hand.h_g_m
    grasp = _grasp(vote.node_index, None, task, hand, grasp_z, settings)
    primitives = [grasp]
    position, yaw = np.asarray(grasp.position_m) + settings.lift_m * E_Z, grasp.yaw_rad
    for j, (slot, axis) in enumerate(zip(task.slots, directions), start=1):
        target = g[j] + tcp_above_g * E_Z
        if j == 1:
            via = [(position[0], position[1], target[2])]
        else:
            # the gripper stands at C_j, just past slot j-1 with the cable in its channel: a vertical rise
            # there lifts the cable out, so it climbs on a slope, on along the held cable's direction there
            # (2 |C_j - S_(j-1)|, shortened so that its footprint keeps clear of slot j's)
            # and no steeper than the held stretch's bending force allows (climb_points)
            line_run = 2 * float(np.linalg.norm(arc_centres[j - 1][:2] - task.slot_centres[j - 2][:2]))
            if settings.climb_keep_out == "footprints":
                allowed = footprint_run_m(position, directions[j - 2], yaw, hand.jaw_length_m / 2,
                                          mm_to_m(hand.slack_stroke_mm) / 2 + hand.jaw_back_m, slot,
                                          task.slot_centres[j - 1], table_axes(task)[j - 1], settings.delta_m)
            else:
                keep_out = slot_radius_m(slot.length_m, slot.width_m) + hand.r_g_m
                allowed = climb_length_m(position, directions[j - 2], task.slot_centres[j - 1], math.inf, keep_out)
            before = task.slots[j - 2]
            exit_xy = task.slot_centres[j - 2][:2] + before.length_m / 2 * table_axes(task)[j - 2][:2]
            via = climb_points(position, directions[j - 2], exit_xy, target[2], line_run, allowed, hand.w_g_m / 2,
                               bending_stiffness_nm2, settings.climb_tension_limit_n)
        limit = settings.climb_tension_limit_n if j > 1 else None
        primitives.append(Offset(slot=j, stroke_mm=hand.slack_stroke_mm, via_m=tuple(tuple(map(float, v)) for v in via),
                                 tension_limit_n=limit))
        yaw = nearest_line_yaw(line_yaw(axis), yaw)
        primitives.append(Guide(slot=j, stroke_mm=hand.slack_stroke_mm, end_m=tuple(target.tolist()), yaw_rad=yaw))
        insert = _insert(
            j,
            arc_centres[j - 1] + tcp_above_g * E_Z,
            target,
            insert_end_height_m(table_z, hand, settings),
            hand,
            settings,
        )
        primitives.append(insert)
        position = insert.arc_points()[-1]
    primitives.append(
        Release(slot=len(task.slots), stroke_mm=release_stroke_mm, lift_to_m=grasp_z + settings.approach_height_m)
    )
    return primitives


def adjust_primitives(adjustment, task, hand, table_z: float, settings) -> list:
    """Grasp N_k, carry it by T, lower, release."""
    grasp_z = table_z + hand.h_g_m
    return [
        _grasp(adjustment.adjust_node, adjustment.slot, task, hand, grasp_z, settings),
        Adjust(
            slot=adjustment.slot, stroke_mm=hand.slack_stroke_mm, translation_m=adjustment.translation_m,
            lower_to_m=grasp_z,
        ),
        Release(slot=adjustment.slot, stroke_mm=hand.open_stroke_mm, lift_to_m=grasp_z + settings.approach_height_m),
    ]


def table_height_m(task) -> float:
    """Height of the perceived table plane normal . p = offset at the world origin, m."""
    return task.table_offset_m / task.table_normal[2]


def plan_single_grasp(task, design, cable, settings: PlannerSettings | None = None, adjust_round: int = 0,
                      insert_corrections=(), previous=None) -> Plan:
    """The :class:`Plan` for one perceived ``task`` (TaskConfig), nail ``design`` and catalogue ``cable``.

    ``adjust_round`` counts the adjust rounds already executed; from ``settings.max_adjust_rounds``
    on the plan carries no adjust step and reports the nodes still inside a circle. ``insert_corrections``
    (shift m, turn rad, farther along m) per slot from the first: added to the inserts' fitted ends (a retry after
    a check, :mod:`nailkit.planning.insert_check`). ``previous``: the last round's
    :class:`~nailkit.planning.preprocess.Preprocessing`, whose adjust steps were executed before ``task`` was
    perceived; when they moved the cable by less than ``settings.min_adjust_progress`` of what they asked, the plan
    carries no adjust step (``preprocessing.stalled``).
    """
    settings = settings or PlannerSettings()
    rounds = settings.max_adjust_rounds
    if isinstance(adjust_round, bool) or not isinstance(adjust_round, int) or not 0 <= adjust_round <= rounds:
        raise DesignError("adjust_round", adjust_round, f"must be an integer in 0..{rounds} (max_adjust_rounds)")
    shape = _route_shape(task, design, cable, settings, insert_corrections)
    vote, hand, table_z = shape.vote, shape.hand, shape.table_z
    keep_out = clamp_keep_out_m(cable.bending_stiffness_nm2, settings.lift_m, settings.clamp_lift_force_n)
    pre = preprocess(task, hand.r_g_m, adjust_round, settings.max_adjust_rounds, previous,
                     settings.min_adjust_progress, keep_out, settings.adjust_steps_per_look)
    routing = routing_primitives(task, vote, hand, shape.g, shape.arc_centres, shape.directions, shape.tcp_above_g,
                                 table_z, settings, design.max_stroke_mm, cable.bending_stiffness_nm2)
    adjust_steps = tuple(
        Sequence(tuple(p), timed_waypoints(p, settings))
        for p in (adjust_primitives(a, task, hand, table_z, settings) for a in pre.adjustments)
    )
    return Plan(
        design=design.name, cable=cable.name, settings=settings, hand=hand, preprocessing=pre,
        adjust_steps=adjust_steps, vote=vote,
        w_s_m=tuple(s.length_m for s in task.slots), h_s_m=tuple(s.height_m for s in task.slots),
        g_m=tuple(tuple(p) for p in shape.g.tolist()), arc_centre_m=tuple(tuple(p) for p in shape.arc_centres.tolist()),
        tcp_above_g_m=shape.tcp_above_g, table_height_m=table_z,
        routing=Sequence(tuple(routing), timed_waypoints(routing, settings)),
    )


@dataclass(frozen=True)
class RouteShape:
    """The planner's geometry of one task before its primitives: the grasp vote, the hand, the table height, the
    guide points G (K + 1, 3), arc centres C (K, 3), held-cable directions (K, 3) and the inserts' end poses."""

    vote: object
    hand: object
    table_z: float
    g: np.ndarray
    arc_centres: np.ndarray
    directions: np.ndarray
    tcp_above_g: float
    insert_poses: tuple


def _voted_grasp(task, design, cable, settings: PlannerSettings):
    """The grasp node's vote and the hand's parameters for it. With ``settings.grasp_clear_of_circles`` the vote
    leaves out the candidates inside a collision circle (R_g of the first vote's hand), unless all are."""
    def voted(excluded=()):
        vote = vote_grasp_node(task.node_array, task.direction_array, task.cable_length_m, task.fixed_end_m,
                               task.slot_centres[0], task.slot_axes[0], excluded)
        lifted = task.cable_length_m / len(task.nodes) * vote.node_index
        return vote, hand_parameters(design, cable, lifted, settings)

    vote, hand = voted()
    if not settings.grasp_clear_of_circles:
        return vote, hand
    inside = {i - 1 for _, i in nodes_inside(task.node_array, task.slot_centres, collision_radii_m(task, hand.r_g_m))}
    return voted(inside) if vote.node_index - 1 in inside else (vote, hand)


def _route_shape(task, design, cable, settings: PlannerSettings, insert_corrections=()) -> RouteShape:
    check_task(task)
    if not task.free_end_seen:
        raise PlanningError("the single-grasp plan needs the whole cable: the task's chain ends where the cable runs "
                            "out of the image (free_end_seen is false)")
    check_cable_fits(task, mm_to_m(cable.diameter_mm))
    if not math.isfinite(task.table_normal[2]) or task.table_normal[2] <= 0.5:
        raise PlanningError(f"table normal {task.table_normal} is not close to +z: the plan assumes a level table")
    vote, hand = _voted_grasp(task, design, cable, settings)
    table_z = table_height_m(task)
    d_h, d_v = slot_offsets(task, hand.w_g_m, hand.h_g_m, settings.delta_m)
    tcp_above_g = hand.h_g_m / 2
    g, arc_centres, directions, poses = shaped_guide_points(
        task, d_h, d_v, hand.r_g_m, tcp_above_g, insert_end_height_m(table_z, hand, settings), settings,
        tuple(insert_corrections))
    return RouteShape(vote, hand, table_z, g, arc_centres, directions, tcp_above_g, tuple(poses))


def insert_end_poses(task, design, cable, settings: PlannerSettings | None = None, insert_corrections=()) -> tuple:
    """The inserts' end poses (:class:`~nailkit.planning.cable_shape.InsertPose` per slot) the single-grasp plan of
    the same arguments uses (:func:`plan_single_grasp`); empty for the paper's points."""
    settings = settings or PlannerSettings()
    return _route_shape(task, design, cable, settings, insert_corrections).insert_poses
