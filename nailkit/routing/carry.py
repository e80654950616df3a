"""The pick-and-place baseline's pinch, lift and carry of one cable, planned from the truth: does the pinch hold?

A contact test of the flat pads, not a routing trial: the task is built from the settled world's truth
(:func:`truth_task`: the slots, the centreline as nodes) instead of perception, so that only the pinch
is measured. The plan is the baseline's own for slot 1 (:func:`~nailkit.planning.pick_and_place.plan_pick_and_place`:
its grasp node, squeeze, carry height, speeds and wrist turn); the routing executor runs it on the arm
(grasp, place, release) with the jaws commanded below the cable and force-limited to the plan's squeeze,
as the trial does (:func:`~nailkit.routing.trial.pinch_sequence`, :func:`~nailkit.routing.trial.squeeze_command_mm`).

Slip (:class:`SlipProbe`, sampled every control period): the arc length from the fixed end (m; the flex
edges are inextensible, so it is a material coordinate) of the cable point nearest the pinch point, from the start of
the held window (jaws closed, before the lift) to the end of the place (the last sample before the jaws
open), and the largest growth of its distance from the pinch point meanwhile.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from nailkit.polyline import project_on_polyline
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


class SlipProbe:
    """Samples the cable point nearest the pinch point (``hold_m`` below the TCP along the tool's z, between the
    pads at the height the plan holds the cable's centre); rides on the executor's per-control-period recorder
    hook. The pinch point, not the TCP: a cable turning in the pads about their normal would move the point
    nearest the TCP along it by (TCP to cable) x sin(turn) without slipping."""

    def __init__(self, scene, hold_m: float):
        from nailkit.sim.routing_scene import HAND
        from nailkit.sim.gripper import TCP_SITE

        self.scene, self.hold_m = scene, float(hold_m)
        self._tcp = scene.model.site(HAND + TCP_SITE).id
        self.samples: list[tuple[float, str, float, float, int, float]] = []
        """(time s, phase label, arc length of the cable point nearest the pinch point m, its distance from it m,
        the fewer contacts of the two jaws on the cable, the weaker jaw's normal force N)."""

    def maybe_capture(self, model, data, label: str = "") -> bool:
        from nailkit.sim.cable import flex_vertices
        from nailkit.sim.world import CABLE_NAME

        vertices = flex_vertices(model, data, f"{CABLE_NAME}_flex")
        pinch = data.site_xpos[self._tcp] + self.hold_m * data.site_xmat[self._tcp].reshape(3, 3)[:, 2]
        distance, arc = project_on_polyline(pinch[None, :], vertices)
        jaws = self.scene.contacts(data).values()
        self.samples.append((float(data.time), label, float(arc[0]), float(distance[0]),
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
    """Arc length of the cable point at the pinch point, end of the place minus start of the held window, mm
    (positive: the cable was pulled through the pads towards the free end); NaN if the run stopped before."""
    max_offset_mm: float
    """Largest growth of the distance from the pinch point to the cable over the held window, mm (the cable
    pulled out of the pads sideways or down)."""
    squeeze_n: float
    """The squeeze (the jaws' force limit), N."""
    peak_squeeze_n: float
    """The executor's peak grip force (the weaker jaw, window mean), N."""
    turn_deg: float
    """The wrist turn from the grasp yaw to the place yaw, deg."""
    carried_mm: float
    """Horizontal distance from the grasp to the place point, mm."""
    held_s: float
    """Duration of the held window measured, s."""
    wall_time_s: float
    """Wall-clock time of the run, s."""
    min_contacts: int
    """Fewest contacts of the weaker jaw on the cable over the held window."""
    samples: tuple = field(default=(), repr=False)
    """(time s, phase, slip so far mm, offset growth mm, contacts, normal force N) every control period of the
    held window."""

    def held(self, tolerance_mm: float) -> bool:
        """No event and the cable slipped less than ``tolerance_mm`` relative to the pads."""
        return not self.event and math.isfinite(self.slip_mm) and abs(self.slip_mm) <= tolerance_mm


def carry_cable(scenario, scene_settings=None, design=None, squeeze_n: float | None = None) -> CarryResult:
    """Pinch, lift and carry the cable of a :class:`~nailkit.sim.scenario.Scenario`'s routing world to its slot 1
    (module docstring); ``scene_settings`` default: flat pads with their default contact, ``design``: the shipped
    one, ``squeeze_n``: the plan's squeeze (None) or this force, N, within the gripper's settable range."""
    from nailkit.cables import load_cable
    from nailkit.geometry.design import default_design
    from nailkit.planning.pick_and_place import plan_pick_and_place
    from nailkit.routing.executor import Executor, ExecutorSettings, TrialStopped, held_window_s
    from nailkit.routing.trial import pinch_sequence, set_gripper_force, squeeze_command_mm
    from nailkit.sim.routing_scene import SceneSettings, build_routing_scene

    started = time.perf_counter()
    design = design or default_design()
    cable = load_cable(scenario.cable)
    scene = build_routing_scene(scenario, design, scene_settings or SceneSettings(pads="flat"))
    plan = plan_pick_and_place(truth_task(scene.world), design, cable, 1)
    set_gripper_force(scene, plan)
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
    streamed = [s for s in probe.samples if not s[1].startswith("approach")]
    slip, offset, samples, held_s, fewest = math.nan, math.nan, (), 0.0, 0
    if streamed:
        t_start = streamed[0][0] + held_start + settings.reference_window_s
        window = [s for s in streamed if s[0] >= t_start and s[1] != f"release_{plan.slot}"]
        if window:
            arc0, distance0 = window[0][2], window[0][3]
            slip = m_to_mm(window[-1][2] - arc0)
            offset = m_to_mm(max(s[3] for s in window) - distance0)
            samples = tuple((s[0], s[1], m_to_mm(s[2] - arc0), m_to_mm(s[3] - distance0), s[4], s[5]) for s in window)
            held_s = window[-1][0] - window[0][0]
            fewest = min(s[4] for s in window)
    grasp, place = plan.routing.primitives[0], plan.routing.primitives[1]
    turn = math.degrees(abs(math.remainder(place.yaw_rad - grasp.yaw_rad, 2 * math.pi)))
    carried = float(np.hypot(place.position_m[0] - grasp.position_m[0], place.position_m[1] - grasp.position_m[1]))
    return CarryResult(cable=cable.name, seed=int(scenario.seed), event=event, slip_mm=slip, max_offset_mm=offset,
                       squeeze_n=squeeze, peak_squeeze_n=executor.peak_squeeze_n, turn_deg=turn,
                       carried_mm=m_to_mm(carried), held_s=held_s, wall_time_s=time.perf_counter() - started,
                       min_contacts=fewest, samples=samples)
