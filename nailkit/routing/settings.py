"""A routing variant as configuration: every knob a trial's layout, planner, executor, scene and scorer take.

:class:`RoutingSettings` nests the modules' own settings dataclasses (their fields and defaults
stay where they are defined) and names the declared layout (``[layout.NAME]`` of
``sim/scenarios.toml``). It is JSON-able (:meth:`RoutingSettings.to_dict`, written whole into every
trial record) and loads from a TOML file (:func:`load_routing_settings`, ``nailkit route/bench
--settings FILE.toml``) whose tables override only what they name::

    variant = "paper-mu02"        # the variant's name (default: the file's stem)
    layout = "paper"              # a [layout.NAME] of sim/scenarios.toml
    [planner]                     # nailkit.planning.settings.PlannerSettings (single grasp)
    [pick_and_place]              # nailkit.planning.settings.PickAndPlaceSettings (the baseline)
    [executor]                    # nailkit.routing.executor.ExecutorSettings
    [executor.tracker]            #   its nailkit.routing_world.arm_control.TrackerSettings
    [scene]                       # nailkit.routing_world.routing_scene.SceneSettings (not pads / robot: the
    [scene.placement]             #   strategy and --robot set those), its BasePlacement
    [scene.contact]               #   and the hand's ContactSettings
    [score]                       # nailkit.routing.score.ScoreSettings
    [check]                       # nailkit.planning.insert_check.CheckSettings (verify and retry, off by default)

Unknown keys are refused naming the closest known one, values of the wrong type naming the field,
and each dataclass's own range checks run. Shipped variants live in ``sim/variants/*.toml``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path

from nailkit.catalogue import read_toml, shipped_dir
from nailkit.checks import Validated
from nailkit.errors import DesignError, InputFileError
from nailkit.overrides import override, to_plain, within
from nailkit.planning.insert_check import CheckSettings
from nailkit.planning.settings import PickAndPlaceSettings, PlannerSettings
from nailkit.routing.executor import ExecutorSettings
from nailkit.routing.score import ScoreSettings
from nailkit.routing_world.routing_scene import SceneSettings
from nailkit.routing_world.scenario import DEFAULT_LAYOUT, DeclaredLayout, declared_layout

DEFAULT_VARIANT = "default"
VARIANTS_FOLDER = "variants"
"""Shipped variant files: ``sim/variants/NAME.toml``."""
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")


@dataclass(frozen=True)
class RoutingSettings(Validated):
    """Everything a routing variant changes (see the module docstring); the defaults are the modules' own."""

    variant: str = DEFAULT_VARIANT
    """The variant's name, as the run's outputs show it (letters, digits, '.', '_', '-')."""
    layout: str = DEFAULT_LAYOUT
    """A declared layout of ``sim/scenarios.toml`` (``paper``, ``wide-turns``, ``anchor-30``, ...)."""
    planner: PlannerSettings = field(default_factory=PlannerSettings)
    """The single-grasp planner's settings."""
    pick_and_place: PickAndPlaceSettings = field(default_factory=PickAndPlaceSettings)
    """The pick-and-place baseline planner's settings (its own copy of the inherited fields)."""
    executor: ExecutorSettings = field(default_factory=ExecutorSettings)
    """The executor's time limits and thresholds, and the arm tracker's."""
    scene: SceneSettings = field(default_factory=SceneSettings)
    """How the robot and hand are put into the world (its ``pads`` and ``robot`` come from the trial)."""
    score: ScoreSettings = field(default_factory=ScoreSettings)
    """The scorer's thresholds."""
    check: CheckSettings = field(default_factory=CheckSettings)
    """The single-grasp inserts' wrist-camera check and retries (beyond the paper; ``retries`` 0: off)."""

    def validate(self) -> "RoutingSettings":
        """The sections check themselves when built; here the variant's name, its layout and the scene fields
        the trial sets."""
        if not (isinstance(self.variant, str) and _NAME.match(self.variant)):
            raise DesignError("variant", self.variant, "must be letters, digits, '.', '_' or '-'")
        self.declared_layout()
        defaults = SceneSettings()
        for name, source in (("pads", "the strategy"), ("robot", "the trial's robot (--robot)")):
            if getattr(self.scene, name) != getattr(defaults, name):
                raise DesignError(f"scene.{name}", getattr(self.scene, name),
                                  f"is set by {source}, not by the settings")
        return self

    def declared_layout(self) -> DeclaredLayout:
        """The ``[layout.NAME]`` this variant's scenes are sampled under."""
        return declared_layout(self.layout)

    def to_dict(self) -> dict:
        """Plain JSON-able data (tuples as lists), every field."""
        return to_plain(self)

    @classmethod
    def from_dict(cls, data: dict, where: str = "settings") -> "RoutingSettings":
        """The defaults overridden by ``data`` (a partial dict changes only what it names), validated."""
        return override(cls(), data, where)


def load_routing_settings(path: str | Path) -> RoutingSettings:
    """The settings of a TOML file (or a shipped variant's name); ``variant`` defaults to the file's stem."""
    path = Path(path)
    if path.suffix != ".toml" and not path.is_file():  # a variant's name (may hold a '.'; a folder does not hide it)
        path = shipped_dir("sim") / VARIANTS_FOLDER / f"{path.name}.toml"
        if not path.is_file():
            raise InputFileError(f"--settings {path.stem}: no such file and no shipped variant of that name "
                                 f"(known: {', '.join(variant_names())})")
    if not path.is_file():
        raise InputFileError(f"--settings {path}: no such file")
    data = dict(read_toml(path))
    data.setdefault("variant", path.stem)
    return RoutingSettings.from_dict(data, where=str(path))


def chosen_settings(path: str | Path | None = None, retries: int | None = None) -> RoutingSettings:
    """The settings a command runs: the TOML file or shipped variant ``path`` (None: the defaults), with ``retries``
    (``--retries``; None: the variant's own) as its inserts' check retries; a count that changes the variant
    renames it ``NAME.retries-N``, so its records and tables do not pass for the variant's own."""
    settings = RoutingSettings() if path is None else load_routing_settings(path)
    if retries is None or retries == settings.check.retries:
        return settings
    check = within("check.", lambda: replace(settings.check, retries=retries))
    return replace(settings, variant=f"{settings.variant}.retries-{retries}", check=check)


def variant_names() -> list[str]:
    """The shipped variants (``sim/variants/*.toml``), by name."""
    return sorted(p.stem for p in (shipped_dir("sim") / VARIANTS_FOLDER).glob("*.toml"))
