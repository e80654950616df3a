"""Scoring a routing trial from simulator truth only: is the cable in every slot, in order?

Inputs are the final cable centreline (the settled flex vertices, world frame, m, from the
fixed end), the slots' truth (:class:`~nailkit.routing_world.world.SlotTruth`: centre, axis, length,
inner width, wall height), the cable diameter D_c and the base-plate top of each slot. The
centreline is first resampled uniformly (step ``resample_step_dc`` x D_c), so the score does
not depend on how densely the cable was sampled. Pure numpy (and scipy's KD-tree): no MuJoCo.

Inside a channel. In a slot's frame (u along its axis, v across it, to the left of the axis,
z up) a centreline point is inside when
  |u| <= length / 2,
  |v| <= inner_width / 2 - D_c / 2 + tolerance   (the cable's *body* between the walls),
  z   <= wall height                             (the cable's *centre* below the wall tops),
  z   >= floor + D_c / 2 - tolerance             (the cable's body above the base plate),
with the tolerance allowing for soft-contact penetration: the larger of ``penetration_radii`` x the
cable radius and ``tolerance_mm``. MuJoCo's soft contacts let a heavy cable pressed into a channel
sink into its floor or a wall by millimetres (a 20 mm hose pressed by its clip: 0.7-3.5 mm), so the
allowance scales with the cable: at 0.5 radii the centreline must stay within the channel volume
shrunk by half a radius (5 mm for the 20 mm hose, 1.5 mm for a 6 mm USB cable). The inside set is computed
exactly per segment (the conditions cut each straight segment in one interval). A *stretch*
is a connected piece of cable inside one channel; its inside fraction is the length of the
slot's axis it spans (max u - min u over the stretch) over the slot's length.

Success: every slot has a stretch of inside fraction >= ``min_inside_fraction`` and there is
one such stretch per slot in slot order along the cable from the fixed end (each starting
after the previous one ends). ``slots_routed`` is the largest number of slots that get such
in-order stretches.

Failure reasons (the paper's table), in this order of precedence:
  "other" (C): the executor passed an event (grasp lost, IK unreachable, unstable simulation,
      time limit) with the primitive during which it happened; the trial did not finish.
  "folded" (A): not a success, and the cable folds or stacks somewhere: its direction turns by
      more than ``fold_angle_deg`` within ``fold_window_dc`` x D_c of arc length ("turn"), or two
      points closer than ``contact_distance_dc`` x D_c (centre to centre: touching cables are
      D_c apart) lie more than ``contact_separation_dc`` x D_c apart along it ("self_contact").
  "misaligned" (B): not a success and no fold: a slot has no qualifying stretch ("missed_slot",
      naming the first such slot), or every slot has one but not in slot order along the cable
      ("out_of_order", a routing that reaches the slots in another order is misaligned).
A successful routing may still show a fold (e.g. a loop in the free tail): it is listed in
``Score.folds`` but does not make the trial fail. Slots are numbered from 1 (as ``slot1_``...).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from nailkit.checks import Validated
from nailkit.errors import DesignError
from nailkit.polyline import arc_lengths, oriented_centreline, resample_uniform
from nailkit.routing_world.top_view import TopViewMarks
from nailkit.slots import footprint_frame
from nailkit.tolerances import TOL
from nailkit.units import m_to_mm, mm_to_m, rad_to_deg

if TYPE_CHECKING:
    from nailkit.routing_world.world import SlotTruth

FOLDED = "folded"
MISALIGNED = "misaligned"
OTHER = "other"
FAILURE_REASONS = (FOLDED, MISALIGNED, OTHER)
EVENT_KINDS = ("grasp_lost", "ik_unreachable", "unstable", "time_limit", "perception_failed", "planning_failed")
"""What an executor may report as a reason-C event."""


@dataclass(frozen=True)
class ScoreSettings(Validated):
    """Thresholds of the scorer (lengths in cable diameters D_c unless stated)."""

    min_inside_fraction: float = 0.6
    """A slot is routed by a stretch spanning at least this fraction of its length (0-1)."""
    fold_angle_deg: float = 120.0
    """A direction change above this within the fold window is a fold, deg."""
    fold_window_dc: float = 3.0
    """Arc length over which the direction change is measured, D_c."""
    contact_distance_dc: float = 1.1
    """Two centreline points closer than this (centre to centre) touch, D_c."""
    contact_separation_dc: float = 5.0
    """Touching points count as self-contact only if this far apart along the cable, D_c."""
    resample_step_dc: float = 0.25
    """Uniform resampling step of the centreline, D_c."""
    tolerance_mm: float = 0.5
    """Least allowance for contact penetration in the wall and floor tests, mm."""
    penetration_radii: float = 0.5
    """Allowance for contact penetration in the wall and floor tests, in cable radii (0-1; the larger of this and
    ``tolerance_mm`` applies; 1: the centreline anywhere within the channel volume)."""

    def validate(self) -> "ScoreSettings":
        if not 0 < self.min_inside_fraction <= 1:
            raise DesignError("min_inside_fraction", self.min_inside_fraction, "must lie in (0, 1]")
        if not 0 < self.fold_angle_deg < 180:
            raise DesignError("fold_angle_deg", self.fold_angle_deg, "must lie in (0, 180) deg")
        for name in ("fold_window_dc", "contact_distance_dc", "contact_separation_dc", "resample_step_dc"):
            if not getattr(self, name) > 0:
                raise DesignError(name, getattr(self, name), "must be > 0 (cable diameters)")
        if not self.tolerance_mm >= 0:
            raise DesignError("tolerance_mm", self.tolerance_mm, "must be >= 0 mm")
        if not 0 <= self.penetration_radii <= 1:
            raise DesignError("penetration_radii", self.penetration_radii, "must lie in 0..1 (cable radii)")
        if self.resample_step_dc > self.fold_window_dc / 2:
            raise DesignError("resample_step_dc", self.resample_step_dc,
                              f"must be at most half the fold window ({self.fold_window_dc / 2:g} D_c)")
        return self

    def to_dict(self) -> dict:
        return asdict(self)

    def tolerance_m(self, radius_m: float) -> float:
        """The penetration allowance for a cable of radius ``radius_m``, m."""
        return max(mm_to_m(self.tolerance_mm), self.penetration_radii * radius_m)

    @classmethod
    def from_dict(cls, values: dict) -> "ScoreSettings":
        """Settings of :meth:`to_dict`; a record from before ``penetration_radii`` was scored without it (0)."""
        values = {"penetration_radii": 0.0, **values}
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise DesignError("score settings", unknown, f"unknown keys; known: {', '.join(sorted(known))}")
        return cls(**values)


@dataclass(frozen=True)
class TrialEvent:
    """Why a trial stopped early (failure reason C), as reported by the executor."""

    kind: str
    """One of :data:`EVENT_KINDS`."""
    primitive: str
    """Name of the primitive that was running (e.g. "guide_2")."""
    message: str = ""
    """Human-readable evidence (e.g. the IK residual, the simulation warning)."""
    time_s: float | None = None
    """Simulation time of the event, s."""

    def __post_init__(self):
        if self.kind not in EVENT_KINDS:
            raise DesignError("event kind", self.kind, f"must be one of {', '.join(EVENT_KINDS)}")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, values: dict) -> "TrialEvent":
        return cls(**values)


@dataclass(frozen=True)
class Stretch:
    """A connected piece of cable inside one channel."""

    slot: int
    """Slot number (1-based)."""
    arc_m: tuple[float, float]
    """Arc-length interval along the (resampled) cable from the fixed end, m."""
    inside_fraction: float
    """Fraction of the slot's length the stretch spans along the axis (0-1)."""
    lateral_offset_m: float
    """Arc-length-weighted mean offset from the channel axis, to the left of the axis, m."""


@dataclass(frozen=True)
class SlotScore:
    """How the cable lies in one slot."""

    slot: int
    """Slot number (1-based)."""
    inside_fraction: float
    """Inside fraction of the stretch credited to the slot (the in-order one, else the longest; 0 if none)."""
    lateral_offset_mm: float
    """Mean lateral offset over that stretch, mm; without a stretch, the offset of the cable point
    nearest the slot centre."""
    arc_interval_m: tuple[float, float] | None
    """Arc-length interval of that stretch along the cable, m (None without one)."""
    routed: bool
    """True if the slot has a stretch of at least the minimum inside fraction (in any order)."""


@dataclass(frozen=True)
class Fold:
    """Where the cable folds or touches itself."""

    kind: str
    """"turn" (a sharp direction change) or "self_contact"."""
    arc_length_m: float
    """Arc length from the fixed end: middle of the turn, or the first of the touching points, m."""
    point_m: tuple[float, float, float]
    """World position of the fold (turn middle, or midway between the touching points), m."""
    angle_deg: float | None = None
    """Turn: direction change within the fold window, deg."""
    other_arc_length_m: float | None = None
    """Self-contact: arc length of the second touching point, m."""
    distance_m: float | None = None
    """Self-contact: centre distance of the touching points, m."""


@dataclass(frozen=True)
class Failure:
    """Why a trial failed, with its evidence."""

    reason: str
    """"folded", "misaligned" or "other"."""
    kind: str
    """"turn" / "self_contact" (folded), "missed_slot" / "out_of_order" (misaligned), or the event kind."""
    text: str
    """One-line human-readable explanation."""
    evidence: dict = field(default_factory=dict)
    """Numbers backing it (slot, fraction, arc length, angle, event, ...; SI units in the key names)."""
    primitive: str | None = None
    """The primitive during which it happened, when known (events)."""

    def to_dict(self) -> dict:
        return {"kind": self.kind, "text": self.text, "evidence": dict(self.evidence)}


@dataclass(frozen=True)
class Score:
    """The score of one trial."""

    success: bool
    """Every slot routed in order (and no event)."""
    slots: tuple[SlotScore, ...]
    """Per slot, in routing order."""
    slots_routed: int
    """Largest number of slots routed in slot order along the cable."""
    folds: tuple[Fold, ...]
    """Every fold found, by arc length."""
    failure: Failure | None
    """None on success."""

    @property
    def failure_reason(self) -> str | None:
        return None if self.failure is None else self.failure.reason

    def top_view_marks(self) -> TopViewMarks:
        """What :func:`~nailkit.routing_world.top_view.write_top_view` marks: each slot's credited stretch (green
        if routed, else orange), the folds and the outcome."""
        outcome = "success" if self.success else f"{self.failure_reason}: {self.failure.text}"
        return TopViewMarks(
            stretches=tuple((s.arc_interval_m, s.routed) for s in self.slots if s.arc_interval_m is not None),
            folds_m=tuple(f.point_m for f in self.folds), outcome=outcome)


# --- geometry ---------------------------------------------------------------------------------

def _slot_frame(slot: "SlotTruth") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Origin on the table (3,) and unit axis u and lateral v (3,) of a slot (horizontal)."""
    centre, axis, lateral = footprint_frame(slot.centre_m, slot.axis)
    return np.append(centre, 0.0), np.append(axis, 0.0), np.append(lateral, 0.0)


def _local(points: np.ndarray, slot: "SlotTruth") -> np.ndarray:
    """Points (N, 3) in a slot's frame (u, v, z)."""
    origin, axis, lateral = _slot_frame(slot)
    d = points - origin
    return np.stack([d @ axis, d @ lateral, points[:, 2]], axis=1)


def _clip_segments(local: np.ndarray, low: np.ndarray, high: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Parameter interval [t0, t1] of each segment of a polyline (N, 3) inside the box low..high.

    Returns t0, t1 (N - 1,); empty where t0 > t1. Liang-Barsky clipping per coordinate.
    """
    p0, d = local[:-1], np.diff(local, axis=0)
    t0 = np.zeros(len(d))
    t1 = np.ones(len(d))
    for k in range(3):
        moving = np.abs(d[:, k]) > 1e-15
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ta = (low[k] - p0[:, k]) / d[:, k]
            tb = (high[k] - p0[:, k]) / d[:, k]
        still_inside = (p0[:, k] >= low[k]) & (p0[:, k] <= high[k])
        t0 = np.where(moving, np.maximum(t0, np.minimum(ta, tb)), np.where(still_inside, t0, 1.0))
        t1 = np.where(moving, np.minimum(t1, np.maximum(ta, tb)), np.where(still_inside, t1, 0.0))
    return t0, t1


def _stretches(points: np.ndarray, arc: np.ndarray, slot: "SlotTruth", number: int, floor_m: float,
               radius_m: float, tolerance_m: float) -> list[Stretch]:
    """The stretches of the polyline inside one slot's channel, by arc length."""
    local = _local(points, slot)
    half_gap = slot.inner_width_m / 2 - radius_m + tolerance_m
    low = np.array([-slot.length_m / 2, -half_gap, floor_m + radius_m - tolerance_m])
    high = np.array([slot.length_m / 2, half_gap, slot.height_m])
    t0, t1 = _clip_segments(local, low, high)
    hit = np.flatnonzero(t0 <= t1)
    stretches: list[Stretch] = []
    run: list[int] = []
    for i in hit:
        if run and not (i == run[-1] + 1 and t1[run[-1]] >= 1.0 and t0[i] <= 0.0):
            stretches.append(_stretch(local, arc, t0, t1, run, slot, number))
            run = []
        run.append(i)
    if run:
        stretches.append(_stretch(local, arc, t0, t1, run, slot, number))
    return stretches


def _stretch(local, arc, t0, t1, run: list[int], slot: "SlotTruth", number: int) -> Stretch:
    idx = np.array(run)
    d = local[idx + 1] - local[idx]
    start = local[idx] + t0[idx, None] * d
    end = local[idx] + t1[idx, None] * d
    u = np.concatenate([start[:, 0], end[:, 0]])
    seg = arc[idx + 1] - arc[idx]
    weights = (t1[idx] - t0[idx]) * seg
    v_mean = 0.5 * (start[:, 1] + end[:, 1])
    offset = float(np.average(v_mean, weights=weights)) if weights.sum() > 0 else float(v_mean.mean())
    return Stretch(
        slot=number,
        arc_m=(float(arc[idx[0]] + t0[idx[0]] * seg[0]), float(arc[idx[-1]] + t1[idx[-1]] * seg[-1])),
        inside_fraction=float(min((u.max() - u.min()) / slot.length_m, 1.0)),
        lateral_offset_m=offset,
    )


def _in_order_chain(candidates: list[Stretch]) -> list[Stretch]:
    """The longest chain of qualifying stretches, one per slot, in slot order along the cable."""
    ordered = sorted(candidates, key=lambda s: s.slot)
    best: list[list[Stretch]] = []
    for c in ordered:
        previous = [chain for chain in best if chain[-1].slot < c.slot and chain[-1].arc_m[1] <= c.arc_m[0]]
        chain = max(previous, key=len, default=[]) + [c]
        best.append(chain)
    return max(best, key=len, default=[])


# --- folds ------------------------------------------------------------------------------------

def _groups(indices: np.ndarray, gap: int) -> list[np.ndarray]:
    """Split sorted indices into runs whose members are at most ``gap`` apart."""
    if len(indices) == 0:
        return []
    cuts = np.flatnonzero(np.diff(indices) > gap) + 1
    return np.split(indices, cuts)


def _turn_folds(points: np.ndarray, step: float, diameter: float, settings: ScoreSettings) -> list[Fold]:
    """Direction changes above the fold angle between segments at most the fold window apart.

    A fold's place is the mean arc length of the segment pairs turning within 1 deg of its
    sharpest turn (a hairpin has many nearly equal pairs; this keeps the place stable).
    """
    tangents = np.diff(points, axis=0)
    tangents /= np.maximum(np.linalg.norm(tangents, axis=1, keepdims=True), 1e-15)
    n = len(tangents)
    window = min(max(int(math.floor(settings.fold_window_dc * diameter / step + TOL.count)), 1), n - 1)
    angles = np.full((n, max(window, 0)), -1.0)  # angles[i, k - 1]: between segments i and i + k
    for lag in range(1, window + 1):
        angles[:-lag, lag - 1] = np.arccos(np.clip(np.sum(tangents[:-lag] * tangents[lag:], axis=1), -1.0, 1.0))
    sharp = np.flatnonzero((angles > math.radians(settings.fold_angle_deg)).any(axis=1)) if window > 0 else []
    folds = []
    for group in _groups(np.asarray(sharp, dtype=int), window):
        block = angles[group]
        worst = float(block.max())
        rows, cols = np.nonzero(block >= worst - math.radians(1.0))
        middle = float(np.mean(group[rows] + (cols + 1) / 2 + 0.5))  # in vertex indices
        lo = min(int(math.floor(middle)), len(points) - 2)
        point = points[lo] + (middle - lo) * (points[lo + 1] - points[lo])
        folds.append(Fold("turn", middle * step, tuple(float(v) for v in point), angle_deg=float(rad_to_deg(worst))))
    return folds


def _contact_folds(points: np.ndarray, step: float, diameter: float, settings: ScoreSettings) -> list[Fold]:
    pairs = cKDTree(points).query_pairs(settings.contact_distance_dc * diameter, output_type="ndarray")
    if len(pairs) == 0:
        return []
    pairs = pairs[(pairs[:, 1] - pairs[:, 0]) * step > settings.contact_separation_dc * diameter]
    if len(pairs) == 0:
        return []
    # pairs next to each other in (i, j) belong to one contact patch
    links = cKDTree(pairs.astype(float)).query_pairs(1.5, output_type="ndarray")
    graph = coo_matrix((np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(len(pairs),) * 2) if len(links) else \
        coo_matrix((len(pairs), len(pairs)))
    _, labels = connected_components(graph, directed=False)
    distance = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1)
    folds = []
    for label in np.unique(labels):
        members = np.flatnonzero(labels == label)
        k = members[np.lexsort((distance[members], pairs[members, 0]))[0]]  # first touching point along the cable
        i, j = pairs[k]
        folds.append(Fold("self_contact", float(i * step), tuple(float(v) for v in 0.5 * (points[i] + points[j])),
                          other_arc_length_m=float(j * step), distance_m=float(distance[k])))
    return folds


def find_folds(points: np.ndarray, step: float, diameter_m: float, settings: ScoreSettings) -> list[Fold]:
    """Turns and self-contacts of a uniformly sampled polyline (spacing ``step``), by arc length."""
    folds = _turn_folds(points, step, diameter_m, settings) + _contact_folds(points, step, diameter_m, settings)
    return sorted(folds, key=lambda f: f.arc_length_m)


# --- the score --------------------------------------------------------------------------------

def slot_floor_m(slot: "SlotTruth") -> float:
    """Top of a slot's base plate above the table, from the slot catalogue, m."""
    from nailkit.slots import load_slot

    return float(mm_to_m(load_slot(slot.slot_type).base_thickness_mm))


def slot_floors_m(slots: Sequence["SlotTruth"]) -> tuple[float, ...]:
    """:func:`slot_floor_m` of each slot, m."""
    return tuple(slot_floor_m(s) for s in slots)


def score(
    centreline_m,
    slots: Sequence["SlotTruth"],
    cable_diameter_m: float,
    fixed_end_m=None,
    floors_m: Sequence[float] | None = None,
    event: TrialEvent | None = None,
    settings: ScoreSettings | None = None,
) -> Score:
    """Score a final cable centreline against the slots' truth (see the module docstring).

    ``centreline_m`` (N, 3) world m, ordered from the fixed end (reversed if its last point is
    nearer ``fixed_end_m``); ``slots`` in routing order; ``floors_m`` the base-plate tops (m,
    default: the slot catalogue's base thickness of each ``slot_type``); ``event`` an executor
    event (reason C).
    """
    settings = settings or ScoreSettings()
    if not cable_diameter_m > 0:
        raise DesignError("cable_diameter_m", cable_diameter_m, "must be > 0")
    if floors_m is None:
        floors_m = slot_floors_m(slots)
    if len(floors_m) != len(slots):
        raise DesignError("floors_m", list(floors_m), f"needs one value per slot ({len(slots)})")
    raw = oriented_centreline(centreline_m, fixed_end_m)
    points = resample_uniform(raw, settings.resample_step_dc * cable_diameter_m)
    arc = arc_lengths(points)
    step = float(arc[-1] / (len(points) - 1))
    radius = cable_diameter_m / 2
    tolerance = settings.tolerance_m(radius)

    per_slot = [
        _stretches(points, arc, s, j + 1, f, radius, tolerance) for j, (s, f) in enumerate(zip(slots, floors_m))
    ]
    qualifying = [s for found in per_slot for s in found if s.inside_fraction >= settings.min_inside_fraction]
    chain = {s.slot: s for s in _in_order_chain(qualifying)}
    slot_scores = []
    for j, (slot, found) in enumerate(zip(slots, per_slot)):
        credited = chain.get(j + 1) or max(found, key=lambda s: s.inside_fraction, default=None)
        if credited is None:
            local = _local(points, slot)
            centre = np.array([0.0, 0.0, slot.height_m / 2])
            offset = float(local[np.argmin(np.linalg.norm(local - centre, axis=1)), 1])
        else:
            offset = credited.lateral_offset_m
        slot_scores.append(SlotScore(
            slot=j + 1,
            inside_fraction=0.0 if credited is None else credited.inside_fraction,
            lateral_offset_mm=float(m_to_mm(offset)),
            arc_interval_m=None if credited is None else credited.arc_m,
            routed=any(s.inside_fraction >= settings.min_inside_fraction for s in found),
        ))
    folds = tuple(find_folds(points, step, cable_diameter_m, settings))
    routed_in_order = len(chain)
    success = event is None and routed_in_order == len(slots)
    failure = None if success else _failure(event, folds, slot_scores, per_slot, settings)
    return Score(success=success, slots=tuple(slot_scores), slots_routed=routed_in_order, folds=folds, failure=failure)


def score_truth(truth, event: TrialEvent | None = None, settings: ScoreSettings | None = None) -> Score:
    """Score a :class:`~nailkit.routing_world.world.WorldTruth` (its centreline, slots, fixed end and diameter)."""
    return score(
        truth.centreline_m, truth.slots, truth.cable_diameter_m, truth.fixed_end_m, event=event, settings=settings
    )


def _failure(event: TrialEvent | None, folds: Sequence[Fold], slot_scores: Sequence[SlotScore],
             per_slot: Sequence[list[Stretch]], settings: ScoreSettings) -> Failure:
    if event is not None:
        text = f"{event.kind.replace('_', ' ')} during {event.primitive}" + (
            f": {event.message}" if event.message else ""
        )
        return Failure(OTHER, event.kind, text, {"event": event.to_dict()}, primitive=event.primitive)
    if folds:
        fold = folds[0]
        evidence = {"arc_length_m": fold.arc_length_m, "point_m": list(fold.point_m), "n_folds": len(folds)}
        if fold.kind == "turn":
            evidence["angle_deg"] = fold.angle_deg
            text = (f"the cable turns by {fold.angle_deg:.0f} deg within {settings.fold_window_dc:g} D_c "
                    f"at {m_to_mm(fold.arc_length_m):.0f} mm from the fixed end")
        else:
            evidence.update(other_arc_length_m=fold.other_arc_length_m, distance_m=fold.distance_m)
            text = (f"the cable touches itself at {m_to_mm(fold.arc_length_m):.0f} mm and "
                    f"{m_to_mm(fold.other_arc_length_m):.0f} mm from the fixed end")
        return Failure(FOLDED, fold.kind, text, evidence)
    missed = [s for s in slot_scores if not s.routed]
    if missed:
        first = missed[0]
        text = (f"slot {first.slot} is not routed: {100 * first.inside_fraction:.0f} % of its length inside "
                f"(needs {100 * settings.min_inside_fraction:.0f} %)")
        return Failure(MISALIGNED, "missed_slot", text, {
            "slot": first.slot, "inside_fraction": first.inside_fraction,
            "lateral_offset_mm": first.lateral_offset_mm, "missed_slots": [s.slot for s in missed]})
    firsts = sorted((min(s.arc_m[0] for s in found if s.inside_fraction >= settings.min_inside_fraction), j + 1)
                    for j, found in enumerate(per_slot))
    order = [slot for _, slot in firsts]
    return Failure(MISALIGNED, "out_of_order", f"every slot holds the cable, but along the cable in the order "
                   f"{', '.join(map(str, order))}", {"order_along_cable": order})
