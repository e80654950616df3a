"""The benchmark's tables and figures from its trial records (no simulator needed).

:func:`write_tables` writes, as one all-or-nothing set into ``OUT``:

* ``trials.csv``: one row per trial, every metric (per-slot values as ``slot<k>_...`` columns);
* ``table.md`` and ``table.csv``: the paper's Table I layout -- category, diameter, rigidity,
  then per strategy side by side success x/N and the failure counts A folded / B misaligned /
  C other -- with the paper's real-robot result (single grasp with nails, from the cable
  catalogue) in its own column for reference, and totals over the medium/high-rigidity cables
  and over all cables; ``table.md`` adds the squeeze force and grasps per strategy;
* ``success_per_cable.png/.svg`` and ``squeeze_and_grasps.png/.svg``.

All records must come from one design, robot and noise model (one benchmark).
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
from nailkit.errors import DesignError
from nailkit.files import staged_folder
from nailkit.routing.bench import CRASH_KIND, STRATEGIES
from nailkit.routing.record import SINGLE_GRASP, TrialRecord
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
    stiff = [row for row in cable_rows if row.rigidity in STIFF_CLASSES]
    totals = [(f"{' + '.join(STIFF_CLASSES)} rigidity", stiff)] if stiff and len(stiff) < len(cable_rows) else []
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
class StrategySummary:
    """Squeeze force and grasps of one strategy over all its trials."""

    strategy: str
    """Strategy name."""
    trials: int
    """Trials."""
    mean_squeeze_N: float
    """Mean peak squeeze force over the trials that measured it, N (NaN if none)."""
    max_squeeze_N: float
    """Largest peak squeeze force, N (NaN if none)."""
    mean_jaw_force_N: float
    """Mean peak jaw force (either jaw, one control period) over the trials that measured it, N (NaN if none)."""
    mean_grasps: float
    """Mean grasps per trial (crashed trials excluded)."""


SUMMARY_HEADER = ("Strategy", "Trials", "Mean peak squeeze / N", "Max peak squeeze / N", "Mean peak jaw force / N",
                  "Mean grasps")


def squeeze_note() -> str:
    """One line defining the summary's squeeze and jaw force, with the executor's default window and control period."""
    from nailkit.routing.executor import ExecutorSettings  # lazy: the executor pulls in MuJoCo

    settings = ExecutorSettings()
    return (f"Squeeze: the jaws' grip force on the cable (the smaller jaw's sum of contact normal forces) averaged over "
            f"{1e3 * settings.squeeze_window_s:.0f} ms; jaw force: the larger jaw's sum in any one "
            f"{1e3 / settings.tracker.control_rate_hz:.0f} ms control period, one-sided pushes, drags and single-step "
            "contact impulses included.")


def summary_cells(summary: "StrategySummary") -> list[str]:
    """One row of the squeeze and grasp summary, as :data:`SUMMARY_HEADER`."""
    s = summary
    return [s.strategy, str(s.trials), format_number(s.mean_squeeze_N), format_number(s.max_squeeze_N),
            format_number(s.mean_jaw_force_N), format_number(s.mean_grasps, 2)]


def strategy_summaries(records: Sequence[TrialRecord], strategies: Sequence[str]) -> list[StrategySummary]:
    out = []
    for s in strategies:
        mine = [r for r in records if r.strategy == s]
        squeeze, jaw = (_finite([getattr(r, key) for r in mine]) for key in ("peak_squeeze_N", "peak_jaw_force_N"))
        grasps = [r.n_grasps for r in mine if not crashed(r)]
        out.append(StrategySummary(s, len(mine), _stat(np.mean, squeeze), _stat(np.max, squeeze), _stat(np.mean, jaw),
                                   _stat(np.mean, grasps)))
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


def failure_phases(records: Sequence[TrialRecord]) -> list[tuple[str, int]]:
    """("B during offset_2", count), ... over the failed trials, most frequent first (ties by name)."""
    counts: dict[str, int] = {}
    for r in records:
        if r.failure_reason is not None:
            key = f"{REASON_LETTERS[r.failure_reason]} during {r.failure_primitive or 'an unknown phase'}"
            counts[key] = counts.get(key, 0) + 1
    return sorted(counts.items(), key=lambda item: (-item[1], item[0]))


def table_markdown(records: Sequence[TrialRecord], table: CableTable) -> str:
    """``table.md``: the cable table, its legend and the squeeze/grasp summary."""
    def line(cells):
        return "| " + " | ".join(c.replace("|", "/") for c in cells) + " |"

    head = table_header(table)
    lines = ["# Cable routing with different cables", "", f"{benchmark_title(records)}; {len(records)} trials.", "",
             line(head), line(["---"] * len(head))]
    lines += [line(table_cells(row)) for row in table.rows]
    lines += ["", LEGEND + " The paper column is the paper's real-robot result (Table I, single grasp with the "
              "nails), for reference; the other columns are this simulation, as measured.", "",
              "## Squeeze force and grasps", "",
              line(list(SUMMARY_HEADER)), line(["---"] * len(SUMMARY_HEADER))]
    lines += [line(summary_cells(s)) for s in strategy_summaries(records, table.strategies)]
    lines += ["", squeeze_note(), "", "## Where the trials failed", "",
              "The phase each failure happened in (`failure_primitive`: a C event's primitive; for A and B the phase "
              "from the truth's score after every phase, `phase_trace`).", ""]
    for strategy in table.strategies:
        phases = failure_phases([r for r in records if r.strategy == strategy])
        lines.append(f"- {strategy}: " + (", ".join(f"{key} x{n}" for key, n in phases) if phases else "no failures"))
    return "\n".join(lines) + "\n"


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
    head = ["cable", "seed", "strategy", "robot", "noise", "design", "design_sha256", "success", "failure_reason",
            "failure_kind", "failure_primitive", "failure_text", "slots_routed", "n_slots", "n_grasps",
            "peak_squeeze_N", "peak_jaw_force_N", "peak_tension_N", "sim_time_s", "wall_time_s", "real_time_factor", "cable_diameter_m"]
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


def success_figure(table: CableTable):
    """Success fraction per cable, one bar per strategy (x/N on the bar), the paper's as black ticks."""
    from matplotlib.figure import Figure

    rows = [r for r in table.rows if r.cable]
    fig = Figure(figsize=(max(6.0, 1.0 + 0.9 * len(rows)), 4.2))
    ax = fig.subplots()
    x = np.arange(len(rows))
    width = 0.8 / max(len(table.strategies), 1)
    for k, strategy in enumerate(table.strategies):
        offset = (k - (len(table.strategies) - 1) / 2) * width
        rates = [r.tallies[k].success / r.tallies[k].trials if r.tallies[k].trials else 0.0 for r in rows]
        bars = ax.bar(x + offset, rates, width * 0.95, label=strategy, color=STRATEGY_COLOURS[k % len(STRATEGY_COLOURS)])
        for bar, row in zip(bars, rows):
            ax.annotate(row.tallies[k].rate, (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                        ha="center", va="bottom", fontsize=7, xytext=(0, 2), textcoords="offset points")
    k = table.strategies.index(SINGLE_GRASP) if SINGLE_GRASP in table.strategies else (len(table.strategies) - 1) / 2
    at = (k - (len(table.strategies) - 1) / 2) * width  # over the single-grasp bar: the paper's strategy
    papers = [(i + at, r.paper.success / r.paper.trials) for i, r in enumerate(rows) if r.paper and r.paper.trials]
    if papers:
        ax.scatter([i for i, _ in papers], [v for _, v in papers], marker="_", s=400, color="black", zorder=3,
                   label="paper, real robot (single grasp)")
    ax.set_xticks(x, [f"{r.cable}\n{r.rigidity}" for r in rows], fontsize=7, rotation=20, ha="right")  # long names overlapped
    ax.set_ylim(0, 1.15)
    ax.set_ylabel("success rate")
    ax.set_title("Routing success per cable", fontsize=10)
    ax.legend(fontsize=7, loc="upper left", ncols=3)
    fig.tight_layout()
    return fig


def squeeze_grasps_figure(records: Sequence[TrialRecord], table: CableTable):
    """Peak squeeze force (top) and grasps (bottom) of every trial, grouped by cable; hollow = failure.

    Crashed trials (no measurement) are left out.
    """
    from matplotlib.figure import Figure

    cables = [r.cable for r in table.rows if r.cable]
    fig = Figure(figsize=(max(6.0, 1.0 + 0.9 * len(cables)), 5.6))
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
            for ax, values in ((ax_force, [r.peak_squeeze_N for r in mine]), (ax_grasps, [math.nan if crashed(r) else r.n_grasps for r in mine])):
                values = np.asarray(values, dtype=float)
                ax.scatter(xs[ok], values[ok], color=colour, s=18, label=strategy if i == 0 else None)
                ax.scatter(xs[~ok], values[~ok], facecolors="none", edgecolors=colour, s=18)
    ax_force.set_ylabel("peak squeeze [N]")
    ax_grasps.set_ylabel("grasps per trial")
    ax_grasps.yaxis.get_major_locator().set_params(integer=True)
    ax_force.set_title("Squeeze force and grasps per trial (filled: success, hollow: failure)", fontsize=10)
    ax_force.legend(fontsize=7)
    ax_grasps.set_xticks(np.arange(len(cables)), cables, fontsize=7, rotation=20, ha="right")
    fig.tight_layout()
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
    texts = {TRIALS_CSV: trials_csv(records), TABLE_MD: table_markdown(records, table), TABLE_CSV: table_csv(table)}
    figures = dict(zip(FIGURES, (success_figure(table), squeeze_grasps_figure(records, table))))
    out_dir = Path(out_dir)
    with staged_folder(out_dir) as stage:
        for name, text in texts.items():
            (stage / name).write_text(text)
        names = list(texts) + [p.name for stem, fig in figures.items() for p in save_figure(fig, stage, stem)]
    return [out_dir / n for n in names]
