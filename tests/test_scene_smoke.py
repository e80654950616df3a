"""Every scene compiles and steps for every shipped design without a MuJoCo warning.

Like mujoco_menagerie's model test: compile, step briefly, and fail on any entry of
``data.warning`` or a non-finite state. Scenes: the force-validation fixture (rigid and flex
cable), the pickup scene (nails and flat pads) and routing worlds of scenario-set entries with
the arm at its home pose carrying the design's hand.
"""

from __future__ import annotations

import mujoco
import pytest

from nailkit.geometry.design import design_names, load_design
from nailkit.sim import force_validation, pickup
from nailkit.sim.force_validation import ValidationSettings, cable_for_diameter, slack_strokes_mm
from nailkit.sim.arm import ARM_PREFIX, add_arm, flange_frame
from nailkit.sim.gripper import HandSettings, hand_spec
from nailkit.sim.health import problems
from nailkit.routing_world.ik import ArmKinematics, home_pose
from nailkit.routing_world.scenario import scenario_set
from nailkit.routing_world.world import build_world

STEPS = 500
"""Steps each scene is run for after compiling."""


def _smallest_cable(design):
    return cable_for_diameter(design.cable_diameter_range_mm[0])


def _force_fixture(design, cable_model: str):
    cable = _smallest_cable(design)
    stroke = float(slack_strokes_mm(design.inner_radius_mm, cable.diameter_mm, 1)[0])
    return force_validation._build(design, cable, stroke, ValidationSettings(cable_model=cable_model))


def _pickup_scene(design, pads: str):
    hand = HandSettings(jaw_control="position" if pads == "nails" else "force")
    scene = pickup._build_scene(design, _smallest_cable(design), pads, pickup.PickupSettings(), hand)
    return scene.model, scene.data


def _routing_world(design, set_name: str, index: int):
    """The routing rig: the world of a scenario-set entry, the arm at home (TCP 0.3 m above the table) with the hand."""
    def arm_and_hand(spec):
        add_arm(spec, q_home=home_pose(ArmKinematics()))
        spec.attach(hand_spec(design), frame=flange_frame(spec), prefix="hand/")

    world = build_world(scenario_set(set_name)[index], parts=[arm_and_hand], settle_s=0.0)
    mujoco.mj_resetDataKeyframe(world.model, world.data, world.model.key(ARM_PREFIX + "home").id)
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

SLOW = {"routing-paper-near-thick", "perception-quick-4-slots"}
"""Scenes that only widen the coverage (more slots, thicker cables): full runs only."""


@pytest.mark.parametrize("scene", [pytest.param(s, marks=pytest.mark.slow) if s in SLOW else s for s in SCENES])
@pytest.mark.parametrize("design_name", design_names())
def test_scene_compiles_and_steps_without_mujoco_warnings(design_name, scene):
    model, data = SCENES[scene](load_design(design_name))
    for _ in range(STEPS):
        mujoco.mj_step(model, data)
    assert problems(model, data) == [], f"{scene} of {design_name} at t = {data.time:.4f} s"
    assert data.time > 0
