"""Bad, hostile or careless command lines: each is one line on stderr, exit 2, no traceback.

Every case here was a traceback, a silently accepted input or unbounded work before; the
test names say what is refused.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import pytest

import nailkit
from nailkit.cli import main
from nailkit.geometry.design import shipped_design_path

DEFAULT_TOML = shipped_design_path("robotiq-2f140-default")


def _refused(capsys, *argv: str) -> str:
    """Run ``nailkit argv`` in-process; assert exit 2 with one line and no traceback; return the line."""
    try:
        code = main(list(argv))
    except SystemExit as exit_:  # argparse refuses a flag by exiting
        code = exit_.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    return err


def _force(design: Path | str) -> list[str]:
    return ["force", "--design", str(design), "--cable-diameter", "6", "--stroke", "10"]


@pytest.mark.parametrize("content", [b"\x8d\x01\xfe" + os.urandom(200), 'gripper = "r\xe9"\n'.encode("latin-1")])
def test_a_design_toml_that_is_not_utf8_is_refused(tmp_path, capsys, content):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(content)
    assert "is not UTF-8 text" in _refused(capsys, *_force(bad))


def test_an_unreadable_design_file_is_refused(tmp_path, capsys, monkeypatch):
    """Root reads a chmod 000 file anyway, so the refusal of the OS is simulated at Path.open."""
    locked = tmp_path / "locked.toml"
    locked.write_bytes(DEFAULT_TOML.read_bytes())
    real_open = Path.open

    def refusing_open(self, *args, **kwargs):
        if self.name == "locked.toml":
            raise PermissionError(13, "Permission denied", str(self))
        return real_open(self, *args, **kwargs)

    monkeypatch.setattr(Path, "open", refusing_open)
    assert "locked.toml: cannot read: Permission denied" in _refused(capsys, *_force(locked))


def test_a_fifo_or_a_folder_as_design_file_is_refused_without_blocking(tmp_path, capsys):
    os.mkfifo(tmp_path / "fifo.toml")  # opening it for reading would wait forever for a writer
    assert "is not a regular file" in _refused(capsys, *_force(tmp_path / "fifo.toml"))
    (tmp_path / "folder.toml").mkdir()
    assert "is a directory" in _refused(capsys, *_force(tmp_path / "folder.toml"))


def test_a_symlink_loop_as_design_file_is_refused(tmp_path, capsys):
    (tmp_path / "a.toml").symlink_to(tmp_path / "b.toml")
    (tmp_path / "b.toml").symlink_to(tmp_path / "a.toml")
    assert "Too many levels of symbolic links" in _refused(capsys, *_force(tmp_path / "a.toml"))


def test_a_bad_mujoco_gl_is_one_line():
    env = dict(os.environ, MUJOCO_GL="bogus", PYTHONPATH=str(Path(nailkit.__file__).resolve().parents[1]))
    result = subprocess.run([sys.executable, "-m", "nailkit", "perceive", "--seed", "3"], env=env,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert "MUJOCO_GL: bogus" in result.stderr


def test_an_unknown_design_key_is_refused_with_the_close_known_key(tmp_path, capsys):
    typo = tmp_path / "typo.toml"
    typo.write_text(DEFAULT_TOML.read_text().replace("[nail]\n", "[nail]\ninner_radus_mm = 14\n"))
    err = _refused(capsys, *_force(typo))
    assert "unknown key 'inner_radus_mm'; did you mean 'inner_radius_mm'?" in err
    top = tmp_path / "top.toml"  # the key put above its table
    top.write_text("inner_radus_mm = 14\n" + DEFAULT_TOML.read_text())
    assert "did you mean '[nail] inner_radius_mm'?" in _refused(capsys, *_force(top))


def test_a_bad_value_of_a_flag_the_run_does_not_use_is_refused(capsys):
    err = _refused(
        capsys, "force", "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "10", "--lifted-length", "-300"
    )
    assert "--lifted-length: '-300': must be a finite number > 0" in err
    assert "--cable-poisson" in _refused(
        capsys, "force", "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "10", "--cable-poisson", "nan"
    )


@pytest.mark.parametrize("argv", [
    ["design", "robotiq-2f140-default", "--out", ""],
    ["sweep", "--out", ""],
    ["demo", "--out", " "],
    ["export-mjcf", "--design", "robotiq-2f140-default", "--stroke", "20", "--out", ""],
    ["validate-force", "--design", "robotiq-2f140-default", "--cable-diameter", "6", "--plot", ""],
])
def test_an_empty_output_name_is_refused_not_the_current_folder(tmp_path, capsys, argv):
    assert f"{argv[-2]}: empty name" in _refused(capsys, *argv)
    assert list(tmp_path.iterdir()) == []


def test_an_empty_cable_list_is_refused(capsys):
    assert "--cables: '': needs at least one name" in _refused(capsys, "sweep", "--cables", "")
    assert "needs at least one name" in _refused(capsys, "sweep", "--cables", " , ")


def test_check_names_the_problem_of_a_corrupt_stl_and_of_a_folder(tmp_path, capsys):
    (tmp_path / "noise.stl").write_bytes(os.urandom(500))
    err = _refused(capsys, "check", str(tmp_path / "noise.stl"))
    assert "not a readable STL file" in err and "charset" not in err and "triangles" in err
    (tmp_path / "cut.stl").write_text("solid x\nfacet normal 0 0 1\n outer loop\n vertex 0 0 0\n")
    assert "ASCII STL cut short" in _refused(capsys, "check", str(tmp_path / "cut.stl"))
    (tmp_path / "parts.stl").mkdir()
    assert "is a directory" in _refused(capsys, "check", str(tmp_path / "parts.stl"))


def test_a_facet_angle_below_the_cap_is_refused_up_front(capsys):
    err = _refused(capsys, "export-mjcf", "--design", "robotiq-2f140-default", "--stroke", "20", "--out", "s.xml",
                   "--facet-angle", "1e-6")
    assert "MIN_FACET_ANGLE_DEG" in err and not Path("s.xml").exists()
    from nailkit.errors import DesignError
    from nailkit.geometry.collision import collision_boxes
    from nailkit.geometry.design import default_design
    from nailkit.geometry.profile import Profile

    with pytest.raises(DesignError, match="MIN_FACET_ANGLE_DEG"):  # the library refuses it too
        design = default_design()
        collision_boxes(Profile.from_design(design), design.width_mm, 1e-6, design.mount_thickness_mm)


def test_a_sweep_grid_beyond_the_cap_is_refused_up_front(capsys):
    assert "MAX_SWEEP_GRID_ROWS" in _refused(capsys, "sweep", "--inner-radius", "4:60:0.0001", "--out", "sweep")
    assert "MAX_SWEEP_GRID_ROWS" in _refused(capsys, "sweep", "--inner-radius", "4:60:1e-12", "--out", "sweep")
    assert "MAX_SWEEP_GRID_ROWS" in _refused(capsys, "sweep", "--stroke-step", "1e-6", "--out", "sweep")
    assert not Path("sweep").exists()


def test_validation_strokes_beyond_the_cap_are_refused_up_front(capsys):
    err = _refused(capsys, "validate-force", "--design", "robotiq-2f140-default", "--cable-diameter", "6",
                   "--strokes", "1000000")
    assert "must be at most 200 (MAX_VALIDATION_STROKES)" in err


@pytest.mark.parametrize(
    "command, required, settings, table",
    [
        ("pickup", ["--design", "d", "--cable", "c"], "nailkit.sim.pickup:PickupSettings", "SETTINGS"),
        (
            "validate-force",
            ["--design", "d", "--cable-diameter", "6"],
            "nailkit.sim.force_validation:ValidationSettings",
            "SETTINGS",
        ),
        ("perceive", ["--seed", "1"], "nailkit.routing_world.scenario:Scenario", "SCENARIO"),
    ],
)
def test_flags_not_given_leave_the_dataclass_defaults(command, required, settings, table):
    import importlib

    module = importlib.import_module("nailkit.commands." + command.replace("-", "_"))
    parser = argparse.ArgumentParser()
    module.add_arguments(parser)
    args = parser.parse_args(required)
    fields = getattr(module, table)
    assert all(getattr(args, dest) is None for dest in fields)  # no copy of a default in the command
    module_name, cls = settings.split(":")
    from nailkit.flags import apply

    dataclass = getattr(importlib.import_module(module_name), cls)
    base = dataclass(seed=1) if cls == "Scenario" else dataclass()
    assert apply(base, args, fields) == base
    given = parser.parse_args([*required, f"--{next(iter(fields)).replace('_', '-')}",
                               {"pickup": "rigid", "validate-force": "flex", "perceive": "usb-4mm"}[command]])
    assert apply(base, given, fields) != base


def test_sweep_flags_not_given_give_the_sweep_config_defaults():
    from nailkit.cables import cable_catalogue
    from nailkit.commands import sweep
    from nailkit.geometry.design import default_design
    from nailkit.model.study import SweepConfig, design_cables

    parser = argparse.ArgumentParser()
    sweep.add_arguments(parser)
    design = default_design()
    expected = SweepConfig(design=design, cables=design_cables(design, cable_catalogue().values()))
    assert sweep._config(parser.parse_args([])) == expected
    assert sweep._config(parser.parse_args(["--mu", "0.4", "--lifted-length", "250"])) == \
        SweepConfig(design=design, cables=expected.cables, mus=(0.4,), lifted_length_mm=250.0)
