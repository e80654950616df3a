"""``nailkit design``, ``check`` and ``demo`` from the command line: output and bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nailkit.cli import main
from nailkit.geometry.design import design_names, gripper_names, shipped_design_path
from nailkit.geometry.formats import stl_bytes

DEFAULT_TOML = shipped_design_path("robotiq-2f140-default").read_text()


def _without_table(toml: str, table: str, first_line: str) -> str:
    """``toml`` with the ``[table]`` section removed and ``first_line`` put on top."""
    lines = toml.split("\n")
    start = lines.index(f"[{table}]")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("[")), len(lines))
    return "\n".join([first_line, *lines[:start], *lines[end:]])


def _nailkit(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "nailkit", *args], cwd=cwd, capture_output=True, text=True, timeout=300
    )


def _one_line_error(result: subprocess.CompletedProcess, fragment: str) -> str:
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert fragment in lines[0]
    return lines[0]


def _in_process(capsys, *args: str) -> subprocess.CompletedProcess:
    """``nailkit args`` run by :func:`nailkit.cli.main` in this process (no interpreter start-up), as a
    CompletedProcess; the real command's exit code and one line are checked once per kind of input below."""
    try:
        code = main(list(args))
    except SystemExit as exit_:  # argparse refuses a flag by exiting
        code = exit_.code
    captured = capsys.readouterr()
    return subprocess.CompletedProcess(["nailkit", *args], code, captured.out, captured.err)


@pytest.mark.parametrize(
    "toml, fragment",
    [
        (None, "file not found"),
        ("[nail\n", "malformed TOML"),
        (DEFAULT_TOML.replace('gripper = "robotiq-2f140"', 'gripper = "robotiq-3f"'), "unknown gripper 'robotiq-3f'"),
        (DEFAULT_TOML.replace("outer_radius_mm = 20.7", "outer_radius_mm = 10.0"), "outer_radius_mm = 10.0"),
        (DEFAULT_TOML.replace("tip_thickness_mm = 1.2", "tip_thickness_mm = 0.5"), "two nozzle widths"),
        (DEFAULT_TOML.replace("[nail]\n", "[nails]\n"), "unknown key 'nails'; did you mean 'nail'?"),
        (
            DEFAULT_TOML.replace("diameter_range_mm = [4.0, 24.0]", "diameter_range_mm = 4"),
            "cable_diameter_range_mm = 4: needs",
        ),
        (
            DEFAULT_TOML.replace("printer_volume_mm = [220.0, 220.0, 250.0]", "printer_volume_mm = 5"),
            "printer_volume_mm = 5: needs",
        ),
        (_without_table(DEFAULT_TOML, "nail", "nail = 5"), "[nail] must be a table, got 5"),
        (
            DEFAULT_TOML.replace("inner_radius_mm = 14.5", 'inner_radius_mm = "13"'),
            "inner_radius_mm = '13': must be a finite number",
        ),
    ],
)
def test_bad_design_files_give_one_line_and_write_nothing(tmp_path, capsys, toml, fragment):
    path = tmp_path / "design.toml"
    if toml is not None:
        path.write_text(toml)
    out = tmp_path / "out"
    line = _one_line_error(_in_process(capsys, "design", str(path), "--out", str(out)), fragment)
    assert not out.exists()
    if "gripper" in fragment:
        assert all(name in line for name in gripper_names())  # lists the known grippers


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["no-such-design"], "unknown design 'no-such-design'"),
        (["robotiq-2f140-default", "--format", "stl,obj"], "format"),
        (["robotiq-2f140-default", "--stroke", "500"], "stroke_mm = 500.0"),
        (["robotiq-2f140-default", "--stroke", "wide"], "--stroke: 'wide': not a number"),
        ([], "either a DESIGN"),
    ],
)
def test_bad_arguments_give_one_line_and_write_nothing(tmp_path, capsys, args, fragment):
    out = tmp_path / "out"
    line = _one_line_error(_in_process(capsys, "design", *args, "--out", str(out)), fragment)
    assert not out.exists()
    if "unknown design" in fragment:
        assert all(name in line for name in design_names())
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, fragment", [
    (["design.toml"], "malformed TOML"),  # a bad design file
    (["robotiq-2f140-default", "--stroke", "wide"], "--stroke: 'wide': not a number"),  # a bad flag
])
def test_the_real_design_command_refuses_in_one_line_with_exit_2(tmp_path, args, fragment):
    (tmp_path / "design.toml").write_text("[nail\n")
    out = tmp_path / "out"
    _one_line_error(_nailkit("design", *args, "--out", str(out), cwd=tmp_path), fragment)
    assert not out.exists()


def test_check_bad_input_is_one_line_exit_2(tmp_path):
    _one_line_error(_nailkit("check", str(tmp_path / "none.stl"), cwd=tmp_path), "file not found")
    (tmp_path / "junk.stl").write_bytes(b"\x00garbage")
    _one_line_error(_nailkit("check", str(tmp_path / "junk.stl"), cwd=tmp_path), "junk.stl")
    flat = stl_bytes(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]), np.array([[0, 1, 2], [0, 2, 1]]))
    (tmp_path / "flat.stl").write_bytes(flat)
    _one_line_error(_nailkit("check", str(tmp_path / "flat.stl"), cwd=tmp_path), "flat.stl")
    (tmp_path / "cube.stl").write_bytes(b"")
    _one_line_error(_nailkit("check", str(tmp_path / "cube.stl"), "--nozzle", "-1", cwd=tmp_path), "--nozzle: '-1'")


@pytest.mark.slow
def test_design_writes_the_set_and_prints_the_manifest(tmp_path, capsys):
    out = tmp_path / "set"
    assert (
        main(
            [
                "design",
                str(shipped_design_path("robotiq-2f85-small")),
                "--out",
                str(out),
                "--format",
                "stl,3mf",
                "--stroke",
                "6",
                "--json",
            ]
        )
        == 0
    )
    manifest = json.loads(capsys.readouterr().out)
    assert manifest["design"]["name"] == "robotiq-2f85-small"
    assert manifest["assembly"]["file"] == "assembly_d6mm.stl"
    assert sorted(p.name for p in out.iterdir()) == sorted([*manifest["files"], "manifest.json"])
    assert not any(p.suffix == ".step" for p in out.iterdir())
    assert manifest["parts"]["jaw_a"]["files"] == {"stl": "jaw_a.stl", "3mf": "jaw_a.3mf"}
    # Human output names d_min and carries the nominal-fastening note.
    assert main(["design", "robotiq-2f85-small", "--out", str(out), "--format", "stl"]) == 0
    text = capsys.readouterr().out
    assert "d_min 0.00 mm" in text and "nominal, verify against your gripper's drawing" in text
    assert not (out / "jaw_a.3mf").exists()  # files the new manifest no longer lists are removed


@pytest.mark.slow
def test_check_reports_pass_and_fail(tmp_path, capsys):
    import trimesh

    out = tmp_path / "set"
    assert main(["design", "robotiq-2f140-default", "--out", str(out), "--format", "stl"]) == 0
    capsys.readouterr()
    assert main(["check", str(out / "jaw_a.stl")]) == 0
    text = capsys.readouterr().out
    assert "printable" in text and "FAIL" not in text and "-x axis down" in text
    plate = trimesh.creation.box((30.0, 30.0, 0.5))
    (tmp_path / "plate.stl").write_bytes(stl_bytes(plate.vertices, plate.faces))
    assert (
        main(["check", str(tmp_path / "plate.stl"), "--nozzle", "0.4", "--printer-volume", "20", "20", "20", "--json"])
        == 1
    )
    report = json.loads(capsys.readouterr().out)
    assert not report["checks"]["min_wall"]["passed"] and not report["checks"]["fits_printer"]["passed"]
    assert report["checks"]["watertight"]["passed"]


@pytest.mark.slow
def test_all_shipped_regenerates_every_design_and_drops_stale_ones(tmp_path, capsys):
    out = tmp_path / "exports"
    stale = out / "retired-design"
    stale.mkdir(parents=True)
    (stale / "jaw_a.stl").write_bytes(b"old")
    (stale / "manifest.json").write_text(json.dumps({"files": {"jaw_a.stl": {}}}))
    keep = out / "notes"
    keep.mkdir()
    (keep / "mine.txt").write_text("not a nailkit export")
    assert main(["design", "--all-shipped", "--out", str(out), "--format", "stl"]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted([*design_names(), "notes"])
    for name in design_names():
        assert json.loads((out / name / "manifest.json").read_text())["design"]["name"] == name
    assert (keep / "mine.txt").exists()


@pytest.mark.slow
def test_demo_runs_every_section_on_the_default_design(tmp_path, capsys, monkeypatch):
    from nailkit.commands import demo

    # one slot (the demo's default is 3): the test is about the sections and their files, not routing three slots
    monkeypatch.setattr(demo, "DEMO_SLOTS", 1)
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    text = captured.out
    ends = [line for line in captured.err.splitlines() if " trial (usb-6mm, seed 1, 1 slots): " in line]
    assert len(ends) == 2 and all(line.endswith(" s)") for line in ends), captured.err  # one timed line per trial
    assert all(": success, " in line or "failed (" in line for line in ends), ends  # a failure names its reason
    assert "robotiq-2f140-default" in text and "jaw_a" in text and "printable" in text
    assert (out / "summary.txt").read_text().strip() == text.strip()
    manifest = json.loads((out / "nails" / "manifest.json").read_text())
    assert manifest["parts"]["jaw_a"]["printability"]["passed"]
    assert "recommended (robotiq-2f140-recommended): R_i " in text and (out / "model" / "recommendation.json").is_file()
    assert "theta>=20: 10 rows" in text and "pass" in text and (out / "sim" / "validate_force.png").stat().st_size > 0
    assert "nails (stroke" in text and "SUCCESS" in text and "the nails hold with" in text
    assert "ordered from the fixed end: yes" in text and (out / "perception" / "overlay.png").stat().st_size > 0
    routing = out / "routing"
    assert "strategy single-grasp" in text and "strategy pick-and-place" in text
    assert len(list((routing / "trials").glob("*.json"))) == 2 and len(list((routing / "media").glob("*.mp4"))) == 2
    assert (routing / "report.html").is_file() and (routing / "table.md").is_file()


def test_demo_steps_print_a_start_and_a_timed_end_line():
    import io

    from nailkit.commands.demo import Steps

    stream = io.StringIO()
    steps = Steps(stream=stream)
    with steps.step("routing: single-grasp trial") as done:
        done.append("failed (misaligned: slot 2 is not routed), 1/3 slots routed")
    with steps.step("tables"):
        pass
    lines = stream.getvalue().splitlines()
    assert len(lines) == 4 and lines[0].endswith("routing: single-grasp trial ...")
    assert lines[1].endswith("routing: single-grasp trial: failed (misaligned: slot 2 is not routed), 1/3 slots routed "
                             f"({lines[1].rsplit('(', 1)[1]}") and lines[1].endswith(" s)")
    assert lines[3].endswith("tables: done (0.0 s)") and all(line.startswith("[") for line in lines)


def test_a_failed_demo_trial_names_its_reason():
    from bench_trials import laid_record

    from nailkit.commands.demo import trial_outcome
    from nailkit.routing.bench import make_tasks
    from nailkit.routing.trial import trial_design

    _, ref = trial_design(None)
    task = make_tasks(ref, ["usb-6mm"], [1], ["single-grasp"], "ur10", "l515")[0]
    assert trial_outcome(laid_record(task)) == "success, 3/3 slots routed"
    failed = laid_record(task, offset_m=0.01)
    text = trial_outcome(failed)
    assert text.startswith(f"failed ({failed.failure_reason}: ") and failed.failure_detail["text"] in text
    assert text.endswith(f"{failed.slots_routed}/3 slots routed") and text != "FAILED"
