"""Atomic output writes and JSON-ready values."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from nailkit.errors import InputFileError
from nailkit.files import atomic_path, atomic_write, json_safe


def test_atomic_write_replaces_whole_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    atomic_write(target, "new")
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]
    assert oct(os.stat(target).st_mode & 0o777) != oct(0o600)  # ordinary permissions, not mkstemp's


def test_failed_write_keeps_the_old_file_and_cleans_up(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_missing_folder_is_a_clear_error(tmp_path):
    with pytest.raises(InputFileError, match="does not exist"):
        atomic_write(tmp_path / "nope" / "out.txt", b"x")


def test_a_folder_as_target_is_a_clear_error(tmp_path):
    with pytest.raises(InputFileError, match="is a folder"):
        atomic_write(tmp_path, b"x")


def test_unwritable_folder_is_a_clear_error(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr("tempfile.mkstemp", refuse)
    with pytest.raises(InputFileError, match="cannot write: Permission denied"):
        atomic_write(tmp_path / "out.txt", b"x")


def test_json_safe_maps_nan_and_inf_to_null_and_numpy_to_python():
    assert json_safe({"a": (1.0, math.nan), "b": np.float64(math.inf), 3: np.int64(2)}) == {
        "a": [1.0, None],
        "b": None,
        "3": 2,
    }
