"""The one exception family of nailkit.

Every error a user can cause (bad design value, unknown catalogue name, unreadable file,
failed simulation) is a :class:`NailkitError`; the CLI prints its message on one line and
exits with code 2.
"""

from __future__ import annotations

from collections.abc import Iterable


def _rebuilt(cls: type, args: tuple, state: dict) -> Exception:
    """An unpickled error: its message and attributes, without calling its own constructor (its built-in
    base's runs on the message, e.g. ImportError's ``msg``)."""
    error = Exception.__new__(cls)
    next(base for base in cls.__mro__ if base.__module__ == "builtins").__init__(error, *args)
    error.__dict__.update(state)
    return error


class NailkitError(Exception):
    """Base class of all errors nailkit raises on purpose.

    Errors pickle (they cross worker processes): the message and attributes are kept, whatever
    arguments a subclass's constructor takes.
    """

    def __reduce__(self):
        return _rebuilt, (type(self), self.args, dict(self.__dict__))


class DesignError(NailkitError, ValueError):
    """A parameter is out of range; the message names the parameter, its value and the limit."""

    def __init__(self, parameter: str, value: object, constraint: str):
        self.parameter = parameter
        self.value = value
        self.constraint = constraint
        super().__init__(f"{parameter} = {value!r}: {constraint}")


class UnknownNameError(NailkitError, KeyError):
    """A catalogue lookup of a name that does not exist; the message lists the known names."""

    def __init__(self, kind: str, name: str, known: Iterable[str]):
        self.kind = kind
        self.name = name
        self.known = sorted(known)
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(self.known)}")

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return self.args[0]


class InputFileError(NailkitError):
    """An input file is missing or malformed."""


class GeometryError(NailkitError):
    """The CAD kernel or a mesh operation failed on a part's geometry (a face without triangulation, a mesh that is not
    a closed 2-manifold)."""


class SimulationError(NailkitError):
    """A simulation diverged (NaN), warned, or could not be set up.

    ``problems`` names what went wrong (MuJoCo warnings, "non-finite state"), when known.
    """

    def __init__(self, message: str, problems: Iterable[str] = ()):
        self.problems = tuple(problems)
        super().__init__(message)


class MissingExtraError(NailkitError, ImportError):
    """An optional dependency is needed for this feature; the message names the extra."""

    def __init__(self, feature: str, package: str, extra: str):
        super().__init__(
            f"{feature} needs the optional package {package!r}: pip install 'nailkit[{extra}]'"
        )


class PerceptionError(NailkitError):
    """The cable, its fixed end or a slot is not (fully) visible, so no task configuration is returned."""

    def __init__(self, stage: str, reason: str, leaves_view_at_m: tuple[float, float, float] | None = None):
        self.stage = stage
        self.reason = reason
        self.leaves_view_at_m = leaves_view_at_m
        """Where the cable runs out of the image, when it does: the mean of its pixels at the border, cut at the
        cable's axis height above the table (world, m); None otherwise."""
        super().__init__(f"perception ({stage}): {reason}")


class PlanningError(NailkitError):
    """No plan exists for this task configuration; the message names the quantities that rule it out."""


class ExecutionError(NailkitError):
    """A plan could not be executed (unreachable pose, lost grasp, time limit); the message says where."""
