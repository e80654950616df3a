"""The simulation commands: export-mjcf, validate-force, pickup (in process, real MuJoCo)."""

from __future__ import annotations

import json
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from nailkit.cli import main


def _run(capsys, *argv) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _plate_faces_x(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[float, float]:
    """x of jaw A's plate face (its max x) and jaw B's (its min x), m."""
    faces = []
    for jaw, side in (("jaw_a", 1), ("jaw_b", -1)):
        geom = model.geom(f"hand/{jaw}/plate").id
        faces.append(data.geom_xpos[geom][0] + side * model.geom_size[geom][0])
    return tuple(faces)


def test_export_mjcf_writes_a_loadable_fixture_with_the_planes_at_0_and_d(capsys, tmp_path):
    out = tmp_path / "scene.xml"
    code, text, _ = _run(capsys, "export-mjcf", "--design", "robotiq-2f85-small", "--stroke", "11.5", "--out", str(out))
    assert code == 0 and "wrote" in text
    model = mujoco.MjModel.from_xml_path(str(out))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    a_face, b_face = _plate_faces_x(model, data)
    assert a_face == pytest.approx(0.0, abs=1e-12) and b_face == pytest.approx(0.0115, abs=1e-12)
    assert model.body("hand/jaw_a/jaw").pos[0] == 0.0 and model.body("hand/jaw_b/jaw").pos[0] == pytest.approx(0.0115)
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.80665])
    assert model.nbody == 3  # world and the two jaws: no cable
    nails = [model.geom(i) for i in range(model.ngeom) if "nail" in model.geom(i).name]
    assert nails and all(g.type[0] == mujoco.mjtGeom.mjGEOM_BOX for g in nails)
    heights = np.array([data.geom_xpos[g.id][2] for g in nails])
    assert heights.max() < 0 and heights.min() > -0.0092  # between O (z = 0) and the tips (R_i + t_tip below)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.xml"]  # no temp files left


def test_export_mjcf_bad_stroke_is_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "scene.xml"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "nailkit",
            "export-mjcf",
            "--design",
            "robotiq-2f140-default",
            "--stroke",
            "-3",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "--stroke: '-3'" in result.stderr and "Traceback" not in result.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_validate_force_json_and_plot(capsys, tmp_path):
    plot = tmp_path / "force.png"
    code, text, _ = _run(capsys, "validate-force", "--design", "robotiq-2f140-default", "--cable-diameter", "6",
                         "--strokes", "3", "--json", "--plot", str(plot))
    assert code == 0
    data = json.loads(text)
    assert len(data["rows"]) == 3
    for row in data["rows"]:
        assert {
            "stroke_mm", "theta_model_deg", "theta_sim_deg", "n_model_N", "n_sim_a_N", "n_sim_b_N", "rel_err",
        } <= set(row)
        assert abs(row["rel_err"]) <= 0.01
    assert data["settings"]["cable_diameter_mm"] == 6.0 and data["settings"]["friction"] == 0.0
    assert data["summary"]["theta>=20"]["pass"] is True
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_validate_force_table_and_bad_diameter(capsys):
    code, text, _ = _run(
        capsys, "validate-force", "--design", "robotiq-2f85-small", "--cable-diameter", "4", "--strokes", "2"
    )
    assert code == 0 and "rel_err" in text and "pass" in text
    code, _, err = _run(capsys, "validate-force", "--design", "robotiq-2f85-small", "--cable-diameter", "16")
    assert code == 2 and err.count("\n") == 1 and "cable_diameter_mm" in err


def test_validate_force_bad_plot_name_fails_before_simulating(capsys, tmp_path):
    code, out, err = _run(capsys, "validate-force", "--design", "robotiq-2f85-small", "--cable-diameter", "4",
                          "--plot", str(tmp_path / "force.jpg"))
    assert code == 2 and out == "" and "plot" in err and ".png" in err
    assert list(tmp_path.iterdir()) == []


def test_pickup_json_nails_and_flat_force(capsys):
    code, text, _ = _run(capsys, "pickup", "--design", "robotiq-2f140-default", "--cable", "usb-6mm",
                         "--cable-model", "rigid", "--length", "100", "--json")
    nails = json.loads(text)
    assert code == 0 and nails["success"] is True and nails["gripper"] == "nails"
    assert nails["holding_normal_force_n"] == pytest.approx(nails["model_force_n"], rel=0.05)
    code, text, _ = _run(
        capsys, "pickup", "--design", "robotiq-2f140-default", "--cable", "usb-6mm", "--gripper", "flat",
        "--cable-model", "rigid", "--length", "100", "--force", "0.001", "--json",
    )
    flat = json.loads(text)
    assert code == 1 and flat["success"] is False and flat["reason"]


def test_pickup_unknown_cable_lists_the_known_ones(capsys):
    code, _, err = _run(capsys, "pickup", "--design", "robotiq-2f140-default", "--cable", "garden-hose")
    assert code == 2 and "usb-4mm" in err and err.count("\n") == 1


@pytest.mark.parametrize("argv, message", [
    (("--length", "1e9"), "cable_length_mm"),
    (("--force", "5"), "--force = 5.0: applies only with --gripper flat"),
])
def test_pickup_bad_size_or_force_is_one_line_exit_2(capsys, argv, message):
    code, out, err = _run(capsys, "pickup", "--design", "robotiq-2f140-default", "--cable", "usb-6mm", *argv)
    assert code == 2 and out == "" and message in err and err.count("\n") == 1


def test_validation_plot_leaves_no_pyplot_state(tmp_path):
    """The figure is a bare matplotlib Figure: pyplot is never imported, the backend never switched."""
    plot = tmp_path / "force.svg"
    script = (
        "import sys, matplotlib; raw = lambda: dict.get(matplotlib.rcParams, 'backend'); backend = raw(); "
        "from nailkit.cli import main; "
        "code = main(['validate-force', '--design', 'robotiq-2f140-default', '--cable-diameter', '6', "
        f"'--strokes', '2', '--plot', {str(plot)!r}]); "
        "print(code, 'matplotlib.pyplot' in sys.modules, raw() is backend)"
    )  # raw rcParams: reading them may import pyplot
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.split()[-3:] == ["0", "False", "True"] and plot.read_text().lstrip().startswith("<?xml")
