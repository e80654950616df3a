"""The benchmark's tables and figures from its trial records (no simulator needed).

:func:`write_tables` writes, as one all-or-nothing set into ``OUT``:

* ``trials.csv``: one row per trial, every metric (per-slot values as ``slot<k>_...`` columns);
* ``table.md`` and ``table.csv``: the paper's Table I layout -- category, diameter, rigidity,
  then per strategy side by side success x/N and the failure counts A folded / B misaligned /
  C other -- with the paper's real-robot result (single grasp with nails, from the cable
  catalogue) in its own column for reference, and totals over the medium/high-rigidity cables,
  the low-rigidity ones and all cables; ``table.md`` adds per strategy the peak squeeze, jaw
  force and tension (mean, median, max), grasps and time per trial, and where the trials
  failed (reason and phase, per strategy);
* ``inserts.csv``: one row per insert tried, with its slot's anchor angle (:mod:`nailkit.routing.inserts`);
  ``table.md`` ends with insert success per anchor-angle band and per cable;
* ``success_per_cable.png/.svg`` and ``squeeze_and_grasps.png/.svg``.

The same functions build ``results.json`` (:mod:`nailkit.routing.results`) and the report.
:func:`sweep_points` groups records that ran an anchor-angle scenario set by angle. All records
must come from one design, robot and noise model (one benchmark).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nailkit.cables import CableType, PaperResult, cable_catalogue
from nailkit.errors import DesignError, NailkitError
from nailkit.files import staged_folder
from nailkit.planning.plan import SINGLE_GRASP, STRATEGIES
from nailkit.routing.bench import CRASH_KIND
from nailkit.routing.inserts import INSERT_BANDS_NOTE, INSERTS_CSV, insert_band_table, inserts_csv, trial_inserts
from nailkit.routing.record import TrialRecord
from nailkit.routing.score import FOLDED, MISALIGNED, OTHER
from nailkit.units import m_to_mm

TRIALS_CSV = "trials.csv"
TABLE_MD = "table.md"
TABLE_CSV = "table.csv"
FIGURES = ("success_per_cable", "squeeze_and_grasps")
"""Figure file stems; each is written as PNG and SVG."""
FIGURE_FORMATS = ("png", "svg")
STIFF_CLASSES = ("medium", "high")
"""Rigidity classes of the paper's headline total (31/35)."""
LIMP_CLASSES = ("low",)
"""Rigidity classes of the other total (the paper's ropes)."""
REASON_LETTERS = {FOLDED: "A", MISALIGNED: "B", OTHER: "C"}
"""The paper's table letters of the failure reasons."""
LEGEND = ("A: the cable got folded. B: the cable is not aligned with a slot. C: other (grasp lost, IK unreachable, "
          "unstable simulation, time limit, trial error).")


@dataclass(frozen=True)
class Tally:
    """Outcome counts of a set of trials."""

    trials: int
    """Trials."""
    success: int
    """Successes."""
    folded: int
    """Failures A (folded)."""
    misaligned: int
    """Failures B (misaligned)."""
    other: int
    """Failures C (other)."""

    @classmethod
    def of(cls, records: Sequence[TrialRecord]) -> "Tally":
        reasons = [r.failure_reason for r in records]
        return cls(trials=len(records), success=sum(r.success for r in records), folded=reasons.count(FOLDED),
                   misaligned=reasons.count(MISALIGNED), other=reasons.count(OTHER))

    @property
    def rate(self) -> str:
        return f"{self.success}/{self.trials}" if self.trials else "-"


@dataclass(frozen=True)
class TableRow:
    """One line of the cable table: a cable, or a total over several."""

    label: str
    """Category (a cable row) or the total's name."""
    cable: str
    """Cable catalogue name ("" for a total)."""
    diameter_mm: float
    """Cable diameter, mm (NaN for a total)."""
    rigidity: str
    """Rigidity class ("" for a total or an uncatalogued cable)."""
    tallies: tuple[Tally, ...]
    """Per strategy, in the table's strategy order."""
    paper: PaperResult | None
    """The paper's real-robot result, summed for a total; None where it has none."""


@dataclass(frozen=True)
class CableTable:
    """The Table I layout of one benchmark."""

    strategies: tuple[str, ...]
    """Strategy columns, in order."""
    rows: tuple[TableRow, ...]
    """Cable rows, then the totals."""


def check_one_benchmark(records: Sequence[TrialRecord]) -> None:
    """Raise :class:`DesignError` unless all records share one design, robot and noise model."""
    for what, values in (("design", {r.design.sha256 or r.design.name for r in records}),
                         ("robot", {r.robot for r in records}), ("noise", {r.noise for r in records})):
        if len(values) > 1:
            raise DesignError(f"records' {what}", sorted(values), "a table shows one benchmark: one value each")


def cable_table(records: Sequence[TrialRecord], catalogue: Mapping[str, CableType] | None = None) -> CableTable:
    """Tally the records per cable and strategy (cables in catalogue order, unknown ones after)."""
    check_one_benchmark(records)
    catalogue = cable_catalogue() if catalogue is None else catalogue
    present = {r.strategy for r in records}
    strategies = tuple(s for s in STRATEGIES if s in present) + tuple(sorted(present - set(STRATEGIES)))
    cables = [c for c in catalogue if any(r.cable == c for r in records)]
    cables += sorted({r.cable for r in records} - set(cables))
    rows = []
    for name in cables:
        mine = [r for r in records if r.cable == name]
        entry = catalogue.get(name)
        tallies = tuple(Tally.of([r for r in mine if r.strategy == s]) for s in strategies)
        if entry is None:
            rows.append(TableRow(name, name, _recorded_diameter_mm(mine), "", tallies, None))
        else:
            rows.append(TableRow(entry.category, name, entry.diameter_mm, entry.rigidity, tallies, entry.paper))
    cable_rows = list(rows)
    totals = []
    for classes in (STIFF_CLASSES, LIMP_CLASSES):
        members = [row for row in cable_rows if row.rigidity in classes]
        if members and len(members) < len(cable_rows):
            totals.append((_classes_label(classes), members))
    totals.append(("all cables", cable_rows))
    for label, members in totals:
        tallies = tuple(_sum_tallies([m.tallies[k] for m in members]) for k in range(len(strategies)))
        rows.append(TableRow(label, "", math.nan, "", tallies, _sum_papers([m.paper for m in members])))
    return CableTable(strategies, tuple(rows))


def _recorded_diameter_mm(records: Sequence[TrialRecord]) -> float:
    """The cable diameter the records state, mm (NaN if none does, e.g. only crashed trials)."""
    known = [r.cable_diameter_m for r in records if isinstance(r.cable_diameter_m, (int, float))
             and math.isfinite(r.cable_diameter_m)]
    return float(m_to_mm(known[0])) if known else math.nan


def _sum_tallies(tallies: Sequence[Tally]) -> Tally:
    return Tally(*(sum(getattr(t, f) for t in tallies) for f in ("trials", "success", "folded", "misaligned", "other")))


def _sum_papers(papers: Sequence[PaperResult | None]) -> PaperResult | None:
    """The sum of the paper's results, or None unless every member has one."""
    if not papers or any(p is None for p in papers):
        return None
    return PaperResult(*(sum(getattr(p, f) for p in papers) for f in ("success", "trials", "failures_a", "failures_b")))


def paper_text(paper: PaperResult | None) -> str:
    return "-" if paper is None else f"{paper.success}/{paper.trials} (A:{paper.failures_a} B:{paper.failures_b})"


def _diameter_text(row: TableRow) -> str:
    return "" if math.isnan(row.diameter_mm) else f"{row.diameter_mm:g}"


# --- text outputs -----------------------------------------------------------------------------

def table_header(table: CableTable) -> list[str]:
    """Column titles of the human-readable table (``table.md``, the report)."""
    head = ["Category", "Dia./mm", "Rigidity"]
    for s in table.strategies:
        head += [f"{s} success", "A", "B", "C"]
    return head + ["paper (real robot, single grasp)"]


def table_cells(row: TableRow) -> list[str]:
    """One row of the human-readable table, as text cells."""
    cells = [row.label, _diameter_text(row), row.rigidity]
    for t in row.tallies:
        cells += [t.rate, str(t.folded), str(t.misaligned), str(t.other)]
    return cells + [paper_text(row.paper)]


@dataclass(frozen=True)
class Spread:
    """Mean, median and largest value of one measurement over the trials that measured it (NaN if none did)."""

    mean: float
    median: float
    max: float

    @classmethod
    def of(cls, values) -> "Spread":
        values = _finite(values)
        return cls(_stat(np.mean, values), _stat(np.median, values), _stat(np.max, values))


@dataclass(frozen=True)
class StrategySummary:
    """Forces, grasps and time of one strategy over all its trials."""

    strategy: str
    """Strategy name."""
    trials: int
    """Trials."""
    squeeze_N: Spread
    """Peak squeeze force per trial (:attr:`TrialRecord.peak_squeeze_N`), N."""
    jaw_force_N: Spread
    """Peak jaw force per trial (:attr:`TrialRecord.peak_jaw_force_N`), N."""
    tension_N: Spread
    """Peak cable tension per trial (:attr:`TrialRecord.peak_tension_N`), N."""
    mean_grasps: float
    """Mean grasps per trial (crashed trials excluded; NaN if none)."""
    mean_wall_time_s: float
    """Mean wall-clock time per trial, s (NaN if none)."""
    mean_sim_time_s: float
    """Mean simulated time per trial (crashed trials excluded), s (NaN if none)."""


SUMMARY_HEADER = ("Strategy", "Trials", "Squeeze mean / N", "Squeeze median / N", "Squeeze max / N",
                  "Jaw force mean / N", "Jaw force max / N", "Tension mean / N", "Tension median / N",
                  "Tension max / N", "Grasps (mean)", "Wall time per trial / s", "Sim time per trial / s")


def squeeze_note() -> str:
    """One line defining the summary's squeeze and jaw force, with the executor's default window and control period."""
    from nailkit.routing.executor import ExecutorSettings  # lazy: the executor pulls in MuJoCo

    settings = ExecutorSettings()
    return (f"Per trial, its peak: squeeze, the jaws' grip force on the cable (the smaller jaw's sum of contact "
            f"normal forces) averaged over {1e3 * settings.squeeze_window_s:.0f} ms; jaw force, the larger jaw's sum "
            f"in any one {1e3 / settings.tracker.control_rate_hz:.0f} ms control period, one-sided pushes, drags and "
            "single-step contact impulses included; tension, the cable's largest tension. Mean, median and max over "
            "the trials that measured it (crashed trials have none).")


def summary_cells(summary: "StrategySummary") -> list[str]:
    """One row of the summary, as :data:`SUMMARY_HEADER`."""
    s = summary
    return [s.strategy, str(s.trials), *(format_number(v) for v in (
        s.squeeze_N.mean, s.squeeze_N.median, s.squeeze_N.max, s.jaw_force_N.mean, s.jaw_force_N.max,
        s.tension_N.mean, s.tension_N.median, s.tension_N.max)), format_number(s.mean_grasps, 2),
        format_number(s.mean_wall_time_s), format_number(s.mean_sim_time_s)]


def strategy_summaries(records: Sequence[TrialRecord], strategies: Sequence[str]) -> list[StrategySummary]:
    out = []
    for s in strategies:
        mine = [r for r in records if r.strategy == s]
        ran = [r for r in mine if not crashed(r)]
        out.append(StrategySummary(
            s, len(mine), *(Spread.of([getattr(r, key) for r in mine])
                            for key in ("peak_squeeze_N", "peak_jaw_force_N", "peak_tension_N")),
            mean_grasps=_stat(np.mean, [r.n_grasps for r in ran]),
            mean_wall_time_s=_stat(np.mean, _finite([r.wall_time_s for r in mine])),
            mean_sim_time_s=_stat(np.mean, _finite([r.sim_time_s for r in ran]))))
    return out


def _finite(values) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    return values[np.isfinite(values)]


def _stat(reduce, values) -> float:
    """``reduce(values)`` as a float, NaN for no values."""
    return float(reduce(values)) if len(values) else math.nan


def crashed(record: TrialRecord) -> bool:
    """True for the record of a trial whose function raised (no measurements, no truth)."""
    return bool(record.failure_detail) and record.failure_detail.get("kind") == CRASH_KIND


def format_number(value: float, digits: int = 1) -> str:
    return "-" if not math.isfinite(value) else f"{value:.{digits}f}"


def benchmark_title(records: Sequence[TrialRecord]) -> str:
    """One line naming the benchmark: design, hash, robot, noise."""
    if not records:
        return "no trials"
    r = records[0]
    sha = f" ({r.design.sha256[:12]})" if r.design.sha256 else ""
    return f"design {r.design.name}{sha}, robot {r.robot}, noise {r.noise}"


FAILURE_PHASE_HEADER = ("Failure", "During")
"""First columns of the "where the trials failed" table; one count column per strategy follows."""
UNKNOWN_PHASE = "an unknown phase"


@dataclass(frozen=True)
class FailurePhase:
    """One line of the "where the trials failed" table: a failure reason in one phase, counted per strategy."""

    letter: str
    """The paper's letter of the reason (A, B or C)."""
    phase: str
    """The phase it happened in (``failure_primitive``), or :data:`UNKNOWN_PHASE`."""
    counts: tuple[int, ...]
    """Failures per strategy, in the table's strategy order."""


def failure_phase_table(records: Sequence[TrialRecord], strategies: Sequence[str]) -> list[FailurePhase]:
    """Failures by reason and phase, per strategy; most frequent (over all strategies) first, ties by reason, phase."""
    counts: dict[tuple[str, str], list[int]] = {}
    for r in records:
        if r.failure_reason is not None and r.strategy in strategies:
            key = (REASON_LETTERS[r.failure_reason], r.failure_primitive or UNKNOWN_PHASE)
            counts.setdefault(key, [0] * len(strategies))[list(strategies).index(r.strategy)] += 1
    lines = [FailurePhase(letter, phase, tuple(n)) for (letter, phase), n in counts.items()]
    return sorted(lines, key=lambda f: (-sum(f.counts), f.letter, f.phase))


def failure_phase_header(strategies: Sequence[str]) -> list[str]:
    return [*FAILURE_PHASE_HEADER, *strategies]


def failure_phase_cells(line: FailurePhase) -> list[str]:
    return [line.letter, line.phase, *(str(n) for n in line.counts)]


FAILURE_PHASE_NOTE = ("The phase each failure happened in (`failure_primitive`: a C event's primitive; for A and B the "
                      "phase from the truth's score after every phase, `phase_trace`).")


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """Lines of a Markdown table of text cells (a ``|`` in a cell becomes ``/``)."""
    def line(cells):
        return "| " + " | ".join(str(c).replace("|", "/") for c in cells) + " |"

    return [line(header), line(["---"] * len(header)), *(line(r) for r in rows)]


PAPER_NOTE = ("The paper column is the paper's real-robot result (Table I, single grasp with the nails), for "
              "reference; the other columns are this simulation, as measured.")


def table_markdown(records: Sequence[TrialRecord], table: CableTable) -> str:
    """``table.md``: the cable table, its legend, the summary and where the trials failed."""
    phases = failure_phase_table(records, table.strategies)
    lines = ["# Cable routing with different cables", "", f"{benchmark_title(records)}; {len(records)} trials.", "",
             *markdown_table(table_header(table), [table_cells(row) for row in table.rows]),
             "", f"{LEGEND} {PAPER_NOTE}", "", "## Squeeze force, tension, grasps and time", "",
             *markdown_table(SUMMARY_HEADER, [summary_cells(s) for s in strategy_summaries(records, table.strategies)]),
             "", squeeze_note(), "", "## Where the trials failed", "", FAILURE_PHASE_NOTE, ""]
    lines += (markdown_table(failure_phase_header(table.strategies), [failure_phase_cells(f) for f in phases])
              if phases else ["No failures."])
    header, rows = insert_band_table(records, table.strategies, table_cables(table))
    lines += ["", "## Inserts against the anchor angle", "", INSERT_BANDS_NOTE, "", *markdown_table(header, rows)]
    return "\n".join(lines) + "\n"


def table_cables(table: CableTable) -> list[str]:
    """The table's cable names in row order (no totals)."""
    return [row.cable for row in table.rows if row.cable]


# --- anchor-angle sweeps -----------------------------------------------------------------------

def scenario_set(record: TrialRecord) -> str | None:
    """The scenario set (declared layout) a record's scene was drawn from, if the record names one.

    Read from the record's ``routing_settings["layout"]`` (or a ``scenario_set`` / ``layout`` attribute).
    """
    for key in ("scenario_set", "layout"):
        value = getattr(record, key, None)
        if isinstance(value, str):
            return value
    settings = getattr(record, "routing_settings", None)
    value = settings.get("layout") if isinstance(settings, Mapping) else None
    return value if isinstance(value, str) else None


def anchor_angle_deg(record: TrialRecord) -> float | None:
    """The anchor angle, deg, of the record's scenario set, if it fixes one (an anchor-angle sweep point), else None.

    A record's own ``anchor_angle_deg`` wins; else the declared layout it names
    (``nailkit.routing_world.scenario.declared_layout(name).rules.anchor_angle_deg``).
    """
    value = getattr(record, "anchor_angle_deg", None)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    name = scenario_set(record)
    return None if name is None else _layout_anchor_angle_deg(name)


def _layout_anchor_angle_deg(name: str) -> float | None:
    from nailkit.routing_world import scenario  # lazy: the scene sampler

    lookup = getattr(scenario, "declared_layout", None)
    if lookup is None:
        return None
    try:
        angle = lookup(name).rules.anchor_angle_deg
    except NailkitError:  # a layout this nailkit does not declare
        return None
    return None if angle is None else float(angle)


@dataclass(frozen=True)
class SweepPoint:
    """The outcomes of one strategy on one group of cables at one anchor angle."""

    strategy: str
    """Strategy name."""
    cables: str
    """The cables' group: a rigidity class ("medium rigidity", "high rigidity", "low rigidity"), "other cables"
    (uncatalogued), or the paper's headline total over classes ("medium + high rigidity")."""
    anchor_angle_deg: float
    """Anchor angle of the scenario set, deg."""
    tally: Tally
    """Outcomes."""
    inserts_tried: int = 0
    """Slot inserts (pick-and-place: placements) the trials tried (:mod:`nailkit.routing.inserts`)."""
    inserts_seated: int = 0
    """... and of those, the ones that went in."""

    @property
    def total(self) -> bool:
        """True for a total over rigidity classes (its trials are also counted in their classes' points)."""
        return self.cables == STIFF_TOTAL


def _classes_label(classes: Sequence[str]) -> str:
    """A group's name from its rigidity classes: "medium + high rigidity", "low rigidity"."""
    return f"{' + '.join(classes)} rigidity"


STIFF_TOTAL = _classes_label(STIFF_CLASSES)
"""The sweep's total over the stiff classes (the paper's headline group)."""
OTHER_CABLES = "other cables"
"""The sweep group of uncatalogued cables."""


def sweep_points(records: Sequence[TrialRecord], strategies: Sequence[str],
                 catalogue: Mapping[str, CableType] | None = None) -> list[SweepPoint]:
    """Success and inserts per strategy, cable group and anchor angle over the records that carry an anchor angle
    (empty: no sweep in these records): the stiff total first, then each rigidity class; in strategy, group, angle
    order."""
    catalogue = cable_catalogue() if catalogue is None else catalogue
    per_set: dict[str | None, float | None] = {}  # one layout look-up per scenario set

    def angle_of(r: TrialRecord) -> float | None:
        if getattr(r, "anchor_angle_deg", None) is not None:
            return anchor_angle_deg(r)
        name = scenario_set(r)
        if name not in per_set:
            per_set[name] = anchor_angle_deg(r)
        return per_set[name]

    groups = [STIFF_TOTAL, *(_classes_label((c,)) for c in (*STIFF_CLASSES, *LIMP_CLASSES)), OTHER_CABLES]
    swept = []  # (record, group, angle, its inserts' seated flags): a stiff record stands in two groups
    for r in records:
        if (a := angle_of(r)) is not None:
            seated = [i.seated for i in trial_inserts(r)]
            swept += [(r, g, a, seated) for g in _sweep_groups(catalogue.get(r.cable))]
    keys = {(r.strategy, g, a) for r, g, a, _ in swept}
    points = []
    for s, g, a in sorted(keys, key=lambda k: (list(strategies).index(k[0]) if k[0] in strategies
                                                else len(strategies), groups.index(k[1]), k[2])):
        mine = [(r, seated) for r, gr, an, seated in swept if (r.strategy, gr, an) == (s, g, a)]
        points.append(SweepPoint(s, g, a, Tally.of([r for r, _ in mine]), sum(len(f) for _, f in mine),
                                 sum(sum(f) for _, f in mine)))
    return points


def _sweep_groups(entry: CableType | None) -> tuple[str, ...]:
    """The sweep groups a cable counts in: its rigidity class, and the stiff total for a stiff class."""
    if entry is None or entry.rigidity not in (*STIFF_CLASSES, *LIMP_CLASSES):
        return (OTHER_CABLES,)
    own = _classes_label((entry.rigidity,))
    return (STIFF_TOTAL, own) if entry.rigidity in STIFF_CLASSES else (own,)


def table_csv(table: CableTable) -> str:
    """``table.csv``: the cable table with one number per cell."""
    head = ["category", "cable", "diameter_mm", "rigidity"]
    for s in table.strategies:
        head += [f"{s}_{k}" for k in ("success", "trials", "failures_a", "failures_b", "failures_c")]
    head += ["paper_success", "paper_trials", "paper_failures_a", "paper_failures_b"]
    rows = []
    for row in table.rows:
        cells = [row.label, row.cable, _diameter_text(row), row.rigidity]
        for t in row.tallies:
            cells += [t.success, t.trials, t.folded, t.misaligned, t.other]
        p = row.paper
        cells += ["", "", "", ""] if p is None else [p.success, p.trials, p.failures_a, p.failures_b]
        rows.append(cells)
    return _csv_text(head, rows)


def trials_csv(records: Sequence[TrialRecord]) -> str:
    """``trials.csv``: one row per trial, every scalar of its record plus the per-slot values."""
    n_slots = max((len(r.per_slot) for r in records), default=0)
    head = [
        "cable", "seed", "strategy", "robot", "noise", "design", "design_sha256", "success", "failure_reason",
        "failure_kind", "failure_primitive", "failure_text", "slots_routed", "n_slots", "n_grasps", "peak_squeeze_N",
        "peak_jaw_force_N", "peak_tension_N", "sim_time_s", "wall_time_s", "real_time_factor", "cable_diameter_m",
    ]
    for k in range(1, n_slots + 1):
        head += [f"slot{k}_inside_fraction", f"slot{k}_lateral_offset_mm", f"slot{k}_routed"]
    rows = []
    for r in sorted(records, key=lambda r: (r.cable, r.strategy, r.seed)):
        detail = r.failure_detail or {}
        cells = [r.cable, r.seed, r.strategy, r.robot, r.noise, r.design.name, r.design.sha256 or "", r.success,
                 r.failure_reason or "", detail.get("kind", ""), r.failure_primitive or "", detail.get("text", ""),
                 r.slots_routed, len(r.slots_truth), r.n_grasps, r.peak_squeeze_N, r.peak_jaw_force_N, r.peak_tension_N,
                 r.sim_time_s, r.wall_time_s, r.real_time_factor, r.cable_diameter_m]
        for k in range(n_slots):
            slot = r.per_slot[k] if k < len(r.per_slot) else {}
            cells += [slot.get("inside_fraction", ""), slot.get("lateral_offset_mm", ""), slot.get("routed", "")]
        rows.append(cells)
    return _csv_text(head, rows)


def _csv_text(head: list[str], rows: list[list]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(head)
    for row in rows:
        writer.writerow(["" if isinstance(v, float) and not math.isfinite(v) else v for v in row])
    return buffer.getvalue()


# --- figures ----------------------------------------------------------------------------------

STRATEGY_COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:purple")


LABEL_INSIDE_RATE = 0.12
"""Bars at least this high carry their x/N label inside, in white; lower ones just above the base."""


def success_figure(table: CableTable):
    """Success fraction per cable, one bar per strategy, the paper's as black ticks over the single-grasp bar.

    Each bar's x/N sits at its base (inside the bar, white, when it is tall enough), so no paper tick
    covers it; the legend lies above the axes, never over a bar.
    """
    from matplotlib.figure import Figure

    rows = [r for r in table.rows if r.cable]
    fig = Figure(figsize=(max(6.0, 1.0 + 0.9 * len(rows)), 4.4), layout="constrained")
    ax = fig.subplots()
    x = np.arange(len(rows))
    width = 0.8 / max(len(table.strategies), 1)
    for k, strategy in enumerate(table.strategies):
        offset = (k - (len(table.strategies) - 1) / 2) * width
        rates = [r.tallies[k].success / r.tallies[k].trials if r.tallies[k].trials else 0.0 for r in rows]
        bars = ax.bar(
            x + offset, rates, width * 0.95, label=strategy, color=STRATEGY_COLOURS[k % len(STRATEGY_COLOURS)]
        )
        for bar, row, rate in zip(bars, rows, rates):
            inside = rate >= LABEL_INSIDE_RATE
            ax.annotate(row.tallies[k].rate, (bar.get_x() + bar.get_width() / 2, 0.0), ha="center", va="bottom",
                        fontsize=7, xytext=(0, 3), textcoords="offset points", color="white" if inside else "black",
                        fontweight="bold" if inside else "normal")
    k = table.strategies.index(SINGLE_GRASP) if SINGLE_GRASP in table.strategies else (len(table.strategies) - 1) / 2
    at = (k - (len(table.strategies) - 1) / 2) * width  # over the single-grasp bar: the paper's strategy
    papers = [(i + at, r.paper.success / r.paper.trials) for i, r in enumerate(rows) if r.paper and r.paper.trials]
    if papers:
        ax.scatter([i for i, _ in papers], [v for _, v in papers], marker="_", s=400, color="black", zorder=3,
                   label="paper, real robot (single grasp)")
    ax.set_xticks(
        x, [f"{r.cable}\n{r.rigidity}" for r in rows], fontsize=7, rotation=20, ha="right"
    )  # long names overlapped
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.set_title("Routing success per cable", fontsize=10)
    fig.legend(fontsize=7, loc="outside upper center", ncols=len(table.strategies) + 1)
    return fig


def squeeze_grasps_figure(records: Sequence[TrialRecord], table: CableTable):
    """Peak squeeze force (top) and grasps (bottom) of every trial, grouped by cable; hollow = failure.

    Crashed trials (no measurement) are left out.
    """
    from matplotlib.figure import Figure

    cables = [r.cable for r in table.rows if r.cable]
    fig = Figure(figsize=(max(6.0, 1.0 + 0.9 * len(cables)), 5.8), layout="constrained")
    ax_force, ax_grasps = fig.subplots(2, 1, sharex=True)
    n = max(len(table.strategies), 1)
    for k, strategy in enumerate(table.strategies):
        colour = STRATEGY_COLOURS[k % len(STRATEGY_COLOURS)]
        for i, cable in enumerate(cables):
            mine = sorted((r for r in records if r.cable == cable and r.strategy == strategy), key=lambda r: r.seed)
            if not mine:
                continue
            spread = np.linspace(-0.3, 0.3, len(mine) + 2)[1:-1] / n
            xs = i + (k - (n - 1) / 2) * 0.8 / n + spread
            ok = np.array([r.success for r in mine])
            grasps = [math.nan if crashed(r) else r.n_grasps for r in mine]
            for ax, values in ((ax_force, [r.peak_squeeze_N for r in mine]), (ax_grasps, grasps)):
                values = np.asarray(values, dtype=float)
                ax.scatter(xs[ok], values[ok], color=colour, s=18, label=strategy if i == 0 else None)
                ax.scatter(xs[~ok], values[~ok], facecolors="none", edgecolors=colour, s=18)
    ax_force.set_ylabel("peak squeeze [N]")
    ax_grasps.set_ylabel("grasps per trial")
    most = max((r.n_grasps for r in records if not crashed(r)), default=1)
    ax_grasps.set_ylim(0, most + 0.6)  # the top row of points whole, above the frame's edge
    ax_grasps.yaxis.get_major_locator().set_params(integer=True)
    ax_force.set_title("Squeeze force and grasps per trial (filled: success, hollow: failure)", fontsize=10)
    fig.legend(*ax_force.get_legend_handles_labels(), fontsize=7, loc="outside upper center",
               ncols=max(len(table.strategies), 1))  # never over a point
    ax_grasps.set_xticks(np.arange(len(cables)), cables, fontsize=7, rotation=20, ha="right")
    return fig


def save_figure(fig, folder: Path, stem: str) -> list[Path]:
    """``stem.png`` and ``stem.svg`` in ``folder``."""
    paths = []
    for fmt in FIGURE_FORMATS:
        path = folder / f"{stem}.{fmt}"
        fig.savefig(path, format=fmt, dpi=120)
        paths.append(path)
    return paths


def write_tables(out_dir: str | Path, records: Sequence[TrialRecord],
                 catalogue: Mapping[str, CableType] | None = None) -> list[Path]:
    """Write the tables and figures into ``out_dir`` (all or nothing); returns the paths written."""
    if not records:
        raise DesignError("records", 0, "need at least one trial record")
    table = cable_table(records, catalogue)
    texts = {TRIALS_CSV: trials_csv(records), TABLE_MD: table_markdown(records, table), TABLE_CSV: table_csv(table),
             INSERTS_CSV: inserts_csv(records)}
    figures = dict(zip(FIGURES, (success_figure(table), squeeze_grasps_figure(records, table))))
    out_dir = Path(out_dir)
    with staged_folder(out_dir) as stage:
        for name, text in texts.items():
            (stage / name).write_text(text)
        names = list(texts) + [p.name for stem, fig in figures.items() for p in save_figure(fig, stage, stem)]
    return [out_dir / n for n in names]
