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
