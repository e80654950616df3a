"""The pick-and-place baseline's pinch, lift and carry of one cable, planned from the truth: does the pinch hold?

A contact test of the flat pads, not a routing trial: the task is built from the settled world's truth
(:func:`truth_task`: the slots, the centreline as nodes) instead of perception, so that only the pinch
is measured. The plan is the baseline's own for slot 1 (:func:`~nailkit.planning.pick_and_place.plan_pick_and_place`:
its grasp node, squeeze, carry height, speeds and wrist turn); the routing executor runs it on the arm
(grasp, place, release) with the jaws commanded below the cable and force-limited to the plan's squeeze,
as the trial does (:func:`~nailkit.routing.trial.pinch_sequence`, :func:`~nailkit.routing.trial.squeeze_command_mm`).

Slip (:class:`SlipProbe`, sampled every control period): the material coordinate of the cable point nearest the
pinch point (:func:`material_arc_m`: its arc length from the fixed end in the settled cable, so that the cable's
own stretch under the carry's tension, up to about 1 % of its length, is not counted as slip), from the start of
the held window (jaws closed, before the lift) to the end of the carry (the place's travel with the wrist turn,
before its descent into the slot), and the largest growth of its distance from the pinch point meanwhile; the
slip to the end of the descent (the last sample before the jaws open) separately.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from nailkit.units import m_to_mm

NODE_SPACING_M = 0.01
"""Spacing of the truth task's cable nodes along the centreline, m (perception's are 4 mm to a radius apart)."""


def truth_task(world, node_spacing_m: float = NODE_SPACING_M):
    """The :class:`~nailkit.perception.task_config.TaskConfig` of a settled routing world's truth (m)."""
    from nailkit.perception.task_config import SlotEstimate, TaskConfig
    from nailkit.polyline import arc_lengths

    truth = world.truth
    slots = [SlotEstimate(centre_m=s.centre_m, axis=s.axis, length_m=s.length_m, width_m=s.width_m,
                          height_m=s.height_m, inner_width_m=s.inner_width_m) for s in truth.slots]
    line = np.asarray(truth.centreline_m, dtype=float)
    arcs = arc_lengths(line)
    targets = np.arange(0.0, arcs[-1], node_spacing_m)
    nodes = np.column_stack([np.interp(targets, arcs, line[:, k]) for k in range(3)])
    return TaskConfig.build(slots, truth.fixed_end_m, nodes, truth.cable_length_m, truth.cable_diameter_m,
                            (0.0, 0.0, 1.0), 0.0)


def material_arc_m(point_m, vertices_m, rest_arcs_m) -> tuple[float, float]:
    """(material coordinate m, distance m) of the point of the polyline ``vertices_m`` (N, 3) nearest ``point_m``:
    its segment's rest arc length ``rest_arcs_m`` (N,) plus its fraction of that segment's rest length."""
    a, b = vertices_m[:-1], vertices_m[1:]
    seg = b - a
    along = np.einsum("nk,nk->n", point_m[None, :] - a, seg)
    t = np.clip(along / np.maximum(np.einsum("nk,nk->n", seg, seg), 1e-18), 0.0, 1.0)
    distance = np.linalg.norm(point_m[None, :] - (a + t[:, None] * seg), axis=1)
    k = int(np.argmin(distance))
    return float(rest_arcs_m[k] + t[k] * (rest_arcs_m[k + 1] - rest_arcs_m[k])), float(distance[k])


class SlipProbe:
    """Samples the cable point nearest the pinch point (``hold_m`` below the TCP along the tool's z, between the
    pads at the height the plan holds the cable's centre); rides on the executor's per-control-period recorder
    hook. The pinch point, not the TCP: a cable turning in the pads about their normal would move the point
    nearest the TCP along it by (TCP to cable) x sin(turn) without slipping."""

    def __init__(self, scene, hold_m: float):
        from nailkit.routing_world.routing_scene import HAND
        from nailkit.sim.gripper import TCP_SITE

        from nailkit.polyline import arc_lengths

        self.scene, self.hold_m = scene, float(hold_m)
        self._rest = arc_lengths(np.asarray(scene.world.truth.centreline_m, dtype=float))
        self._tcp = scene.model.site(HAND + TCP_SITE).id
        self.samples: list[tuple[float, str, float, float, int, float]] = []
        """(time s, phase label, material coordinate of the cable point nearest the pinch point m, its distance m,
        the fewer contacts of the two jaws on the cable, the weaker jaw's normal force N)."""

    def maybe_capture(self, model, data, label: str = "") -> bool:
        from nailkit.sim.cable import flex_vertices
        from nailkit.routing_world.world import CABLE_NAME

        vertices = flex_vertices(model, data, f"{CABLE_NAME}_flex")
        pinch = data.site_xpos[self._tcp] + self.hold_m * data.site_xmat[self._tcp].reshape(3, 3)[:, 2]
        arc, distance = material_arc_m(pinch, vertices, self._rest)
        jaws = self.scene.contacts(data).values()
        self.samples.append((float(data.time), label, arc, distance,
                             min(c.count for c in jaws), min(c.normal_sum_n for c in jaws)))
        return False

    def close(self) -> None:
        pass


@dataclass(frozen=True)
class CarryResult:
    """One pinch-lift-carry (mm, N, deg, s)."""

    cable: str
    """Catalogue cable name."""
    seed: int
    """Scenario seed."""
    event: str
    """The executor's reason-C event ("kind during phase"), "" if none stopped the run."""
    slip_mm: float
    """Material coordinate of the cable point at the pinch point, end of the carry (the place's travel, before its
    descent) minus start of the held window, mm (positive: the cable was pulled through the pads towards the free
    end); NaN if the run stopped before the held window."""
    max_offset_mm: float
    """Largest growth of the distance from the pinch point to the cable over the carry, mm (the cable pulled out
    of the pads sideways or down)."""
    max_slip_mm: float
    """Largest magnitude of the slip over the carry, mm (a cable turning back and forth in the pads ends near 0)."""
    placed_slip_mm: float
    """As ``slip_mm``, to the end of the place's descent (the slot's walls and the table may push the cable)."""
    squeeze_n: float
    """The squeeze (the jaws' force limit), N."""
    peak_squeeze_n: float
    """The executor's peak grip force (the weaker jaw, window mean), N."""
    turn_deg: float
    """The wrist turn from the grasp yaw to the place yaw, deg."""
    carried_mm: float
    """Horizontal distance from the grasp to the place point, mm."""
    held_s: float
    """Duration of the carry measured (held window start to the end of the travel), s."""
    wall_time_s: float
    """Wall-clock time of the run, s."""
    min_contacts: int
    """Fewest contacts of the weaker jaw on the cable over the carry."""
    samples: tuple = field(default=(), repr=False)
    """(time s, phase, slip so far mm, offset growth mm, contacts, normal force N) every control period of the
    held window."""

    def held(self, tolerance_mm: float) -> bool:
        """No event, and over the carry the cable slipped along the pads and away from the pinch point by at most
        ``tolerance_mm`` (mm)."""
        return not self.event and self.max_slip_mm <= tolerance_mm and self.max_offset_mm <= tolerance_mm


def carry_cable(scenario, scene_settings=None, design=None, squeeze_n: float | None = None) -> CarryResult:
    """Pinch, lift and carry the cable of a :class:`~nailkit.routing_world.scenario.Scenario`'s routing world to its
    slot 1 (module docstring); ``scene_settings`` default: flat pads with their default contact, ``design``: the shipped
    one, ``squeeze_n``: the plan's squeeze (None) or this force, N, within the gripper's settable range."""
    from nailkit.cables import load_cable
    from nailkit.geometry.design import default_design
    from nailkit.planning.pick_and_place import plan_pick_and_place
    from nailkit.planning.settings import PickAndPlaceSettings
    from nailkit.routing.executor import Executor, ExecutorSettings, TrialStopped, held_window_s
    from nailkit.routing.trial import closing_at_plan_speed, pinch_sequence, squeeze_command_mm
    from nailkit.routing_world.routing_scene import SceneSettings, build_routing_scene

    started = time.perf_counter()
    design = design or default_design()
    cable = load_cable(scenario.cable)
    planner = PickAndPlaceSettings()
    scene = build_routing_scene(scenario, design,
                                closing_at_plan_speed(scene_settings or SceneSettings(pads="flat"), planner))
    plan = plan_pick_and_place(truth_task(scene.world), design, cable, 1, planner)
    squeeze = plan.hand.tight_force_n if squeeze_n is None else float(squeeze_n)
    scene.set_jaw_force_limit(squeeze)
    command = squeeze_command_mm(scene, plan.hand.tight_stroke_mm, squeeze)
    sequence = pinch_sequence(plan.routing, plan.hand.tight_stroke_mm, command)
    probe = SlipProbe(scene, plan.hold_depth_m)
    settings = ExecutorSettings()
    executor = Executor(scene, settings, recorder=probe)
    event = ""
    try:
        executor.run_sequence(sequence)
    except TrialStopped as stop:
        event = f"{stop.event.kind} during {stop.event.primitive}"
    held_start, _ = held_window_s(sequence)
    w = sequence.waypoints
    place_index = [p.name for p in sequence.primitives].index("place")
    travelled = w.t_s[sequence.primitives[place_index].above_row(w, place_index)]  # arrived, before the descent
    streamed = [s for s in probe.samples if not s[1].startswith("approach")]
    slip, largest, offset, placed, samples, held_s, fewest = math.nan, math.nan, math.nan, math.nan, (), 0.0, 0
    if streamed:
        t0 = streamed[0][0]  # the stream's start, to one control period
        t_start, t_end = t0 + held_start + settings.reference_window_s, t0 + travelled + settings.reference_window_s
        window = [s for s in streamed if s[0] >= t_start and s[1] != f"release_{plan.slot}"]
        carry_window = [s for s in window if s[0] <= t_end]
        if carry_window:
            arc0, distance0 = window[0][2], window[0][3]
            slip = m_to_mm(carry_window[-1][2] - arc0)
            largest = m_to_mm(max(abs(s[2] - arc0) for s in carry_window))
            offset = m_to_mm(max(s[3] for s in carry_window) - distance0)
            placed = m_to_mm(window[-1][2] - arc0)
            samples = tuple((s[0], s[1], m_to_mm(s[2] - arc0), m_to_mm(s[3] - distance0), s[4], s[5]) for s in window)
            held_s = carry_window[-1][0] - carry_window[0][0]
            fewest = min(s[4] for s in carry_window)
    grasp, place = plan.routing.primitives[0], plan.routing.primitives[1]
    turn = math.degrees(abs(math.remainder(place.yaw_rad - grasp.yaw_rad, 2 * math.pi)))
    carried = float(np.hypot(place.position_m[0] - grasp.position_m[0], place.position_m[1] - grasp.position_m[1]))
    return CarryResult(cable=cable.name, seed=int(scenario.seed), event=event, slip_mm=slip, max_offset_mm=offset,
                       max_slip_mm=largest, placed_slip_mm=placed,
                       squeeze_n=squeeze, peak_squeeze_n=executor.peak_squeeze_n, turn_deg=turn,
                       carried_mm=m_to_mm(carried), held_s=held_s, wall_time_s=time.perf_counter() - started,
                       min_contacts=fewest, samples=samples)
