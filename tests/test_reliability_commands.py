"""Defects found by attacking the commands (issue 20, section 3): each case was a traceback, a hang, a destroyed
file, a write outside the output folder or a silently accepted value before; now one line, exit 2.

Root reads and writes through any chmod, so a refusal of the OS is made real where the file system can
(``chattr +i``, ``/proc/self/mem``) and simulated at the call otherwise.
"""

from __future__ import annotations

import json
import os
import socket
import stat
import subprocess
from pathlib import Path

import pytest
from test_planning_tasks import line_task
from test_reliability_inputs import _refused

from nailkit.cli import main


def _task(tmp_path: Path, document: dict | None = None, name: str = "task.json") -> str:
    path = tmp_path / name
    path.write_text(json.dumps(document if document is not None else line_task().to_dict()))
    return str(path)


def _plan(task: str, *flags: str) -> list[str]:
    return ["plan", "--task", task, "--cable", "usb-6mm", *flags]


# --- input files ---------------------------------------------------------------------------------------------------

def test_check_of_a_mesh_the_os_refuses_to_read_is_one_line(tmp_path, capsys, monkeypatch):
    """The regression: the STL sniffing read the bytes outside the reader's error handling."""
    (tmp_path / "mem.stl").symlink_to("/proc/self/mem")  # a regular file whose read fails (EIO at address 0)
    assert "mem.stl: cannot read: Input/output error" in _refused(capsys, "check", str(tmp_path / "mem.stl"))
    locked = tmp_path / "locked.stl"
    locked.write_text("solid x\nendsolid x\n")
    real_open = Path.open

    def refusing_open(self, *args, **kwargs):
        if self.name == "locked.stl":
            raise PermissionError(13, "Permission denied", str(self))
        return real_open(self, *args, **kwargs)

    monkeypatch.setattr(Path, "open", refusing_open)
    assert "locked.stl: cannot read: Permission denied" in _refused(capsys, "check", str(locked))


def test_a_task_file_that_is_not_utf8_is_refused(tmp_path, capsys):
    bad = tmp_path / "latin.json"
    bad.write_bytes('{"cable": "r\xe9"}'.encode("latin-1"))
    assert "--task " + str(bad) + ": not a JSON file: byte 12 is not UTF-8 text" in _refused(capsys, *_plan(str(bad)))


def test_a_fifo_as_task_file_is_refused_without_blocking(tmp_path, capsys):
    os.mkfifo(tmp_path / "f.json")  # opening it for reading would wait forever for a writer
    assert "is not a regular file, expected a JSON file" in _refused(capsys, *_plan(str(tmp_path / "f.json")))
    (tmp_path / "d.json").mkdir()
    assert "is a directory, expected a JSON file" in _refused(capsys, *_plan(str(tmp_path / "d.json")))


# --- output paths that are not regular files ------------------------------------------------------------------------

def _specials(tmp_path: Path) -> dict[str, Path]:
    """A link to the device /dev/full, a FIFO and a socket, by kind."""
    (tmp_path / "full.script").symlink_to("/dev/full")
    os.mkfifo(tmp_path / "fifo.png")
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(tmp_path / "sock.xml"))
    sock.close()  # the socket file stays
    return {
        "character device": tmp_path / "full.script",
        "FIFO": tmp_path / "fifo.png",
        "socket": tmp_path / "sock.xml",
    }


def _still_special(path: Path) -> bool:
    mode = os.stat(path).st_mode
    return stat.S_ISCHR(mode) or stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode)


@pytest.mark.parametrize("kind, argv", [
    ("character device", lambda task, p: _plan(task, "--urscript", str(p))),
    ("FIFO", lambda task, p: _plan(task, "--plot", str(p))),
    ("socket", lambda task, p: ["export-mjcf", "--design", "robotiq-2f140-default", "--stroke", "20", "--out", str(p)]),
    ("FIFO", lambda task, p: ["validate-force", "--design", "robotiq-2f140-default", "--cable-diameter", "6",
                              "--plot", str(p)]),
    ("FIFO", lambda task, p: ["perceive", "--seed", "3", "--overlay", str(p)]),
    ("FIFO", lambda task, p: ["route", "--seed", "3", "--video", str(p.with_name("fifo.gif"))]),
])
def test_an_output_file_that_is_a_device_fifo_or_socket_is_refused_and_kept(tmp_path, capsys, kind, argv):
    specials = _specials(tmp_path)
    os.mkfifo(tmp_path / "fifo.gif")
    target = specials[kind]
    err = _refused(capsys, *argv(_task(tmp_path), target))
    assert f"exists and is a {kind}, not a regular file" in err
    assert _still_special(target) and os.readlink(specials["character device"]) == "/dev/full"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


def test_a_design_export_over_a_fifo_of_the_same_name_is_refused(tmp_path, capsys):
    out = tmp_path / "set"
    out.mkdir()
    os.mkfifo(out / "jaw_a.stl")
    err = _refused(capsys, "design", "robotiq-2f140-default", "--out", str(out), "--format", "stl")
    assert "jaw_a.stl: exists and is a FIFO, not a regular file" in err
    assert stat.S_ISFIFO(os.stat(out / "jaw_a.stl").st_mode) and sorted(os.listdir(out)) == ["jaw_a.stl"]


def test_a_design_export_over_a_fifo_manifest_is_refused_without_blocking(tmp_path, capsys):
    """The earlier export's manifest is read to drop its files: a FIFO there blocked forever."""
    out = tmp_path / "set"
    out.mkdir()
    os.mkfifo(out / "manifest.json")
    err = _refused(capsys, "design", "robotiq-2f140-default", "--out", str(out), "--format", "stl")
    assert "manifest.json: exists and is a FIFO, not a regular file" in err
    assert sorted(os.listdir(out)) == ["manifest.json"]


# --- output folders the OS or their mode refuse --------------------------------------------------------------------

@pytest.fixture
def immutable(tmp_path):
    """A folder no one may write into: ``chattr +i`` as root (who ignores the mode), mode 0555 otherwise."""
    folder = tmp_path / "immutable"
    folder.mkdir()
    as_root = os.geteuid() == 0
    subprocess.run(["chattr", "+i", str(folder)], check=True) if as_root else folder.chmod(0o555)
    yield folder
    subprocess.run(["chattr", "-i", str(folder)], check=True) if as_root else folder.chmod(0o755)


@pytest.mark.parametrize("argv", [
    lambda task, d: ["sweep", "--out", str(d / "sweep")],
    lambda task, d: ["design", "robotiq-2f140-default", "--out", str(d / "set"), "--format", "stl"],
    lambda task, d: ["export-mjcf", "--design", "robotiq-2f140-default", "--stroke", "20", "--out", str(d / "s.xml")],
    lambda task, d: _plan(task, "--urscript", str(d / "p.script")),
])
def test_an_output_inside_an_immutable_folder_is_one_line(tmp_path, capsys, immutable, argv):
    err = _refused(capsys, *argv(_task(tmp_path), immutable))
    assert "cannot write: Operation not permitted" in err or "Permission denied" in err
    assert os.listdir(immutable) == []


@pytest.mark.parametrize("argv", [
    lambda task, d: ["sweep", "--out", str(d / "sweep")],
    lambda task, d: ["export-mjcf", "--design", "robotiq-2f140-default", "--stroke", "20", "--out", str(d / "s.xml")],
    lambda task, d: _plan(task, "--urscript", str(d / "p.script")),
])
def test_an_output_below_a_folder_the_os_will_not_search_is_one_line(tmp_path, capsys, monkeypatch, argv):
    """Path.exists and Path.is_dir let EACCES out (a user without x permission on a folder on the way)."""
    locked = tmp_path / "locked"
    locked.mkdir()
    real_stat = Path.stat

    def refusing_stat(self, *args, **kwargs):
        if "locked" in self.parts[:-1]:
            raise PermissionError(13, "Permission denied", str(self))
        return real_stat(self, *args, **kwargs)

    task = _task(tmp_path)
    monkeypatch.setattr(Path, "stat", refusing_stat)
    assert "cannot write: Permission denied" in _refused(capsys, *argv(task, locked))


def test_a_read_only_output_folder_is_refused_not_replaced(tmp_path, capsys):
    """The earlier in-place writes failed in a read-only folder; the whole-folder swap needs the check."""
    out = tmp_path / "ro"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    out.chmod(0o555)
    try:
        err = _refused(capsys, "design", "robotiq-2f140-default", "--out", str(out), "--format", "stl")
        assert f"{out}: is read-only (mode 0555)" in err
        assert os.listdir(out) == ["keep.txt"] and stat.S_IMODE(out.stat().st_mode) == 0o555
    finally:
        out.chmod(0o755)


# --- names that would lead out of the output folder ----------------------------------------------------------------

@pytest.mark.parametrize("name", ["../../evil", ".", "", "sub/x", ".hidden"])
def test_a_recommend_name_is_a_plain_file_stem(tmp_path, capsys, monkeypatch, name):
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    err = _refused(
        capsys, "recommend", "--gripper", "robotiq-2f140", "--cables", "usb-6mm", "--out", "r", "--name", name
    )
    assert "--name" in err and "must be a plain file stem" in err
    assert sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*")) == ["a", "a/b"]


# --- values accepted before ----------------------------------------------------------------------------------------

def test_route_out_empty_is_refused_not_the_current_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert "--out: empty name" in _refused(capsys, "route", "--seed", "3", "--out", "")
    assert "--video: empty name" in _refused(capsys, "route", "--seed", "3", "--video", " ")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [
    ["route", "--seed", "3", "--design", "robotiq-2f85-small", "--cable", "nylon-rope-24mm"],
    ["bench", "--design", "robotiq-2f85-small", "--cables", "usb-6mm,nylon-rope-24mm", "--trials", "1",
     "--workers", "1", "--out", "b"],
])
def test_a_cable_the_nails_cannot_cradle_is_refused_before_simulating(tmp_path, capsys, monkeypatch, argv):
    """Before, route simulated and recorded a planning failure (bench: a C failure)."""
    monkeypatch.chdir(tmp_path)
    err = _refused(capsys, *argv)
    assert "must be below 2*inner_radius_mm = 16 of design 'robotiq-2f85-small'" in err and "'nylon-rope-24mm'" in err
    assert list(tmp_path.iterdir()) == []


def test_force_checks_a_poisson_ratio_it_does_not_use(capsys):
    err = _refused(
        capsys, "force", "--inner-radius", "13", "--cable-diameter", "6", "--stroke", "5", "--cable-poisson", "0.7"
    )
    assert "--cable-poisson: '0.7': must lie in [0, 0.5)" in err


def test_perceive_bounds_the_seed_and_the_nodes(capsys):
    assert "--seed" in _refused(capsys, "perceive", "--seed", "99999999999999999999999")
    assert "(MAX_SEED)" in _refused(capsys, "perceive", "--seed", str(2**32))
    assert "must be at most 1000 (MAX_TASK_NODES)" in _refused(capsys, "perceive", "--seed", "3", "--nodes", "100000")


# --- plan inputs beyond the caps -----------------------------------------------------------------------------------

def _bad_tasks() -> dict[str, tuple[dict, str]]:
    good = line_task().to_dict()
    far = json.loads(json.dumps(good))
    far["slots"][1]["centre_m"][0] = 100.0
    high = json.loads(json.dumps(good))
    high["nodes"][5][2] = 2.0
    count = 100_000
    many = {**good, "nodes": [[-0.3 + 0.6 * i / count, -0.1, 0.003] for i in range(count)],
            "directions": [[1.0, 0.0, 0.0]] * count}
    return {
        "nodes at one point": ({**good, "nodes": [good["nodes"][0]] * len(good["nodes"])}, "nodes at one point"),
        "slot 100 m away": (far, "slot 2 lies 100 m from the world origin, beyond MAX_TASK_RADIUS_M = 1.3 m"),
        "node 2 m above the table": (high, "node 6 lies 2 m from the table plane, beyond MAX_TASK_HEIGHT_M"),
        "diameter 0": ({**good, "cable_diameter_m": 0.0}, "cable_diameter_m = 0 must lie in (0, 0.05]"),
        "diameter 1 m": ({**good, "cable_diameter_m": 1.0}, "cable_diameter_m = 1 must lie in (0, 0.05]"),
        "50 slots": ({**good, "slots": good["slots"] * 17},
                     "task slots = 51: the slot count exceeds the cap MAX_TASK_SLOTS"),
        "100 000 nodes": (many, "task nodes = 100000: the node count exceeds the cap MAX_TASK_NODES = 1,000"),
    }


@pytest.mark.parametrize("case", list(_bad_tasks()))
def test_a_task_beyond_the_caps_is_refused(tmp_path, capsys, case):
    document, message = _bad_tasks()[case]
    assert message in _refused(capsys, *_plan(_task(tmp_path, document)))


@pytest.mark.parametrize("value", ["99", "4", "-1"])
def test_an_adjust_round_beyond_the_planners_rounds_is_refused(tmp_path, capsys, value):
    err = _refused(capsys, *_plan(_task(tmp_path), "--adjust-round", value))
    assert "must be an integer in 0..3 (max_adjust_rounds)" in err


def test_the_plan_summary_stays_short_at_the_node_cap(tmp_path, capsys):
    assert main(_plan(_task(tmp_path, line_task(n_nodes=1000).to_dict()))) == 0
    out = capsys.readouterr().out
    assert len(out) < 2000 and len(out.splitlines()) < 20, out


# --- interrupts ----------------------------------------------------------------------------------------------------

def test_a_signal_during_the_clean_up_of_the_swap_finishes_it_first(tmp_path, monkeypatch):
    """Ctrl-C while the replaced set was deleted left a partly deleted ``.OUT.nailkit-old-*`` until the next run."""
    import signal

    from nailkit.files import staged_folder, atomic_write
    from nailkit.interrupts import Interrupted, handle_signals

    out = tmp_path / "out"
    out.mkdir()
    for i in range(5):
        (out / f"old{i}.txt").write_text("old")
    real_unlink, sent = os.unlink, []

    def unlink(path, *args, **kwargs):  # Ctrl-C as the first file of the replaced set is deleted
        real_unlink(path, *args, **kwargs)
        if not sent:
            sent.append(path)
            os.kill(os.getpid(), signal.SIGINT)

    with handle_signals(), pytest.raises(Interrupted) as caught:
        with staged_folder(out, replaces=[f"old{i}.txt" for i in range(5)]) as stage:
            atomic_write(stage / "new.txt", "new")
            monkeypatch.setattr(os, "unlink", unlink)
    assert sent and caught.value.message() == f"interrupted (SIGINT); {out} written completely"
    assert os.listdir(out) == ["new.txt"] and os.listdir(tmp_path) == ["out"]
