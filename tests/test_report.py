"""The benchmark's HTML report: self-contained, every part present, and rendered by headless Chromium."""

from __future__ import annotations

import dataclasses
import io
import re
import shutil
import subprocess
import tempfile

import numpy as np
import pytest
from PIL import Image

from bench_trials import laid_record
from provenance_checks import NAMED, assert_names_versions
from nailkit.catalogue import shipped_dir
from nailkit.geometry.export import read_manifest
from nailkit.planning.plan import PICK_AND_PLACE, SINGLE_GRASP
from nailkit.routing.bench import make_tasks
from nailkit.routing.record import DesignRef
from nailkit.routing.bench_figures import distribution_figure, shared_bins, sweep_figure
from nailkit.routing.report import KEYFRAMES, MEDIA_FOLDER, task_stem, write_report
from nailkit.routing.tables import cable_table, squeeze_grasps_figure, success_figure, sweep_points

EXPORT = shipped_dir("designs").parent / "exports" / "robotiq-2f140-default"
MANIFEST = read_manifest(EXPORT)
DESIGN = DesignRef(MANIFEST["design"]["name"], MANIFEST["inputs_sha256"])
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def records():
    """usb-6mm: single grasp one success and one misaligned; pick-and-place two folds (no success)."""
    sg = make_tasks(DESIGN, ["usb-6mm"], [1, 2], [SINGLE_GRASP], "ur10", "l515")
    pnp = make_tasks(DESIGN, ["usb-6mm"], [1, 2], [PICK_AND_PLACE], "ur10", "l515")
    return [laid_record(sg[0]), laid_record(sg[1], offset_m=0.003), laid_record(pnp[0], folded=True, squeeze_n=30.0),
            laid_record(pnp[1], folded=True, squeeze_n=31.0)]


def write_media(folder, recs) -> None:
    """A 12-frame MP4 for the single-grasp success and a GIF for the first pick-and-place failure (real files)."""
    import imageio.v2 as imageio

    folder.mkdir()
    frames = [np.full((96, 128, 3), (20 * k, 120, 255 - 20 * k), dtype=np.uint8) for k in range(12)]
    with imageio.get_writer(folder / f"{task_stem(recs[0])}.mp4", format="FFMPEG", fps=6, codec="libx264",
                            pixelformat="yuv420p", macro_block_size=2, ffmpeg_log_level="error") as writer:
        for frame in frames:
            writer.append_data(frame)
    Image.fromarray(frames[0]).save(folder / f"{task_stem(recs[2])}.gif", save_all=True,
                                    append_images=[Image.fromarray(f) for f in frames[1:]], duration=100)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    recs = records()
    write_media(out / MEDIA_FOLDER, recs)
    return write_report(out, recs, design_dir=EXPORT)


def test_report_is_self_contained_and_complete(report):
    page = report.read_text()
    links = re.findall(r'(?:src|href)="([^"]*)"', page)
    assert links and all(link.startswith("data:") for link in links)
    assert "http://" not in page and "https://" not in page
    nail = MANIFEST["design"]
    assert MANIFEST["inputs_sha256"] in page  # hash, R_i, R_o
    assert f"{nail['inner_radius_mm']:g} mm" in page and f"{nail['outer_radius_mm']:g} mm" in page
    # render, success per cable, a force distribution per strategy, squeeze per trial, top views, keyframes (MP4 + GIF)
    assert page.count("<img") == 1 + 1 + 2 + 1 + 3 + 2 * KEYFRAMES
    assert page.count("<video") == 1
    assert "pick-and-place has no success in this benchmark." in page
    assert "single-grasp has no" not in page
    assert re.search(r"<td>USB cable</td><td>6</td><td>medium</td><td>1/2</td><td>0</td><td>1</td><td>0</td>"
                     r"<td>0/2</td><td>2</td><td>0</td><td>0</td><td class=\"paper\">5/5 \(A:0 B:0\)</td>", page)


def test_report_names_what_produced_the_trials(report):
    produced_by = report.read_text().split("<h2>Produced by</h2>", 1)[1]
    values = records()[0].provenance
    assert_names_versions(values)
    assert "<th>4 trial(s)</th>" in produced_by and f"<th>nailkit</th><td>{values['nailkit']}</td>" in produced_by
    for name in NAMED:
        assert f"<th>{name}</th><td>{values['packages'][name]}</td>" in produced_by, name
    if values["git"] is not None:
        assert f"<th>git commit</th><td>{values['git']['commit']}" in produced_by


def test_report_leads_with_the_table_and_lists_both_strategies(report):
    page = report.read_text()
    order = [page.index(f"<h2>{name}</h2>") for name in (
        "Cable routing with different cables", "Success against the anchor angle", "Where the trials failed",
        "Squeeze force, tension, grasps and time", f"Example trials: {SINGLE_GRASP}",
        f"Example trials: {PICK_AND_PLACE}", "Design")]
    assert order == sorted(order)
    assert page.index('<table class="cables">') < order[1]  # the answer first
    head = page[page.index('<table class="cables">'):].split("</thead>", 1)[0]
    assert f"<th>{SINGLE_GRASP} success</th>" in head and f"<th>{PICK_AND_PLACE} success</th>" in head
    assert "<th>paper (real robot, single grasp)</th>" in head
    assert "No sweep in this benchmark" in page  # the records ran no anchor-angle scenario set
    phases = page[page.index('<table class="phases">'):].split("</table>", 1)[0]
    assert f"<th>Failure</th><th>During</th><th>{SINGLE_GRASP}</th><th>{PICK_AND_PLACE}</th>" in phases
    assert "<tr><td>A</td><td>place_1</td><td>0</td><td>2</td></tr>" in phases  # the two folds (laid_record)
    assert "<tr><td>B</td><td>insert_1</td><td>1</td><td>0</td></tr>" in phases  # the 3 mm offset
    summary = page[page.index('<table class="summary">'):].split("</table>", 1)[0]
    assert f"<td>{PICK_AND_PLACE}</td><td>2</td><td>30.5</td><td>30.5</td><td>31.0</td>" in summary
    for strategy in (SINGLE_GRASP, PICK_AND_PLACE):
        assert f'alt="force distributions {strategy}"' in page


def test_report_draws_the_anchor_angle_curve_when_the_records_carry_angles(tmp_path):
    swept = []
    for angle in (0.0, 30.0):
        for record in records():
            record = dataclasses.replace(record, seed=record.seed + int(angle))
            object.__setattr__(record, "anchor_angle_deg", angle)
            swept.append(record)
    unnamed = dataclasses.replace(records()[0], seed=99)  # e.g. a crashed trial's record: no scenario set
    page = write_report(tmp_path, swept + [unnamed]).read_text()
    assert "No sweep in this benchmark" not in page and 'alt="success against the anchor angle"' in page
    assert "1 of the 9 trials are not on the curve" in page
    sweep = page[page.index('<table class="sweep">'):].split("</table>", 1)[0]
    assert (f"<th>Cables</th><th>Anchor angle / deg</th><th>{SINGLE_GRASP} success</th>"
            f"<th>{SINGLE_GRASP} inserts went in</th><th>{PICK_AND_PLACE} success</th>"
            f"<th>{PICK_AND_PLACE} inserts went in</th>") in sweep
    for group in ("medium + high rigidity", "medium rigidity"):  # the USB records: a medium class, in the total
        assert f"<tr><td>{group}</td><td>30</td><td>1/2</td><td>3/6</td><td>0/2</td><td>4/6</td></tr>" in sweep


def test_the_report_figures_keep_their_text_inside_and_apart():
    from test_figure_text import assert_text_inside, draw

    recs = records()
    table = cable_table(recs)
    points = []
    for angle in (0.0, 15.0, 30.0):
        for record in recs:
            record = dataclasses.replace(record, seed=record.seed + int(angle))
            object.__setattr__(record, "anchor_angle_deg", angle)
            points.append(record)
    figures = [distribution_figure(recs, s, k, shared_bins(recs)) for k, s in enumerate(table.strategies)]
    figures.append(sweep_figure(sweep_points(points, table.strategies), table.strategies))
    for fig in figures:
        fig.savefig(io.BytesIO(), format="png")
        assert_text_inside(fig)
        renderer = draw(fig)
        legends = [fig.legends[0]] if fig.legends else [ax.get_legend() for ax in fig.axes if ax.get_legend()]
        boxes = [fig._suptitle.get_window_extent(renderer), *(g.get_window_extent(renderer) for g in legends)]
        assert all(not a.overlaps(b) for i, a in enumerate(boxes) for b in boxes[i + 1:]), [b.bounds for b in boxes]
    for fig in figures[:2]:  # the histograms' one legend lies outside every panel (never over a bar)
        renderer = draw(fig)
        legend = fig.legends[0].get_window_extent(renderer)
        assert not any(legend.overlaps(ax.get_window_extent(renderer)) for ax in fig.axes)


def test_the_per_cable_figures_keep_labels_apart_and_legends_off_the_data():
    from test_bench_tables import RECORDS
    from test_figure_text import assert_text_inside, draw

    table = cable_table(RECORDS)
    for fig in (success_figure(table), squeeze_grasps_figure(RECORDS, table)):
        fig.savefig(io.BytesIO(), format="png")
        assert_text_inside(fig)
        renderer = draw(fig)
        legend = fig.legends[0].get_window_extent(renderer)
        assert not any(legend.overlaps(ax.get_window_extent(renderer)) for ax in fig.axes)
        labels = [t.get_window_extent(renderer) for ax in fig.axes for t in ax.texts]
        assert all(not a.overlaps(b) for i, a in enumerate(labels) for b in labels[i + 1:])
        ticks = [t.get_window_extent(renderer) for t in fig.axes[-1].get_xticklabels() if t.get_text()]
        assert len(ticks) == 2 and not ticks[0].overlaps(ticks[1])
    paper_ticks = success_figure(table).axes[0].collections[-1].get_offsets()
    bar_labels = [t.xyann[1] for t in success_figure(table).axes[0].texts]
    assert len(paper_ticks) == 2 and set(bar_labels) == {3}  # every x/N at its bar's base, under any paper tick


def _chromium(*args: str) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run([CHROMIUM, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args],
                              capture_output=True, text=True, timeout=120)


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install chromium; .ci/run does it)")
def test_report_renders_in_headless_chromium(report):
    images = report.read_text().count("<img")
    dom = _chromium("--dump-dom", report.as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert 'data-render-check="ok"' in dom.stdout, re.findall(r'id="render-check"[^<]*', dom.stdout)
    assert f'data-images="{images}" data-broken="0"' in dom.stdout
    assert re.search(r'<table class="cables">.*USB cable.*all cables.*</table>', dom.stdout, re.S)
    assert re.search(r'<table class="phases">.*place_1.*</table>', dom.stdout, re.S)  # where the trials failed
    assert SINGLE_GRASP in dom.stdout and PICK_AND_PLACE in dom.stdout

    shot = report.parent / "report.png"
    run = _chromium(f"--screenshot={shot}", "--window-size=1280,4000", report.as_uri())
    assert run.returncode == 0 and shot.is_file(), run.stderr[-2000:]
    with Image.open(shot) as image:
        assert image.size == (1280, 4000)
        pixels = np.asarray(image.convert("L"), dtype=float)
    assert pixels[:2000].std() > 20  # not a blank page: text, table and figures are drawn
