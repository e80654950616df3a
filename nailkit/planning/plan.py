"""The Plan: everything an executor needs, as data with a JSON round trip.

A plan holds the adjust steps (each a grasp / adjust / release sequence) and the routing
sequence (grasp, then offset, guide, insert per slot, then release). Each sequence is its
primitives plus timed waypoints (t_s, TCP position_m (3,), yaw_rad, stroke_mm, primitive
index); linear interpolation between consecutive waypoints is the intended motion. How to run
it: while ``adjustments`` is non-empty, execute them, perceive again and re-plan with
``adjust_round + 1``; otherwise execute ``routing``. Geometry is in the world frame = robot
base frame (m, z up, table top z = 0), conventions in :mod:`nailkit.planning.primitives`.

:class:`PickAndPlacePlan` is the baseline's plan of one slot (grasp, place, release with flat
pads; no adjust steps): the same schema and keys where they apply, told apart by
``strategy``. :func:`plan_from_dict` reads either.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import ClassVar

from nailkit.errors import InputFileError, PlanningError
from nailkit.planning.hand import FlatPadParameters, HandParameters
from nailkit.planning.preprocess import Adjustment, Preprocessing
from nailkit.planning.primitives import Waypoints, primitive_from_dict, primitive_to_dict
from nailkit.planning.settings import PickAndPlaceSettings, PlannerSettings
from nailkit.planning.voting import VoteTable

PLAN_SCHEMA = "nailkit.plan/1"
"""Schema name and version of the plan JSON."""
SINGLE_GRASP, PICK_AND_PLACE = "single-grasp", "pick-and-place"
"""The planner strategies (the JSON's ``strategy``; a document without it is single-grasp)."""
STRATEGIES = (SINGLE_GRASP, PICK_AND_PLACE)
"""Every strategy, in the order tables and benchmarks list them (the one home of the names: planning and routing
import them from here)."""

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Sequence:
    """Primitives executed in one go, with their timed waypoints."""

    primitives: tuple
    """Typed primitives (:mod:`nailkit.planning.primitives`), in order."""
    waypoints: Waypoints
    """Timed waypoints of the whole sequence."""

    @property
    def duration_s(self) -> float:
        return self.waypoints.t_s[-1] if len(self.waypoints) else 0.0

    def primitive_records(self) -> list[dict]:
        """Per primitive: name, slot, mode, stroke_mm, parameters, its waypoints and duration_s."""
        w = self.waypoints
        records, t_end = [], 0.0
        for index, primitive in enumerate(self.primitives):
            rows = [n for n, p in enumerate(w.primitive) if p == index]
            t_last = w.t_s[rows[-1]] if rows else t_end
            records.append({
                **primitive_to_dict(primitive),
                "waypoints_m": [list(w.position_m[n]) for n in rows],
                "waypoint_range": [rows[0], rows[-1]] if rows else None,
                "duration_s": t_last - t_end,
            })
            t_end = t_last
        return records

    def to_dict(self) -> dict:
        w = self.waypoints
        return {
            "primitives": self.primitive_records(),
            "waypoints": {"t_s": list(w.t_s), "position_m": [list(p) for p in w.position_m], "yaw_rad": list(w.yaw_rad),
                          "stroke_mm": list(w.stroke_mm), "primitive": list(w.primitive)},
            "duration_s": self.duration_s,
        }

    @classmethod
    def from_dict(cls, data: dict) -> "Sequence":
        w = data["waypoints"]
        return cls(
            primitives=tuple(primitive_from_dict(p) for p in data["primitives"]),
            waypoints=Waypoints(
                t_s=tuple(float(t) for t in w["t_s"]),
                position_m=tuple(tuple(float(x) for x in p) for p in w["position_m"]),
                yaw_rad=tuple(float(y) for y in w["yaw_rad"]),
                stroke_mm=tuple(float(s) for s in w["stroke_mm"]),
                primitive=tuple(int(i) for i in w["primitive"]),
            ),
        )


def _header(plan) -> dict:
    return {"schema": plan.schema, "strategy": plan.strategy, "design": plan.design, "cable": plan.cable}


def _footer(plan) -> dict:
    return {"table_height_m": plan.table_height_m, "hand": plan.hand.to_dict(), "settings": plan.settings.to_dict(),
            **plan.routing.to_dict()}


def _check_header(data: dict, strategy: str) -> None:
    if data["schema"] != PLAN_SCHEMA:
        raise InputFileError(f"plan: schema {data['schema']!r} is not {PLAN_SCHEMA!r}")
    if data.get("strategy", SINGLE_GRASP) != strategy:
        raise InputFileError(f"plan: strategy {data.get('strategy')!r} is not {strategy!r}")


def _json(text: str) -> dict:
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputFileError(f"plan: malformed JSON: {exc}") from None


def sequence_part(sequence: Sequence, first: int, last: int) -> Sequence:
    """Primitives ``first``..``last`` (indices, inclusive) of ``sequence`` with their waypoints, timed from 0 at
    the waypoint where the part starts (the last one before it; for the first primitive, its own first one):
    the rest of a sequence run in parts, each part beginning where the one before it ended."""
    if not 0 <= first <= last < len(sequence.primitives):
        raise PlanningError(f"sequence part {first}..{last} of {len(sequence.primitives)} primitives")
    w = sequence.waypoints
    rows = [n for n, p in enumerate(w.primitive) if first <= p <= last]
    if rows[0] > 0:
        rows = [rows[0] - 1, *rows]
    t0 = w.t_s[rows[0]]
    waypoints = Waypoints(
        t_s=tuple(w.t_s[n] - t0 for n in rows), position_m=tuple(w.position_m[n] for n in rows),
        yaw_rad=tuple(w.yaw_rad[n] for n in rows), stroke_mm=tuple(w.stroke_mm[n] for n in rows),
        primitive=tuple(max(w.primitive[n], first) - first for n in rows),
    )
    return Sequence(sequence.primitives[first:last + 1], waypoints)


@dataclass(frozen=True)
class Plan:
    """One single-grasp routing plan (see the module docstring for how to execute it)."""

    design: str
    """Nail design name."""
    cable: str
    """Cable catalogue name the strokes are sized for."""
    settings: PlannerSettings
    """Settings the plan was made with."""
    hand: HandParameters
    """w_g, h_g, R_g and the open / slack / tight strokes."""
    preprocessing: Preprocessing
    """Collision circles, adjust steps, the nodes still inside."""
    adjust_steps: tuple[Sequence, ...]
    """One sequence per adjustment, same order."""
    vote: VoteTable
    """The grasp-point vote."""
    w_s_m: tuple[float, ...]
    """Slot extent along its axis per slot (the paper's slot width w_s), m."""
    h_s_m: tuple[float, ...]
    """Slot height per slot, m."""
    g_m: tuple[Vec3, ...]
    """G_0 (the fixed end), G_1..G_K: the paper's guide targets S_j + d^v_Sj + d^h_Sj, m."""
    arc_centre_m: tuple[Vec3, ...]
    """Insert arc centre C_j per slot: the fixed end, then S_(j-1) + d^h_S(j-1), m."""
    tcp_above_g_m: float
    """The TCP stands this far above a G point (h_g / 2: the middle of the nails is at G), m."""
    table_height_m: float
    """Table top height the plan used, m."""
    routing: Sequence
    """Grasp, offset / guide / insert per slot, release."""
    schema: str = PLAN_SCHEMA
    """Schema name and version."""
    strategy: ClassVar[str] = SINGLE_GRASP

    @property
    def clear(self) -> bool:
        return self.preprocessing.clear

    def to_dict(self) -> dict:
        pre = self.preprocessing
        hand = self.hand
        return {
            **_header(self),
            "next": "adjust" if pre.adjustments else "route",
            "grasp": self.vote.to_dict(),
            "preprocessing": {
                "collision_radius_m": list(pre.collision_radius_m),
                "r_s_m": list(pre.r_s_m),
                "r_g_m": pre.r_g_m,
                "adjust_round": pre.adjust_round,
                "adjustments": [
                    {"slot": a.slot, "closest_node": a.closest_node, "adjust_node": a.adjust_node,
                     "vector_m": list(a.vector_m), "translation_m": list(a.translation_m), **steps.to_dict()}
                    for a, steps in zip(pre.adjustments, self.adjust_steps)
                ],
                "inside": [list(p) for p in pre.inside],
                "clear": pre.clear,
                "stalled": pre.stalled,
            },
            "offsets": {"w_g_m": hand.w_g_m, "h_g_m": hand.h_g_m, "delta_m": self.settings.delta_m,
                        "w_s_m": list(self.w_s_m), "h_s_m": list(self.h_s_m)},
            "G_m": [list(g) for g in self.g_m],
            "arc_centre_m": [list(c) for c in self.arc_centre_m],
            "tcp_above_g_m": self.tcp_above_g_m,
            "strokes_mm": {"open": hand.open_stroke_mm, "slack": hand.slack_stroke_mm, "tight": hand.tight_stroke_mm},
            **_footer(self),
        }

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, data: dict) -> "Plan":
        """Inverse of :meth:`to_dict`; malformed input raises :class:`InputFileError`."""
        try:
            _check_header(data, cls.strategy)
            pre = data["preprocessing"]
            adjustments = tuple(
                Adjustment(slot=int(a["slot"]), closest_node=int(a["closest_node"]), adjust_node=int(a["adjust_node"]),
                           vector_m=tuple(a["vector_m"]), translation_m=tuple(a["translation_m"]))
                for a in pre["adjustments"]
            )
            return cls(
                design=data["design"],
                cable=data["cable"],
                settings=PlannerSettings.from_dict(data["settings"]),
                hand=HandParameters.from_dict(data["hand"]),
                preprocessing=Preprocessing(
                    r_s_m=tuple(pre["r_s_m"]),
                    r_g_m=float(pre["r_g_m"]),
                    collision_radius_m=tuple(pre["collision_radius_m"]),
                    adjustments=adjustments,
                    inside=tuple(tuple(p) for p in pre["inside"]),
                    adjust_round=int(pre["adjust_round"]),
                    stalled=bool(pre.get("stalled", False)),  # absent from plans written before it
                ),
                adjust_steps=tuple(Sequence.from_dict(a) for a in pre["adjustments"]),
                vote=VoteTable.from_dict(data["grasp"]),
                w_s_m=tuple(data["offsets"]["w_s_m"]),
                h_s_m=tuple(data["offsets"]["h_s_m"]),
                g_m=tuple(tuple(g) for g in data["G_m"]),
                arc_centre_m=tuple(tuple(c) for c in data["arc_centre_m"]),
                tcp_above_g_m=float(data["tcp_above_g_m"]),
                table_height_m=float(data["table_height_m"]),
                routing=Sequence.from_dict(data),
                schema=data["schema"],
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputFileError(f"plan: missing or malformed field {exc}") from None

    @classmethod
    def from_json(cls, text: str) -> "Plan":
        return cls.from_dict(_json(text))


@dataclass(frozen=True)
class PickAndPlacePlan:
    """The pick-and-place baseline's plan of one slot (:mod:`nailkit.planning.pick_and_place`).

    How to run it: execute ``routing`` (grasp, place, release), perceive again, plan the next slot.
    """

    design: str
    """Design name (its gripper, with flat pads instead of the nails)."""
    cable: str
    """Cable catalogue name the strokes are sized for."""
    settings: PickAndPlaceSettings
    """Settings the plan was made with."""
    hand: FlatPadParameters
    """Jaw length, pad depth, R_g and the open / pinch strokes."""
    slot: int
    """Slot j placed by this plan, 1-based."""
    n_slots: int
    """Slots K in the task."""
    anchor_m: Vec3
    """A_j: where the routed cable is held before slot j (the fixed end; the exit of slot j-1), m."""
    anchor_arc_m: float
    """Chain arc length from the fixed end at the anchor (the chain point nearest to A_j), m."""
    anchor_offset_m: float
    """Distance from A_j to the perceived chain, m (large: slot j-1 does not hold the cable)."""
    taut_length_m: float
    """Cable needed taut from the anchor to the grasped point: laid through slot j, or at the carry height, m."""
    target_arc_m: float
    """Chain arc length asked for at the grasp: anchor arc + (1 + slack_fraction) x taut length, m."""
    node_index: int
    """Grasped node, 1-based: the first node at or beyond the target arc length (else the last node)."""
    node_arc_m: float
    """Chain arc length of the grasped node, m."""
    grasp_clear: bool
    """True when the grasped node lies outside every slot's collision circle R_s + R_g (open flat-pad jaws)."""
    w_s_m: float
    """Slot j's extent along its axis (the paper's slot width w_s), m."""
    h_s_m: float
    """Slot j's height (wall tops above the table), m."""
    beyond_m: float
    """b = L_jaw / 2 + w_s / 2 + delta, plus the lay's extension (:mod:`~nailkit.planning.pick_and_place`): the
    grasped point ends this far beyond S_j along O_j, m."""
    place_point_m: Vec3
    """Where the grasped point (the cable's centre under the TCP) is released: S_j + b O_j at the cable height, m."""
    place_yaw_rad: float
    """Gripper yaw at the place (the slot axis, turning the grasped direction V onto +O_j), rad."""
    hold_depth_m: float
    """The pinched cable's centre lies this far below the TCP, m."""
    carry_height_m: float
    """TCP height of the carry, m."""
    place_height_m: float
    """TCP height at the release, m."""
    table_height_m: float
    """Table top height the plan used, m."""
    routing: Sequence
    """Grasp (tight pinch), place, release."""
    schema: str = PLAN_SCHEMA
    """Schema name and version."""
    strategy: ClassVar[str] = PICK_AND_PLACE
    adjust_steps: ClassVar[tuple] = ()
    """No adjust step: the baseline re-perceives after each slot instead."""

    def to_dict(self) -> dict:
        hand = self.hand
        return {
            **_header(self),
            "next": "route",
            "slot": self.slot,
            "n_slots": self.n_slots,
            "grasp": {"node_index": self.node_index, "node_arc_m": self.node_arc_m, "clear": self.grasp_clear,
                      "anchor_m": list(self.anchor_m),
                      "anchor_arc_m": self.anchor_arc_m, "anchor_offset_m": self.anchor_offset_m,
                      "taut_length_m": self.taut_length_m, "target_arc_m": self.target_arc_m},
            "place": {"point_m": list(self.place_point_m), "beyond_m": self.beyond_m, "yaw_rad": self.place_yaw_rad,
                      "hold_depth_m": self.hold_depth_m, "carry_height_m": self.carry_height_m,
                      "place_height_m": self.place_height_m, "pads": "flat"},
            "offsets": {"w_g_m": hand.jaw_length_m, "h_g_m": hand.pad_depth_m, "delta_m": self.settings.delta_m,
                        "w_s_m": self.w_s_m, "h_s_m": self.h_s_m},
            "strokes_mm": {"open": hand.open_stroke_mm, "tight": hand.tight_stroke_mm},
            **_footer(self),
        }

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, data: dict) -> "PickAndPlacePlan":
        """Inverse of :meth:`to_dict`; malformed input raises :class:`InputFileError`."""
        try:
            _check_header(data, cls.strategy)
            grasp, place, offsets = data["grasp"], data["place"], data["offsets"]
            return cls(
                design=data["design"],
                cable=data["cable"],
                settings=PickAndPlaceSettings.from_dict(data["settings"]),
                hand=FlatPadParameters.from_dict(data["hand"]),
                slot=int(data["slot"]),
                n_slots=int(data["n_slots"]),
                anchor_m=tuple(grasp["anchor_m"]),
                anchor_arc_m=float(grasp["anchor_arc_m"]),
                anchor_offset_m=float(grasp["anchor_offset_m"]),
                taut_length_m=float(grasp["taut_length_m"]),
                target_arc_m=float(grasp["target_arc_m"]),
                node_index=int(grasp["node_index"]),
                node_arc_m=float(grasp["node_arc_m"]),
                grasp_clear=bool(grasp["clear"]),
                w_s_m=float(offsets["w_s_m"]),
                h_s_m=float(offsets["h_s_m"]),
                beyond_m=float(place["beyond_m"]),
                place_point_m=tuple(place["point_m"]),
                place_yaw_rad=float(place["yaw_rad"]),
                hold_depth_m=float(place["hold_depth_m"]),
                carry_height_m=float(place["carry_height_m"]),
                place_height_m=float(place["place_height_m"]),
                table_height_m=float(data["table_height_m"]),
                routing=Sequence.from_dict(data),
                schema=data["schema"],
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputFileError(f"plan: missing or malformed field {exc}") from None

    @classmethod
    def from_json(cls, text: str) -> "PickAndPlacePlan":
        return cls.from_dict(_json(text))


def plan_from_dict(data: dict) -> Plan | PickAndPlacePlan:
    """A :class:`Plan` or :class:`PickAndPlacePlan` by the document's ``strategy`` (none: single-grasp)."""
    if not isinstance(data, dict):
        raise InputFileError("plan: expected a JSON object")
    strategy = data.get("strategy", SINGLE_GRASP)
    kinds = {SINGLE_GRASP: Plan, PICK_AND_PLACE: PickAndPlacePlan}
    if strategy not in kinds:
        raise InputFileError(f"plan: unknown strategy {strategy!r} (known: {', '.join(kinds)})")
    return kinds[strategy].from_dict(data)


def plan_from_json(text: str) -> Plan | PickAndPlacePlan:
    return plan_from_dict(_json(text))
