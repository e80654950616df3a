"""Value checks shared by every area: "a finite number > 0".

Each check returns the checked value or raises :class:`~nailkit.errors.DesignError` naming
the parameter, the offending value and the constraint. :class:`Validated` makes a settings
dataclass run its own checks when it is constructed.
"""

from __future__ import annotations

import math
import numbers
import re

import numpy as np

from nailkit.errors import DesignError

POSITIVE = "must be a finite number > 0"
"""The constraint text of both checks."""


class Validated:
    """Base of a (frozen) settings dataclass that checks itself when constructed, by its ``__init__`` and by
    ``dataclasses.replace`` alike, so an out-of-range value never exists in one: ``__post_init__`` runs
    ``validate()``, which raises :class:`~nailkit.errors.DesignError` naming the field and returns self.
    A subclass with its own ``__post_init__`` calls ``super().__post_init__()`` after computing its defaults."""

    def __post_init__(self) -> None:
        self.validate()

    def validate(self):
        """Raise :class:`~nailkit.errors.DesignError` naming the first out-of-range field; return self."""
        raise NotImplementedError(f"{type(self).__name__} defines no validate()")


def require_positive(name: str, value) -> float:
    """``value`` as a float; raises unless it is a real number (not a bool), finite and > 0."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise DesignError(name, value, POSITIVE)
    number = float(value)
    if not (math.isfinite(number) and number > 0):
        raise DesignError(name, value, POSITIVE)
    return number


def as_float_array(name: str, value) -> np.ndarray:
    """``value`` (scalar or array) as a float ndarray; raises if it is not numeric."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise DesignError(name, value, "must be a number") from None


def require_positive_array(name: str, value) -> np.ndarray:
    """``value`` (scalar or array) as a float ndarray; raises unless every entry is finite and > 0."""
    array = as_float_array(name, value)
    if array.size and not (array.min() > 0 and array.max() < math.inf):  # one pass each; NaN fails both
        bad = array[~(np.isfinite(array) & (array > 0))].flat[0]
        raise DesignError(name, bad.item() if isinstance(bad, np.generic) else bad, POSITIVE)
    return array


FILE_STEM = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
"""A plain file stem: letters, digits, '.', '_', '-', starting with a letter or digit (no folder, not '.' or '..')."""


def require_file_stem(name: str, value: str) -> str:
    """``value`` if it is a plain file stem (:data:`FILE_STEM`), else :class:`DesignError`: a name that becomes a file
    inside an output folder must not lead out of it."""
    if not (isinstance(value, str) and FILE_STEM.fullmatch(value)):
        raise DesignError(name, value, "must be a plain file stem (letters, digits, '.', '_', '-', starting with a "
                                       "letter or digit; no folder)")
    return value


def require_poisson(name: str, value) -> float:
    """``value`` if it is a Poisson's ratio of an isotropic solid in [0, 0.5) (0.5 is incompressible, where the
    squeeze model divides by zero), else :class:`DesignError`."""
    if not (isinstance(value, numbers.Real) and 0 <= value < 0.5):
        raise DesignError(name, value, "must lie in [0, 0.5)")
    return float(value)
