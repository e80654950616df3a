"""Value types of command-line flags, and putting the given flags onto a settings dataclass.

A flag's value is checked when the command line is parsed, so a bad value is refused (one
line, exit 2) even when the run would not use that flag. Flags default to None ("not given"):
:func:`apply` replaces only the given ones on the library's settings dataclass, so each
default lives in its dataclass field alone.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Callable, Mapping
from pathlib import Path

from nailkit.checks import require_file_stem, require_poisson, require_positive
from nailkit.errors import DesignError


def _check(check: Callable[[str], object]) -> Callable[[str], object]:
    """An argparse type from ``check``; its DesignError or ValueError becomes argparse's one-line error."""

    def parse(text: str):
        try:
            return check(text)
        except DesignError as exc:
            raise argparse.ArgumentTypeError(f"{text!r}: {exc.constraint}") from None
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: not a number") from None

    parse.__name__ = check.__name__
    return parse


@_check
def number(text: str) -> float:
    """Any finite number."""
    value = float(text)
    if not math.isfinite(value):
        raise DesignError("value", text, "must be a finite number")
    return value


@_check
def positive(text: str) -> float:
    """A finite number > 0."""
    return require_positive("value", float(text))


@_check
def non_negative(text: str) -> float:
    """A finite number >= 0."""
    value = float(text)
    if not (math.isfinite(value) and value >= 0):
        raise DesignError("value", text, "must be a finite number >= 0")
    return value


def count(cap: int | None = None, cap_name: str = "") -> Callable[[str], int]:
    """An integer >= 1, at most ``cap`` (the constant ``cap_name`` of :mod:`nailkit.limits`)."""

    @_check
    def whole_number(text: str) -> int:
        value = int(text)
        if value < 1:
            raise DesignError("value", text, "must be at least 1")
        if cap is not None and value > cap:
            raise DesignError("value", text, f"must be at most {cap} ({cap_name})")
        return value

    return whole_number


@_check
def retries(text: str) -> int:
    """An integer 0..MAX_INSERT_RETRIES (``--retries``)."""
    from nailkit.limits import MAX_INSERT_RETRIES

    value = int(text)
    if not 0 <= value <= MAX_INSERT_RETRIES:
        raise DesignError("value", text, f"must be an integer in 0..{MAX_INSERT_RETRIES} (MAX_INSERT_RETRIES)")
    return value


@_check
def poisson_ratio(text: str) -> float:
    """A Poisson's ratio in [0, 0.5)."""
    return require_poisson("value", float(text))


@_check
def seed(text: str) -> int:
    """A scenario seed: an integer in [0, MAX_SEED] of :mod:`nailkit.limits`."""
    from nailkit.limits import MAX_SEED

    value = int(text)
    if not 0 <= value <= MAX_SEED:
        raise DesignError("value", text, f"must lie in 0..{MAX_SEED} (MAX_SEED)")
    return value


@_check
def facet_angle(text: str) -> float:
    """A facet angle of the collision boxes, degrees, within the cap of :mod:`nailkit.limits`."""
    from nailkit.limits import check_facet_angle

    return check_facet_angle("value", float(text))


def add_variant_flags(parser: argparse.ArgumentParser, runs: str) -> None:
    """``--retries N`` and ``--settings FILE.toml``: the routing variant that ``runs`` (help text, e.g. "every trial
    runs"), read by :func:`nailkit.routing.settings.chosen_settings` (None: not given)."""
    from nailkit.limits import MAX_INSERT_RETRIES

    parser.add_argument("--retries", type=retries, metavar="N",
                        help="verify and retry each single-grasp insert: after it the wrist camera checks the slot "
                             f"and a missed insert is tried again up to N times (0-{MAX_INSERT_RETRIES}; default: the "
                             "variant's own, 0 = the paper's open loop)")
    parser.add_argument("--settings", metavar="FILE.toml",
                        help=f"the variant{' ' + runs if runs else ''}: a routing settings TOML or a shipped variant's "
                             "name (sim/variants; default: the built-in settings, layout paper)")


def out_path(text: str) -> Path:
    """A file or folder name to write; an empty name (the current folder) is refused."""
    if not text.strip():
        raise argparse.ArgumentTypeError("empty name; give a file or folder name")
    return Path(text)


@_check
def file_stem(text: str) -> str:
    """A name that becomes a file name inside an output folder; a path, '.', '..' or an empty name is refused."""
    return require_file_stem("value", text)


def names(text: str) -> tuple[str, ...]:
    """A comma-separated list of at least one name."""
    parts = tuple(part.strip() for part in text.split(",") if part.strip())
    if not parts:
        raise argparse.ArgumentTypeError(f"{text!r}: needs at least one name")
    return parts


def apply(settings, args: argparse.Namespace, fields: Mapping[str, str]):
    """``settings`` with ``fields`` (flag dest -> dataclass field) replaced where the flag was given (lists as
    tuples)."""
    return dataclasses.replace(settings, **given(args, fields))


def given(args: argparse.Namespace, fields: Mapping[str, str]) -> dict:
    """The dataclass fields of the flags given, by ``fields`` (flag dest -> dataclass field), lists as tuples."""
    values = {field: getattr(args, dest) for dest, field in fields.items() if getattr(args, dest) is not None}
    return {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}


def default_text(value, axis: bool = False) -> str:
    """A dataclass default as help text: the values, or ``4:60:1`` for an evenly spaced ``axis``."""
    if isinstance(value, (tuple, list)):
        steps = {round(b - a, 9) for a, b in zip(value, value[1:])}
        if axis and len(value) > 2 and len(steps) == 1:
            return f"{value[0]:g}:{value[-1]:g}:{steps.pop():g}"
        return " ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)
