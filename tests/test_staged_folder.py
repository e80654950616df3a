"""nailkit.files.staged_folder: a set of files takes its folder's place whole or not at all."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from nailkit.errors import InputFileError
from nailkit.files import BACKUP_TAG, STAGE_TAG, atomic_write, staged_folder
from nailkit.interrupts import Interrupted, handle_signals


def _tree(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir()}


def _hidden(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_new_folder_appears_complete_with_ordinary_permissions(tmp_path):
    out = tmp_path / "a" / "b"
    with staged_folder(out) as stage:
        atomic_write(stage / "x.txt", "1")
        atomic_write(stage / "y.txt", "2")
        assert not out.exists()
    assert _tree(out) == {"x.txt": b"1", "y.txt": b"2"}
    assert os.stat(out).st_mode & 0o777 != 0o700  # not mkdtemp's
    assert _hidden(tmp_path / "a") == []


def test_existing_folder_gets_new_files_keeps_others_and_drops_replaced_ones(tmp_path):
    out = tmp_path / "out"
    (out / "sub").mkdir(parents=True)
    (out / "x.txt").write_text("old")
    (out / "other.txt").write_text("mine")
    (out / "stale.txt").write_text("from the earlier set")
    (out / "sub" / "deep.txt").write_text("kept")
    with staged_folder(out, replaces={"stale.txt"}) as stage:
        atomic_write(stage / "x.txt", "new")
    assert sorted(p.name for p in out.iterdir()) == ["other.txt", "sub", "x.txt"]
    assert (out / "x.txt").read_text() == "new" and (out / "other.txt").read_text() == "mine"
    assert (out / "sub" / "deep.txt").read_text() == "kept"
    assert _hidden(tmp_path) == []


def test_failure_in_the_block_leaves_everything_as_it_was(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "x.txt").write_text("old")
    with pytest.raises(RuntimeError):
        with staged_folder(out) as stage:
            atomic_write(stage / "x.txt", "new")
            raise RuntimeError("late")
    assert _tree(out) == {"x.txt": b"old"}
    with pytest.raises(RuntimeError):
        with staged_folder(tmp_path / "n" / "m") as stage:
            atomic_write(stage / "x.txt", "new")
            raise RuntimeError("late")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_failed_swap_puts_the_old_folder_back(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    for name in ("a", "b"):
        (out / name).write_text(f"old {name}")
    real_rename, calls = os.rename, []

    def rename(src, dst):
        calls.append(dst)
        if len(calls) == 2:  # old -> backup done, new -> target fails
            raise OSError(28, "No space left on device")
        return real_rename(src, dst)

    with pytest.raises(InputFileError, match="cannot write: No space left"):
        with staged_folder(out) as stage:
            for name in ("a", "b"):
                atomic_write(stage / name, f"new {name}")
            monkeypatch.setattr(os, "rename", rename)
    monkeypatch.undo()
    assert _tree(out) == {"a": b"old a", "b": b"old b"}
    assert _hidden(tmp_path) == []


def test_bad_targets_are_clear_errors(tmp_path):
    (tmp_path / "file").write_text("keep")
    with pytest.raises(InputFileError, match="not a folder"):
        with staged_folder(tmp_path / "file"):
            pass
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "x.txt").mkdir()
    with pytest.raises(InputFileError, match="is a folder"):
        with staged_folder(tmp_path / "d") as stage:
            atomic_write(stage / "x.txt", "new")
    assert [p.name for p in (tmp_path / "d").iterdir()] == ["x.txt"]
    for where in ("", ".", str(tmp_path.parent)):  # the tests run in tmp_path
        with pytest.raises(InputFileError, match="empty name|current folder"):
            with staged_folder(where):
                pass
    assert _hidden(tmp_path) == []


def test_a_link_to_a_folder_stays_a_link(tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to("real")
    with staged_folder(tmp_path / "link") as stage:
        atomic_write(stage / "x.txt", "new")
    assert (tmp_path / "link").is_symlink() and (tmp_path / "real" / "x.txt").read_text() == "new"


def test_leftovers_of_a_killed_run_are_put_back_or_removed(tmp_path):
    dead, alive = _dead_pid(), os.getpid()
    out = tmp_path / "out"
    backup = tmp_path / f".out{BACKUP_TAG}{dead}-abc"
    backup.mkdir()
    (backup / "x.txt").write_text("old complete set")  # killed between the two renames of a swap
    (tmp_path / f".out{STAGE_TAG}{dead}-def").mkdir()
    (tmp_path / f".out{STAGE_TAG}{alive}-ghi").mkdir()  # a live run's staging folder is not touched
    with pytest.raises(RuntimeError):
        with staged_folder(out):
            raise RuntimeError("stop before the commit")
    assert _tree(out) == {"x.txt": b"old complete set"}
    assert _hidden(tmp_path) == [f".out{STAGE_TAG}{alive}-ghi"]
    (tmp_path / f".out{BACKUP_TAG}{dead}-jkl").mkdir()  # killed after the swap, before deleting the backup
    with staged_folder(out) as stage:
        atomic_write(stage / "x.txt", "new")
    assert _tree(out) == {"x.txt": b"new"}
    assert _hidden(tmp_path) == [f".out{STAGE_TAG}{alive}-ghi"]


def test_a_signal_before_the_commit_leaves_the_old_set_and_says_so(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "x.txt").write_text("old")
    with handle_signals(), pytest.raises(Interrupted) as caught:
        with staged_folder(out) as stage:
            atomic_write(stage / "x.txt", "new")
            os.kill(os.getpid(), signal.SIGTERM)
            signal.sigtimedwait([], 0)  # a bytecode boundary for the handler
    assert caught.value.exit_code == 143
    assert caught.value.message() == f"interrupted (SIGTERM); {out} left as it was"
    assert _tree(out) == {"x.txt": b"old"} and _hidden(tmp_path) == []


def test_a_signal_during_the_swap_waits_for_it_and_says_the_set_was_written(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    (out / "x.txt").write_text("old")
    real_rename = os.rename

    def rename(src, dst):  # Ctrl-C between the two renames of the swap
        real_rename(src, dst)
        if str(dst).count(BACKUP_TAG):
            os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(os, "rename", rename)
    with handle_signals(), pytest.raises(Interrupted) as caught:
        with staged_folder(out) as stage:
            atomic_write(stage / "x.txt", "new")
    assert caught.value.exit_code == 130
    assert caught.value.message() == f"interrupted (SIGINT); {out} written completely"
    assert _tree(out) == {"x.txt": b"new"} and _hidden(tmp_path) == []


def test_an_interrupt_inside_a_weakref_callback_still_stops_the_run():
    """A signal handled while a weakref callback runs would be printed as "Exception ignored" and lost."""
    import gc
    import weakref

    class Thing:
        pass

    with pytest.raises(Interrupted) as caught:
        with handle_signals():
            thing = Thing()
            weakref.finalize(thing, signal.raise_signal, signal.SIGTERM)  # the signal lands inside the callback
            del thing
            gc.collect()
            for _ in range(200):  # ordinary lines after the callback: the interrupt surfaces here
                time.sleep(0.005)
    assert caught.value.signum == signal.SIGTERM
