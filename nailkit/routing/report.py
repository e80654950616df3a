"""The benchmark's report: one self-contained HTML page (``OUT/report.html``), no network needed.

The page leads with the answer: the cable table in the paper's Table I layout per strategy
next to the paper's real-robot column, and the success per cable; then success against the
anchor angle (when the records ran an anchor-angle scenario set, else a line saying there is
no sweep), where the trials failed (reason and phase per strategy), insert success per anchor-angle
band and per cable, the squeeze / tension /
grasps / time summary with each strategy's force distributions, and per strategy one
successful and one failed trial: its top view from the record's truth, plus keyframes and
the video when a trial video is in the media folder (``<media>/<task stem>.mp4`` or ``.gif``,
where the task stem is :attr:`~nailkit.routing.bench.TrialTask.file_name` without ``.json``);
a strategy without a success or without a failure says so. Last, the design summary (name,
radii, hash, from the design's export manifest) with a render of the exported nail set
(matplotlib mplot3d, offscreen). Every image is a base64 data URI, the CSS is inline, and a
script marks the page (``body[data-render-check]``: "ok" or "broken") once it has checked
that every image decoded, so a headless browser can verify it. The page ends
with what produced the trials (each record's provenance: nailkit's version and git commit, Python's
and the libraries' versions), one column per distinct provenance.
"""

from __future__ import annotations

import base64
import html
import io
import json
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from nailkit.cables import CableType
from nailkit.errors import DesignError, InputFileError
from nailkit.files import atomic_write
from nailkit.routing.bench import task_of
from nailkit.routing.bench_figures import distribution_figure, shared_bins, sweep_figure
from nailkit.routing.inserts import INSERT_BANDS_NOTE, insert_band_table
from nailkit.routing.record import TrialRecord, rescore
from nailkit.routing.tables import (
    FAILURE_PHASE_NOTE,
    LEGEND,
    SUMMARY_HEADER,
    CableTable,
    benchmark_title,
    cable_table,
    crashed,
    failure_phase_cells,
    failure_phase_header,
    failure_phase_table,
    format_number,
    squeeze_grasps_figure,
    squeeze_note,
    strategy_summaries,
    success_figure,
    summary_cells,
    sweep_points,
    table_cables,
    table_cells,
    table_header,
)

REPORT_HTML = "report.html"
MEDIA_FOLDER = "media"
"""Default folder (under OUT) of trial videos named by task stem."""
KEYFRAMES = 4
"""Frames taken from a trial video for the page."""
MAX_EMBEDDED_VIDEO_BYTES = 25_000_000
"""Larger videos are shown by their keyframes only."""
CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.6em 0; }
th, td { border: 1px solid #bbb; padding: 3px 7px; text-align: center; }
th { background: #eee; } tr.total td { font-weight: bold; background: #f6f6f6; }
td.paper { background: #f3f0e6; } img { max-width: 100%; }
.examples, .design { display: flex; flex-wrap: wrap; gap: 1em; } .design { align-items: center; }
.design > div { flex: 1 1 420px; } .design th { white-space: nowrap; text-align: left; }
.example { flex: 1 1 45%; border: 1px solid #ccc; padding: 0.6em; }
.keyframes img { width: 49%; } .none { color: #a33; font-style: italic; } .note { color: #555; font-size: 0.9em; }
"""
CHECK_SCRIPT = """
window.addEventListener('load', function () {
  var images = Array.prototype.slice.call(document.images);
  var broken = images.filter(function (im) { return !(im.complete && im.naturalWidth > 0); });
  var mark = document.getElementById('render-check');
  mark.setAttribute('data-images', String(images.length));
  mark.setAttribute('data-broken', String(broken.length));
  mark.textContent = broken.length ? 'broken images: ' + broken.map(function (im) { return im.alt; }).join(', ')
                                   : 'all ' + images.length + ' images rendered';
  document.body.setAttribute('data-render-check', broken.length ? 'broken' : 'ok');
});
"""


def _e(text) -> str:
    return html.escape(str(text))


def data_uri(data: bytes, mime: str) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _img(data: bytes, alt: str, mime: str = "image/png") -> str:
    return f'<img alt="{_e(alt)}" src="{data_uri(data, mime)}">'


def figure_png(fig, dpi: int = 110) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


# --- the design ---------------------------------------------------------------------------------

def read_design_export(design_dir: str | Path) -> tuple[dict, Path]:
    """The export manifest of a design folder (``nailkit design --out``) and the STL to render.

    The STL is the assembly preview if the manifest lists one, else jaw A's part.
    """
    design_dir = Path(design_dir)
    try:
        manifest = json.loads((design_dir / "manifest.json").read_text())
    except (OSError, ValueError) as exc:
        raise InputFileError(f"{design_dir}: no readable export manifest.json ({exc})") from None
    name = (manifest.get("assembly") or {}).get("file") or "jaw_a.stl"
    stl = design_dir / name
    if not stl.is_file():
        raise InputFileError(f"{stl}: the design's exported mesh is missing")
    return manifest, stl


def render_mesh_png(stl: str | Path, title: str = "", size_in: tuple[float, float] = (5.5, 4.5)) -> bytes:
    """A shaded offscreen render of an STL (mm) as PNG bytes (matplotlib mplot3d, no pyplot)."""
    import trimesh
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    mesh = trimesh.load(stl, force="mesh")
    if len(mesh.faces) == 0:
        raise InputFileError(f"{stl}: mesh without faces")
    light = np.array([0.4, -0.5, 0.75])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.clip(mesh.face_normals @ light, 0.0, 1.0)
    colours = np.column_stack([0.20 + 0.55 * shade, 0.35 + 0.5 * shade, 0.55 + 0.45 * shade, np.ones_like(shade)])
    fig = Figure(figsize=size_in)
    ax = fig.add_subplot(projection="3d")
    ax.add_collection3d(Poly3DCollection(mesh.triangles, facecolors=np.clip(colours, 0, 1), edgecolor="none"))
    low, high = mesh.bounds
    centre, half = (low + high) / 2, (high - low).max() / 2
    for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        set_lim(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=24, azim=-58)
    ax.set_xlabel("x [mm]", fontsize=7)
    ax.set_ylabel("y [mm]", fontsize=7)
    ax.set_zlabel("z [mm]", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return figure_png(fig)


def design_section(records: Sequence[TrialRecord], design_dir: str | Path | None) -> str:
    ref = records[0].design
    if design_dir is None:
        return (f"<p>Design <b>{_e(ref.name)}</b>, hash <code>{_e(ref.sha256)}</code>.</p>"
                '<p class="none">No design export folder was given: no render of the nail set.</p>')
    manifest, stl = read_design_export(design_dir)
    d = manifest["design"]
    rows = [("name", d["name"]), ("gripper", d["gripper"]["display_name"]),
            ("inner radius R_i", f"{d['inner_radius_mm']:g} mm"), ("outer radius R_o", f"{d['outer_radius_mm']:g} mm"),
            ("tip thickness", f"{d['tip_thickness_mm']:g} mm"), ("nail width", f"{d['width_mm']:g} mm"),
            ("clearance", f"{d['clearance_mm']:g} mm"), ("material", d["material"]["name"]),
            ("cables", f"{d['cable_diameter_range_mm'][0]:g}-{d['cable_diameter_range_mm'][1]:g} mm"),
            ("inputs hash", manifest.get("inputs_sha256", ""))]
    note = ""
    if manifest.get("inputs_sha256") != ref.sha256:
        note = (f'<p class="none">The trials ran design hash {_e(ref.sha256)}, not this export\'s '
                f'{_e(manifest.get("inputs_sha256"))}.</p>')
    table = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in rows)
    render = _img(render_mesh_png(stl, f"{d['name']}: {stl.name}"), f"render of {stl.name}")
    return f'<div class="design"><div><table>{table}</table>{note}</div><div>{render}</div></div>'


# --- tables and figures ------------------------------------------------------------------------

def _table(header: Sequence[str], rows: Sequence[Sequence[str]], css_class: str = "") -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in row) + "</tr>" for row in rows)
    attribute = f' class="{css_class}"' if css_class else ""
    return f"<table{attribute}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def cable_table_html(table: CableTable) -> str:
    """The Table I layout per strategy, the paper's real-robot column shaded, the totals in bold."""
    body = []
    for row in table.rows:
        cells = table_cells(row)
        tds = "".join(f'<td class="paper">{_e(c)}</td>' if k == len(cells) - 1 else f"<td>{_e(c)}</td>"
                      for k, c in enumerate(cells))
        body.append(f"<tr>{tds}</tr>" if row.cable else f'<tr class="total">{tds}</tr>')
    return (f'<table class="cables"><thead><tr>{"".join(f"<th>{_e(h)}</th>" for h in table_header(table))}</tr>'
            f"</thead><tbody>{''.join(body)}</tbody></table>"
            f'<p class="note">{_e(LEGEND)} The shaded column is the paper\'s real-robot result (Table I, single '
            "grasp with the nails), for reference; every other number is this simulation, as measured.</p>"
            + _img(figure_png(success_figure(table)), "success per cable"))


def sweep_html(records: Sequence[TrialRecord], table: CableTable, catalogue: Mapping[str, CableType] | None) -> str:
    """Success against the anchor angle: the curves and their counts, or a line saying there is no sweep."""
    points = sweep_points(records, table.strategies, catalogue)
    if not points:
        return ('<p class="none">No sweep in this benchmark: no trial ran an anchor-angle scenario set '
                "(a layout that fixes the anchor angle).</p>")
    cells = {(p.cables, p.anchor_angle_deg, p.strategy): p for p in points}
    keys = sorted({(p.cables, p.anchor_angle_deg) for p in points},
                  key=lambda k: ([p.cables for p in points].index(k[0]), k[1]))
    rows = [[group, f"{angle:g}",
             *(cell for s in table.strategies for cell in _sweep_cells(cells.get((group, angle, s))))]
            for group, angle in keys]
    placed = sum(p.tally.trials for p in points if not p.total)
    note = "" if placed == len(records) else (
        f'<p class="none">{len(records) - placed} of the {len(records)} trials are not on the curve: their records '
        "name no anchor-angle scenario set (e.g. a crashed trial's record holds no routing settings).</p>")
    return (_img(figure_png(sweep_figure(points, table.strategies)), "success against the anchor angle")
            + _table(["Cables", "Anchor angle / deg",
                      *(h for s in table.strategies for h in (f"{s} success", f"{s} inserts went in"))], rows, "sweep")
            + note)


def _sweep_cells(point) -> tuple[str, str]:
    """A sweep point's success and inserts-seated cells ("-" where the strategy has no point)."""
    if point is None:
        return "-", "-"
    return point.tally.rate, f"{point.inserts_seated}/{point.inserts_tried}" if point.inserts_tried else "-"


def insert_bands_html(records: Sequence[TrialRecord], table: CableTable) -> str:
    """Insert success per anchor-angle band and per cable."""
    header, rows = insert_band_table(records, table.strategies, table_cables(table))
    return _table(header, rows, "inserts") + f'<p class="note">{_e(INSERT_BANDS_NOTE)}</p>'


def failure_phase_html(records: Sequence[TrialRecord], table: CableTable) -> str:
    """Where the trials failed: reason and phase, counted per strategy."""
    lines = failure_phase_table(records, table.strategies)
    if not lines:
        return '<p class="note">No failures.</p>'
    return (_table(failure_phase_header(table.strategies), [failure_phase_cells(f) for f in lines], "phases")
            + f'<p class="note">{_e(FAILURE_PHASE_NOTE.replace("`", ""))}</p>')


def forces_html(records: Sequence[TrialRecord], table: CableTable) -> str:
    """The squeeze / tension / grasps / time summary, each strategy's force distributions and the per-trial plot."""
    summary = _table(SUMMARY_HEADER, [summary_cells(s) for s in strategy_summaries(records, table.strategies)],
                     "summary")
    bins = shared_bins(records)
    figures = [_img(figure_png(distribution_figure(records, s, k, bins)), f"force distributions {s}")
               for k, s in enumerate(table.strategies)]
    return (f'{summary}<p class="note">{_e(squeeze_note())}</p>{"".join(figures)}'
            + _img(figure_png(squeeze_grasps_figure(records, table)), "squeeze force and grasps per trial"))


# --- example trials ----------------------------------------------------------------------------

def pick_examples(records: Sequence[TrialRecord], strategy: str) -> tuple[TrialRecord | None, TrialRecord | None]:
    """The first success and the first failure of a strategy (by cable, then seed); None where there is none."""
    mine = sorted((r for r in records if r.strategy == strategy), key=lambda r: (r.cable, r.seed))
    return next((r for r in mine if r.success), None), next((r for r in mine if not r.success), None)


def task_stem(record: TrialRecord) -> str:
    """The record's task file name without ``.json`` (the name of its media files)."""
    return Path(task_of(record).file_name).stem


def keyframes(video: Path, count: int = KEYFRAMES) -> list[bytes]:
    """``count`` evenly spaced frames of a video as PNG bytes."""
    import imageio.v3 as iio
    from PIL import Image

    frames = iio.imread(video, index=None) if video.suffix.lower() == ".gif" else np.stack(list(iio.imiter(video)))
    if len(frames) == 0:
        raise InputFileError(f"{video}: no frames")
    out = []
    for i in np.unique(np.linspace(0, len(frames) - 1, count).round().astype(int)):
        buffer = io.BytesIO()
        Image.fromarray(np.asarray(frames[i])[..., :3]).save(buffer, format="PNG")
        out.append(buffer.getvalue())
    return out


def top_view_png(record: TrialRecord) -> bytes:
    """The record's top view (slots, final centreline, credited stretches, folds) as PNG bytes."""
    from nailkit.routing_world.top_view import write_top_view

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "top.png"
        write_top_view(path, record.slots_truth, record.final_centreline_m, record.fixed_end_m,
                       rescore(record).top_view_marks(),
                       title=f"{record.cable}, seed {record.seed}, {record.strategy}")
        return path.read_bytes()


def example_html(record: TrialRecord | None, outcome: str, strategy: str, media_dirs: Sequence[Path]) -> str:
    if record is None:
        return f'<div class="example"><h3>{_e(outcome)}</h3><p class="none">{_e(strategy)} has no {outcome} ' \
               "in this benchmark.</p></div>"
    text = "success" if record.success else f"{record.failure_reason}: {(record.failure_detail or {}).get('text', '')}"
    parts = [
        f"<h3>{_e(outcome)}: {_e(record.cable)}, seed {record.seed}</h3><p>{_e(text)}</p>",
        f'<p class="note">{record.slots_routed}/{len(record.slots_truth)} slots routed, {record.n_grasps} '
        f"grasp(s), peak squeeze {format_number(record.peak_squeeze_N)} N, sim {format_number(record.sim_time_s)} s, "
        f"wall {format_number(record.wall_time_s)} s</p>",
    ]
    if crashed(record) or len(record.final_centreline_m) < 2:
        parts.append('<p class="none">No top view: the trial recorded no final cable state.</p>')
    else:
        parts.append(_img(top_view_png(record), f"top view {task_stem(record)}"))
    video = _find_video(media_dirs, record)
    if video is None:
        parts.append('<p class="note">No trial video in the media folder.</p>')
    else:
        frames = "".join(_img(f, f"keyframe {k + 1} of {video.name}") for k, f in enumerate(keyframes(video)))
        parts.append(f'<div class="keyframes">{frames}</div>')
        data = video.read_bytes()
        if video.suffix.lower() == ".mp4" and len(data) <= MAX_EMBEDDED_VIDEO_BYTES:
            parts.append(f'<video controls muted width="100%" src="{data_uri(data, "video/mp4")}"></video>')
        elif video.suffix.lower() == ".mp4":
            parts.append(f'<p class="note">The video ({len(data) / 1e6:.0f} MB) is too large to embed: '
                         f"{_e(video.name)}.</p>")
    return f'<div class="example">{"".join(parts)}</div>'


def _find_video(media_dirs: Sequence[Path], record: TrialRecord) -> Path | None:
    """The record's video in the first of ``media_dirs`` that has one (mp4 before gif), or None."""
    for folder in media_dirs:
        for suffix in (".mp4", ".gif"):
            path = folder / f"{task_stem(record)}{suffix}"
            if path.is_file():
                return path
    return None


def _media_folders(media_dir) -> tuple[Path, ...]:
    """``media_dir`` (None, one folder or several) as a tuple of folders."""
    if media_dir is None:
        return ()
    if isinstance(media_dir, (str, Path)):
        return (Path(media_dir),)
    return tuple(Path(m) for m in media_dir)


# --- provenance -------------------------------------------------------------------------------

def provenance_rows(values: Mapping) -> list[tuple[str, str]]:
    """(name, value) rows of one :func:`nailkit.provenance.provenance` dict."""
    git = values.get("git")
    commit = "not a git checkout" if not git else \
        f"{git.get('commit')}{' (uncommitted changes)' if git.get('dirty') else ''}"
    rows = [("nailkit", str(values.get("nailkit"))), ("git commit", commit), ("python", str(values.get("python")))]
    return rows + [(name, version or "not installed") for name, version in (values.get("packages") or {}).items()]


def provenance_section(records: Sequence[TrialRecord]) -> str:
    """A table of what produced the trials: one column per distinct provenance, headed by its trial count."""
    groups: dict[str, list] = {}
    for record in records:
        key = json.dumps(record.provenance, sort_keys=True)
        groups.setdefault(key, [record.provenance, 0])[1] += 1
    columns = [(provenance_rows(values), count) for values, count in groups.values()]
    names = list(dict.fromkeys(name for rows, _ in columns for name, _ in rows))
    head = "".join(f"<th>{count} trial(s)</th>" for _, count in columns)
    cells = [dict(rows) for rows, _ in columns]
    body = "".join(f"<tr><th>{_e(name)}</th>" + "".join(f"<td>{_e(c.get(name, ''))}</td>" for c in cells) + "</tr>"
                   for name in names)
    return f'<table class="provenance"><thead><tr><th></th>{head}</tr></thead><tbody>{body}</tbody></table>'


# --- the page ----------------------------------------------------------------------------------

def report_html(records: Sequence[TrialRecord], design_dir: str | Path | None = None,
                media_dir: str | Path | Sequence[str | Path] | None = None,
                catalogue: Mapping[str, CableType] | None = None) -> str:
    """The report page as one HTML string (see the module docstring); ``media_dir``: one folder of trial videos or
    several (a report over several benchmark folders), searched in order."""
    if not records:
        raise DesignError("records", 0, "need at least one trial record")
    media = _media_folders(media_dir)
    table = cable_table(records, catalogue)
    examples = []
    for strategy in table.strategies:
        success, failure = pick_examples(records, strategy)
        examples.append(f"<h2>Example trials: {_e(strategy)}</h2><div class=\"examples\">"
                        f"{example_html(success, 'success', strategy, media)}"
                        f"{example_html(failure, 'failure', strategy, media)}</div>")
    sections = [("Cable routing with different cables", cable_table_html(table)),
                ("Success against the anchor angle", sweep_html(records, table, catalogue)),
                ("Where the trials failed", failure_phase_html(records, table)),
                ("Inserts against the anchor angle", insert_bands_html(records, table)),
                ("Squeeze force, tension, grasps and time", forces_html(records, table))]
    title = "nailkit routing benchmark"
    return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{title}</title>'
            f"<style>{CSS}</style></head><body><h1>{title}</h1><p>{_e(benchmark_title(records))}; "
            f"{len(records)} trials; strategies {_e(', '.join(table.strategies))}.</p>"
            + "".join(f"<h2>{_e(name)}</h2>{body}" for name, body in sections) + "".join(examples)
            + f"<h2>Design</h2>{design_section(records, design_dir)}"
            + f"<h2>Produced by</h2>{provenance_section(records)}"
            f'<p id="render-check" class="note">images not checked (scripts off)</p>'
            f"<script>{CHECK_SCRIPT}</script></body></html>\n")


def write_report(out_dir: str | Path, records: Sequence[TrialRecord], design_dir: str | Path | None = None,
                 media_dir: str | Path | Sequence[str | Path] | None = None,
                 catalogue: Mapping[str, CableType] | None = None) -> Path:
    """Write ``OUT/report.html`` atomically; ``media_dir`` defaults to ``OUT/media`` when it exists."""
    out_dir = Path(out_dir)
    if media_dir is None and (out_dir / MEDIA_FOLDER).is_dir():
        media_dir = out_dir / MEDIA_FOLDER
    path = out_dir / REPORT_HTML
    atomic_write(path, report_html(records, design_dir, media_dir, catalogue))
    return path
