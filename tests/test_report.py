"""The benchmark's HTML report: self-contained, every part present, and rendered by headless Chromium."""

from __future__ import annotations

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
from nailkit.routing.bench import PICK_AND_PLACE, make_tasks
from nailkit.routing.record import SINGLE_GRASP, DesignRef
from nailkit.routing.report import KEYFRAMES, MEDIA_FOLDER, task_stem, write_report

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
    assert page.count("<img") == 1 + 2 + 3 + 2 * KEYFRAMES  # render, figures, top views, keyframes (MP4 + GIF)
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

    shot = report.parent / "report.png"
    run = _chromium(f"--screenshot={shot}", "--window-size=1280,4000", report.as_uri())
    assert run.returncode == 0 and shot.is_file(), run.stderr[-2000:]
    with Image.open(shot) as image:
        assert image.size == (1280, 4000)
        pixels = np.asarray(image.convert("L"), dtype=float)
    assert pixels[:2000].std() > 20  # not a blank page: text, table and figures are drawn
