"""RGB-D perception against simulator truth, on the quick scenario set (with and without noise)."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from nailkit.errors import DesignError, MissingExtraError
from nailkit.perception.cable import CableSettings, near_main_path, touches_border
from nailkit.camera_model import CameraModel, Intrinsics
from nailkit.errors import PerceptionError
from nailkit.perception.evaluate import score_world
from nailkit.perception.pipeline import PerceptionSettings, perceive
from nailkit.perception.plane import fit_table_plane
from nailkit.perception.segmentation import ColourContrastSegmenter, Segmenter, YoloSegmenter
from nailkit.perception.slots import detect_slots
from nailkit.perception.task_config import TaskConfig
from nailkit.polyline import project_on_polyline
from nailkit.sim.camera import RgbdFrame
from nailkit.routing.observe import perceive_scene
from nailkit.routing_world.scenario import Scenario, declared_layout, scenario_set
from nailkit.routing_world.world import build_world

QUICK = scenario_set("perception-quick")


def _segmenter(scenario: Scenario) -> ColourContrastSegmenter:
    return ColourContrastSegmenter(scenario.cable_type().rgba[:3])


@pytest.fixture(scope="module")
def scenes():
    """Each quick scenario: (scenario, world, frame, perception, score), rendered once."""
    out = []
    for scenario in QUICK:
        world = build_world(scenario)
        frame = world.observe()
        perception = perceive(
            frame.rgb, frame.depth_m, frame.camera, _segmenter(scenario), world.clamp_rgb, n_slots=scenario.n_slots
        )
        out.append((scenario, world, frame, perception, score_world(perception.config, world.truth)))
    return out


def test_quick_set_covers_thin_and_thick_cables_with_and_without_noise():
    assert {s.noise for s in QUICK} == {"none", "l515"}
    assert {s.cable for s in QUICK} >= {"usb-4mm", "nylon-rope-24mm"}


@pytest.mark.parametrize("noise", ["none", "l515"])
def test_slot_centres_and_axes(scenes, noise):
    scores = [s for scenario, *_, s in scenes if scenario.noise == noise]
    centre_mm = 1000 * np.concatenate([s.slot_centre_errors_m for s in scores])
    axis_deg = np.concatenate([s.slot_axis_errors_deg for s in scores])
    assert np.median(centre_mm) <= 3.0 and np.percentile(centre_mm, 95) <= 6.0
    assert axis_deg.max() <= 3.0


@pytest.mark.parametrize("index", range(len(QUICK)))
def test_cable_nodes_are_an_equally_spaced_ordered_chain_on_the_cable(scenes, index):
    scenario, world, _, perception, score = scenes[index]
    assert score.node_mean_distance_m <= 0.002
    assert score.ordered
    assert abs(score.length_error) <= 0.03
    config = perception.config
    assert len(config.nodes) == 20
    assert config.cable_diameter_m == pytest.approx(world.truth.cable_diameter_m, rel=0.15)
    spacing = np.linalg.norm(np.diff(config.node_array, axis=0), axis=1)
    assert spacing.max() / spacing.min() < 1.2  # equally spaced along the cable


def test_grasp_directions_follow_the_chain(scenes):
    config = scenes[0][3].config
    nodes, v = config.node_array, config.direction_array
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0)
    chord = nodes[2:] - nodes[:-2]
    assert np.allclose(v[1:-1], chord / np.linalg.norm(chord, axis=1, keepdims=True))
    assert np.allclose(v[0], (nodes[1] - nodes[0]) / np.linalg.norm(nodes[1] - nodes[0]))


def test_table_plane_is_estimated_from_depth(scenes):
    for scenario, _, _, perception, _ in scenes:
        assert perception.plane.n @ [0, 0, 1] > np.cos(np.radians(0.3))
        assert abs(perception.plane.offset_m) < 1e-3


def test_timing_is_reported_per_stage(scenes):
    timing = scenes[0][3].timing_ms
    assert set(timing) == {"plane", "segmentation", "cable", "slots", "total"}
    assert timing["total"] >= max(v for k, v in timing.items() if k != "total") > 0


def test_perception_is_deterministic(scenes):
    scenario, _, frame, perception, _ = scenes[-1]
    again = perceive(
        frame.rgb, frame.depth_m, frame.camera, _segmenter(scenario), scenario.clamp_rgb, n_slots=scenario.n_slots
    )
    assert again.config == perception.config


def test_task_config_round_trips_through_json(scenes):
    config = scenes[1][3].config
    assert TaskConfig.from_json(config.to_json()) == config
    assert TaskConfig.from_dict(config.to_dict()).slot_centres.shape == (len(config.slots), 3)


# --- what the frame does not show ------------------------------------------------------------

def _crop(frame: RgbdFrame, rows: slice, cols: slice) -> RgbdFrame:
    """The frame a camera with a smaller sensor window would have taken (same pose)."""
    k = frame.camera.intrinsics
    r0, c0 = rows.start or 0, cols.start or 0
    rgb, depth = frame.rgb[rows, cols], frame.depth_m[rows, cols]
    intrinsics = Intrinsics(depth.shape[1], depth.shape[0], k.fx, k.fy, k.cx - c0, k.cy - r0)
    return RgbdFrame(rgb, depth, dataclasses.replace(frame.camera, intrinsics=intrinsics))


def test_no_cable_is_reported():
    scenario = Scenario(seed=7, cable="pvc-hose-14mm", n_slots=2)
    frame = build_world(scenario, include_cable=False).observe()
    with pytest.raises(PerceptionError, match="no cable visible") as error:
        perceive(frame.rgb, frame.depth_m, frame.camera, _segmenter(scenario), scenario.clamp_rgb)
    assert error.value.stage == "cable"


def test_a_side_branch_off_the_chains_main_path_is_not_cable():
    # a cable along x (a band 4 mm wide) with a bridged branch at x = 0.15 running 30 mm off to +y
    x, y = np.meshgrid(np.arange(0.0, 0.3, 0.001), np.arange(-0.002, 0.0021, 0.001))
    band = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    branch = np.column_stack([np.full(25, 0.15), np.linspace(0.006, 0.03, 25), np.zeros(25)])
    points = np.vstack([band, branch])
    pairs = cKDTree(points).query_pairs(0.0045, output_type="ndarray")
    lengths = np.linalg.norm(points[pairs[:, 0]] - points[pairs[:, 1]], axis=1)
    graph = sparse.coo_matrix((lengths, (pairs[:, 0], pairs[:, 1])), shape=(len(points),) * 2)
    sources = np.flatnonzero(band[:, 0] == 0.0)
    geodesic, predecessors, _ = csgraph.dijkstra(graph, directed=False, indices=sources, min_only=True,
                                                 return_predecessors=True)
    kept = near_main_path(points, geodesic, predecessors, np.ones(len(points), dtype=bool), 0.004 + 0.003)
    assert kept[: len(band)].all()  # the whole band, its outer edge included
    assert not kept[len(band):][branch[:, 1] > 0.008].any()  # the branch beyond the cable's diameter + margin
    assert not near_main_path(points, geodesic, predecessors, np.zeros(len(points), dtype=bool), 0.007).any()


def test_a_black_cable_beside_a_clip_is_not_drawn_into_the_clips_shaded_edge():
    """paper-gentle-roomy seed 9: the usb-4mm cable passes 15-20 mm beside slot 1, whose shaded faces the colour
    test finds as the black cable's; before the main-path test the chain bent 15 mm towards them."""
    scenario = declared_layout("paper-gentle-roomy").scenario(9, "usb-4mm", 3, "l515")
    world = build_world(scenario)
    frame = world.observe()
    perception = perceive(frame.rgb, frame.depth_m, frame.camera, _segmenter(scenario), world.clamp_rgb, n_slots=3)
    distance, _ = project_on_polyline(perception.config.node_array, np.asarray(world.truth.centreline_m))
    assert distance.max() < 0.003


def test_cable_leaving_the_view_is_reported(scenes):
    scenario, world, frame, _, _ = scenes[0]
    u, v = frame.camera.project(np.array([world.truth.fixed_end_m]))[0]
    window = _crop(frame, slice(max(int(v) - 80, 0), int(v) + 80), slice(max(int(u) - 80, 0), int(u) + 120))
    with pytest.raises(PerceptionError, match="out of the field of view") as error:
        perceive(window.rgb, window.depth_m, window.camera, _segmenter(scenario), scenario.clamp_rgb)
    # where it leaves: on the window's border, at the cable's axis height, on the cable's side of the fixed end
    leaves = np.array(error.value.leaves_view_at_m)
    u, v = window.camera.project(leaves[None, :])[0]
    k = window.camera.intrinsics
    assert min(u, v, k.width - 1 - u, k.height - 1 - v) < 3
    polyline = np.asarray(world.truth.centreline_m)
    t = np.linspace(0.0, 1.0, 20)[:, None, None]
    dense = (polyline[:-1] + t * (polyline[1:] - polyline[:-1])).reshape(-1, 3)
    assert np.min(np.linalg.norm(dense - leaves, axis=1)) < 0.01  # within 1 cm of the true centreline


def test_a_cable_leaving_the_view_can_be_cut_at_the_edge_into_the_chain_of_its_stretch_in_view(scenes):
    scenario, world, frame, perception, _ = scenes[0]
    u, v = frame.camera.project(np.array([world.truth.fixed_end_m]))[0]
    window = _crop(frame, slice(max(int(v) - 80, 0), int(v) + 80), slice(max(int(u) - 80, 0), int(u) + 120))
    with pytest.raises(PerceptionError, match="out of the field of view") as error:
        perceive(window.rgb, window.depth_m, window.camera, _segmenter(scenario), scenario.clamp_rgb,
                 known_slots=perception.config.slots)
    cut = perceive(window.rgb, window.depth_m, window.camera, _segmenter(scenario), scenario.clamp_rgb,
                   known_slots=perception.config.slots, cut_at_view_edge=True)
    config, truth = cut.config, np.asarray(world.truth.centreline_m)
    assert not config.free_end_seen and np.allclose(cut.cable.leaves_view_m, error.value.leaves_view_at_m)
    assert TaskConfig.from_json(config.to_json()) == config
    # the chain lies on the true centreline and runs from the fixed end to a diameter or so short of the border
    distance, arc = project_on_polyline(config.node_array, truth)
    assert distance.max() < 0.003 and np.all(np.diff(arc) > 0)
    leaves_arc = project_on_polyline(np.array([error.value.leaves_view_at_m]), truth)[1][0]
    diameter = world.truth.cable_diameter_m
    assert leaves_arc - 2 * diameter - 0.01 < config.cable_length_m < leaves_arc < world.truth.cable_length_m
    assert np.linalg.norm(np.subtract(config.fixed_end_m, perception.config.fixed_end_m)) < 0.002
    # a cable in view is perceived as without the cut
    whole = perceive(frame.rgb, frame.depth_m, frame.camera, _segmenter(scenario), scenario.clamp_rgb,
                     n_slots=scenario.n_slots, cut_at_view_edge=True)
    assert whole.config == perception.config and whole.config.free_end_seen


def test_border_margin_zero_checks_nothing_and_margins_count_pixels(scenes):
    scenario, _, frame, perception, _ = scenes[0]
    settings = PerceptionSettings(cable=CableSettings(border_margin_px=0))
    again = perceive(
        frame.rgb, frame.depth_m, frame.camera, _segmenter(scenario), scenario.clamp_rgb, settings=settings
    )
    assert again.config == perception.config
    mask = np.zeros((10, 12), dtype=bool)
    mask[2, 5] = True
    assert not touches_border(mask, 0) and not touches_border(mask, 2) and touches_border(mask, 3)
    mask[2, 5], mask[4, 10] = False, True  # 1 px from the right edge
    assert not touches_border(mask, 1) and touches_border(mask, 2)
    with pytest.raises(DesignError, match="border_margin_px"):
        CableSettings(border_margin_px=-1).validate()


def test_missing_fixed_end_marker_is_reported(scenes):
    scenario, _, frame, _, _ = scenes[0]
    with pytest.raises(PerceptionError, match="marker is not visible"):  # no clamp of that colour in the cell
        perceive(frame.rgb, frame.depth_m, frame.camera, _segmenter(scenario), (0.1, 0.9, 0.1))


def test_missing_slot_is_reported(scenes):
    scenario, _, frame, _, _ = scenes[0]
    with pytest.raises(PerceptionError, match=f"{scenario.n_slots} slots visible, {scenario.n_slots + 1} expected"):
        perceive(
            frame.rgb,
            frame.depth_m,
            frame.camera,
            _segmenter(scenario),
            scenario.clamp_rgb,
            n_slots=scenario.n_slots + 1,
        )


def test_slot_cut_by_the_image_border_is_reported(scenes):
    scenario, world, frame, perception, _ = scenes[0]
    u, _ = frame.camera.project(np.array([world.truth.slots[0].centre_m]))[0]
    window = _crop(frame, slice(None), slice(int(u), None))  # the left border runs through slot 1
    plane = perception.plane
    depth = window.depth_m.astype(float)
    heights = np.where(depth > 0, window.camera.heights(depth, plane.normal, plane.offset_m), 0.0)
    with pytest.raises(PerceptionError, match="partly outside the field of view"):
        detect_slots(depth, heights, np.zeros(depth.shape, dtype=bool), window.camera, plane)


def test_frame_shape_must_match_the_camera(scenes):
    scenario, _, frame, _, _ = scenes[0]
    with pytest.raises(PerceptionError, match="depth shape"):
        perceive(frame.rgb, frame.depth_m[:-1], frame.camera, _segmenter(scenario), scenario.clamp_rgb)


def test_flat_depth_without_a_table_is_reported():
    with pytest.raises(PerceptionError, match="valid depth points"):
        fit_table_plane(np.zeros((10, 3)), np.array([0, 0, 1.0]))


# --- segmenters ----------------------------------------------------------------------------

def test_colour_segmenter_is_a_segmenter_and_finds_the_cable(scenes):
    scenario, _, frame, perception, _ = scenes[0]
    segmenter = _segmenter(scenario)
    assert isinstance(segmenter, Segmenter)
    mask = segmenter.segment(frame.rgb)
    rows, cols = perception.cable.pixels
    assert mask[rows, cols].mean() > 0.9  # the chain was built on cable-coloured pixels


def test_yolo_segmenter_needs_the_optional_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ultralytics", None)  # as if not installed
    with pytest.raises(MissingExtraError, match=r"nailkit\[yolo\]"):
        YoloSegmenter("cable-seg.pt")


def test_camera_model_projects_its_back_projection():
    camera = CameraModel.looking_at(Intrinsics(640, 480, 457.0, 461.0, 319.5, 239.5), (0.1, -0.1, 0.6), (0, 0, 0))
    rows, cols = np.array([0, 100, 479]), np.array([0, 320, 639])
    points = camera.world_points(np.array([0.5, 0.6, 0.7]), rows, cols)
    assert np.allclose(camera.project(points), np.column_stack([cols, rows]))
    assert np.allclose(camera.to_camera(points)[:, 2], [0.5, 0.6, 0.7])
    depth = np.full(camera.shape, 0.55)
    image = camera.to_world(camera.back_project(depth))
    assert np.allclose(image[rows, cols], camera.world_points(depth[rows, cols], rows, cols))
    assert np.allclose(camera.heights(depth, (0, 0, 1), 0.0), image[..., 2])


def test_known_slots_are_reported_as_given_and_the_cable_is_still_perceived(scenes):
    scenario, _, frame, perception, _ = scenes[0]
    moved = tuple(
        dataclasses.replace(s, centre_m=tuple(np.add(s.centre_m, (0.01, 0.0, 0.0)))) for s in perception.config.slots
    )
    again = perceive(frame.rgb, frame.depth_m, frame.camera, _segmenter(scenario), scenario.clamp_rgb,
                     n_slots=scenario.n_slots, known_slots=moved)
    np.testing.assert_allclose([s.centre_m for s in again.config.slots], [s.centre_m for s in moved])
    np.testing.assert_allclose(again.config.nodes, perception.config.nodes)


def test_known_slots_survive_a_frame_where_a_slot_is_hidden(scenes):
    scenario, world, frame, perception, _ = scenes[0]
    slot = world.truth.slots[-1]
    corners = np.array(slot.centre_m) + np.array([[dx, dy, 0.0] for dx in (-0.05, 0.05) for dy in (-0.05, 0.05)])
    uv = frame.camera.project(corners)
    (u0, v0), (u1, v1) = np.floor(uv.min(axis=0)).astype(int), np.ceil(uv.max(axis=0)).astype(int)
    depth = frame.depth_m.copy()
    depth[max(v0, 0):v1, max(u0, 0):u1] = 0.0  # no depth where the last slot stands (e.g. occluded)
    with pytest.raises(PerceptionError, match="slots visible"):
        perceive(frame.rgb, depth, frame.camera, _segmenter(scenario), scenario.clamp_rgb, n_slots=scenario.n_slots)
    again = perceive(frame.rgb, depth, frame.camera, _segmenter(scenario), scenario.clamp_rgb, n_slots=scenario.n_slots,
                     known_slots=perception.config.slots)
    assert len(again.config.slots) == scenario.n_slots


def test_a_clip_the_cable_runs_along_is_still_found():
    """usb-4mm seed 3 on paper-gentle-roomy (a near-slot scene, L515 noise): the cable runs along slot 1's wall tops
    and its exclusion band leaves 69 px of that clip (the others 270-310 px); it is found, near its true place."""
    scenario = declared_layout("paper-gentle-roomy").scenario(3, "usb-4mm", 3, "l515")
    observed = perceive_scene(scenario)
    assert len(observed.perception.config.slots) == 3
    assert max(observed.score.slot_centre_errors_m) < 0.003
    assert observed.score.slot_axis_errors_deg[0] < 8.0 and max(observed.score.slot_axis_errors_deg[1:]) < 1.0


def test_the_chain_starts_from_the_axis_points_nearest_the_clamp_marker_when_an_oblique_view_casts_them_off_it():
    from scipy.spatial import cKDTree

    from nailkit.perception.cable import _footprint_sources
    from nailkit.perception.plane import Plane

    table = Plane((0.0, 0.0, 1.0), 0.0)
    marker = cKDTree(np.array([[x, y] for x in np.linspace(-0.01, 0.0, 11) for y in np.linspace(-0.01, 0.01, 21)]))

    def cable(gap_m):  # a straight cable along +x from gap_m past the marker's edge, a point every mm
        return np.column_stack([gap_m + np.arange(0.0, 0.1, 0.001), np.zeros(100), np.full(100, 0.003)])

    sources = _footprint_sources(cable(0.001), table, marker, 0.0036, 0.0236)
    assert sources.tolist() == [0, 1, 2]  # within 3.6 mm of the marker's edge
    sources = _footprint_sources(cable(0.0041), table, marker, 0.0036, 0.0236)  # none within 3.6 mm: the nearest
    assert sources.tolist() == [0, 1, 2, 3]  # 4.1 mm off and those within 3.6 mm of it
    assert _footprint_sources(cable(0.03), table, marker, 0.0036, 0.0236).size == 0  # beyond the seeds' reach
