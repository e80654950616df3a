"""Every scene compiles and steps for every shipped design without a MuJoCo warning.

Like mujoco_menagerie's model test: compile, step briefly, and fail on any entry of
``data.warning`` or a non-finite state. Scenes: the force-validation fixture (rigid and flex
cable), the pickup scene (nails and flat pads) and routing worlds of scenario-set entries with
the design's gripper hanging above the table.
"""

from __future__ import annotations

import mujoco
import pytest

from nailkit.geometry.design import design_names, load_design
from nailkit.sim import force_validation, pickup
from nailkit.sim.force_validation import ValidationSettings, cable_for_diameter, slack_strokes_mm
from nailkit.sim.gripper import GripperDrive, gripper_spec
from nailkit.sim.health import problems
from nailkit.sim.scenario import scenario_set
from nailkit.sim.world import build_world

STEPS = 500
"""Steps each scene is run for after compiling."""
GRIPPER_HEIGHT_M = 0.35
"""Height of the gripper above the table in the routing worlds (clear of the cable and slots)."""


def _smallest_cable(design):
    return cable_for_diameter(design.cable_diameter_range_mm[0])


def _force_fixture(design, cable_model: str):
    cable = _smallest_cable(design)
    stroke = float(slack_strokes_mm(design.inner_radius_mm, cable.diameter_mm, 1)[0])
    return force_validation._build(design, cable, stroke, ValidationSettings(cable_model=cable_model))


def _pickup_scene(design, pads: str):
    drive = GripperDrive(jaw_control="position" if pads == "nails" else "force")
    scene, _ = pickup._build_scene(design, _smallest_cable(design), pads, pickup.PickupSettings(), drive)
    return scene.model, scene.data


def _routing_world(design, set_name: str, index: int):
    def hand(spec):
        frame = spec.worldbody.add_frame(pos=[0.0, 0.0, GRIPPER_HEIGHT_M])
        spec.attach(gripper_spec(design), frame=frame, prefix="gripper/")

    world = build_world(scenario_set(set_name)[index], parts=[hand], settle_s=0.0)
    return world.model, world.data


SCENES = {
    "force-fixture-rigid": lambda d: _force_fixture(d, "rigid"),
    "force-fixture-flex": lambda d: _force_fixture(d, "flex"),
    "pickup-nails": lambda d: _pickup_scene(d, "nails"),
    "pickup-flat": lambda d: _pickup_scene(d, "flat"),
    "routing-smoke-clear": lambda d: _routing_world(d, "routing-smoke", 0),
    "routing-smoke-near": lambda d: _routing_world(d, "routing-smoke", 2),
    "routing-paper-near-thick": lambda d: _routing_world(d, "routing-paper", 3),
    "perception-quick-4-slots": lambda d: _routing_world(d, "perception-quick", 2),
}


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("design_name", design_names())
def test_scene_compiles_and_steps_without_mujoco_warnings(design_name, scene):
    model, data = SCENES[scene](load_design(design_name))
    for _ in range(STEPS):
        mujoco.mj_step(model, data)
    assert problems(model, data) == [], f"{scene} of {design_name} at t = {data.time:.4f} s"
    assert data.time > 0
