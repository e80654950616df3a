"""The record of one routing trial: what ran, how it scored, and the truth to re-score it.

A :class:`TrialRecord` is what ``nailkit route --json`` prints and what the benchmark stores,
one JSON object per trial (keys = the field names; see :meth:`TrialRecord.to_dict`). It
carries the settled cable centreline, the slots' truth (with each base-plate top,
``floor_m``), the executor's event and the scorer's settings, so that :func:`rescore`
reproduces the score from the JSON alone, with no simulator and no catalogue. Lengths are
SI (m) unless the key says otherwise (``_mm``, ``_N``, ``_s``). It names what produced it
(``provenance``: :func:`nailkit.provenance.process_provenance`) and, in a benchmark, the digest of the
trial's whole configuration (``digest``: :func:`nailkit.routing.bench.trial_digest`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from nailkit.errors import DesignError, InputFileError
from nailkit.files import atomic_write, json_safe
from nailkit.planning.plan import SINGLE_GRASP
from nailkit.provenance import process_provenance
from nailkit.routing.score import FAILURE_REASONS, Score, ScoreSettings, TrialEvent, score, slot_floors_m
from nailkit.routing.trace import PhaseState, blame, slot_story
from nailkit.routing_world.robots import ROBOTS

if TYPE_CHECKING:
    from nailkit.routing_world.world import SlotTruth, WorldTruth

SCHEMA_VERSION = 4
"""Version of the record's JSON layout; bump it when a key changes meaning."""


@dataclass(frozen=True)
class DesignRef:
    """Which nail design ran."""

    name: str
    """Design name (the TOML's stem or its ``name``)."""
    sha256: str | None = None
    """Hash identifying the design's inputs (e.g. the export manifest's ``inputs_sha256``)."""


@dataclass(frozen=True)
class TrialMetrics:
    """What the executor measured during a trial."""

    n_grasps: int
    """Number of grasps used."""
    peak_squeeze_N: float
    """Peak grip force of the jaws on the cable (the smaller jaw's contact normal sum, window-averaged), N (NaN if not
    measured)."""
    peak_jaw_force_N: float
    """Peak contact normal sum of either jaw on the cable in one control period, N (NaN if not measured)."""
    peak_tension_N: float
    """Largest cable tension, N (NaN if not measured)."""
    sim_time_s: float
    """Simulated time, s."""
    wall_time_s: float
    """Wall-clock time of the trial, s."""
    phase_peak_tension_N: dict[str, float] = field(default_factory=dict)
    """Peak cable tension per phase label, N."""
    tension_overruns: tuple[dict, ...] = ()
    """Phases whose peak tension passed the limit their primitive was planned for: ``phase``, ``peak_n``,
    ``limit_n`` (:class:`~nailkit.routing.executor.TensionOverrun`)."""
    insert_checks: tuple[dict, ...] = ()
    """The wrist camera's checks of the inserts, in order (:class:`~nailkit.planning.insert_check.InsertCheck`);
    empty without retries."""


@dataclass(frozen=True, eq=False)
class TrialRecord:
    """One routing trial (the JSON keys are the field names, plus ``real_time_factor``)."""

    seed: int
    """Scenario seed."""
    cable: str
    """Cable catalogue name."""
    cable_diameter_m: float
    """Cable diameter D_c, m (the scorer's unit of fold distances)."""
    design: DesignRef
    """The nail design."""
    robot: str
    """"ur10" or "floating"."""
    strategy: str
    """Planner strategy, e.g. "single-grasp"."""
    noise: str
    """Depth-noise model of the scenario ("none", "l515", ...)."""
    success: bool
    """Every slot routed in order, no event."""
    failure_reason: str | None
    """None, "folded", "misaligned" or "other"."""
    failure_detail: dict | None
    """The failure's kind, one-line text and evidence (see :class:`~nailkit.routing.score.Failure`)."""
    failure_primitive: str | None
    """Phase during which the failure happened, when known: an event's primitive, else from ``phase_trace``
    (:func:`~nailkit.routing.trace.blame`)."""
    slots_routed: int
    """Slots routed in slot order."""
    n_grasps: int
    """Grasps used."""
    peak_squeeze_N: float
    """Peak grip force of the jaws on the cable (the smaller jaw's sum of contact normal forces, averaged over the
    executor's squeeze window), N."""
    peak_jaw_force_N: float
    """Peak sum of contact normal forces of either jaw on the cable in one control period (one-sided pushes and
    contact impulses included), N."""
    peak_tension_N: float
    """Peak cable tension, N."""
    sim_time_s: float
    """Simulated time, s."""
    wall_time_s: float
    """Wall time, s."""
    per_slot: tuple[dict, ...]
    """Per slot: ``inside_fraction``, ``lateral_offset_mm``, ``arc_interval_m``, ``routed``."""
    phase_trace: tuple[PhaseState, ...]
    """The truth's score at the end of every phase, in order (:mod:`nailkit.routing.trace`)."""
    final_centreline_m: np.ndarray
    """Settled cable centreline (N, 3) from the fixed end, world frame, m."""
    fixed_end_m: tuple[float, float, float]
    """Where the cable leaves the clamp, m."""
    slots_truth: tuple["SlotTruth", ...]
    """The slots as placed in the simulator, in routing order (JSON: the SlotTruth fields plus ``floor_m``)."""
    slot_floors_m: tuple[float, ...]
    """Top of each slot's base plate above the table, m (``floor_m`` in each ``slots_truth`` entry)."""
    event: TrialEvent | None
    """The executor's reason-C event, if any."""
    score_settings: ScoreSettings
    """Thresholds the trial was scored with."""
    phase_peak_tension_N: dict[str, float] = field(default_factory=dict)
    """Peak cable tension per phase label, N."""
    tension_overruns: tuple[dict, ...] = ()
    """Phases whose peak cable tension passed the limit their primitive was planned for (the climb from a seated
    slot): ``phase``, ``peak_n``, ``limit_n``."""
    insert_checks: tuple[dict, ...] = ()
    """The wrist camera's checks of the inserts, in order (slot, attempt, stations, seen offsets and heights, missed
    stations, in view); empty without retries (``check.retries`` 0)."""
    routing_settings: dict | None = None
    """The trial's whole :class:`~nailkit.routing.settings.RoutingSettings` (variant, layout, planner, executor,
    scene, score), as plain data; None in records made without one (e.g. a crashed trial's)."""
    provenance: dict = field(default_factory=process_provenance)
    """What produced the trial: nailkit's version and git commit, Python's and the libraries' versions
    (:func:`nailkit.provenance.process_provenance`: taken once in the process that ran the trial, as it began)."""
    digest: str | None = None
    """The benchmark's digest of the trial's configuration, code revision and MuJoCo version
    (:func:`nailkit.routing.bench.trial_digest`); None outside a benchmark."""
    schema_version: int = SCHEMA_VERSION
    """Layout version of the JSON."""

    @property
    def real_time_factor(self) -> float:
        """Simulated time over wall time (NaN if the wall time is 0)."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.nan

    def to_dict(self) -> dict:
        """JSON-ready dict (NaN becomes null)."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "design":
                value = {"name": value.name, "sha256": value.sha256}
            elif f.name == "final_centreline_m":
                value = np.asarray(value, dtype=float).tolist()
            elif f.name == "slots_truth":
                value = [_slot_dict(s, floor) for s, floor in zip(value, self.slot_floors_m)]
            elif f.name == "slot_floors_m":
                continue
            elif f.name == "phase_trace":
                value = [p.to_dict() for p in value]
            elif f.name in ("event", "score_settings"):
                value = None if value is None else value.to_dict()
            out[f.name] = value
            if f.name == "wall_time_s":
                out["real_time_factor"] = self.real_time_factor
        return json_safe(out)

    def to_json(self, indent: int | None = None) -> str:
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    def write(self, path: str | Path) -> None:
        """Write the JSON to ``path`` atomically."""
        atomic_write(path, self.to_json(indent=1) + "\n")

    @classmethod
    def from_dict(cls, values: dict) -> "TrialRecord":
        """The record of a dict made by :meth:`to_dict`; raises :class:`InputFileError` if malformed."""
        from nailkit.routing_world.world import SlotTruth

        version = values.get("schema_version")
        if version != SCHEMA_VERSION:
            raise InputFileError(
                f"trial record schema_version {version!r}: this nailkit reads version {SCHEMA_VERSION}"
            )
        try:
            slots = [dict(s) for s in values["slots_truth"]]
            kwargs = {f.name: values[f.name] for f in fields(cls)
                      if f.name not in ("slot_floors_m", "routing_settings", "insert_checks")}
            kwargs["routing_settings"] = values.get("routing_settings")
            kwargs.update(
                design=DesignRef(**values["design"]),
                per_slot=tuple(dict(p) for p in values["per_slot"]),
                phase_trace=tuple(PhaseState.from_dict(p) for p in values["phase_trace"]),
                final_centreline_m=np.asarray(values["final_centreline_m"], dtype=float).reshape(-1, 3),
                fixed_end_m=tuple(float(v) for v in values["fixed_end_m"]),
                slots_truth=tuple(_slot_truth(SlotTruth, s) for s in slots),
                slot_floors_m=tuple(float(s["floor_m"]) for s in slots),
                event=None if values["event"] is None else TrialEvent.from_dict(values["event"]),
                score_settings=ScoreSettings.from_dict(values["score_settings"]),
                phase_peak_tension_N={str(k): float(v) for k, v in values["phase_peak_tension_N"].items()},
                tension_overruns=tuple(dict(o) for o in values["tension_overruns"]),
                insert_checks=tuple(dict(c) for c in values.get("insert_checks", ())),
                **{k: math.nan if values[k] is None else float(values[k])
                   for k in ("peak_squeeze_N", "peak_jaw_force_N", "peak_tension_N", "sim_time_s", "wall_time_s")},
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise InputFileError(f"trial record: missing or malformed entry {exc}") from None
        if not isinstance(kwargs["provenance"], dict) or not isinstance(kwargs["digest"], (str, type(None))):
            raise InputFileError("trial record: provenance must be an object and digest a string or null")
        if any(len(p.inside_fraction) != len(slots) or len(p.routed) != len(slots) for p in kwargs["phase_trace"]):
            raise InputFileError(f"trial record: a phase_trace entry does not have one value per slot ({len(slots)})")
        if kwargs["failure_reason"] not in (None, *FAILURE_REASONS):
            raise InputFileError(f"trial record: failure_reason {kwargs['failure_reason']!r} is not null or one of "
                                 f"{', '.join(FAILURE_REASONS)}")
        return cls(**kwargs)

    @classmethod
    def from_json(cls, text: str) -> "TrialRecord":
        try:
            values = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputFileError(f"trial record: not JSON ({exc})") from None
        if not isinstance(values, dict):
            raise InputFileError("trial record: expected one JSON object")
        return cls.from_dict(values)

    @classmethod
    def read(cls, path: str | Path) -> "TrialRecord":
        path = Path(path)
        try:
            text = path.read_bytes().decode("utf-8")
        except OSError as exc:
            raise InputFileError(f"{path}: cannot read: {exc.strerror or exc}") from None
        except UnicodeDecodeError as exc:
            raise InputFileError(f"{path}: trial record: not UTF-8 text (byte {exc.start})") from None
        try:
            return cls.from_json(text)
        except InputFileError as exc:
            raise InputFileError(f"{path}: {exc}") from None


def _slot_dict(slot: "SlotTruth", floor_m: float) -> dict:
    return {**asdict(slot), "floor_m": floor_m}


def _slot_truth(cls, entry: dict) -> "SlotTruth":
    values = {f.name: entry[f.name] for f in fields(cls)}
    return cls(**{k: tuple(float(x) for x in v) if isinstance(v, list) else v for k, v in values.items()})


def make_record(
    *,
    seed: int,
    cable: str,
    design: DesignRef,
    robot: str,
    truth: "WorldTruth",
    metrics: TrialMetrics,
    noise: str,
    strategy: str = SINGLE_GRASP,
    event: TrialEvent | None = None,
    phase_trace: Sequence[PhaseState] = (),
    settings: ScoreSettings | None = None,
    routing_settings: dict | None = None,
) -> TrialRecord:
    """Score a finished trial and record it.

    ``truth`` is the world's truth with the *final* centreline (e.g. ``dataclasses.replace(
    world.truth, centreline_m=final_vertices)``); the slot floors come from the slot catalogue.
    ``phase_trace`` (the truth's score after every phase) names the phase to blame for an A or B
    failure (an event's primitive names it for C).
    """
    if robot not in ROBOTS:
        raise DesignError("robot", robot, f"must be one of {', '.join(ROBOTS)}")
    settings = settings or ScoreSettings()
    floors = slot_floors_m(truth.slots)
    result = score(truth.centreline_m, truth.slots, truth.cable_diameter_m, truth.fixed_end_m, floors, event, settings)
    failure = result.failure
    return TrialRecord(
        seed=int(seed), cable=cable, cable_diameter_m=float(truth.cable_diameter_m), design=design, robot=robot,
        strategy=strategy, noise=noise, success=result.success,
        failure_reason=result.failure_reason,
        failure_detail=None if failure is None else failure.to_dict(),
        failure_primitive=blame(phase_trace, failure),
        slots_routed=result.slots_routed, n_grasps=int(metrics.n_grasps),
        peak_squeeze_N=float(metrics.peak_squeeze_N), peak_jaw_force_N=float(metrics.peak_jaw_force_N),
        peak_tension_N=float(metrics.peak_tension_N),
        sim_time_s=float(metrics.sim_time_s), wall_time_s=float(metrics.wall_time_s),
        per_slot=tuple(_slot_entry(s) for s in result.slots), phase_trace=tuple(phase_trace),
        final_centreline_m=np.asarray(truth.centreline_m, dtype=float),
        fixed_end_m=tuple(float(v) for v in truth.fixed_end_m),
        slots_truth=tuple(truth.slots), slot_floors_m=floors, event=event, score_settings=settings,
        phase_peak_tension_N=dict(metrics.phase_peak_tension_N), tension_overruns=tuple(metrics.tension_overruns),
        insert_checks=tuple(metrics.insert_checks), routing_settings=routing_settings,
    )


def _slot_entry(slot) -> dict:
    return {"inside_fraction": slot.inside_fraction, "lateral_offset_mm": slot.lateral_offset_mm,
            "arc_interval_m": None if slot.arc_interval_m is None else list(slot.arc_interval_m), "routed": slot.routed}


def rescore(record: TrialRecord, settings: ScoreSettings | None = None) -> Score:
    """Score a record again from its own truth (its recorded settings unless ``settings`` is given).

    The record's ``phase_trace`` and ``failure_primitive`` stay as recorded (scored with its own settings)."""
    return score(record.final_centreline_m, record.slots_truth, record.cable_diameter_m, record.fixed_end_m,
                 record.slot_floors_m, record.event, settings or record.score_settings)


def summary_text(record: "TrialRecord") -> str:
    """The text report of a trial (what `nailkit route` prints): outcome, per-slot fractions, metrics."""
    from nailkit.units import m_to_mm

    outcome = "success" if record.success else f"FAILED ({record.failure_reason})"
    lines = [
        f"route seed {record.seed}: cable {record.cable}, {len(record.slots_truth)} slots, design "
        f"{record.design.name}, "
        f"robot {record.robot}, strategy {record.strategy}, noise {record.noise}{_variant_text(record)}",
        f"  {outcome}: {record.slots_routed}/{len(record.slots_truth)} slots routed, {record.n_grasps} grasp(s)",
    ]
    if record.failure_detail is not None:
        where = f" during {record.failure_primitive}" if record.failure_primitive else ""
        lines.append(f"  reason{where}: {record.failure_detail.get('text', '')}")
        if record.failure_detail.get("kind") == "missed_slot" and record.phase_trace:
            lines.append(f"  {slot_story(record.phase_trace, int(record.failure_detail['evidence']['slot']))}")
    for j, slot in enumerate(record.per_slot, start=1):
        lines.append(f"  slot {j}: {100 * slot['inside_fraction']:.0f} % of its length inside, "
                     f"lateral offset {slot['lateral_offset_mm']:.1f} mm")
    lines.append(
        f"  peak squeeze {record.peak_squeeze_N:.1f} N (grip per jaw), peak jaw force {record.peak_jaw_force_N:.1f} N, "
        f"peak cable tension {record.peak_tension_N:.2f} N"
    )
    for overrun in record.tension_overruns:
        lines.append(f"  {overrun['phase']}: peak cable tension {overrun['peak_n']:.1f} N above its planned limit "
                     f"{overrun['limit_n']:g} N")
    lines.append(
        f"  simulated {record.sim_time_s:.1f} s in {record.wall_time_s:.1f} s wall "
        f"(real-time factor {record.real_time_factor:.2f}); final cable {len(record.final_centreline_m)} vertices, "
        f"{m_to_mm(record.cable_diameter_m):.0f} mm"
    )
    return "\n".join(lines)


def _variant_text(record: "TrialRecord") -> str:
    """``, variant V (layout L)`` of a record with routing settings, else empty."""
    settings = record.routing_settings
    if not settings:
        return ""
    return f", variant {settings.get('variant')} (layout {settings.get('layout')})"
