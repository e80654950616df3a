"""``nailkit force`` and ``nailkit sweep``: output contract and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from nailkit.cli import main
from nailkit.model.force import cable_weight_n
from nailkit.model.grasp import grasp_state

KEYS = ("mode", "theta_deg", "cable_center_mm", "contact_point_mm", "n_c_N", "n_p_N", "ratio_nail_to_parallel",
        "crossover_stroke_mm")


def force_json(capsys, *argv) -> dict:
    assert main(["force", *argv, "--json"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1  # exactly one line: one JSON object
    report = json.loads(out)
    assert isinstance(report, dict) and all(key in report for key in KEYS)
    return report


def test_force_without_lifted_length_assumes_the_default_and_says_so(capsys):
    given = force_json(
        capsys, "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20", "--linear-density", "30",
        "--lifted-length", "300",
    )
    assumed = force_json(
        capsys, "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20", "--linear-density", "30"
    )
    assert assumed["n_c_N"] == given["n_c_N"] and assumed["n_c_N"] is not None
    assert any("L = 300 mm assumed" in note for note in assumed["notes"])


def test_force_json_slack_matches_the_api(capsys):
    report = force_json(capsys, "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20",
                        "--lifted-length", "300", "--linear-density", "38", "--mu", "0.4")
    state = grasp_state(
        20.0, 13.0, 6.0, weight_n=cable_weight_n(linear_density_g_per_m=38, lifted_length_mm=300), mu=0.4
    )
    assert report["mode"] == "slack"
    assert report["theta_deg"] == pytest.approx(float(state.theta_deg))
    assert report["n_c_N"] == pytest.approx(float(state.n_c_n))
    assert report["n_p_N"] == pytest.approx(float(state.n_p_n))
    assert report["ratio_nail_to_parallel"] == pytest.approx(float(state.ratio))
    assert report["cable_center_mm"] == pytest.approx(state.cable_center_mm.tolist())
    assert report["contact_point_mm"] == pytest.approx(state.contact_point_mm.tolist())
    assert report["crossover_stroke_mm"] == pytest.approx(float(state.crossover_stroke_mm))


def test_force_json_tight_with_design_and_catalogue_cable(capsys):
    report = force_json(capsys, "--design", "robotiq-2f140-default", "--cable", "usb-6mm", "--stroke", "5.9",
                        "--lifted-length", "300")
    assert report["mode"] == "tight"
    assert report["theta_deg"] is None and report["cable_center_mm"] is None and report["contact_point_mm"] is None
    assert 0 < report["n_c_N"] < 125.0 and report["tight_force_capped"] is False
    assert report["gripper"] == "robotiq-2f140" and report["safety_factor"] > 1
    capped = force_json(capsys, "--design", "robotiq-2f140-default", "--cable", "usb-6mm", "--stroke", "3",
                        "--lifted-length", "300")
    assert capped["n_c_N"] == 125.0 and capped["tight_force_capped"] is True


def test_force_json_release_and_divergence(capsys):
    release = force_json(capsys, "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "30", "--mass", "20")
    assert release["mode"] == "release"
    assert all(release[key] is None for key in ("theta_deg", "cable_center_mm", "contact_point_mm", "n_c_N",
                                                 "ratio_nail_to_parallel"))
    assert release["n_p_N"] == pytest.approx(cable_weight_n(mass_g=20) / (2 * 0.5))
    diverged = force_json(capsys, "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "6", "--mass", "20")
    assert diverged["mode"] == "slack" and diverged["diverged"] is True and diverged["n_c_N"] is None


def test_force_without_weight_gives_geometry_and_ratio(capsys):
    report = force_json(capsys, "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20")
    assert report["n_c_N"] is None and report["n_p_N"] is None
    assert report["theta_deg"] is not None and report["ratio_nail_to_parallel"] is not None
    assert any("weight" in note for note in report["notes"])


def test_force_text_report_names_the_mode_forces_and_crossover(capsys):
    assert main(["force", "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20", "--mass", "20"]) == 0
    out = capsys.readouterr().out
    assert "slack" in out and "N_c per side" in out and "crossover stroke" in out


@pytest.mark.parametrize(
    "argv,needle",
    [
        (["--inner-radius", "-13", "--cable-diameter", "6", "--stroke", "20"], "--inner-radius: '-13'"),
        (["--inner-radius", "13", "--cable-diameter", "0", "--stroke", "20"], "--cable-diameter: '0'"),
        (["--inner-radius", "13", "--cable-diameter", "6", "--stroke", "-1"], "--stroke: '-1'"),
        (["--inner-radius", "13", "--cable-diameter", "26", "--stroke", "20"], "cable_diameter_mm"),
        (["--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20", "--mu", "0"], "--mu: '0'"),
        (["--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20", "--mu", "1.6"], "mu"),
        (["--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20", "--mass", "-3"], "--mass: '-3'"),
        (
            ["--inner-radius", "13", "--cable-diameter", "6", "--stroke", "20", "--mass", "3", "--linear-density", "3"],
            "not allowed",
        ),
        (
            ["--inner-radius", "13", "--design", "robotiq-2f140-default", "--cable-diameter", "6", "--stroke", "20"],
            "not allowed",
        ),
        (["--inner-radius", "13", "--cable-diameter", "6"], "--stroke"),
        (["--inner-radius", "x", "--cable-diameter", "6", "--stroke", "20"], "--inner-radius: 'x': not a number"),
        (["--inner-radius", "13", "--cable", "no-such-cable", "--stroke", "20"], "known:"),
        (["--design", "no-such-design", "--cable-diameter", "6", "--stroke", "20"], "known:"),
    ],
)
def test_force_bad_input_is_one_line_exit_2(capsys, argv, needle):
    code = exit_code(["force", *argv])
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert captured.err.count("\n") == 1 and needle in captured.err and "Traceback" not in captured.err


def exit_code(argv: list[str]) -> int:
    """main()'s return code, or the code of the SystemExit argparse raises for bad flags."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def test_force_json_subprocess_prints_one_object():
    done = subprocess.run([sys.executable, "-m", "nailkit", "force", "--inner-radius", "13", "--cable-diameter", "6",
                           "--stroke", "20", "--mass", "10", "--json"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stderr == ""
    assert len(done.stdout.splitlines()) == 1 and json.loads(done.stdout)["mode"] == "slack"


SMALL_SWEEP = ["--inner-radius", "10:40:10", "--cable-diameter", "4,20", "--stroke-step", "20", "--mu", "0.5",
               "--cables", "usb-6mm,nylon-rope-24mm", "--no-progress"]


@pytest.mark.slow
def test_sweep_cli_text_and_json(tmp_path, capsys):
    assert main(["sweep", *SMALL_SWEEP, "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "recommended (robotiq-2f140-recommended): R_i 14 mm" in out and "worst robust half-window" in out
    assert (tmp_path / "a" / "fig1_force_curves.png").is_file()
    assert main(["sweep", *SMALL_SWEEP, "--out", str(tmp_path / "b"), "--json"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    report = json.loads(out)
    assert (
        report["recommendation"]["recommendation"]["inner_radius_mm"] == 14.0 and report["gripper"] == "robotiq-2f140"
    )


@pytest.mark.parametrize(
    "extra,needle",
    [
        (["--inner-radius", "40:10:1"], "--inner-radius"),
        (["--inner-radius", "a:b:c"], "--inner-radius"),
        (["--mu", "2"], "mu"),
        (["--cables", "usb-6mm,nope"], "known:"),
        (["--gripper", "franka-hand"], "pad width"),
        (["--lifted-length", "0"], "--lifted-length: '0'"),
        (["--stroke-step", "500"], "stroke_step_mm = 500.0: must not exceed the largest stroke"),
    ],
)
def test_sweep_bad_input_is_one_line_exit_2(tmp_path, capsys, extra, needle):
    code = exit_code(["sweep", *SMALL_SWEEP, *extra, "--out", str(tmp_path / "x")])
    captured = capsys.readouterr()
    assert code == 2 and captured.err.count("\n") == 1 and needle in captured.err
    assert not (tmp_path / "x").exists()


def test_sweep_out_is_a_file(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("keep")
    assert main(["sweep", *SMALL_SWEEP, "--out", str(target)]) == 2
    assert "not a folder" in capsys.readouterr().err and target.read_text() == "keep"
