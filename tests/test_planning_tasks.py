"""Synthetic task configurations for the planner tests, and the planner's property tests.

``line_task`` is a hand-checkable scene: slots along +x, the cable curving below them; the
hypothesis strategy draws random but valid scenes (slots progressing away from the fixed end,
a random-walk cable from it).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, reject, settings
from hypothesis import strategies as st

from nailkit.cables import load_cable
from nailkit.errors import PlanningError
from nailkit.geometry.design import default_design
from nailkit.limits import MAX_TASK_RADIUS_M
from nailkit.perception.task_config import SlotEstimate, TaskConfig, orient_along_route
from nailkit.planning.plan import Plan
from nailkit.planning.single_grasp import plan_single_grasp
from nailkit.polyline import polyline_length

CLIP = dict(length_m=0.04, width_m=0.016, height_m=0.022, inner_width_m=0.008)
"""The clip-8mm footprint as perception reports it."""


def slot(x: float, y: float, axis=(1.0, 0.0, 0.0), **sizes) -> SlotEstimate:
    dims = {**CLIP, **sizes}
    return SlotEstimate(centre_m=(x, y, dims["height_m"] / 2), axis=tuple(axis), **dims)


def task_from(slots, nodes, fixed_end=None, cable_diameter_m=0.006) -> TaskConfig:
    nodes = np.asarray(nodes, dtype=float)
    return TaskConfig.build(
        slots=slots, fixed_end_m=nodes[0] if fixed_end is None else fixed_end, nodes_m=nodes,
        cable_length_m=polyline_length(nodes), cable_diameter_m=cable_diameter_m,
        table_normal=(0.0, 0.0, 1.0), table_offset_m=0.0,
    )


def line_task(n_slots: int = 3, n_nodes: int = 20) -> TaskConfig:
    """Slots at x = -0.15, 0, 0.15 (axis +x); the cable from (-0.3, 0) bends to y = -0.1 and runs along x."""
    x = np.linspace(-0.3, 0.3, n_nodes)
    y = -0.1 * (1 - np.exp(-(x + 0.3) / 0.05))
    nodes = np.column_stack([x, y, np.full(n_nodes, 0.003)])
    return task_from([slot(sx, 0.0) for sx in (-0.15, 0.0, 0.15)[:n_slots]], nodes)


@st.composite
def random_tasks(draw) -> TaskConfig:
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    k = draw(st.integers(1, 3))
    fixed = np.array([-0.3, 0.0, 0.003])
    centres, point = [], fixed[:2].copy()
    for _ in range(k):
        heading = rng.uniform(-math.pi / 3, math.pi / 3)
        point = point + rng.uniform(0.1, 0.2) * np.array([math.cos(heading), math.sin(heading)])
        centres.append(point.copy())
    q = draw(st.integers(2, 30))
    step = rng.uniform(0.01, 0.04)
    turns = np.cumsum(rng.normal(0.0, 0.3, q - 1)) + rng.uniform(-math.pi, math.pi)
    walk = np.vstack([[0.0, 0.0], np.cumsum(step * np.column_stack([np.cos(turns), np.sin(turns)]), axis=0)])
    nodes = np.column_stack([fixed[:2] + walk, np.full(q, fixed[2])])
    assume(np.max(np.linalg.norm(nodes, axis=1)) <= MAX_TASK_RADIUS_M)  # a longer walk is refused as input
    sizes = [dict(CLIP), dict(length_m=0.054, width_m=0.028, height_m=0.032, inner_width_m=0.018)]
    dims = [sizes[int(rng.integers(2))] for _ in range(k)]
    centres3 = np.array([[c[0], c[1], d["height_m"] / 2] for c, d in zip(centres, dims)])
    angles = rng.uniform(-math.pi / 4, math.pi / 4, k) + np.arctan2(
        *(np.diff(np.vstack([fixed[:2], centres]), axis=0).T[::-1])
    )
    axes = orient_along_route(np.column_stack([np.cos(angles), np.sin(angles), np.zeros(k)]), fixed, centres3)
    slots = [SlotEstimate(centre_m=tuple(c), axis=tuple(a), **d) for c, a, d in zip(centres3, axes, dims)]
    return task_from(slots, nodes, fixed_end=fixed)


PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


UNPLANNABLE = ("every node lies inside a collision circle", "no grasp candidate", "no insert arc")
"""The reasons a random scene may have no plan; any other PlanningError fails the property. "no insert arc": a
slot whose G_j stands right above the previous insert's end, the centre of its arc (a random task can place a slot
there; no circle about that centre leads down)."""


def _plan(task):
    try:
        return plan_single_grasp(task, default_design(), load_cable("usb-6mm"))
    except PlanningError as exc:
        if not any(reason in str(exc) for reason in UNPLANNABLE):
            raise
        reject()


@PROPERTY
@given(random_tasks())
def test_chosen_node_is_always_a_candidate(task):
    plan = _plan(task)
    assert plan.vote.node_index in plan.vote.candidates
    assert sum(plan.vote.votes) == 50
    assert Plan.from_json(plan.to_json()) == plan


@PROPERTY
@given(random_tasks())
def test_every_waypoint_keeps_the_nail_tips_above_the_table(task):
    plan = _plan(task)
    lowest_tcp = plan.table_height_m + plan.hand.h_g_m
    for sequence in (plan.routing, *plan.adjust_steps):
        z = sequence.waypoints.positions()[:, 2]
        assert z.min() >= lowest_tcp - 1e-12
        assert np.all(np.diff(sequence.waypoints.t_s) > 0)


@PROPERTY
@given(random_tasks())
def test_insert_arc_grows_from_its_distance_to_the_previous_guide_point(task):
    plan = _plan(task)
    w = plan.routing.waypoints
    positions, index = w.positions(), np.array(w.primitive)
    for n, primitive in enumerate(plan.routing.primitives):
        if primitive.name != "insert":
            continue
        centre = np.array(plan.arc_centre_m[primitive.slot - 1]) + (0.0, 0.0, plan.tcp_above_g_m)
        radius = np.linalg.norm(np.array(plan.g_m[primitive.slot]) - np.array(plan.arc_centre_m[primitive.slot - 1]))
        points = positions[index == n]
        assert len(points) >= 2
        distances = np.linalg.norm(points - centre, axis=1)
        assert distances[0] == pytest.approx(radius, rel=1e-12)
        assert distances[-1] == pytest.approx(radius + primitive.radius_growth_m, rel=1e-12)
        assert primitive.radius_growth_m >= 0 and np.all(np.diff(distances) >= -1e-12)  # grows with the angle
        assert np.all(np.diff(points[:, 2]) < 0)  # descending
        times = np.array(w.t_s)[index == n]
        speed = np.linalg.norm(np.diff(points, axis=0), axis=1) / np.diff(times)
        np.testing.assert_allclose(speed, plan.settings.insert_speed_m_s, rtol=1e-9)


def test_line_task_is_clear_and_routes_every_slot():
    plan = _plan(line_task())
    assert plan.clear and not plan.adjust_steps
    names = [p.name for p in plan.routing.primitives]
    assert names == ["grasp"] + ["offset", "guide", "insert"] * 3 + ["release"]


def test_a_climb_cut_short_by_the_next_keep_out_has_no_zero_length_step():
    """Found by hypothesis: the climb's vertical rest landed on its last point (a step of no time, t_s not rising)."""
    slots = (SlotEstimate(centre_m=(-0.14199377021961243, -0.1181880081016053, 0.011),
                          axis=(0.9972798472270631, 0.07370825133433717, 0.0), length_m=0.04, width_m=0.016,
                          height_m=0.022, inner_width_m=0.008),
             SlotEstimate(centre_m=(-0.06971428566204957, -0.04495375122609645, 0.016),
                          axis=(0.28026491153664124, 0.9599226944714656, 0.0), length_m=0.054, width_m=0.028,
                          height_m=0.032, inner_width_m=0.018))
    direction = (-0.28196679702410016, 0.9594241634313625, 0.0)
    task = TaskConfig(slots=slots, fixed_end_m=(-0.3, 0.0, 0.003),
                      nodes=((-0.3, 0.0, 0.003), (-0.30986249778650465, 0.033558272775472006, 0.003)),
                      directions=(direction, direction), cable_length_m=0.0349775146953267, cable_diameter_m=0.006,
                      table_normal=(0.0, 0.0, 1.0), table_offset_m=0.0)
    plan = plan_single_grasp(task, default_design(), load_cable("usb-6mm"))
    assert np.all(np.diff(plan.routing.waypoints.t_s) > 0)
