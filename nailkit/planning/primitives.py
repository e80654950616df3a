"""The motion primitives as typed, parameterised data, and their timed waypoints.

World frame = robot base frame (m, z up, table top z = 0); the TCP, yaw and stroke follow the
routing conventions (ARCHITECTURE / COMMON): yaw is the angle about z of tool y (along the
grasped cable), stroke the jaw-plane separation d in mm. Each primitive lists its *targets*
from the tool state it starts in: (position, yaw, stroke, speed class). :func:`timed_waypoints`
turns a primitive sequence into waypoints whose linear interpolation is the intended motion:
straight segments are exact, the insert arc is sampled every ``arc_step_deg``. A segment lasts
max(|dp| / v, |d yaw| / yaw rate, |d stroke| / gripper speed), v the speed of its class
(``travel``, ``approach``, ``insert``: the insert arc runs at the constant v_insert).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar, NamedTuple

import numpy as np

from nailkit.errors import DesignError, InputFileError

Vec3 = tuple[float, float, float]
TRAVEL, APPROACH, INSERT = "travel", "approach", "insert"
SAME_POSITION_M = 1e-9
"""Waypoint positions closer than this are the same target's, m."""


class ToolState(NamedTuple):
    """Where a primitive starts: TCP position (3,) m, yaw rad, stroke mm."""

    position: np.ndarray
    yaw: float
    stroke: float


Target = tuple[np.ndarray, float, float, str]


def _up(point, z: float) -> np.ndarray:
    """``point`` with its height set to z."""
    return np.array([point[0], point[1], z], dtype=float)


class _Primitive:
    """Shared (de)serialisation: every field is a parameter; ``name`` and ``mode`` are class data."""

    name: ClassVar[str]
    mode: ClassVar[str]

    def parameters(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("slot", "stroke_mm", "mode")}

    def targets(self, start: ToolState | None) -> list[Target]:
        raise NotImplementedError


@dataclass(frozen=True)
class Grasp(_Primitive):
    """Approach above the node with the jaws open, tips (or flat pads) down to the table, close, lift."""

    name: ClassVar[str] = "grasp"
    slot: int | None
    """Slot this grasp serves (an adjust step's slot, the placed slot), or None for the routing grasp."""
    stroke_mm: float
    """Stroke closed to (slack with nails, a tight pinch with flat pads), mm."""
    node: int
    """Grasped node, 1-based."""
    position_m: Vec3
    """TCP at the grasp: over the node, nail tips (or pad bottoms) at the table, m."""
    yaw_rad: float
    """Gripper yaw: the node's cable direction, rad."""
    open_stroke_mm: float
    """Stroke while approaching, mm."""
    approach_height_m: float
    """Start height above ``position_m``, m."""
    lift_m: float
    """Lift after closing, m."""
    mode: str = "slack"
    """Grasp mode: "slack" (the nails' single grasp) or "tight" (the flat-pad pinch of pick-and-place)."""

    def __post_init__(self) -> None:
        if self.mode not in ("slack", "tight"):
            raise DesignError("grasp.mode", self.mode, "must be 'slack' or 'tight'")

    def targets(self, start):
        grasp = np.asarray(self.position_m, dtype=float)
        above = grasp + (0.0, 0.0, self.approach_height_m)
        return [(above, self.yaw_rad, self.open_stroke_mm, TRAVEL),
                (grasp, self.yaw_rad, self.open_stroke_mm, APPROACH),
                (grasp, self.yaw_rad, self.stroke_mm, APPROACH),  # closed: the cable is held from here on
                (grasp + (0.0, 0.0, self.lift_m), self.yaw_rad, self.stroke_mm, APPROACH)]

    def closed_row(self, waypoints: "Waypoints", index: int) -> int:
        """The row of ``waypoints`` (this grasp being their primitive ``index``) where the jaws have closed on the
        cable: the grasp's last row at :attr:`position_m` (the closing ends there, the lift leaves it; a target
        :func:`timed_waypoints` dropped, e.g. a zero lift, moves nothing), or its first row if none is there."""
        rows = [n for n, p in enumerate(waypoints.primitive) if p == index]
        if not rows:
            raise DesignError("grasp index", index, "must be the index of this grasp's waypoints")
        at_grasp = [n for n in rows if np.allclose(waypoints.position_m[n], self.position_m, rtol=0.0,
                                                     atol=SAME_POSITION_M)]
        return at_grasp[-1] if at_grasp else rows[0]


@dataclass(frozen=True)
class Offset(_Primitive):
    """Slack-mode translation along z and along the slot axis (the gripper slides on the cable)."""

    name: ClassVar[str] = "offset"
    mode: ClassVar[str] = "slack"
    slot: int
    """The slot the following guide goes to, 1-based."""
    stroke_mm: float
    """Slack stroke, mm (reopened from tight first when coming from an insert)."""
    via_m: tuple[Vec3, ...]
    """TCP points passed in order, m."""
    tension_limit_n: float | None = None
    """The held cable's tension the move was planned to stay below (the climb from a seated slot), N; the executor
    reports a larger one. None: no bound."""

    def targets(self, start):
        moves = [(np.asarray(v, dtype=float), start.yaw, self.stroke_mm, TRAVEL) for v in self.via_m]
        return [(start.position, start.yaw, self.stroke_mm, TRAVEL), *moves]


@dataclass(frozen=True)
class Guide(_Primitive):
    """Slack-mode straight move to G_j, turning the held cable onto the slot axis."""

    name: ClassVar[str] = "guide"
    mode: ClassVar[str] = "slack"
    slot: int
    """Slot j, 1-based."""
    stroke_mm: float
    """Slack stroke, mm."""
    end_m: Vec3
    """TCP at G_j, m."""
    yaw_rad: float
    """Yaw at G_j: the slot axis O_j, rad."""

    def targets(self, start):
        return [(np.asarray(self.end_m, dtype=float), self.yaw_rad, self.stroke_mm, TRAVEL)]


@dataclass(frozen=True)
class Insert(_Primitive):
    """Tight-mode arc about G_{j-1} in the vertical plane through G_{j-1} and G_j, descending at v_insert.

    The radius grows linearly with the arc's angle from |G_j - G_{j-1}| at the start by ``radius_growth_m``
    at the end (0: the paper's circle): room for the held stretch's length beyond its chord.
    """

    name: ClassVar[str] = "insert"
    mode: ClassVar[str] = "tight"
    slot: int
    """Slot j, 1-based."""
    stroke_mm: float
    """Tight stroke, mm."""
    centre_m: Vec3
    """Arc centre: the TCP point of G_{j-1}, m."""
    start_m: Vec3
    """Arc start: the TCP point of G_j, m."""
    end_height_m: float
    """TCP height where the arc ends (the held cable at the channel, tips above the table), m."""
    arc_step_deg: float
    """Angular sampling step, degrees."""
    radius_growth_m: float = 0.0
    """Growth of the radius from the start to the end of the arc, m (0: a circle, the paper's arc)."""

    @property
    def radius_m(self) -> float:
        """Radius at the start, |G_j - G_{j-1}|, m."""
        return float(np.linalg.norm(np.subtract(self.start_m, self.centre_m)))

    @property
    def end_radius_m(self) -> float:
        """Radius at the end, m."""
        return self.radius_m + self.radius_growth_m

    def arc_points(self) -> np.ndarray:
        """Sampled arc (n, 3) from ``start_m`` down to ``end_height_m``; |p - centre| grows linearly with the angle
        from ``radius_m`` to ``end_radius_m``."""
        centre, start = np.asarray(self.centre_m, dtype=float), np.asarray(self.start_m, dtype=float)
        horizontal = start[:2] - centre[:2]
        u = np.array([*(horizontal / np.linalg.norm(horizontal)), 0.0])
        phi0 = math.atan2(start[2] - centre[2], float(np.linalg.norm(horizontal)))
        phi1 = math.asin((self.end_height_m - centre[2]) / self.end_radius_m)
        n = max(1, math.ceil(math.degrees(phi0 - phi1) / self.arc_step_deg))
        phi = np.linspace(phi0, phi1, n + 1)
        r = self.radius_m + self.radius_growth_m * np.linspace(0.0, 1.0, n + 1)[:, None]
        points = centre + r * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * np.array([0.0, 0.0, 1.0]))
        points[0] = start
        return points

    def targets(self, start):
        return [(p, start.yaw, self.stroke_mm, INSERT) for p in self.arc_points()]


@dataclass(frozen=True)
class Retract(_Primitive):
    """Tight-mode lift back along a missed insert's arc to its start, then a move to the next try's start
    (beyond the paper: a retry after a check, :mod:`nailkit.planning.insert_check`)."""

    name: ClassVar[str] = "retract"
    mode: ClassVar[str] = "tight"
    slot: int
    """The slot whose insert is tried again, 1-based."""
    stroke_mm: float
    """Tight stroke, mm."""
    via_m: tuple[Vec3, ...]
    """TCP points passed at ``yaw_rad``: the missed arc from its end back to its start, m."""
    yaw_rad: float
    """Yaw along the missed arc, rad."""
    end_m: Vec3
    """The next try's start: its G_j, m."""
    end_yaw_rad: float
    """The next try's yaw, rad."""

    def targets(self, start):
        back = [(np.asarray(v, dtype=float), self.yaw_rad, self.stroke_mm, INSERT) for v in self.via_m]
        return [*back, (np.asarray(self.end_m, dtype=float), self.end_yaw_rad, self.stroke_mm, TRAVEL)]


@dataclass(frozen=True)
class Adjust(_Primitive):
    """Carry the grasped node by T in the table plane, then lower the tips back to the table."""

    name: ClassVar[str] = "adjust"
    mode: ClassVar[str] = "slack"
    slot: int
    """Slot whose circle is cleared, 1-based."""
    stroke_mm: float
    """Slack stroke, mm."""
    translation_m: Vec3
    """T = (S_j + V_a) - N_i, m (z = 0)."""
    lower_to_m: float
    """TCP height after the move (the grasp height: tips on the table), m."""

    def targets(self, start):
        moved = start.position + np.asarray(self.translation_m, dtype=float)
        return [
            (moved, start.yaw, self.stroke_mm, TRAVEL),
            (_up(moved, self.lower_to_m), start.yaw, self.stroke_mm, APPROACH),
        ]


@dataclass(frozen=True)
class Place(_Primitive):
    """Tight pinch: rise to the carry height, travel above the place point turning to its yaw, lower."""

    name: ClassVar[str] = "place"
    mode: ClassVar[str] = "tight"
    slot: int
    """Slot j the cable is placed into, 1-based."""
    stroke_mm: float
    """Pinch stroke, mm."""
    carry_height_m: float
    """TCP height of the carry (pads above every slot wall top), m."""
    position_m: Vec3
    """TCP at the place: above the place point, at the place height, m."""
    yaw_rad: float
    """Yaw at the place: the slot axis, rad."""

    def targets(self, start):
        place = np.asarray(self.position_m, dtype=float)
        return [(_up(start.position, self.carry_height_m), start.yaw, self.stroke_mm, APPROACH),
                (_up(place, self.carry_height_m), self.yaw_rad, self.stroke_mm, TRAVEL),  # the carry has arrived
                (place, self.yaw_rad, self.stroke_mm, APPROACH)]

    def above_row(self, waypoints: "Waypoints", index: int) -> int:
        """The row of ``waypoints`` (this place being their primitive ``index``) where the carry has arrived above
        the place point, before the descent: the last row at the carry height over :attr:`position_m`, among the
        place's rows and the row it starts from (a target :func:`timed_waypoints` dropped, e.g. a descent of zero,
        moves nothing); the place's first row if none is there."""
        rows = [n for n, p in enumerate(waypoints.primitive) if p == index]
        if not rows:
            raise DesignError("place index", index, "must be the index of this place's waypoints")
        above = _up(self.position_m, self.carry_height_m)
        at_above = [n for n in range(max(rows[0] - 1, 0), rows[-1] + 1)
                    if np.allclose(waypoints.position_m[n], above, rtol=0.0, atol=SAME_POSITION_M)]
        return at_above[-1] if at_above else rows[0]


@dataclass(frozen=True)
class Release(_Primitive):
    """Open the jaws where the tool is, then lift."""

    name: ClassVar[str] = "release"
    mode: ClassVar[str] = "release"
    slot: int | None
    """Slot of the step, 1-based (the last slot after routing)."""
    stroke_mm: float
    """Open stroke, mm (model mode release, d > 2 R_i)."""
    lift_to_m: float
    """TCP height after the lift, m."""

    def targets(self, start):
        return [(start.position, start.yaw, self.stroke_mm, APPROACH),
                (_up(start.position, self.lift_to_m), start.yaw, self.stroke_mm, APPROACH)]


PRIMITIVES = {cls.name: cls for cls in (Grasp, Offset, Guide, Insert, Retract, Adjust, Place, Release)}
"""Primitive classes by name."""


def _frozen(value):
    return tuple(_frozen(v) for v in value) if isinstance(value, list) else value


def primitive_to_dict(primitive) -> dict:
    return {"name": primitive.name, "slot": primitive.slot, "mode": primitive.mode,
            "stroke_mm": primitive.stroke_mm, "parameters": primitive.parameters()}


def primitive_from_dict(data: dict):
    try:
        cls = PRIMITIVES[data["name"]]
        mode = {"mode": data["mode"]} if "mode" in {f.name for f in fields(cls)} else {}
        return cls(slot=data["slot"], stroke_mm=float(data["stroke_mm"]), **mode,
                   **{k: _frozen(v) for k, v in data["parameters"].items()})
    except (KeyError, TypeError) as exc:
        raise InputFileError(f"plan: malformed primitive {exc}") from None


@dataclass(frozen=True)
class Waypoints:
    """Timed waypoints, as columns (one entry per waypoint)."""

    t_s: tuple[float, ...]
    """Time from the start of the sequence, s."""
    position_m: tuple[Vec3, ...]
    """TCP position, world frame, m."""
    yaw_rad: tuple[float, ...]
    """Gripper yaw (tool y about world z), rad."""
    stroke_mm: tuple[float, ...]
    """Commanded jaw-plane separation, mm."""
    primitive: tuple[int, ...]
    """Index of the primitive (in its sequence) the waypoint belongs to."""

    def __len__(self) -> int:
        return len(self.t_s)

    def positions(self) -> np.ndarray:
        """(n, 3) array of the positions, m."""
        return np.array(self.position_m, dtype=float).reshape(-1, 3)

    def at(self, t_s: float) -> tuple[ToolState, int]:
        """(the commanded tool state, the primitive index) at time t, linear between waypoints, clamped to the ends."""
        t = np.asarray(self.t_s)
        positions = self.positions()
        position = np.array([np.interp(t_s, t, positions[:, k]) for k in range(3)])
        segment = int(np.clip(np.searchsorted(t, t_s), 0, len(t) - 1))
        state = ToolState(position, float(np.interp(t_s, t, self.yaw_rad)), float(np.interp(t_s, t, self.stroke_mm)))
        return state, self.primitive[segment]


def segment_duration(a: Target, b: Target, speeds: dict[str, float], yaw_rate: float, stroke_rate: float) -> float:
    """Time from target a to target b at b's speed class, s."""
    distance = float(np.linalg.norm(b[0] - a[0]))
    return max(distance / speeds[b[3]], abs(b[1] - a[1]) / yaw_rate, abs(b[2] - a[2]) / stroke_rate)


def timed_waypoints(primitives, settings) -> Waypoints:
    """Waypoints of a primitive sequence (first at t = 0); a target equal to the last one is dropped."""
    speeds = {
        TRAVEL: settings.travel_speed_m_s,
        APPROACH: settings.approach_speed_m_s,
        INSERT: settings.insert_speed_m_s,
    }
    t, last, rows = 0.0, None, []
    for index, primitive in enumerate(primitives):
        state = None if last is None else ToolState(last[0], last[1], last[2])
        for target in primitive.targets(state):
            if last is not None:
                dt = segment_duration(last, target, speeds, settings.yaw_speed_rad_s, settings.gripper_speed_mm_s)
                if dt == 0.0:
                    continue
                t += dt
            rows.append((t, tuple(float(x) for x in target[0]), float(target[1]), float(target[2]), index))
            last = target
    columns = list(zip(*rows))
    return Waypoints(*(tuple(c) for c in columns))
