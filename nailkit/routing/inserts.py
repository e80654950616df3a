"""Each slot's insert in a benchmark against its anchor angle: insert success per angle band and per cable.

From each record's truth (the scoring side; the planner never sees it), slot j's anchor angle is the angle between
its channel axis and the line from its anchor (the fixed end for slot 1, slot j-1's exit after) to its centre, as
the layout rules bound it (:func:`nailkit.routing_world.scenario.anchor_angles_deg`). Slot j's insert was
tried when the trial reached the end of a phase that seats it (single grasp ``insert_j``; pick-and-place
``place_j`` or ``release_j``), and went in when the scorer counted slot j routed at the end of the last such phase
(after any retries). A trial stopped before it reached slot j tried no insert there.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass

from nailkit.planning.plan import PICK_AND_PLACE
from nailkit.routing.record import TrialRecord
from nailkit.routing_world.scenario import anchor_angles_deg

BAND_EDGES_DEG = (10.0, 20.0, 30.0)
"""Upper edges of the anchor-angle bands, deg: under 10, 10-20, 20-30, 30 and over (issue 21's bands)."""
BANDS = (f"< {BAND_EDGES_DEG[0]:g}", *(f"{a:g}-{b:g}" for a, b in zip(BAND_EDGES_DEG, BAND_EDGES_DEG[1:])),
         f">= {BAND_EDGES_DEG[-1]:g}")
"""Band labels, deg, in order ("< 10", "10-20", "20-30", ">= 30")."""
ALL_CABLES = "all cables"
"""The row over every cable."""
INSERTS_CSV = "inserts.csv"
"""File name of the per-insert table."""


@dataclass(frozen=True)
class Insert:
    """One slot's insert (or placement) in one trial."""

    cable: str
    strategy: str
    seed: int
    slot: int
    """Slot number, 1-based."""
    anchor_angle_deg: float
    """Signed angle from the anchor line to the slot's axis, deg."""
    seated: bool
    """The scorer counted the slot routed at the end of its insert."""

    @property
    def band(self) -> str:
        return band_of(self.anchor_angle_deg)


@dataclass(frozen=True)
class InsertBand:
    """Inserts of one strategy and cable (or every cable) in one anchor-angle band."""

    strategy: str
    cable: str
    band: str
    tried: int
    seated: int

    @property
    def rate(self) -> str:
        return f"{self.seated}/{self.tried}" if self.tried else "-"


def band_of(angle_deg: float) -> str:
    """The band label of an anchor angle (its magnitude), deg."""
    magnitude = abs(angle_deg)
    for label, edge in zip(BANDS, BAND_EDGES_DEG):
        if magnitude < edge:
            return label
    return BANDS[-1]


def seating_phases(strategy: str, slot: int) -> tuple[str, ...]:
    """The phase labels at whose end slot ``slot`` (1-based) is judged seated."""
    return (f"place_{slot}", f"release_{slot}") if strategy == PICK_AND_PLACE else (f"insert_{slot}",)


def trial_inserts(record: TrialRecord) -> list[Insert]:
    """The inserts one trial tried (none for a crashed trial: it holds no truth)."""
    slots = record.slots_truth
    if not slots or not record.phase_trace:
        return []
    angles = anchor_angles_deg(record.fixed_end_m, [s.centre_m for s in slots], [s.axis for s in slots],
                                     [s.length_m for s in slots])
    out = []
    for j, angle in enumerate(angles, start=1):
        phases = seating_phases(record.strategy, j)
        ends = [p for p in record.phase_trace if p.phase in phases]
        if ends:
            seated = bool(ends[-1].routed[j - 1])
            out.append(Insert(record.cable, record.strategy, record.seed, j, float(angle), seated))
    return out


def benchmark_inserts(records: Sequence[TrialRecord]) -> list[Insert]:
    """Every insert of the records, in record order."""
    return [i for r in records for i in trial_inserts(r)]


def insert_bands(records: Sequence[TrialRecord], strategies: Sequence[str],
                 cables: Sequence[str]) -> list[InsertBand]:
    """Per strategy, per cable of ``cables`` then every cable, per band: inserts tried and seated (every
    combination, tried 0 included), in that order."""
    inserts = benchmark_inserts(records)
    rows = []
    for strategy in strategies:
        for cable in [*cables, ALL_CABLES]:
            for band in BANDS:
                chosen = [i for i in inserts if i.strategy == strategy and i.band == band
                          and cable in (ALL_CABLES, i.cable)]
                rows.append(InsertBand(strategy, cable, band, len(chosen), sum(i.seated for i in chosen)))
    return rows


def inserts_csv(records: Sequence[TrialRecord]) -> str:
    """``inserts.csv``: one row per insert tried (cable, strategy, seed, slot, anchor angle deg, band, seated 0/1)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["cable", "strategy", "seed", "slot", "anchor_angle_deg", "band", "seated"])
    for i in benchmark_inserts(records):
        writer.writerow([i.cable, i.strategy, i.seed, i.slot, f"{i.anchor_angle_deg:.2f}", i.band, int(i.seated)])
    return buffer.getvalue()


INSERT_BANDS_NOTE = ("Each cell: inserts that went in / inserts tried, by the magnitude of the slot's anchor angle "
                     "(deg, from the truth: the angle between the slot's axis and the line from the fixed end, or "
                     "the previous slot's exit, to its centre). An insert is judged at the end of its insert "
                     "(pick-and-place: its placement); a trial that stopped earlier tried none at that slot.")


def insert_band_table(records: Sequence[TrialRecord], strategies: Sequence[str],
                      cables: Sequence[str]) -> tuple[list[str], list[list[str]]]:
    """Header and text rows: one row per cable (then every cable), one column per strategy and band."""
    cells = {(b.strategy, b.cable, b.band): b.rate for b in insert_bands(records, strategies, cables)}
    header = ["Cable", *(f"{s} {band}" for s in strategies for band in BANDS)]
    rows = [[cable, *(cells[(s, cable, band)] for s in strategies for band in BANDS)]
            for cable in [*cables, ALL_CABLES]]
    return header, rows
