"""A stretch of cable held up off the table (as a stiff cable stands up out of a clip after a place) is perceived
at its height, not dropped onto the table; the pick-and-place grasp goes down to it there."""

from __future__ import annotations

import numpy as np
import pytest

import nailkit.routing_world.world as world_module
from nailkit.perception.cable import CableSettings
from nailkit.perception.evaluate import project_on_polyline
from nailkit.perception.pipeline import PerceptionSettings, perceive
from nailkit.perception.segmentation import ColourContrastSegmenter
from nailkit.polyline import arc_lengths
from nailkit.routing_world.scenario import scenario_set
from nailkit.routing_world.world import build_world

ARCH_M = 0.05
"""Height of the arch the cable is laid with, m (the flex keeps its laid shape as its rest shape)."""


def _arched(vertices: np.ndarray) -> np.ndarray:
    """The laid cable with a raised-cosine arch ``ARCH_M`` high over 40-70 % of its length."""
    s = arc_lengths(vertices) / arc_lengths(vertices)[-1]
    u = np.clip((s - 0.4) / 0.3, 0.0, 1.0)
    raised = vertices.copy()
    raised[:, 2] += ARCH_M * 0.5 * (1 - np.cos(2 * np.pi * u))
    return raised


@pytest.fixture(scope="module")
def arched_world():
    scenario = next(s for s in scenario_set("perception-quick") if s.cable == "pvc-hose-14mm")
    laid = world_module.cable_vertices
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(world_module, "cable_vertices", lambda layout, edge_m: _arched(laid(layout, edge_m)))
        world = build_world(scenario)
    return scenario, world, world.observe()


def _perceive(scenario, world, frame, cable: CableSettings = CableSettings()):
    segmenter = ColourContrastSegmenter(scenario.cable_type().rgba[:3])
    return perceive(frame.rgb, frame.depth_m, frame.camera, segmenter, world.clamp_rgb, n_slots=scenario.n_slots,
                    settings=PerceptionSettings(cable=cable))


def test_a_held_up_stretch_is_perceived_at_its_height(arched_world):
    scenario, world, frame = arched_world
    truth = world.truth.centreline_m
    table = world.truth.cable_diameter_m / 2
    assert truth[:, 2].max() > table + 0.03  # the arch still stands after settling
    nodes = _perceive(scenario, world, frame).config.node_array
    distance, _ = project_on_polyline(nodes, truth)
    assert distance.max() <= 0.008 and distance.mean() <= 0.003  # the flanks: a window's top lies up the slope
    top = nodes[:, 2].argmax()
    nearest = truth[np.linalg.norm(truth - nodes[top], axis=1).argmin()]
    assert nodes[top, 2] > table + 0.025 and abs(nodes[top, 2] - nearest[2]) <= 0.005


def test_laid_flat_on_the_table_the_arch_would_be_misplaced(arched_world):
    """The same frame perceived as if every cable point rested on the table (no raised margin reached): the nodes
    under the arch leave the cable, which is what the held-up axis fixes."""
    scenario, world, frame = arched_world
    flat = _perceive(scenario, world, frame, CableSettings(max_raised_height_m=0.04, raised_margin_m=1.0))
    distance, _ = project_on_polyline(flat.config.node_array, world.truth.centreline_m)
    assert distance.max() > 0.02
