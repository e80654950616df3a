"""Settings check themselves when built (issue 23): an out-of-range value cannot exist in a settings object, built
directly or by ``dataclasses.replace``; the error names the field."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil

import pytest

import nailkit
from nailkit.checks import Validated
from nailkit.errors import DesignError
from nailkit.geometry.cad import CadSettings
from nailkit.geometry.printability import PrintLimits
from nailkit.model.recommend import RecommendSettings
from nailkit.perception.cable import CableSettings
from nailkit.planning.insert_check import CheckSettings
from nailkit.planning.settings import PickAndPlaceSettings, PlannerSettings
from nailkit.routing.executor import ExecutorSettings
from nailkit.routing.score import ScoreSettings
from nailkit.routing.settings import RoutingSettings
from nailkit.routing.trial import TrialConfig
from nailkit.routing_world.arm_control import TrackerSettings
from nailkit.routing_world.ik import IkSettings
from nailkit.routing_world.routing_scene import SceneSettings
from nailkit.routing_world.scenario import LayoutRules, Scenario, noise_models
from nailkit.sim.arm import ArmSettings
from nailkit.sim.gripper import HandSettings, PadSettings
from nailkit.sim.pickup import PickupSettings

BAD = [  # (a good instance's maker, a bad change, the parameter named)
    (PlannerSettings, {"delta_m": -0.01}, "delta_m"),
    (PickAndPlaceSettings, {"pinch_safety_factor": 0.5}, "pinch_safety_factor"),
    (ExecutorSettings, {"time_limit_s": -1.0}, "time_limit_s"),
    (TrackerSettings, {"max_tool_speed_m_s": 0.0}, "max_tool_speed_m_s"),
    (SceneSettings, {"palm_length_mm": -5.0}, "palm_length_mm"),
    (SceneSettings, {"cable_edge_mm": 20.0}, "cable_edge_mm"),
    (ScoreSettings, {"min_inside_fraction": 1.5}, "min_inside_fraction"),
    (CheckSettings, {"retries": 99}, "retries"),
    (LayoutRules, {"slot_step_scale": 0.0}, "layout.slot_step_scale"),
    (IkSettings, {"max_iterations": 0}, "max_iterations"),
    (ArmSettings, {"base_radius_m": 0.0}, "base_radius_m"),
    (PadSettings, {"pieces": 0}, "pieces"),
    (HandSettings, {"jaw_mass_kg": -1.0}, "jaw_mass_kg"),
    (PickupSettings, {"friction": 2.0}, "friction"),
    (lambda: noise_models()["l515"], {"edge_dropout": 1.5}, "noise.edge_dropout"),  # DepthNoise, no defaults
    (CableSettings, {"n_nodes": 2}, "n_nodes"),
    (RecommendSettings, {"diameter_tolerance": -0.1}, "diameter_tolerance"),
    (CadSettings, {"arc_step_deg": 20.0}, "arc_step_deg"),
    (PrintLimits, {"wall_samples": 0}, "wall_samples"),
    (RoutingSettings, {"variant": "a b"}, "variant"),
]


def _raised(build) -> DesignError:
    with pytest.raises(DesignError) as caught:
        build()
    return caught.value


IDS = [good.__name__ if isinstance(good, type) else "DepthNoise" for good, _, _ in BAD]


@pytest.mark.parametrize("good, change, parameter", BAD, ids=IDS)
def test_a_bad_value_is_refused_when_the_settings_are_built(good, change, parameter):
    values = {f.name: getattr(good(), f.name) for f in dataclasses.fields(good())}
    assert _raised(lambda: type(good())(**{**values, **change})).parameter == parameter


@pytest.mark.parametrize("good, change, parameter", BAD, ids=IDS)
def test_a_bad_value_is_refused_by_replace(good, change, parameter):
    good = good()
    assert good.validate() is good  # validate() still returns the settings
    error = _raised(lambda: dataclasses.replace(good, **change))
    assert error.parameter == parameter and str(error).startswith(f"{parameter} = ")


def test_tasks_and_scenes_check_themselves_too():
    assert _raised(lambda: TrialConfig(seed=1, strategy="teleport")).parameter == "strategy"
    assert _raised(lambda: dataclasses.replace(Scenario(seed=1), n_slots=9)).parameter == "n_slots"
    routing = RoutingSettings()
    assert _raised(lambda: dataclasses.replace(routing, scene=dataclasses.replace(routing.scene, pads="flat"))
                   ).parameter == "scene.pads"  # a check of the whole, on its parts


def test_a_nested_tables_bad_value_is_named_under_its_table():
    """Loaded from a table (a settings file), the sections' own checks name the key path."""
    cases = [({"planner": {"mu": -0.5}}, "planner.mu"), ({"executor": {"time_limit_s": -1.0}}, "executor.time_limit_s"),
             ({"executor": {"tracker": {"max_tool_speed_m_s": -0.1}}}, "executor.tracker.max_tool_speed_m_s"),
             ({"scene": {"contact": {"condim": 2}}}, "scene.contact.condim"), ({"variant": "a b"}, "variant")]
    for table, parameter in cases:
        assert _raised(lambda: RoutingSettings.from_dict(table, where="x.toml")).parameter == parameter


def _dataclasses_with_validate():
    for info in pkgutil.walk_packages(nailkit.__path__, "nailkit."):
        module = importlib.import_module(info.name)
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if cls.__module__ == info.name and dataclasses.is_dataclass(cls) and "validate" in vars(cls):
                yield cls


CONTEXT = {"Fastening": "names its errors under the gripper that holds it (the gripper checks it)",
           "PaperResult": "names its errors under its cable (the cable type checks it)"}
"""Dataclasses whose validate() needs outside context, checked by the dataclass that holds them."""


def test_every_dataclass_with_a_validate_checks_itself_when_built():
    found = {cls.__name__: cls for cls in _dataclasses_with_validate()}
    assert {"PlannerSettings", "RoutingSettings", "NailDesign", "CableType", "SlotType"} <= set(found)
    unchecked = sorted(name for name, cls in found.items() if not issubclass(cls, Validated) and name not in CONTEXT)
    assert unchecked == []
    assert set(CONTEXT) <= set(found) and not any(issubclass(found[name], Validated) for name in CONTEXT)
