"""The pick-and-place baseline planner: one slot at a time, flat pads, from the perceived TaskConfig.

The common strategy the paper compares against (Jin et al., "Robotic cable routing with
spatial representation", RA-L 2022): for each slot in turn perceive, grasp the cable near the
slot with flat parallel pads (no nails), lift, place the cable into the slot from above,
release, retreat, perceive again. This module plans slot j of the current perception; the
trial re-perceives and calls it again for slot j + 1. World frame = robot base frame (m, z up,
table top from the perceived plane), O_j the slot axis projected on the table, unit.

**Grasp node.** The cable already routed ends at the *anchor* A_j: the fixed end for j = 1,
the exit of slot j-1, S_(j-1) + (w_s(j-1) / 2) O_(j-1), for j >= 2 (its chain arc length
s_A is that of the chain point nearest to A_j; the chain runs fixed end, N_1, ..., N_Q). The
grasped point must end at the place point P = S_j + b O_j, beyond the slot by

    b = L_jaw / 2 + w_s / 2 + delta

(L_jaw the jaw length along the cable, delta the planner's redundancy tolerance: the same
form as the single-grasp offset d^h), so the pads come down clear of the slot's end face and
never over its walls. The cable from A_j to the grasped point must reach, taut, both the laid
path, A_j straight to the slot's entry E_j = S_j - (w_s / 2) O_j then along the channel to P
(length |E_j - A_j| + w_s / 2 + b), and the carry, A_j to P at the carry height; the larger is
the taut length L. The grasp node is the **first node whose chain arc length is at least
s_A + (1 + slack_fraction) L**: on the free side of slot j, with the slack it needs and no
more, skipping nodes inside a slot's collision circle R_s + R_g (R_g of the open flat-pad jaws;
the pads would come down on that slot) while a clear one follows. When the chain ends before
the target, the last node, if it still lies at least s_A + L along (less slack); a cable
shorter than that is a :class:`PlanningError` naming the lengths. A chain cut where the cable runs out of the
image (``TaskConfig.free_end_seen`` False, ``PickAndPlaceSettings.plan_from_stretch_in_view``) is planned alike:
the place needs the cable up to the grasped node only. The plan records whether
the grasp node is clear of every circle. The grasped node lies up to a node spacing past the target, and
laid, that excess bows the stretch beside the slot. With ``taut_lay`` (off by default; measured in
docs/experiments/pick-and-place-lay.md) the place point moves on along O_j until the larger taut length is the
held length (the node's arc length less s_A) over 1 + slack_fraction, so that the laid stretch has the slack
it was given and no more; at most ``LAY_EXTENSION_MAX_M``, and never into another slot's collision circle.

**Heights.** The flat pads' bottom edge lies h_g = R_i + t_tip below the TCP (as the nail tips
do; :mod:`nailkit.planning.hand`). Pinch: TCP at table + h_g + ``pad_table_clearance_m``, so
the pads' bottoms are just above the table and their faces meet the cable at its equator
(the clearance must stay below D_c / 2); the pinched centre then lies
hold = h_g + clearance - D_c / 2 below the TCP. After a place a stiff stretch can stand up out of the
clip: the pads' bottoms come down to ``raised_pad_margin_m`` below the grasp node's perceived underside
(its height less D_c / 2) when that lies above the table's pinch (the tall pads take the cable anywhere
along their face); the carry then lies at least ``lift_m`` above the pinch. Carry: the pads' bottoms
``carry_clearance_m`` above the highest wall top of the task. Place: the held cable's centre
at the slot's mid-height (S_j's height; never lower than resting on the table), so the
stretch the pads hold straight along O_j runs level into the channel between the walls;
the pads, beyond the end face, may go below the wall tops without touching the slot.

**Yaw.** Grasp: the node's cable direction V_g as a line. Place: the slot axis, reached by the
wrist turn that takes V_g (towards the free end) onto +O_j, not -O_j, so the pinched cable is
not turned round on itself (a fold).

**Primitives.** *grasp* (mode tight: open D_c + 2 x jaw clearance above the node, down, close
to the pinch stroke, lift), *place* (up to the carry height, travel above P turning to the
place yaw, down), *release* (open, up by ``approach_height_m``). The pinch stroke is below
D_c by the compression of the cable's squeeze model at the squeeze sized for the carry
(:class:`~nailkit.planning.settings.PickAndPlaceSettings`: the held stretch's weight, inertia,
bending moment and pull across the jaws, from the anchor to the grasped node at the carry height,
times the safety factor), within the gripper's force range. One grasp per slot.
"""

from __future__ import annotations

import math

import numpy as np

from nailkit.errors import DesignError, PlanningError
from nailkit.frames import line_yaw
from nailkit.planning.hand import flat_open_footprint, flat_pad_parameters, jaw_length_mm, nail_height_m
from nailkit.planning.inputs import check_cable_fits, check_task
from nailkit.planning.plan import PickAndPlacePlan, Sequence
from nailkit.planning.preprocess import planar_distances
from nailkit.slots import slot_radius_m
from nailkit.planning.primitives import Grasp, Place, Release, timed_waypoints
from nailkit.planning.settings import PickAndPlaceSettings
from nailkit.planning.single_grasp import table_axes, table_height_m
from nailkit.polyline import arc_lengths, project_on_polyline
from nailkit.units import mm_to_m

LAY_EXTENSION_MAX_M = 0.08
"""Longest move of the place point beyond its b that takes up a grasped node's excess length, m (two node spacings)."""


def chain(task) -> np.ndarray:
    """The perceived cable as a polyline (Q + 1, 3): the fixed end, then N_1..N_Q, m."""
    return np.vstack([np.asarray(task.fixed_end_m, dtype=float), task.node_array])


def anchor(task, slot_index: int) -> tuple[np.ndarray, float, float]:
    """(A_j (3,), its chain arc length s_A, its distance to the chain), m (module docstring)."""
    if slot_index == 1:
        return np.asarray(task.fixed_end_m, dtype=float), 0.0, 0.0
    previous = task.slots[slot_index - 2]
    point = task.slot_centres[slot_index - 2] + previous.length_m / 2 * table_axes(task)[slot_index - 2]
    distance, arc = project_on_polyline(point[None, :], chain(task))
    return point, float(arc[0]), float(distance[0])


def grasp_node(node_arcs, target_arc_m: float, clear) -> int | None:
    """0-based index of the first node whose arc length reaches ``target_arc_m``, the first ``clear`` one
    if any is; None when no node reaches it."""
    reached = np.flatnonzero(np.asarray(node_arcs) >= target_arc_m)
    if reached.size == 0:
        return None
    free = reached[np.asarray(clear, dtype=bool)[reached]]
    return int(free[0] if free.size else reached[0])


def place_yaw(grasp_yaw: float, grasp_direction, axis) -> float:
    """Yaw at the place: ``grasp_yaw`` turned by the angle taking ``grasp_direction`` onto ``axis`` (in (-pi, pi])."""
    turn = math.atan2(axis[1], axis[0]) - math.atan2(grasp_direction[1], grasp_direction[0])
    return grasp_yaw + math.remainder(turn, 2 * math.pi)


def _lay_lengths(a, entry, place_point, carry_centre_z: float, half_length_m: float, beyond_m: float
                 ) -> tuple[float, float]:
    """(laid, carried): the taut lengths from the anchor ``a`` to the grasped point at ``place_point`` laid (straight
    to the slot's ``entry``, then along the channel: its half length and ``beyond_m`` past its centre) and carried
    (straight to above it, the held centre at ``carry_centre_z``), m."""
    laid = float(np.linalg.norm(entry - a)) + half_length_m + beyond_m
    carried = float(np.linalg.norm(np.array([place_point[0], place_point[1], carry_centre_z]) - a))
    return laid, carried


def _lay_extension(a, entry, place_point, axis, carry_centre_z: float, half_length_m: float, beyond_m: float,
                   held_m: float, room_m: float) -> float:
    """How far beyond ``place_point`` along ``axis`` the grasped point goes so that the larger of its laid and
    carried lengths (:func:`_lay_lengths`) is ``held_m``, the held length less the slack: the grasped node lies up to
    a node spacing past the target, and that excess would otherwise bow the laid stretch beside the slot. At most
    ``room_m``, never negative, m."""
    def taut(e: float) -> float:
        return max(_lay_lengths(a, entry, place_point + e * axis, carry_centre_z, half_length_m, beyond_m + e))

    if room_m <= 0 or taut(0.0) >= held_m:
        return 0.0
    if taut(room_m) <= held_m:
        return room_m
    low, high = 0.0, room_m
    for _ in range(40):  # both lengths grow with e: bisection to well under a micrometre
        mid = 0.5 * (low + high)
        low, high = (mid, high) if taut(mid) < held_m else (low, mid)
    return low


def _room_beyond(task, slot_index: int, place_point, axis, radii) -> float:
    """How far the grasped point may move beyond ``place_point`` along ``axis`` while it stays outside every other
    slot's collision circle (``radii``, R_s + R_g), m (0 if it is already inside one)."""
    room = LAY_EXTENSION_MAX_M
    for k, (centre, radius) in enumerate(zip(task.slot_centres, radii), start=1):
        if k == slot_index:
            continue
        d = np.asarray(centre, dtype=float)[:2] - np.asarray(place_point, dtype=float)[:2]
        if d @ d < radius ** 2:
            return 0.0
        along = float(d @ axis[:2])
        across_sq = float(d @ d) - along ** 2
        if across_sq < radius ** 2 and along > 0:  # the line ahead enters this circle
            room = min(room, along - math.sqrt(radius ** 2 - across_sq))
    return room


def _check_slot_index(slot_index, n_slots: int) -> None:
    if isinstance(slot_index, bool) or not isinstance(slot_index, int) or not 1 <= slot_index <= n_slots:
        raise DesignError("slot_index", slot_index, f"must be an integer in [1, {n_slots}] (the task's slots)")


def plan_pick_and_place(
    task, design, cable, slot_index: int, settings: PickAndPlaceSettings | None = None
) -> PickAndPlacePlan:
    """The :class:`PickAndPlacePlan` placing the perceived ``task``'s cable into slot ``slot_index`` (1-based).

    ``design`` gives the gripper and the hand sizes (its nails are not used: flat pads),
    ``cable`` the catalogue cable the pinch is sized for. Rules in the module docstring.
    """
    settings = settings or PickAndPlaceSettings()
    check_task(task)
    _check_slot_index(slot_index, len(task.slots))
    check_cable_fits(task, mm_to_m(cable.diameter_mm))
    if not math.isfinite(task.table_normal[2]) or task.table_normal[2] <= 0.5:
        raise PlanningError(f"table normal {task.table_normal} is not close to +z: the plan assumes a level table")
    d_c = mm_to_m(cable.diameter_mm)
    if not settings.pad_table_clearance_m < d_c / 2:
        raise DesignError(
            "pad_table_clearance_m",
            settings.pad_table_clearance_m,
            f"must be below D_c / 2 = {d_c / 2:g} m of {cable.name}: the flat pads must meet the cable below its "
            "equator",
        )
    j, slot = slot_index, task.slots[slot_index - 1]
    centre, axis = task.slot_centres[j - 1], table_axes(task)[j - 1]
    table_z = table_height_m(task)
    jaw_length, h_g = mm_to_m(jaw_length_mm(design)), nail_height_m(design)
    hold = h_g + settings.pad_table_clearance_m - d_c / 2
    grasp_z = table_z + h_g + settings.pad_table_clearance_m
    carry_z = max(
        table_z + max(s.height_m for s in task.slots) + settings.carry_clearance_m + h_g, grasp_z + settings.lift_m
    )
    beyond = jaw_length / 2 + slot.length_m / 2 + settings.delta_m
    place_point = centre + beyond * axis
    place_point[2] = max(centre[2], table_z + d_c / 2)
    place_z = float(place_point[2] + hold)

    a, s_a, offset = anchor(task, j)
    entry = centre - slot.length_m / 2 * axis
    taut = max(_lay_lengths(a, entry, place_point, carry_z - hold, slot.length_m / 2, beyond))
    target = s_a + (1 + settings.slack_fraction) * taut
    arcs = arc_lengths(chain(task))[1:]
    _, r_g = flat_open_footprint(design, cable.diameter_mm, settings)
    radii = np.array([slot_radius_m(s.length_m, s.width_m) + r_g for s in task.slots])
    clear = np.all(planar_distances(task.node_array, task.slot_centres) >= radii[None, :], axis=1)
    g = grasp_node(arcs, target, clear)
    if g is None:
        if arcs[-1] < s_a + taut:
            seen = "" if task.free_end_seen else " (where it runs out of the image; its free end is out of view)"
            raise PlanningError(
                f"slot {j}: the perceived cable ends {arcs[-1] - s_a:.3f} m along the chain past its anchor{seen}, "
                f"shorter than the {taut:.3f} m it needs taut to be placed"
            )
        g = len(arcs) - 1
    extend = 0.0 if not settings.taut_lay else _lay_extension(
        a, entry, place_point, axis, carry_z - hold, slot.length_m / 2, beyond,
        (arcs[g] - s_a) / (1 + settings.slack_fraction), _room_beyond(task, j, place_point, axis, radii))
    beyond += extend
    place_point = place_point + extend * axis
    node, direction = task.node_array[g], task.direction_array[g]
    grasp_z = max(grasp_z, float(node[2] - d_c / 2 - settings.raised_pad_margin_m + h_g))
    carry_z = max(carry_z, grasp_z + settings.lift_m)
    hand = flat_pad_parameters(design, cable, arcs[g] - s_a, carry_z - hold - table_z - d_c / 2, settings)
    yaw = line_yaw(direction)
    primitives = [
        Grasp(
            slot=j,
            stroke_mm=hand.tight_stroke_mm,
            node=g + 1,
            position_m=(float(node[0]), float(node[1]), grasp_z),
            yaw_rad=yaw,
            open_stroke_mm=hand.open_stroke_mm,
            approach_height_m=settings.approach_height_m,
            lift_m=settings.lift_m,
            mode="tight",
        ),
        Place(
            slot=j,
            stroke_mm=hand.tight_stroke_mm,
            carry_height_m=carry_z,
            position_m=(float(place_point[0]), float(place_point[1]), place_z),
            yaw_rad=place_yaw(yaw, direction, axis),
        ),
        Release(slot=j, stroke_mm=hand.open_stroke_mm, lift_to_m=place_z + settings.approach_height_m),
    ]
    return PickAndPlacePlan(
        design=design.name,
        cable=cable.name,
        settings=settings,
        hand=hand,
        slot=j,
        n_slots=len(task.slots),
        anchor_m=tuple(a.tolist()),
        anchor_arc_m=s_a,
        anchor_offset_m=offset,
        taut_length_m=taut,
        target_arc_m=target,
        node_index=g + 1,
        node_arc_m=float(arcs[g]),
        grasp_clear=bool(clear[g]),
        w_s_m=slot.length_m,
        h_s_m=slot.height_m,
        beyond_m=beyond,
        place_point_m=tuple(place_point.tolist()),
        place_yaw_rad=primitives[1].yaw_rad,
        hold_depth_m=hold,
        carry_height_m=carry_z,
        place_height_m=place_z,
        table_height_m=table_z,
        routing=Sequence(tuple(primitives), timed_waypoints(primitives, settings)),
    )
