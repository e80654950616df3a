"""Reading input files: regular files only, every failure one :class:`~nailkit.errors.InputFileError`.

A FIFO or a device would block or never end, a folder is not a file, and an OS refusal
(permission denied, an I/O error, a symlink loop) or text that is not UTF-8 is named in one
line instead of a traceback. Every reader of a user's file (TOML, task JSON, mesh) goes
through :func:`check_input_file`.
"""

from __future__ import annotations

import stat
from pathlib import Path

from nailkit.errors import InputFileError


def check_input_file(path: str | Path, expected: str, label: str | None = None) -> Path:
    """``path`` as a Path if it names a regular file (links followed); else :class:`InputFileError`.

    ``expected`` says what the file should be ("a TOML file"); ``label`` starts the message
    (default the path, e.g. ``--task t.json`` to name the flag).
    """
    path = Path(path)
    label = str(path) if label is None else label
    try:
        mode = path.stat().st_mode  # follows links; a loop or a missing target raises here
    except FileNotFoundError:
        raise InputFileError(f"{label}: file not found") from None
    except OSError as exc:  # permission denied, a symlink loop, a parent that is a file
        raise InputFileError(f"{label}: cannot read: {exc.strerror or exc}") from None
    if stat.S_ISDIR(mode):
        raise InputFileError(f"{label}: is a directory, expected {expected}")
    if not stat.S_ISREG(mode):  # a FIFO or device would block or never end
        raise InputFileError(f"{label}: is not a regular file, expected {expected}")
    return path


def read_input_bytes(path: str | Path, expected: str, label: str | None = None) -> bytes:
    """The bytes of a regular file (see :func:`check_input_file`); a read failure is :class:`InputFileError`."""
    path = check_input_file(path, expected, label)
    try:
        with path.open("rb") as handle:
            return handle.read()
    except OSError as exc:  # permission denied, an I/O error
        raise InputFileError(f"{str(path) if label is None else label}: cannot read: {exc.strerror or exc}") from None


def read_input_text(path: str | Path, expected: str, label: str | None = None) -> str:
    """The UTF-8 text of a regular file; bytes that are not UTF-8 raise :class:`InputFileError` naming the first."""
    data = read_input_bytes(path, expected, label)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError(
            f"{path if label is None else label}: not {expected}: byte {exc.start} is not UTF-8 text"
        ) from None
