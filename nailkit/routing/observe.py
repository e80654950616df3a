"""Observe a routing scene: build the seeded world, render one RGB-D frame, perceive it, score it.

The one place that joins :mod:`nailkit.sim` (world, camera) and :mod:`nailkit.perception`:
perception gets only what a user would give it -- the frame, the camera model, the cable's
nominal colour (for the colour segmenter) and the work cell's clamp colour (from the world) --
and the score compares its estimate with the simulator truth afterwards. The ``perceive``
command, the demo and ``analysis/bench_perception.py`` all go through here.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from nailkit.perception.evaluate import PerceptionScore, score_world
from nailkit.perception.pipeline import Perception, PerceptionSettings, perceive
from nailkit.perception.segmentation import ColourContrastSegmenter, Segmenter
from nailkit.sim.camera import RgbdFrame
from nailkit.routing_world.scenario import Scenario
from nailkit.routing_world.world import RoutingWorld, build_world
from nailkit.units import m_to_mm, s_to_ms


@dataclass(frozen=True, eq=False)
class ObservedScene:
    """One scene seen once: the world, its frame, the perception and its score."""

    world: RoutingWorld
    """The settled world (its ``truth`` is for scoring only)."""
    frame: RgbdFrame
    """The RGB-D frame perception saw (with the scenario's sensor noise)."""
    perception: Perception
    """The estimate and its per-stage timing."""
    score: PerceptionScore
    """Errors of the estimate against the truth."""
    render_ms: float
    """Wall time of rendering (and degrading) the frame, ms."""

    @property
    def scenario(self) -> Scenario:
        return self.world.scenario


def cable_segmenter(scenario: Scenario) -> Segmenter:
    """The colour-contrast segmenter of the scenario's cable (its catalogue colour)."""
    return ColourContrastSegmenter(scenario.cable_type().rgba[:3])


def perceive_frame(world: RoutingWorld, frame: RgbdFrame, settings: PerceptionSettings = PerceptionSettings(),
                   segmenter: Segmenter | None = None) -> Perception:
    """Perceive ``frame`` of ``world`` as a user would: the cable's segmenter, the cell's clamp colour, K slots."""
    scenario = world.scenario
    return perceive(frame.rgb, frame.depth_m, frame.camera, segmenter or cable_segmenter(scenario),
                    world.clamp_rgb, n_slots=scenario.n_slots, settings=settings)


def perceive_scene(scenario: Scenario, settings: PerceptionSettings = PerceptionSettings()) -> ObservedScene:
    """Build and settle the world of ``scenario``, render one frame, perceive it, score it."""
    world = build_world(scenario)
    start = time.perf_counter()
    frame = world.observe()
    render_ms = s_to_ms(time.perf_counter() - start)
    perception = perceive_frame(world, frame, settings)
    return ObservedScene(world, frame, perception, score_world(perception.config, world.truth), render_ms)


def report_lines(observed: ObservedScene) -> list[str]:
    """The human report: scene, per-slot estimate and error, cable, node accuracy, timing."""
    scenario, world, perception, score = observed.scenario, observed.world, observed.perception, observed.score
    config = perception.config
    lines = [f"scene seed {scenario.seed}: cable {scenario.cable}, {scenario.n_slots} slots, noise {scenario.noise}"]
    for j, (slot, centre_error, axis_error) in enumerate(
            zip(config.slots, score.slot_centre_errors_m, score.slot_axis_errors_deg), start=1):
        x, y, z = m_to_mm(slot.centre_m)
        lines.append(
            f"  slot {j}: centre ({x:7.1f}, {y:7.1f}, {z:5.1f}) mm, axis ({slot.axis[0]:+.3f}, {slot.axis[1]:+.3f}),"
            f" {m_to_mm(slot.height_m):.1f} mm high | error {m_to_mm(centre_error):.2f} mm, {axis_error:.2f} deg"
        )
    lines.append(f"  cable: {len(config.nodes)} nodes, length {m_to_mm(config.cable_length_m):.1f} mm "
                 f"(true {m_to_mm(world.truth.cable_length_m):.1f}, error {100 * score.length_error:+.2f} %), "
                 f"diameter {m_to_mm(config.cable_diameter_m):.1f} mm")
    lines.append(
        f"  nodes to true centreline: mean {m_to_mm(score.node_mean_distance_m):.2f} mm, "
        f"max {m_to_mm(score.node_max_distance_m):.2f} mm, ordered from the fixed end: "
        f"{'yes' if score.ordered else 'NO'}"
    )
    stages = ", ".join(f"{name} {ms:.1f}" for name, ms in perception.timing_ms.items() if name != "total")
    lines.append(f"  perception {perception.timing_ms['total']:.1f} ms ({stages}); render {observed.render_ms:.1f} ms")
    return lines


def report_dict(observed: ObservedScene) -> dict:
    """JSON-ready: ``scenario``, ``camera``, ``truth``, ``estimate`` (with the fine ``centreline_m``), ``score``,
    ``timing_ms``."""
    estimate = observed.perception.config.to_dict()
    estimate["centreline_m"] = observed.perception.cable.polyline_m.tolist()
    return {
        "scenario": observed.scenario.to_dict(),
        "camera": observed.frame.camera.to_dict(),
        "truth": observed.world.truth.to_dict(),
        "estimate": estimate,
        "score": observed.score.to_dict(),
        "timing_ms": {**observed.perception.timing_ms, "render": observed.render_ms},
    }
