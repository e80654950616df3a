"""Routing world: slot catalogue and builder, seeded scenarios, settled world, L515-like camera."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy import ndimage

from nailkit.errors import DesignError, InputFileError, SimulationError, UnknownNameError
from nailkit.camera_model import CameraModel, Intrinsics
from nailkit.polyline import polyline_length, project_on_polyline, routing_directions
from nailkit.cables import cable_catalogue
from nailkit.sim.camera import (
    CameraPose,
    DepthNoise,
    RgbdFrame,
    RgbdRenderer,
    add_camera,
    apply_noise,
    camera_in_world,
    l515_intrinsics,
    observation_camera,
)
from nailkit.routing_world.scenario import (
    SELF_ARC_FACTOR,
    LayoutRules,
    Scenario,
    Workspace,
    collision_circle_m,
    noise_models,
    scenario_set,
    scenario_sets,
    slot_gap_m,
)
from nailkit.sim.scene import add_table, new_spec
from nailkit.sim.slots import add_slot, slot_boxes_m
from nailkit.slots import FIT_CLEARANCE_MM, load_slot, slot_catalogue
from nailkit.routing_world.world import build_world, cable_vertices
from nailkit.units import mm_to_m


# --- slot catalogue and builder ---------------------------------------------------------

def test_every_catalogue_cable_fits_a_slot():
    slots = slot_catalogue().values()
    for cable in cable_catalogue().values():
        assert any(s.fits(cable.diameter_mm) for s in slots), cable.name
    assert load_slot("clip-8mm").fits(6.0) and not load_slot("clip-8mm").fits(8.0 - FIT_CLEARANCE_MM + 0.5)
    with pytest.raises(UnknownNameError, match="clip-8mm"):
        load_slot("clip-99mm")


def test_slot_type_validation_names_the_field():
    slot = load_slot("clip-18mm")
    with pytest.raises(DesignError, match="length_mm"):
        dataclasses.replace(slot, length_mm=30.0).validate()
    with pytest.raises(DesignError, match="base_thickness_mm"):
        dataclasses.replace(slot, base_thickness_mm=40.0).validate()


def test_attached_slot_stands_on_the_table_at_its_pose():
    slot = load_slot("clip-18mm")
    spec = new_spec()
    add_table(spec)
    add_slot(spec, slot, (0.1, -0.05), math.radians(30), prefix="slot1_")
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    rot = np.array([[math.cos(math.radians(30)), -math.sin(math.radians(30)), 0],
                    [math.sin(math.radians(30)), math.cos(math.radians(30)), 0], [0, 0, 1]])
    for name, centre, half in slot_boxes_m(slot):
        geom = model.geom(f"slot1_{name}")
        assert np.allclose(geom.size, half)
        assert np.allclose(data.geom_xpos[geom.id], np.array([0.1, -0.05, 0]) + rot @ centre, atol=1e-9)
    tops = [
        data.geom_xpos[model.geom(f"slot1_{w}").id][2] + model.geom(f"slot1_{w}").size[2]
        for w in ("wall_left", "wall_right")
    ]
    assert np.allclose(tops, mm_to_m(slot.wall_height_mm))
    gap = np.linalg.norm(
        data.geom_xpos[model.geom("slot1_wall_left").id] - data.geom_xpos[model.geom("slot1_wall_right").id]
    )
    assert gap == pytest.approx(mm_to_m(slot.inner_width_mm + slot.wall_thickness_mm))


# --- scenarios -----------------------------------------------------------------------------

def test_same_seed_same_layout_and_different_seeds_differ():
    a, b = (
        Scenario(seed=11, cable="pvc-hose-14mm", n_slots=3).layout(),
        Scenario(seed=11, cable="pvc-hose-14mm", n_slots=3).layout(),
    )
    assert a == b
    c = Scenario(seed=12, cable="pvc-hose-14mm", n_slots=3).layout()
    assert a.slots != c.slots and a.cable_points_m != c.cable_points_m


@pytest.mark.parametrize("changes, field", [
    ({"n_slots": 0}, "n_slots"), ({"n_slots": 5}, "n_slots"), ({"seed": -3}, "seed"),
    ({"slot_types": ("clip-8mm",), "cable": "nylon-rope-14mm"}, "slot_types"),
    ({"cable_length_mm": 50.0}, "cable_length_mm"), ({"clamp_rgb": (1.2, 0.1, 0.1)}, "clamp_rgb"),
    ({"clamp_rgb": (0.5, 0.5)}, "clamp_rgb"),
])
def test_scenario_validation_names_the_choice(changes, field):
    with pytest.raises(DesignError, match=field):
        dataclasses.replace(Scenario(seed=1), **changes).validate()


def test_scenario_unknown_names_list_the_known_ones():
    with pytest.raises(UnknownNameError, match="usb-4mm"):
        Scenario(seed=1, cable="garden-hose").validate()
    with pytest.raises(UnknownNameError, match="l515"):
        Scenario(seed=1, noise="kinect").validate()


def test_scenario_sets_expand_from_the_catalogue():
    sets = scenario_sets()
    default = sets["perception-default"]
    assert len(default) >= 40 and {s.noise for s in default} == {"none", "l515"}
    assert {s.n_slots for s in default} == {1, 2, 3, 4}
    assert {s.cable for s in default} >= {"usb-4mm", "pvc-hose-20mm", "nylon-rope-24mm"}
    assert isinstance(noise_models()["l515"], DepthNoise)


def _slot_gap(points: np.ndarray, slot) -> float:
    """Least distance of points to a slot's footprint rectangle, computed here independently of the sampler."""
    catalogue_slot = load_slot(slot.slot_type)
    half = np.array([mm_to_m(catalogue_slot.length_mm), mm_to_m(catalogue_slot.outer_width_mm)]) / 2
    c, s = math.cos(slot.yaw_rad), math.sin(slot.yaw_rad)
    local = (points[:, :2] - slot.centre_xy_m) @ np.array([[c, -s], [s, c]])
    return float(np.linalg.norm(np.maximum(np.abs(local) - half, 0.0), axis=1).min())


def _assert_layout_promises(scenario: Scenario):
    """Slot order, spacing and axes, and the cable's length, self-clearance, slot clearance and visibility; the
    layout."""
    rules, layout, camera = scenario.rules, scenario.layout(), observation_camera()
    fixed = np.array(layout.fixed_end_m)
    centres = np.array([[*s.centre_xy_m, 0.0] for s in layout.slots])
    # slots ordered from the fixed end outward, spaced, axis along the route
    distance = np.linalg.norm((centres - fixed)[:, :2], axis=1)
    assert np.all(np.diff(distance) >= mm_to_m(rules.slot_step_out_mm) - 1e-9)
    if len(centres) > 1:
        gaps = np.linalg.norm(centres[:, None] - centres[None], axis=2) + np.eye(len(centres))
        assert gaps.min() >= mm_to_m(rules.slot_spacing_mm) - 1e-9
    axes = np.array([s.axis for s in layout.slots])
    along = np.sum(axes * routing_directions(fixed, centres), axis=1)
    assert np.all(along >= math.cos(math.radians(rules.axis_spread_deg)) - 1e-9)
    # cable: right length, starts at the fixed end, no self-contact, clear of the slots, in view
    points = layout.points
    radius = mm_to_m(scenario.cable_type().radius_mm)
    assert np.allclose(points[0], fixed)
    assert polyline_length(points) == pytest.approx(layout.cable_length_m, rel=1e-3)
    arc = np.linspace(0, layout.cable_length_m, len(points))
    clearance = rules.self_clearance_m(radius)
    far = np.abs(arc[:, None] - arc[None]) >= SELF_ARC_FACTOR * clearance
    assert np.linalg.norm(points[:, None] - points[None], axis=2)[far].min() >= clearance - 1e-9
    least_gap = rules.near_gap_mm if scenario.near_slot else rules.slot_clearance_mm
    for slot in layout.slots:
        assert _slot_gap(points, slot) >= radius + mm_to_m(least_gap) - 1e-9
        assert _slot_gap(points, slot) == pytest.approx(slot_gap_m(points[:, :2], slot))
    if scenario.near_slot is not None:
        margin = rules.near_circle_margin_mm if scenario.near_slot else rules.clear_circle_margin_mm
        inside = [np.linalg.norm(points[:, :2] - s.centre_xy_m, axis=1).min() < collision_circle_m(s, margin)
                  for s in layout.slots]
        assert any(inside) == scenario.near_slot
    assert Workspace().inside(points[:, :2], radius)
    uv = camera.project(np.column_stack([points[:, :2], np.full(len(points), 2 * radius)]))
    assert np.all((uv > 5) & (uv < [635, 475]))
    return layout


@pytest.mark.parametrize("cable", ["usb-4mm", "pvc-hose-14mm", "nylon-rope-24mm"])
def test_layouts_keep_their_promises(cable):
    for seed in range(12):
        _assert_layout_promises(Scenario(seed=seed, cable=cable, n_slots=1 + seed % 4))


def _layout_digest(layout) -> str:
    def rounded(x):
        if isinstance(x, float):
            return round(x, 9)
        if isinstance(x, (list, tuple)):
            return [rounded(v) for v in x]
        if isinstance(x, dict):
            return {k: rounded(v) for k, v in x.items()}
        return x

    return hashlib.sha256(json.dumps(rounded(dataclasses.asdict(layout)), sort_keys=True).encode()).hexdigest()[:16]


def test_layouts_of_existing_sets_and_scenarios_are_unchanged():
    """Layouts recorded before the routing sets and layout rules were added still come out."""
    recorded = json.loads((Path(__file__).parent / "data" / "scenario_layouts.json").read_text())["layouts"]
    sets = scenario_sets()
    for key, digest in recorded.items():
        parts = key.split("/")
        if parts[0] in sets:
            scenario = next(s for s in sets[parts[0]] if s.seed == int(parts[1]))
        else:
            scenario = Scenario(seed=int(parts[1]), cable=parts[0], n_slots=int(parts[2]))
        assert _layout_digest(scenario.layout()) == digest, key


def test_a_finer_cable_keeps_the_layouts_shape():
    """Finer flex edges: a spline through the layout's 15 mm polyline, through its points, the same length."""
    layout = Scenario(seed=3, cable="usb-6mm", n_slots=3).layout()
    assert np.array_equal(cable_vertices(layout), layout.points)
    fine = cable_vertices(layout, 0.005)
    steps = np.linalg.norm(np.diff(fine, axis=0), axis=1)
    assert np.max(steps) <= 0.005 * 1.01 and np.ptp(steps) < 1e-4  # the spline's chords: within 1 %
    assert np.allclose(fine[[0, -1]], layout.points[[0, -1]])
    assert polyline_length(fine) == pytest.approx(layout.cable_length_m, rel=2e-3)
    gaps, _ = project_on_polyline(layout.points, fine)
    assert np.max(gaps) < 2e-4  # the layout's points lie on the finer cable (within 0.2 mm)
    world = build_world(Scenario(seed=3, cable="usb-6mm", n_slots=3), cable_edge_m=0.0075)
    assert len(world.truth.centreline_m) == len(cable_vertices(layout, 0.0075))


def _planner_finds_nodes_in_circles(scenario: Scenario, layout) -> set[bool]:
    """For each shipped design that holds the cable: does the planner's preprocessing see a node
    (20 equally spaced along the initial cable) inside a collision circle?"""
    from nailkit.geometry.design import design_names, load_design
    from nailkit.planning.hand import footprint_radius_mm, open_stroke_mm
    from nailkit.planning.preprocess import nodes_inside
    from nailkit.slots import slot_radius_m
    from nailkit.planning.settings import PlannerSettings
    from nailkit.polyline import resample_uniform

    nodes = resample_uniform(layout.points, layout.cable_length_m / 19)
    centres = np.array([[*p.centre_xy_m, 0.0] for p in layout.slots])
    r_s = [slot_radius_m(mm_to_m(load_slot(p.slot_type).length_mm), mm_to_m(load_slot(p.slot_type).outer_width_mm))
           for p in layout.slots]
    cable, seen = scenario.cable_type(), set()
    for design in map(load_design, design_names()):
        low, high = design.cable_diameter_range_mm
        if low <= cable.diameter_mm <= high:
            r_g = mm_to_m(
                footprint_radius_mm(
                    design, open_stroke_mm(design, cable.diameter_mm, PlannerSettings().jaw_clearance_mm)
                )
            )
            seen.add(bool(nodes_inside(nodes, centres, [r + r_g for r in r_s])))
    return seen


def test_routing_paper_set_has_the_papers_cables_near_scenes_and_turning_slots():
    scenes = scenario_set("routing-paper")
    assert {s.cable for s in scenes} == set(cable_catalogue())
    assert {s.n_slots for s in scenes} == {3}
    near = [s for s in scenes if s.near_slot]
    assert len(near) == math.floor(0.3 * len(scenes)) and all(s.near_slot is False for s in scenes if not s.near_slot)
    assert scenes[0].rules == dataclasses.replace(LayoutRules(), axis_spread_deg=60.0)
    turns = []
    for scenario in scenes[:10]:  # 3 near scenes among them
        layout = _assert_layout_promises(scenario)
        # near scenes are the ones the planner's cable preprocessing acts on, for every shipped design
        assert _planner_finds_nodes_in_circles(scenario, layout) == {scenario.near_slot}
        yaws = [s.yaw_rad for s in layout.slots]
        turns += [abs((math.degrees(b - a) + 180) % 360 - 180) for a, b in zip(yaws, yaws[1:])]
    assert max(turns) > 90  # neighbouring slots whose orientations differ strongly


@pytest.mark.parametrize("name, scale, spacing_m", [("routing-aligned", 1.0, (0.13, 0.20)),
                                                    ("routing-aligned-wide", 1.5, (0.19, 0.26))])
def test_routing_aligned_sets_turn_their_slots_gently(name, scale, spacing_m):
    scenes = scenario_set(name)
    assert {s.cable for s in scenes} == {"usb-6mm", "pvc-hose-14mm", "nylon-rope-8mm"} and {
        s.n_slots for s in scenes
    } == {3}
    assert scenes[0].rules == dataclasses.replace(
        LayoutRules(), axis_spread_deg=0.0, route_turn_deg=20.0, slot_step_scale=scale
    )
    turns, gaps = [], []
    for scenario in scenes:
        layout = _assert_layout_promises(scenario)
        yaws = [s.yaw_rad for s in layout.slots]
        turns += [abs((math.degrees(b - a) + 180) % 360 - 180) for a, b in zip(yaws, yaws[1:])]
        centres = np.array([s.centre_xy_m for s in layout.slots])
        gaps += list(np.linalg.norm(np.diff(centres, axis=0), axis=1))
    # each axis runs along its routing direction (the chord S_(j+1) - S_(j-1), between the headings into and out of
    # slot j): neighbouring axes differ by at most two of the route's turns (13 deg at most in these scenes)
    assert 5 < max(turns) <= 2 * 20 + 1e-9
    assert spacing_m[0] - 1e-9 <= min(gaps) and max(gaps) <= spacing_m[1]


def test_routing_smoke_set_has_a_near_and_a_clear_scene_and_is_reproducible():
    scenes = scenario_set("routing-smoke")
    assert {s.cable for s in scenes} == {"usb-6mm"} and {s.n_slots for s in scenes} == {2}
    assert {s.near_slot for s in scenes} == {True, False}
    for scenario in scenes:
        layout = _assert_layout_promises(scenario)
        assert _planner_finds_nodes_in_circles(scenario, layout) == {scenario.near_slot}
        assert dataclasses.replace(scenario).layout() == layout
    assert scenes[0].to_dict()["near_slot"] is False and "layout" not in scenes[0].to_dict()
    assert "near_slot" not in Scenario(seed=1).to_dict()


@pytest.mark.parametrize("text, field", [
    ("near_share = 1.5", "near_share"),
    ("[set.x.layout]\naxis_spread_deg = 120.0", "axis_spread_deg"),
    ("[set.x.layout]\nroute_turn_deg = 200.0", "route_turn_deg"),
    ("[set.x.layout]\nslot_step_scale = 0.0", "slot_step_scale"),
    ("[set.x.layout]\nnear_gap_mm = 50.0", "near_gap_mm"),
    ("[set.x.layout]\nnear_circle_margin_mm = 150.0", "near_circle_margin_mm"),
])
def test_bad_routing_set_rules_name_the_key(tmp_path, text, field):
    path = tmp_path / "scenarios.toml"
    path.write_text(
        '[set.x]\nseed0 = 1\nscenes = 2\ncables = ["usb-6mm"]\nslots = [2]\nnoise = ["none"]\n' + text + "\n"
    )
    with pytest.raises(DesignError, match=field):
        scenario_sets(path)


def test_unknown_routing_set_rule_names_the_closest_key(tmp_path):
    path = tmp_path / "scenarios.toml"
    path.write_text('[set.x]\nseed0 = 1\nscenes = 2\ncables = ["usb-6mm"]\nslots = [2]\nnoise = ["none"]\n'
                    "[set.x.layout]\nslot_clearence_mm = 10.0\n")
    with pytest.raises(InputFileError, match="set.x.layout: unknown key 'slot_clearence_mm'; did you mean 'slot_"):
        scenario_sets(path)


def test_workspace_lies_in_the_camera_view_with_margin():
    camera = observation_camera()
    ws = Workspace()
    corners = np.array([[x, y, z] for x in ws.x_range_m for y in ws.y_range_m for z in (0.0, 0.045)])
    uv = camera.project(corners)
    assert np.all(uv[:, 0] > 20) and np.all(uv[:, 0] < 620) and np.all(uv[:, 1] > 20) and np.all(uv[:, 1] < 460)


# --- the settled world ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def world():
    return build_world(Scenario(seed=5, cable="usb-6mm", n_slots=3))


def test_world_is_reproducible(world):
    again = build_world(Scenario(seed=5, cable="usb-6mm", n_slots=3))
    assert np.array_equal(again.truth.centreline_m, world.truth.centreline_m)
    assert again.truth.slots == world.truth.slots


def test_settled_cable_lies_on_the_table_with_its_end_clamped(world):
    truth, layout = world.truth, world.layout
    radius = truth.cable_diameter_m / 2
    assert np.allclose(truth.centreline_m[0], layout.points[0], atol=1e-9)
    assert np.all(np.abs(truth.centreline_m[2:, 2] - radius) < 1e-3)
    assert truth.cable_length_m == pytest.approx(layout.cable_length_m, rel=5e-3)  # inextensible
    assert np.abs(world.data.qvel).max() < 1e-3  # at rest
    # the initial shape survives settling (elastic rest curvature), so it stays clear of the slots
    assert project_on_polyline(truth.centreline_m, layout.points)[0].max() < 2e-3


def test_world_truth_matches_the_compiled_slots(world):
    for j, slot in enumerate(world.truth.slots, start=1):
        body = world.model.body(f"slot{j}_slot")
        centre = world.data.xpos[body.id]
        assert np.allclose(centre[:2], slot.centre_m[:2], atol=1e-9)
        x_axis = world.data.xmat[body.id].reshape(3, 3)[:, 0]
        assert np.allclose(x_axis, slot.axis, atol=1e-9)
    assert world.model.geom("clamp").contype == 0  # a visual fixture; the pin clamps the cable


def test_world_spec_is_composable():
    def probe(spec):
        spec.worldbody.add_body(name="probe", pos=[0, 0, 0.3]).add_geom(
            type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0]
        )

    bare = build_world(Scenario(seed=5, n_slots=1), parts=[probe], include_cable=False)
    assert bare.model.body("probe").id > 0 and bare.model.nflex == 0 and len(bare.truth.centreline_m) == 0


def test_the_clamp_has_the_scenario_colour_that_the_world_tells_perception():
    scenario = Scenario(seed=5, n_slots=1, clamp_rgb=(0.1, 0.2, 0.9))
    world = build_world(scenario, include_cable=False)
    assert world.clamp_rgb == (0.1, 0.2, 0.9)
    assert np.allclose(world.model.geom("clamp").rgba, [0.1, 0.2, 0.9, 1.0])


# --- camera ----------------------------------------------------------------------------------

def _table_with_markers(camera: CameraModel, markers_xy=()):
    spec = new_spec()
    add_table(spec, size_m=(3.0, 3.0))
    for x, y in markers_xy:
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.015, 0.015, 0.0005], pos=[x, y, 0.0005],
                                rgba=[1, 0, 0, 1])
    add_camera(spec, camera, "l515")
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


def test_a_world_that_does_not_compile_is_a_simulation_error():
    def massless(spec):
        spec.worldbody.add_body(name="massless").add_freejoint()

    with pytest.raises(SimulationError, match="routing world of scenario seed 5: MuJoCo could not compile"):
        build_world(Scenario(seed=5, n_slots=1), parts=[massless], include_cable=False)


def test_depth_is_metric_distance_to_a_known_plane():
    camera = CameraModel.looking_at(l515_intrinsics(), (0.05, 0.02, 0.8), (0.05, 0.02, 0.0), up_hint=(0, 1, 0))
    model, data = _table_with_markers(camera)
    with RgbdRenderer(model, camera) as renderer:
        frame = renderer.render(data)
    assert frame.depth_m.shape == (480, 640) and frame.rgb.shape == (480, 640, 3)
    assert np.abs(frame.depth_m - 0.8).max() < 2e-4  # z-depth of the table plane 0.8 m below
    # the tilted observation camera: every back-projected pixel lies on the table plane z = 0
    observation = observation_camera()
    model, data = _table_with_markers(observation)
    with RgbdRenderer(model, observation) as renderer:
        depth = renderer.render(data).depth_m
    rows, cols = np.nonzero(depth > 0)
    assert len(rows) == 640 * 480
    assert np.abs(observation.world_points(depth[rows, cols], rows, cols)[:, 2]).max() < 5e-4
    with pytest.raises(UnknownNameError, match="unknown camera 'wrist'; known: l515"):
        RgbdRenderer(model, observation, "wrist")


def test_a_camera_on_a_body_rides_with_it_and_frames_carry_its_pose():
    """A wrist-like camera: its pose is given in the body's frame; frames report the world pose at render time."""
    intrinsics = Intrinsics.from_fov(64, 48, 70.0, 55.0)
    mount = CameraPose(eye_m=(0.0, 0.0, 0.1), target_m=(0.0, 0.0, -1.0), up_hint=(0.0, 1.0, 0.0)).camera(intrinsics)
    spec = new_spec()
    add_table(spec, size_m=(3.0, 3.0))
    wrist = spec.worldbody.add_body(name="wrist", pos=[0.0, 0.0, 0.5])
    wrist.add_joint(name="x", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
    wrist.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], pos=[0, 0, 0.2], contype=0, conaffinity=0)
    add_camera(spec, mount, "wrist_cam", body=wrist)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[0] = 0.25
    mujoco.mj_forward(model, data)
    seen = camera_in_world(model, data, "wrist_cam", intrinsics)
    np.testing.assert_allclose(seen.position_m, [0.25, 0.0, 0.6], atol=1e-12)
    np.testing.assert_allclose(seen.R, mount.R, atol=1e-9)  # the body is not rotated
    with RgbdRenderer(model, mount, "wrist_cam") as renderer:
        frame = renderer.render(data)
    assert frame.camera == seen
    assert np.abs(frame.depth_m - 0.6).max() < 2e-4  # the table 0.6 m below the camera
    fixed = observation_camera()
    assert fixed == observation_camera(CameraPose()) and fixed.position_m == CameraPose().eye_m


def test_rendered_markers_land_where_the_camera_model_projects_them():
    intrinsics = Intrinsics(640, 480, fx=450.0, fy=470.0, cx=300.0, cy=255.0)  # off-centre, non-square
    camera = CameraModel.looking_at(intrinsics, (0.0, -0.1, 0.7), (0.0, 0.0, 0.0))
    markers = [(0.0, 0.0), (0.2, 0.1), (-0.25, -0.15), (0.25, -0.2), (-0.3, 0.2)]
    model, data = _table_with_markers(camera, markers)
    with RgbdRenderer(model, camera) as renderer:
        rgb = renderer.render(data).rgb.astype(int)
    red = rgb[..., 0] > 2 * rgb[..., 1] + 20
    labels, count = ndimage.label(red)
    centroids = np.array(ndimage.center_of_mass(red, labels, range(1, count + 1)))[:, ::-1]  # (u, v)
    assert count == len(markers)
    for x, y in markers:
        predicted = camera.project(np.array([[x, y, 0.001]]))[0]
        assert np.min(np.linalg.norm(centroids - predicted, axis=1)) < 0.6  # px


def test_depth_noise_keeps_missing_pixels_missing():
    depth = np.full((60, 80), 0.65, dtype=np.float32)
    depth[10:40, 20:60] = 0.0  # no return
    rgb = np.zeros((60, 80, 3), dtype=np.uint8)
    noise = dataclasses.replace(noise_models()["l515"], blob_rate=0.0, edge_dropout=0.0)
    _, noisy = apply_noise(rgb, depth, noise, np.random.default_rng(0))
    assert np.all(noisy[10:40, 20:60] == 0.0)
    assert np.all(noisy[depth > 0] != 0.65) and np.all(noisy[depth > 0] > 0)


def test_frames_of_a_noisy_world_differ_but_are_seeded():
    world = build_world(Scenario(seed=5, n_slots=1, noise="l515"), include_cable=False, settle_s=0.0)
    clean = RgbdFrame(np.zeros((48, 64, 3), np.uint8), np.full((48, 64), 0.65, np.float32), world.camera)
    first, again, second = world.degrade(clean), world.degrade(clean, 0), world.degrade(clean, 1)
    assert np.array_equal(first.depth_m, again.depth_m) and np.array_equal(first.rgb, again.rgb)
    assert not np.array_equal(first.depth_m, second.depth_m)
    with pytest.raises(DesignError, match="frame_index"):
        world.degrade(clean, -1)


def test_depth_noise_is_seeded_and_l515_like():
    camera = CameraModel.looking_at(l515_intrinsics(), (0.0, 0.0, 0.65), (0.0, 0.0, 0.0), up_hint=(0, 1, 0))
    model, data = _table_with_markers(camera, [(0.0, 0.0), (0.1, 0.1)])
    with RgbdRenderer(model, camera) as renderer:
        clean = renderer.render(data)
    noise = noise_models()["l515"]
    rgb1, depth1 = apply_noise(clean.rgb, clean.depth_m, noise, np.random.default_rng(3))
    rgb2, depth2 = apply_noise(clean.rgb, clean.depth_m, noise, np.random.default_rng(3))
    _, depth3 = apply_noise(clean.rgb, clean.depth_m, noise, np.random.default_rng(4))
    assert np.array_equal(depth1, depth2) and np.array_equal(rgb1, rgb2) and not np.array_equal(depth1, depth3)
    valid = depth1 > 0
    expected_sigma = 1e-3 * (noise.sigma_base_mm + noise.sigma_quadratic_mm * 0.65**2)
    assert np.std((depth1 - clean.depth_m)[valid]) == pytest.approx(expected_sigma, rel=0.05)
    missing = ~valid
    labels, count = ndimage.label(missing)
    largest = np.bincount(labels.ravel())[1:].max() if count else 0
    assert 0.0005 < missing.mean() < 0.02  # a few blobs, not a broken sensor
    assert largest <= math.pi * noise.blob_radius_px[1] ** 2 * 2.5  # blobs of realistic size (may overlap)
    with pytest.raises(DesignError, match="edge_dropout"):
        dataclasses.replace(noise, edge_dropout=1.5).validate()
