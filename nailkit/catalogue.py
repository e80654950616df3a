"""Shipped data (designs, gripper profiles, materials, cables, slots, scenarios) and TOML reading.

Catalogues are TOML files a user can copy and edit. In a source checkout or editable install
they live in the repository's top-level ``designs/`` and ``sim/`` folders; a wheel carries
copies under ``nailkit/_shipped/``. :func:`shipped_dir` finds whichever exists.
"""

from __future__ import annotations

import difflib
import functools
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from nailkit.errors import DesignError, InputFileError, UnknownNameError

T = TypeVar("T")

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

_PACKAGE_DIR = Path(__file__).resolve().parent


def shipped_dir(name: str) -> Path:
    """The shipped data folder ``name`` ("designs" or "sim"); raises if it is missing."""
    for candidate in (_PACKAGE_DIR / "_shipped" / name, _PACKAGE_DIR.parent / name):
        if candidate.is_dir():
            return candidate
    raise InputFileError(f"shipped data folder {name!r} not found next to the nailkit package")


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file; a missing, unreadable or malformed file raises :class:`InputFileError`."""
    from nailkit.input_files import read_input_text

    text = read_input_text(path, "a TOML file")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputFileError(f"{path}: malformed TOML: {exc}") from None


def check_keys(where: str, table: dict[str, Any], known: dict[str, Any]) -> None:
    """Refuse keys of ``table`` that ``known`` lacks, recursively (a nested dict lists a sub-table's keys).

    The error names the key and suggests the closest known one, so a typo is not silently ignored.
    """
    for key, value in table.items():
        if key not in known:
            spelled = {k: k for k in known} | {  # a key of a sub-table, e.g. one put above its [table]
                k: f"[{t}] {k}" for t, sub in known.items() if isinstance(sub, dict) for k in sub if k not in known}
            close = difflib.get_close_matches(key, list(spelled), n=1, cutoff=0.6)
            hint = f"; did you mean {spelled[close[0]]!r}?" if close else f"; known: {', '.join(sorted(known))}"
            raise InputFileError(f"{where}: unknown key {key!r}{hint}")
        if isinstance(known[key], dict) and isinstance(value, dict):
            check_keys(f"{where} [{key}]", value, known[key])


def catalogue_names(folder: str, subfolder: str = "") -> list[str]:
    """Names (file stems) of the TOML entries in a shipped folder, sorted."""
    directory = shipped_dir(folder) / subfolder
    return sorted(p.stem for p in directory.glob("*.toml"))


def catalogue_entry_path(kind: str, folder: str, subfolder: str, name: str) -> Path:
    """Path of the shipped TOML entry ``name``; unknown names list the known ones."""
    path = shipped_dir(folder) / subfolder / f"{name}.toml"
    if not path.is_file():
        raise UnknownNameError(kind, name, catalogue_names(folder, subfolder))
    return path


def table_catalogue(kind: str, path: Path) -> dict[str, dict[str, Any]]:
    """A catalogue stored as one TOML file of named tables (e.g. ``[PETG]``, ``[usb-4mm]``)."""
    data = read_toml(path)
    if not data or not all(isinstance(v, dict) for v in data.values()):
        raise InputFileError(f"{path}: expected one table per {kind}")
    return data


def shipped_once(build: Callable[..., dict[str, T]]) -> Callable[..., dict[str, T]]:
    """Wrap a catalogue reader ``build(path=None) -> {name: frozen entry}`` so that the shipped file (``path`` None:
    package data, unchanged while the process runs) is parsed once per process; every call returns a fresh dict. A
    user's file (a path) is read every time."""
    shipped = functools.cache(lambda: build(None))

    @functools.wraps(build)
    def catalogue(path: str | Path | None = None) -> dict[str, T]:
        return build(path) if path is not None else dict(shipped())

    return catalogue


def build_entries(
    kind: str, path: Path, rows: dict[str, Any], build: Callable[[str, dict[str, Any]], T]
) -> dict[str, T]:
    """``{name: build(name, row)}`` over the tables of a catalogue file.

    A missing or malformed field becomes an :class:`InputFileError` naming the file, the
    entry and the field; a :class:`DesignError` from validation passes through unchanged.
    """
    entries: dict[str, T] = {}
    for name, row in rows.items():
        try:
            entries[name] = build(name, row)
        except DesignError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise InputFileError(f"{path}: {kind} {name!r}: missing or malformed field {exc}") from None
    return entries


def lookup(kind: str, catalogue: dict[str, Any], name: str) -> Any:
    """``catalogue[name]``, or an :class:`UnknownNameError` listing the known names."""
    try:
        return catalogue[name]
    except KeyError:
        raise UnknownNameError(kind, name, catalogue) from None
