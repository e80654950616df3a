"""The routing world: table, slots, clamped cable, camera and light, assembled from parts.

:func:`world_spec` composes the MjSpec from small builders (later issues pass extra
``parts`` -- e.g. a function attaching a UR10-like arm with a nailed gripper -- that are
applied before compiling). :func:`build_world` compiles it, settles the cable by simulation
and returns the world with its :class:`WorldTruth` (slot poses, cable centreline, fixed end),
which is kept apart from anything perception sees. World frame: z up, table top z = 0, SI.

The fixed end: the first cable edge is pinned to the world (``pin id="0 1"``) and a clamp
block of its own colour (the scenario's ``clamp_rgb``, distinct from every cable and slot colour;
:attr:`RoutingWorld.clamp_rgb` tells perception) sits right behind the first vertex, so the
camera sees where the cable leaves the clamp.
The clamp is a visual fixture (no contacts): the pin does the clamping.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.interpolate import CubicSpline

from nailkit.errors import DesignError
from nailkit.camera_model import CameraModel
from nailkit.polyline import arc_lengths, polyline_length, segment_lengths
from nailkit.sim.cable import ROUTING_EDGE_M, FlexSettings, add_flex_cable, flex_vertices
from nailkit.sim.camera import RgbdFrame, RgbdRenderer, add_camera, apply_noise, observation_camera
from nailkit.sim.control import step_until
from nailkit.sim.health import compile_spec
from nailkit.routing_world.scenario import Layout, Scenario, clamp_half_size_m
from nailkit.sim.scene import PhysicsSettings, add_light, add_table, new_spec, rotation_z
from nailkit.sim.slots import add_slot
from nailkit.slots import load_slot
from nailkit.units import mm_to_m

CAMERA_NAME = "l515"
CABLE_NAME = "cable"
SETTLE_S = 0.6
"""Default settling time, s."""

Part = Callable[[mujoco.MjSpec], None]
"""A builder that adds something to the world spec before it is compiled."""


@dataclass(frozen=True)
class SlotTruth:
    """A slot as placed in the simulator (world frame, m)."""

    slot_type: str
    """Catalogue name."""
    centre_m: tuple[float, float, float]
    """Footprint centre lifted by half the wall height."""
    axis: tuple[float, float, float]
    """Unit channel axis, along the routing direction."""
    length_m: float
    """Length along the axis."""
    width_m: float
    """Outer width across the axis."""
    inner_width_m: float
    """Channel width between the walls."""
    height_m: float
    """Wall height above the table."""


@dataclass(frozen=True, eq=False)
class WorldTruth:
    """Simulator ground truth of a settled routing world (for scoring only; world frame, m)."""

    slots: tuple[SlotTruth, ...]
    """Slots in routing order."""
    centreline_m: np.ndarray
    """Cable axis polyline (N, 3) from the fixed end (flex vertices after settling)."""
    fixed_end_m: tuple[float, float, float]
    """First cable vertex (where the cable leaves the clamp)."""
    cable_length_m: float
    """Arc length of the settled centreline."""
    cable_diameter_m: float
    """Catalogue diameter."""

    @property
    def slot_centres(self) -> np.ndarray:
        return np.array([s.centre_m for s in self.slots]).reshape(-1, 3)

    @property
    def slot_axes(self) -> np.ndarray:
        return np.array([s.axis for s in self.slots]).reshape(-1, 3)

    def to_dict(self) -> dict:
        """JSON-ready dict (metres, world frame); each slot under its :class:`SlotTruth` field names, as in a
        trial record's ``slots_truth``."""
        return {
            "slots": [
                {
                    "slot_type": s.slot_type,
                    "centre_m": list(s.centre_m),
                    "axis": list(s.axis),
                    "length_m": s.length_m,
                    "width_m": s.width_m,
                    "inner_width_m": s.inner_width_m,
                    "height_m": s.height_m,
                }
                for s in self.slots
            ],
            "fixed_end_m": list(self.fixed_end_m),
            "centreline_m": np.asarray(self.centreline_m).tolist(),
            "cable_length_m": self.cable_length_m,
            "cable_diameter_m": self.cable_diameter_m,
        }


@dataclass
class RoutingWorld:
    """A compiled, settled routing world."""

    scenario: Scenario
    layout: Layout
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    data: mujoco.MjData
    camera: CameraModel
    truth: WorldTruth

    @property
    def clamp_rgb(self) -> tuple[float, float, float]:
        """Colour of the fixed-end clamp block, RGB in [0, 1] (the marker perception looks for)."""
        return tuple(float(v) for v in self.scenario.clamp_rgb)

    def renderer(self) -> RgbdRenderer:
        """An RGB-D renderer of the world's camera (close it, or use ``with``)."""
        return RgbdRenderer(self.model, self.camera, CAMERA_NAME)

    def observe(self, renderer: RgbdRenderer | None = None, frame_index: int = 0) -> RgbdFrame:
        """RGB-D frame number ``frame_index`` with the scenario's sensor noise (see :meth:`degrade`)."""
        if renderer is not None:
            return self.degrade(renderer.render(self.data), frame_index)
        with self.renderer() as own:
            return self.degrade(own.render(self.data), frame_index)

    def degrade(self, frame: RgbdFrame, frame_index: int = 0) -> RgbdFrame:
        """``frame`` with the scenario's sensor noise applied, or as is without a noise model.

        The noise is seeded by the scenario and ``frame_index`` (an integer >= 0): the same
        index gives the same noise, different indices independent noise.
        """
        noise = self.scenario.noise_model()
        if noise is None:
            return frame
        if not (isinstance(frame_index, (int, np.integer)) and frame_index >= 0):
            raise DesignError("frame_index", frame_index, "must be an integer >= 0")
        rgb, depth = apply_noise(frame.rgb, frame.depth_m, noise, self.scenario.rng(1, int(frame_index)))
        return RgbdFrame(rgb=rgb, depth_m=depth, camera=frame.camera)


def add_room_lighting(spec: mujoco.MjSpec) -> None:
    """A shadowless top light plus ambient light, so vertical faces are not black."""
    light = add_light(spec)
    light.castshadow = False
    light.diffuse = [0.55, 0.55, 0.55]
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.3, 0.3, 0.3]
    spec.visual.headlight.specular = [0.1, 0.1, 0.1]


def add_clamp(spec: mujoco.MjSpec, layout: Layout, half_size_m: np.ndarray, rgb) -> mujoco.MjsGeom:
    """The fixed-end clamp block of colour ``rgb``, its front face through the first cable vertex."""
    yaw = layout.clamp_yaw_rad
    fixed = np.asarray(layout.fixed_end_m)
    centre = fixed[:2] - half_size_m[0] * np.array([np.cos(yaw), np.sin(yaw)])
    return spec.worldbody.add_geom(
        name="clamp", type=mujoco.mjtGeom.mjGEOM_BOX, size=half_size_m.tolist(),
        pos=[float(centre[0]), float(centre[1]), float(half_size_m[2])], quat=rotation_z(yaw).tolist(),
        rgba=[*map(float, rgb), 1.0], contype=0, conaffinity=0,
    )


def add_slots(spec: mujoco.MjSpec, layout: Layout) -> list[mujoco.MjsBody]:
    """The layout's slots, attached as ``slot1_``, ``slot2_``, ... in routing order."""
    return [add_slot(spec, load_slot(p.slot_type), p.centre_xy_m, p.yaw_rad, prefix=f"slot{j + 1}_")
            for j, p in enumerate(layout.slots)]


def world_spec(
    scenario: Scenario,
    layout: Layout | None = None,
    camera: CameraModel | None = None,
    parts: Sequence[Part] = (),
    include_cable: bool = True,
    cable_edge_m: float = ROUTING_EDGE_M,
) -> mujoco.MjSpec:
    """The uncompiled routing world of ``scenario`` (its sampled layout unless one is given), the cable's flex
    edges about ``cable_edge_m`` long or shorter (:func:`cable_vertices`)."""
    layout = layout or scenario.layout()
    camera = camera or observation_camera()
    cable = scenario.cable_type()
    spec = new_spec(PhysicsSettings(integrator="discrete", timestep_s=0.002), model_name=f"routing_{scenario.seed}")
    add_table(spec)
    add_room_lighting(spec)
    add_slots(spec, layout)
    add_clamp(spec, layout, clamp_half_size_m(cable), scenario.clamp_rgb)
    if include_cable:
        add_flex_cable(
            spec, cable, cable_vertices(layout, cable_edge_m), pin_first_end=True, name=CABLE_NAME,
            flex=FlexSettings(damping_s=0.002),
        )
    add_camera(spec, camera, CAMERA_NAME)
    for part in parts:
        part(spec)
    return spec


def cable_vertices(layout: Layout, edge_m: float = ROUTING_EDGE_M) -> np.ndarray:
    """The flex cable's initial vertices (N, 3), m: the layout's polyline itself when its spacing is within
    ``edge_m``, else a cubic spline through it (by its chord lengths) at equal steps of ``edge_m`` or less (the
    spline's chords within 1 % of them), so that a finer cable keeps the layout's smooth shape rather than its
    15 mm chords."""
    points = layout.points
    if np.max(segment_lengths(points)) <= edge_m * (1 + 1e-9):
        return points
    arc = arc_lengths(points)
    count = int(np.ceil(arc[-1] / edge_m - 1e-9)) + 1
    return CubicSpline(arc, points, axis=0)(np.linspace(0.0, arc[-1], count))


def slot_truth(layout: Layout) -> tuple[SlotTruth, ...]:
    """Slot ground truth of a layout (the slots are static)."""
    truth = []
    for p in layout.slots:
        slot = load_slot(p.slot_type)
        height = mm_to_m(slot.wall_height_mm)
        truth.append(SlotTruth(
            slot_type=slot.name,
            centre_m=(p.centre_xy_m[0], p.centre_xy_m[1], height / 2),
            axis=tuple(float(v) for v in p.axis),
            length_m=mm_to_m(slot.length_mm), width_m=mm_to_m(slot.outer_width_mm),
            inner_width_m=mm_to_m(slot.inner_width_mm), height_m=height,
        ))
    return tuple(truth)


def settle(model: mujoco.MjModel, data: mujoco.MjData, duration_s: float, context: str) -> None:
    """Step ``duration_s`` of simulated time, health-checked (:func:`~nailkit.sim.control.step_until`)."""
    step_until(model, data, context, duration_s=duration_s)


def build_world(
    scenario: Scenario,
    camera: CameraModel | None = None,
    parts: Sequence[Part] = (),
    settle_s: float = SETTLE_S,
    include_cable: bool = True,
    initial_state: Callable[[mujoco.MjModel, mujoco.MjData], None] | None = None,
    cable_edge_m: float = ROUTING_EDGE_M,
) -> RoutingWorld:
    """Compile the routing world, let the cable settle on the table, record the ground truth.

    ``initial_state(model, data)`` sets up the parts' start (e.g. a robot's home keyframe) before settling.
    """
    layout = scenario.layout()
    camera = camera or observation_camera()
    spec = world_spec(scenario, layout, camera, parts, include_cable, cable_edge_m)
    model = compile_spec(spec, f"routing world of scenario seed {scenario.seed}")
    data = mujoco.MjData(model)
    if initial_state is not None:
        initial_state(model, data)
    cable = scenario.cable_type()
    if include_cable:
        settle(model, data, settle_s, f"settling the cable of scenario seed {scenario.seed}")
        centreline = flex_vertices(model, data, f"{CABLE_NAME}_flex")
    else:
        mujoco.mj_forward(model, data)
        centreline = np.empty((0, 3))
    truth = WorldTruth(
        slots=slot_truth(layout),
        centreline_m=centreline,
        fixed_end_m=tuple(float(v) for v in (centreline[0] if len(centreline) else layout.fixed_end_m)),
        cable_length_m=polyline_length(centreline) if len(centreline) else 0.0,
        cable_diameter_m=mm_to_m(cable.diameter_mm),
    )
    return RoutingWorld(scenario, layout, spec, model, data, camera, truth)
