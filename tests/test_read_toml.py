"""read_toml parses a settled file once per process and still sees every edit."""

from __future__ import annotations

import os

import pytest

from nailkit import catalogue
from nailkit.catalogue import read_toml, shipped_dir
from nailkit.errors import InputFileError


def test_a_settled_file_gives_equal_fresh_copies():
    path = shipped_dir("sim") / "slots.toml"
    first = read_toml(path)
    first[next(iter(first))]["length_mm"] = -1.0  # a caller changing its copy
    second = read_toml(path)
    assert second == catalogue._parse_toml(path) and second[next(iter(second))]["length_mm"] != -1.0


def test_an_in_place_edit_of_the_same_size_is_seen(tmp_path):
    path = tmp_path / "a.toml"
    path.write_text("x = 1\n")
    assert read_toml(path) == {"x": 1}
    path.write_text("x = 2\n")  # same size, same inode, likely the same mtime and ctime (a coarse clock)
    assert read_toml(path) == {"x": 2}


def test_an_edit_of_a_cached_file_is_seen(tmp_path, monkeypatch):
    monkeypatch.setattr(catalogue, "SETTLED_S", 0.0)  # cache even a file just written
    path = tmp_path / "a.toml"
    path.write_text("x = 1\n")
    assert read_toml(path) == read_toml(path) == {"x": 1}
    path.write_text("x = 22\n")
    assert read_toml(path) == {"x": 22}
    (tmp_path / "b.toml").write_text("y = 3\n")
    os.replace(tmp_path / "b.toml", path)  # another file (inode) under the same name
    assert read_toml(path) == {"y": 3}
    path.write_text("x = [\n")
    with pytest.raises(InputFileError, match="malformed TOML"):
        read_toml(path)
