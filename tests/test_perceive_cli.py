"""``nailkit perceive``: JSON contract, overlay file, one-line errors."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import subprocess
import sys

import numpy as np
import pytest

from nailkit.cli import main
from nailkit.routing_world.world import SlotTruth


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """One JSON run (with an overlay), shared by the tests."""
    overlay = tmp_path_factory.mktemp("perceive") / "scene.png"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["perceive", "--seed", "21", "--cable", "pvc-hose-14mm", "--slots", "2", "--noise", "l515",
                     "--json", "--overlay", str(overlay)])
    return code, out.getvalue(), overlay


def test_json_is_one_object_with_truth_estimate_and_timing(report):
    code, text, _ = report
    assert code == 0
    data = json.loads(text)  # exactly one JSON document
    assert {"truth", "estimate", "timing_ms"} <= set(data)
    truth, estimate = data["truth"], data["estimate"]
    assert len(truth["slots"]) == len(estimate["slots"]) == 2
    assert all(set(slot) == {f.name for f in dataclasses.fields(SlotTruth)} for slot in truth["slots"])  # record's keys
    for slot in truth["slots"] + estimate["slots"]:
        assert len(slot["centre_m"]) == 3 and np.linalg.norm(slot["axis"]) == pytest.approx(1.0)
    assert np.array(truth["centreline_m"]).shape[1] == 3 and np.array(estimate["centreline_m"]).shape[1] == 3
    nodes = np.array(estimate["nodes"])
    assert nodes.shape == (20, 3) and np.abs(nodes).max() < 1.0  # metres, on the table
    true_centres, estimated = (
        np.array([s["centre_m"] for s in truth["slots"]]),
        np.array([s["centre_m"] for s in estimate["slots"]]),
    )
    assert np.linalg.norm(true_centres - estimated, axis=1).max() < 0.006
    assert estimate["cable_length_m"] == pytest.approx(truth["cable_length_m"], rel=0.03)
    assert {"plane", "segmentation", "cable", "slots", "total", "render"} <= set(data["timing_ms"])


def test_overlay_is_a_png_of_the_frame(report):
    _, _, overlay = report
    assert overlay.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image

    assert matplotlib.image.imread(overlay).shape[:2] == (480, 640)
    assert [p.name for p in overlay.parent.iterdir()] == ["scene.png"]  # no temp file left behind


def test_text_report_names_slots_and_cable(capsys):
    assert main(["perceive", "--seed", "4", "--slots", "1"]) == 0
    out = capsys.readouterr().out
    assert "slot 1:" in out and "cable:" in out and "ordered from the fixed end: yes" in out


@pytest.mark.parametrize("argv, message", [
    (["--seed", "1", "--slots", "5"], "n_slots = 5"),
    (["--seed", "1", "--cable", "garden-hose"], "known: "),
    (["--seed", "1", "--noise", "kinect"], "unknown noise model"),
    (["--seed", "1", "--nodes", "2"], "n_nodes = 2"),
])
def test_bad_input_is_one_line_exit_2(capsys, argv, message):
    assert main(["perceive", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_overlay_path_writes_nothing(tmp_path, capsys):
    assert main(["perceive", "--seed", "1", "--overlay", str(tmp_path / "missing" / "x.png")]) == 2
    assert main(["perceive", "--seed", "1", "--overlay", str(tmp_path / "x.jpg")]) == 2
    err = capsys.readouterr().err
    assert "does not exist" in err and "*.png" in err
    assert list(tmp_path.iterdir()) == []


def test_seed_is_required(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["perceive"])
    assert exit_.value.code == 2
    assert "--seed" in capsys.readouterr().err


def test_overlay_leaves_no_pyplot_state(tmp_path):
    """The overlay is drawn on a bare matplotlib Figure: pyplot is never imported, the backend never switched."""
    overlay = tmp_path / "scene.png"
    script = (
        "import sys, matplotlib; raw = lambda: dict.get(matplotlib.rcParams, 'backend'); backend = raw(); "
        "from nailkit.cli import main; "
        f"code = main(['perceive', '--seed', '4', '--slots', '1', '--overlay', {str(overlay)!r}]); "
        "print(code, 'matplotlib.pyplot' in sys.modules, raw() is backend)"
    )  # raw rcParams: reading them may import pyplot
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.split()[-3:] == ["0", "False", "True"] and overlay.exists()


def test_the_default_scene_is_the_one_route_runs(report):
    """perceive and route draw a seed's world from the same declared layout (paper, retaining clips)."""
    from nailkit.routing_world.scenario import DEFAULT_LAYOUT, declared_layout

    slots = json.loads(report[1])["truth"]["slots"]
    layout = declared_layout(DEFAULT_LAYOUT).scenario(21, "pvc-hose-14mm", 2, "l515").layout()
    assert [s["slot_type"] for s in slots] == [p.slot_type for p in layout.slots]
    assert np.allclose([s["centre_m"][:2] for s in slots], [p.centre_xy_m for p in layout.slots], atol=1e-9)
