"""Overriding a frozen settings dataclass from a TOML/JSON table, field by field, recursively.

:func:`override` returns the dataclass with the fields a table names replaced (a partial table
changes only what it names; a sub-table overrides a nested dataclass the same way). An unknown key
is refused naming the closest known one; a value of the wrong type is refused naming the field and
the type it needs (numbers for ``float``, integers for ``int``, lists of the right length for
tuples). Range checks stay with each dataclass's own ``validate``, which a settings dataclass
(:class:`~nailkit.checks.Validated`) runs when it is built: a sub-table's out-of-range value is refused
naming it under its table (``planner.mu``). :func:`to_plain` is the inverse: the dataclass as plain
JSON-able dicts, lists, numbers and strings.
"""

from __future__ import annotations

import difflib
import math
import types
import typing
from collections.abc import Callable
from dataclasses import fields, is_dataclass, replace
from typing import Any

from nailkit.errors import DesignError, InputFileError


def override(instance: Any, table: dict, where: str, _section: str = "") -> Any:
    """``instance`` (a dataclass) with the fields named in ``table`` replaced; ``where`` prefixes the names of
    unknown keys and mistyped values, the sub-table's key path (``_section``) those of out-of-range ones."""
    if not isinstance(table, dict):
        raise DesignError(where, table, "must be a table of settings")
    hints = _hints(type(instance))
    known = [f.name for f in fields(instance)]
    changes = {}
    for key, value in table.items():
        if key not in known:
            close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else f"; known: {', '.join(sorted(known))}"
            raise InputFileError(f"{where}: unknown key {key!r}{hint}")
        current = getattr(instance, key)
        if is_dataclass(current):
            changes[key] = override(current, value, f"{where}.{key}", f"{_section}{key}.")
        else:
            changes[key] = _coerce(hints.get(key, type(current)), value, f"{where}.{key}")
    return within(_section, lambda: replace(instance, **changes))


def within(section: str, build: Callable[[], Any]) -> Any:
    """``build()``; a :class:`DesignError` it raises names its parameter under ``section`` (e.g. ``"planner."``)
    unless it already does."""
    try:
        return build()
    except DesignError as exc:
        if exc.parameter.startswith(section):
            raise
        raise DesignError(f"{section}{exc.parameter}", exc.value, exc.constraint) from None


def _hints(cls: type) -> dict:
    """The resolved field annotations of a dataclass; empty if one cannot be resolved (then the default's type)."""
    try:
        return typing.get_type_hints(cls)
    except (NameError, TypeError):
        return {}


def _coerce(hint: Any, value: Any, where: str) -> Any:
    options = _options(hint)
    for option in options:
        converted = _convert(option, value)
        if converted is not _NO:
            return converted
    raise DesignError(where, value, f"must be {' or '.join(_describe(o) for o in options if o is not type(None))}")


_NO = object()


def _options(hint: Any) -> list:
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return list(typing.get_args(hint))
    return [hint]


def _convert(option: Any, value: Any) -> Any:
    if option is type(None):
        return None if value is None else _NO  # JSON null (TOML has none: there a field keeps its default)
    if option is bool:
        return value if isinstance(value, bool) else _NO
    if option is int:
        return value if isinstance(value, int) and not isinstance(value, bool) else _NO
    if option is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
        return float(value) if ok else _NO
    if option is str:
        return value if isinstance(value, str) else _NO
    if typing.get_origin(option) is tuple:
        args = typing.get_args(option)
        if not isinstance(value, (list, tuple)):
            return _NO
        items = args[:1] * len(value) if len(args) == 2 and args[1] is Ellipsis else args
        if len(items) != len(value):
            return _NO
        converted = [_convert(a, v) for a, v in zip(items, value)]
        return _NO if any(c is _NO for c in converted) else tuple(converted)
    return _NO


def _describe(option: Any) -> str:
    if typing.get_origin(option) is tuple:
        args = typing.get_args(option)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of {_describe(args[0])}s"
        return f"a list of {len(args)} {_describe(args[0])}s"
    names = {bool: "true or false", int: "an integer", float: "a finite number", str: "a string"}
    return names.get(option, str(option))


def to_plain(instance: Any) -> Any:
    """A dataclass (or value) as JSON-able plain data: dicts of its fields, lists for tuples."""
    if is_dataclass(instance):
        return {f.name: to_plain(getattr(instance, f.name)) for f in fields(instance)}
    if isinstance(instance, (list, tuple)):
        return [to_plain(v) for v in instance]
    return instance

