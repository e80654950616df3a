"""The benchmark's results as data: ``OUT/results.json``, and the Markdown block the README quotes from it.

:func:`results_dict` builds, from the trial records and with the same functions as ``table.md``
(:mod:`nailkit.routing.tables`), one JSON-ready dict:

* ``cable_table``: the paper's Table I layout, per cable and the totals (medium + high and low
  rigidity, all cables), per strategy success / trials and failures A / B / C, with the paper's
  real-robot column; every row as numbers and as the text cells of ``table.md``;
* ``summary``: per strategy mean / median / max of the peak squeeze, jaw force and tension (N),
  the mean grasps and the mean wall and simulated time per trial (s);
* ``failure_phases``: where the trials failed (reason letter, phase, count per strategy);
* ``anchor_angle_sweep``: success and inserts seated per strategy, cable group (the medium + high total, then each
  rigidity class) and anchor angle (empty: no sweep),
  and ``anchor_angle_sweep_left_out``: the trials of a sweep whose records name no angle (crashed);
* ``insert_bands``: per strategy, cable (and all cables) and anchor-angle band, the inserts tried and
  those that went in (:mod:`nailkit.routing.inserts`);
* ``produced_by``: the records' provenance (one entry per distinct one, with its trial count),
  the benchmark's pinned settings (``OUT/bench.json``) and the settings the records carry.

:func:`results_markdown` renders such a dict (read back from the file alone) as Markdown;
:func:`replace_block` puts it between the README's :data:`BEGIN` and :data:`END` markers
(``analysis/readme_results.py``).
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

from nailkit.cables import CableType
from nailkit.errors import DesignError, InputFileError
from nailkit.files import atomic_write, json_safe
from nailkit.routing.bench import SETTINGS_FILE
from nailkit.routing.inserts import ALL_CABLES, BANDS, INSERT_BANDS_NOTE, insert_bands
from nailkit.routing.record import TrialRecord
from nailkit.routing.tables import (
    FAILURE_PHASE_NOTE,
    LEGEND,
    PAPER_NOTE,
    REASON_LETTERS,
    SUMMARY_HEADER,
    benchmark_title,
    cable_table,
    failure_phase_cells,
    failure_phase_header,
    failure_phase_table,
    markdown_table,
    scenario_set,
    squeeze_note,
    strategy_summaries,
    summary_cells,
    sweep_points,
    table_cables,
    table_cells,
    table_header,
)

RESULTS_JSON = "results.json"
FORMAT = "nailkit-bench-results"
FORMAT_VERSION = 1
"""Version of the layout of ``results.json``; bump it when a key changes meaning."""
PROVENANCE_KEYS = ("provenance", "versions")
"""Record attributes read, in order, for what produced a trial (the first that is a dict)."""
BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"
"""The markers around the README's generated results block."""


# --- building --------------------------------------------------------------------------------

def record_provenance(record: TrialRecord) -> dict | None:
    """What produced a trial, as the record states it (see :data:`PROVENANCE_KEYS`), or None."""
    for key in PROVENANCE_KEYS:
        value = getattr(record, key, None)
        if isinstance(value, Mapping):
            return dict(value)
    return None


def current_provenance() -> dict:
    """What runs now (for records that state no provenance): :func:`nailkit.provenance.provenance`.

    The one place to change when the provenance module changes; until it exists (a checkout without
    it), nailkit's and the libraries' versions from :mod:`importlib.metadata` and the git commit.
    """
    try:
        from nailkit.provenance import provenance
    except ImportError:
        return _versions_now()
    return provenance()


def _versions_now() -> dict:
    """:func:`current_provenance` without ``nailkit.provenance`` (same keys; ``git`` None outside a checkout)."""
    import platform
    import subprocess
    from importlib.metadata import PackageNotFoundError, version

    from nailkit import __version__

    def installed(name: str) -> str | None:
        try:
            return version(name)
        except PackageNotFoundError:
            return None

    root = Path(__file__).resolve().parents[2]
    try:
        run = [subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10,
                              stdin=subprocess.DEVNULL) for args in (("rev-parse", "HEAD"),
                                                                     ("status", "--porcelain", "--untracked-files=no"))]
        git = {"commit": run[0].stdout.strip(), "dirty": bool(run[1].stdout.strip())} \
            if (root / ".git").exists() and all(r.returncode == 0 for r in run) else None
    except (OSError, subprocess.SubprocessError):
        git = None
    return {"nailkit": __version__, "git": git, "python": platform.python_version(),
            "packages": {n: installed(n) for n in ("mujoco", "numpy", "cadquery", "manifold3d", "trimesh")}}


def provenance_groups(records: Sequence[TrialRecord]) -> tuple[list[dict], str]:
    """([{"trials": n, "provenance": {...}}, ...] one entry per distinct provenance, where it came from).

    From the records (``"trial records"``) when every record states one; else one entry for all the
    trials with :func:`current_provenance` (``"results.json writer"``: the records hold none).
    """
    stated = [record_provenance(r) for r in records]
    if any(p is None for p in stated):
        return [{"trials": len(records), "provenance": json_safe(current_provenance())}], "results.json writer"
    groups: dict[str, dict] = {}
    for values in stated:
        key = json.dumps(json_safe(values), sort_keys=True)
        groups.setdefault(key, {"trials": 0, "provenance": json_safe(values)})["trials"] += 1
    return list(groups.values()), "trial records"


def _distinct(values) -> list:
    """JSON-ready distinct values, in first-seen order."""
    seen: dict[str, object] = {}
    for v in values:
        v = json_safe(v)
        seen.setdefault(json.dumps(v, sort_keys=True), v)
    return list(seen.values())


def _tally(t) -> dict:
    return {"trials": t.trials, "success": t.success, "failures_a": t.folded, "failures_b": t.misaligned,
            "failures_c": t.other}


def _spread(s) -> dict:
    return {"mean": s.mean, "median": s.median, "max": s.max}


def results_dict(records: Sequence[TrialRecord], bench_settings: Mapping | None = None,
                 catalogue: Mapping[str, CableType] | None = None) -> dict:
    """The benchmark's results (see the module docstring), JSON-ready (NaN as null)."""
    if not records:
        raise DesignError("records", 0, "need at least one trial record")
    table = cable_table(records, catalogue)
    strategies = list(table.strategies)
    rows = []
    for row in table.rows:
        p = row.paper
        rows.append({"label": row.label, "cable": row.cable or None, "total": not row.cable,
                     "diameter_mm": row.diameter_mm, "rigidity": row.rigidity or None,
                     "strategies": {s: _tally(t) for s, t in zip(strategies, row.tallies)},
                     "paper": None if p is None else {"success": p.success, "trials": p.trials,
                                                      "failures_a": p.failures_a, "failures_b": p.failures_b},
                     "cells": table_cells(row)})
    summaries = strategy_summaries(records, strategies)
    phases = failure_phase_table(records, strategies)
    provenance, source = provenance_groups(records)
    sweep = sweep_points(records, strategies, catalogue)
    first = records[0]
    return json_safe({
        "format": FORMAT, "format_version": FORMAT_VERSION,
        "benchmark": {"title": benchmark_title(records), "trials": len(records), "strategies": strategies,
                      "design": {"name": first.design.name, "sha256": first.design.sha256},
                      "robot": first.robot, "noise": first.noise,
                      "cables": [row.cable for row in table.rows if row.cable],
                      "seeds": sorted({int(r.seed) for r in records}),
                      "slots": sorted({len(r.slots_truth) for r in records if r.slots_truth}),
                      "scenario_sets": _distinct(scenario_set(r) for r in records)},
        "cable_table": {"header": table_header(table), "rows": rows, "legend": LEGEND, "note": PAPER_NOTE,
                        "reasons": {letter: reason for reason, letter in REASON_LETTERS.items()}},
        "summary": {"header": list(SUMMARY_HEADER), "note": squeeze_note(),
                    "strategies": {s.strategy: {"trials": s.trials, "squeeze_N": _spread(s.squeeze_N),
                                                "jaw_force_N": _spread(s.jaw_force_N),
                                                "tension_N": _spread(s.tension_N), "mean_grasps": s.mean_grasps,
                                                "mean_wall_time_s": s.mean_wall_time_s,
                                                "mean_sim_time_s": s.mean_sim_time_s, "cells": summary_cells(s)}
                                   for s in summaries}},
        "failure_phases": {"header": failure_phase_header(strategies), "note": FAILURE_PHASE_NOTE,
                           "rows": [{"failure": f.letter, "during": f.phase, "counts": dict(zip(strategies, f.counts)),
                                     "cells": failure_phase_cells(f)} for f in phases]},
        "anchor_angle_sweep": [{"strategy": p.strategy, "cables": p.cables, "anchor_angle_deg": p.anchor_angle_deg,
                                **_tally(p.tally), "inserts_tried": p.inserts_tried,
                                "inserts_seated": p.inserts_seated} for p in sweep],
        "anchor_angle_sweep_left_out": len(records) - sum(p.tally.trials for p in sweep if not p.total) if sweep
        else 0,
        "insert_bands": {"bands": list(BANDS), "note": INSERT_BANDS_NOTE,
                         "rows": [{"strategy": b.strategy, "cable": b.cable, "band": b.band, "tried": b.tried,
                                   "seated": b.seated}
                                  for b in insert_bands(records, strategies, table_cables(table))]},
        "produced_by": {"provenance": provenance, "provenance_from": source,
                        "bench_settings": None if bench_settings is None else dict(bench_settings),
                        "score_settings": _distinct(r.score_settings.to_dict() for r in records),
                        "routing_settings": _distinct(getattr(r, "routing_settings", None) for r in records)},
    })


def read_bench_settings(out_dir: str | Path) -> dict | None:
    """``OUT/bench.json`` (the benchmark's pinned settings), None if there is none."""
    path = Path(out_dir) / SETTINGS_FILE
    return _read_json(path, "benchmark settings") if path.is_file() else None


def write_results(out_dir: str | Path, records: Sequence[TrialRecord],
                  catalogue: Mapping[str, CableType] | None = None, bench_settings: Mapping | None = None) -> Path:
    """Write ``OUT/results.json`` atomically; returns its path. ``bench_settings``: what produced the
    records besides their own settings (default: ``OUT/bench.json`` when it exists)."""
    out_dir = Path(out_dir)
    settings = read_bench_settings(out_dir) if bench_settings is None else bench_settings
    path = out_dir / RESULTS_JSON
    atomic_write(path, json.dumps(results_dict(records, settings, catalogue), indent=1, allow_nan=False) + "\n")
    return path


def _read_json(path: Path, what: str):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise InputFileError(f"{path}: unreadable {what} ({exc})") from None


def read_results(path: str | Path) -> dict:
    """A ``results.json`` written by :func:`write_results`; raises :class:`InputFileError` otherwise."""
    path = Path(path)
    values = _read_json(path, "benchmark results")
    if not (isinstance(values, dict) and values.get("format") == FORMAT):
        raise InputFileError(f"{path}: not a nailkit benchmark results file (no \"format\": \"{FORMAT}\")")
    if values.get("format_version") != FORMAT_VERSION:
        raise InputFileError(f"{path}: results format_version {values.get('format_version')!r}: this nailkit reads "
                             f"version {FORMAT_VERSION}")
    return values


# --- the README's block ------------------------------------------------------------------------

def describe_provenance(values: Mapping) -> str:
    """One line of a provenance dict: ``nailkit 0.1.0, git 0123456789ab (dirty), mujoco 4.1.0, ...``."""
    git = values.get("git") if isinstance(values.get("git"), Mapping) else None
    parts = [f"nailkit {values.get('nailkit')}"]
    if git:
        parts.append(f"git {str(git.get('commit'))[:12]}{' (uncommitted changes)' if git.get('dirty') else ''}")
    packages = values.get("packages") if isinstance(values.get("packages"), Mapping) else {}
    return ", ".join(parts + [f"{k} {v or 'not installed'}" for k, v in packages.items()])


README_FAILURE_ROWS = 6
"""The README's "where the trials failed" table lists this many phases (the most failures first); the rest are
summed up in one line (all of them: ``results.json``, ``table.md``, ``report.html``)."""


def results_markdown(results: Mapping, source: str) -> str:
    """The README's results block for a results dict; ``source`` names the file it came from."""
    bench, table, summary, phases = (results[k] for k in ("benchmark", "cable_table", "summary", "failure_phases"))
    produced = results["produced_by"]
    made = "; ".join(f"{describe_provenance(g['provenance'])} ({g['trials']} trials)" for g in produced["provenance"])
    if produced["provenance_from"] != "trial records":
        made += " (as the results were written: the trial records state none)"
    lines = [f"<!-- generated from {source} by `python analysis/readme_results.py`; do not edit by hand -->",
             f"Latest benchmark ([{source}]({source})): {bench['title']}; {bench['trials']} trials, "
             f"{', '.join(str(n) for n in bench['slots'])} slots. Produced by {made}.", "",
             *markdown_table(table["header"], [row["cells"] for row in table["rows"]]), "",
             f"{table['legend']} {table['note']}", "",
             *markdown_table(summary["header"], [s["cells"] for s in summary["strategies"].values()]), "",
             "Where the trials failed:", ""]
    rows = [row["cells"] for row in phases["rows"]]
    lines += markdown_table(phases["header"], rows[:README_FAILURE_ROWS]) if rows else ["No failures."]
    if len(rows) > README_FAILURE_ROWS:
        rest = rows[README_FAILURE_ROWS:]
        counts = sum(int(c) for row in rest for c in row[2:] if str(c).isdigit())
        lines += ["", f"... and {len(rest)} more phases with {counts} failures between them ({source})."]
    sweep = results["anchor_angle_sweep"]
    if sweep:
        left_out = results["anchor_angle_sweep_left_out"]
        lines += ["", "Success against the anchor angle" + (f" ({left_out} trials name no angle, not counted)"
                                                             if left_out else "") + ":", "",
                  *markdown_table(["Strategy", "Cables", "Anchor angle / deg", "Success", "Inserts went in"],
                                  [[p["strategy"], p["cables"], f"{p['anchor_angle_deg']:g}",
                                    f"{p['success']}/{p['trials']}",
                                    f"{p['inserts_seated']}/{p['inserts_tried']}" if "inserts_tried" in p else "-"]
                                   for p in sweep])]
    bands = results.get("insert_bands")  # absent from results written before it was added
    if bands:
        every = {(r["strategy"], r["band"]): r for r in bands["rows"] if r["cable"] == ALL_CABLES}
        lines += ["", "Inserts against the anchor angle, all cables (went in / tried, deg; per cable in table.md):", "",
                  *markdown_table(["Strategy", *bands["bands"]],
                                  [[s, *(f"{every[(s, b)]['seated']}/{every[(s, b)]['tried']}"
                                         if every[(s, b)]["tried"] else "-" for b in bands["bands"])]
                                   for s in bench["strategies"]])]
    return "\n".join(lines) + "\n"


_BLOCK = re.compile(re.escape(BEGIN) + r"\n(.*?)" + re.escape(END), re.S)


def readme_block(text: str, where: str = "README") -> str:
    """The text between the markers (exactly one pair)."""
    found = _BLOCK.findall(text)
    if len(found) != 1 or text.count(BEGIN) != 1 or text.count(END) != 1:
        raise InputFileError(f"{where}: needs exactly one {BEGIN} ... {END} block (found {len(found)})")
    return found[0]


def replace_block(text: str, block: str, where: str = "README") -> str:
    """``text`` with the block between the markers replaced by ``block``."""
    readme_block(text, where)
    return _BLOCK.sub(lambda _: f"{BEGIN}\n{block}{END}", text)


_SOURCE = re.compile(r"<!-- generated from (\S+) by ")


def block_source(block: str) -> str | None:
    """The results file a generated block names, or None."""
    found = _SOURCE.search(block)
    return None if found is None else found.group(1)
