"""The planner's formulas against hand-computed cases: voting, circles, offsets, strokes, timing, JSON."""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
from test_planning_tasks import line_task, slot, task_from

from nailkit.cables import load_cable
from nailkit.errors import DesignError, InputFileError, PlanningError
from nailkit.model.tight import TightModel
from nailkit.frames import line_yaw, nearest_line_yaw, tool_rotation
from nailkit.planning.hand import footprint_radius_mm, hand_parameters, slack_stroke_mm
from nailkit.planning.inputs import check_cable_fits, task_from_document
from nailkit.planning.plan import Plan
from nailkit.planning.preprocess import adjust_progress, clamp_keep_out_m, plan_adjustments, preprocess
from nailkit.slots import slot_radius_m
from nailkit.planning.primitives import APPROACH, TRAVEL, Insert, segment_duration
from nailkit.planning.settings import PlannerSettings
from nailkit.planning.single_grasp import _insert, guide_points, held_stretch_excess_m, plan_single_grasp, slot_offsets
from nailkit.planning.voting import candidate_indices, distance_scores, vote, vote_grasp_node, weight_pairs

USB6 = load_cable("usb-6mm")


# --- voting -------------------------------------------------------------------------------------

def test_weight_pairs_follow_the_paper():
    w_d, w_theta = weight_pairs()
    k = np.arange(1, 51)
    np.testing.assert_allclose(w_theta, 0.02 * (k - 1), atol=1e-15)
    np.testing.assert_allclose(w_d, 1 - 0.02 * (k - 1), atol=1e-15)


def test_candidates_are_the_nodes_whose_length_is_below_the_fixed_end_distance():
    # L_i = 0.7 / 20 * i = 0.035 i < 0.15  <=>  i <= 4
    assert candidate_indices(20, 0.7, 0.15).tolist() == [0, 1, 2, 3]
    assert candidate_indices(16, 0.8, 0.2).tolist() == [0, 1, 2]  # L_4 = 0.8 / 16 * 4 = 0.2 is not below
    assert distance_scores([0.3, 0.3]).tolist() == [1.0, 1.0]  # D_max = D_min


def test_vote_decides_when_distance_and_angle_disagree():
    # A best by distance, B best by angle. Scores with t = w_Theta: A = 1 - 0.6 t, B = t, C = 0.8 - 0.15 t.
    # A > C iff t < 0.444 (t = 0 .. 0.44: 23 votes); C > B iff t < 0.696 (t = 0.46 .. 0.68: 12); B: 0.70 .. 0.98: 15.
    winner, votes = vote([1.0, 0.0, 0.8], [0.4, 1.0, 0.65])
    assert votes.tolist() == [23, 15, 12]
    assert winner == 0  # while the balanced score would pick C (0.725 > 0.7)


def test_frequency_tie_goes_to_the_higher_balanced_score():
    # B = 0.9 t, A = 1 - t, C = 0.75 - 0.4 t: A wins t <= 0.40 (21), B wins t >= 0.58 (21), C the 8 between.
    # Balanced: B 0.45, A 0.5, so A (the second candidate) wins the tie, not the lower index.
    winner, votes = vote([0.0, 1.0, 0.75], [0.9, 0.0, 0.35])
    assert votes.tolist() == [21, 21, 8]
    assert winner == 1


def test_one_candidate_takes_every_vote():
    winner, votes = vote([1.0], [0.3])
    assert winner == 0 and votes.tolist() == [50]


def test_vote_grasp_node_from_geometry():
    # S_1 at the origin, O_1 = +x; fixed end 0.35 m away; six nodes, L = 0.6 (L_i = 0.1 i): candidates N1..N3.
    # D = 0.3, 0.2, 0.1 -> D_norm 0, 0.5, 1; line angles 0, 36 (direction reversed), 72 deg -> Theta_norm 1, 0.6, 0.2.
    # Scores: N1 = t, N2 = 0.5 + 0.1 t, N3 = 1 - 0.8 t: N3 wins t <= 0.54 (28 votes), N1 t >= 0.56 (22), N2 never.
    s1, o1 = (0.0, 0.0, 0.01), (1.0, 0.0, 0.0)
    nodes = [
        (-0.3, 0.0, 0.01),
        (-0.2, 0.0, 0.01),
        (0.0, -0.1, 0.01),
        (0.1, -0.2, 0.01),
        (0.2, -0.3, 0.01),
        (0.3, -0.3, 0.01),
    ]
    a36, a72 = math.radians(36), math.radians(72)
    directions = [(1, 0, 0), (-math.cos(a36), -math.sin(a36), 0), (math.cos(a72), math.sin(a72), 0)] + [(1, 0, 0)] * 3
    table = vote_grasp_node(nodes, directions, 0.6, (-0.35, 0.0, 0.01), s1, o1)
    assert table.candidates == (1, 2, 3)
    np.testing.assert_allclose(table.distance_m, [0.3, 0.2, 0.1], rtol=1e-12)
    np.testing.assert_allclose(table.d_norm, [0.0, 0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(table.theta_norm, [1.0, 0.6, 0.2], atol=1e-12)
    assert table.votes == (22, 0, 28) and table.node_index == 3


def test_no_candidate_is_a_planning_error_naming_the_distances():
    with pytest.raises(PlanningError, match="L_1 = L_total / n = 0.2000 m .* 0.1000 m"):
        vote_grasp_node([(0, 0, 0), (1, 0, 0)], [(1, 0, 0)] * 2, 0.4, (0, 0, 0), (0.1, 0, 0), (1, 0, 0))


# --- preprocessing --------------------------------------------------------------------------------

def test_slot_radius_is_half_the_footprint_diagonal():
    assert slot_radius_m(0.04, 0.03) == pytest.approx(0.025, rel=1e-12)


def test_adjustment_by_hand():
    # R_c = 0.06 about the origin; nodes along y = 0.03 at x = -0.1 .. 0.1: N2, N3, N4 inside, N3 closest.
    # V_a = 0.06 (0, 1); T = (0, 0.06) - (0, 0.03) = (0, 0.03). N1 and N5 are both two steps away: N5 (free end side).
    nodes = [(x, 0.03, 0.003) for x in (-0.1, -0.05, 0.0, 0.05, 0.1)]
    (step,) = plan_adjustments(nodes, [(0.0, 0.0, 0.011)], [(1.0, 0.0, 0.0)], [0.06])
    assert (step.slot, step.closest_node, step.adjust_node) == (1, 3, 5)
    np.testing.assert_allclose(step.vector_m, (0.0, 0.06, 0.0), atol=1e-15)
    np.testing.assert_allclose(step.translation_m, (0.0, 0.03, 0.0), atol=1e-15)


def test_fixed_end_is_never_the_adjust_node_and_a_node_on_the_centre_moves_across_the_axis():
    nodes = [(-0.1, 0.0, 0.0), (0.0, 0.0, 0.0), (0.2, 0.0, 0.0)]
    (step,) = plan_adjustments(nodes, [(0.0, 0.0, 0.01)], [(1.0, 0.0, 0.0)], [0.15])
    assert step.closest_node == 2 and step.adjust_node == 3  # N1 is outside too, and as near, but clamped
    np.testing.assert_allclose(step.vector_m, (0.0, 0.15, 0.0), atol=1e-15)


def test_no_node_nearer_the_clamp_than_its_keep_out_is_grasped_to_adjust():
    # R_c = 0.07 about (-0.03, 0); nodes along y = 0.03 at x = -0.15 .. 0.1: N3 closest, N3 and N4 inside. N2 is the
    # nearest outside node, but 0.05 m from the clamp along the chain: with a 0.06 m keep-out N5 is grasped instead.
    nodes = [(x, 0.03, 0.003) for x in (-0.15, -0.1, -0.05, 0.0, 0.05, 0.1)]
    args = ([(-0.03, 0.0, 0.011)], [(1.0, 0.0, 0.0)], [0.07])
    (near,) = plan_adjustments(nodes, *args)
    (kept,) = plan_adjustments(nodes, *args, keep_out_m=0.06)
    assert (near.closest_node, near.adjust_node, kept.adjust_node) == (3, 2, 5)
    # with no node outside the circles beyond the keep-out, the slot is not adjusted (the planner stops asking)
    assert plan_adjustments(nodes[:5], *args, keep_out_m=0.21) == ()
    # a clamped cantilever lifted 30 mm under 10 N: (3 EI h / F)^(1/3); no keep-out at 0 N (the setting's off)
    assert clamp_keep_out_m(0.0942, 0.03, 10.0) == pytest.approx((3 * 0.0942 * 0.03 / 10.0) ** (1 / 3))
    assert clamp_keep_out_m(0.0942, 0.03, 0.0) == 0.0


def test_a_look_after_every_adjust_step_plans_one_step_per_round(design):
    """Two slots with a node in their circles: one step each in the paper's round; with adjust_steps_per_look 1 only
    the first slot's, the second planned from the next look."""
    task = task_from(
        [slot(-0.15, 0.0), slot(0.0, 0.0)],
        [(-0.3, 0.0, 0.003), (-0.2, -0.02, 0.003), (-0.15, -0.03, 0.003), (-0.05, -0.1, 0.003), (0.0, -0.03, 0.003),
         (0.1, -0.1, 0.003)],
    )
    both = preprocess(task, 0.037, adjust_round=0, max_rounds=3)
    (first,) = preprocess(task, 0.037, adjust_round=0, max_rounds=3, steps_per_look=1).adjustments
    assert [a.slot for a in both.adjustments] == [1, 2] and first == both.adjustments[0]
    plan = plan_single_grasp(task, design, USB6, PlannerSettings(adjust_steps_per_look=1))
    assert len(plan.adjust_steps) == 1 and len(plan_single_grasp(task, design, USB6).adjust_steps) == 2
    for bad in ({"adjust_steps_per_look": -1}, {"adjust_steps_per_look": 1.5}, {"clamp_lift_force_n": -1.0}):
        with pytest.raises(DesignError, match=next(iter(bad))):
            PlannerSettings(**bad).validate()


def test_the_grasp_vote_can_leave_out_nodes_inside_a_collision_circle(design):
    """A cable passing 0.04 m from each slot (R_c = R_s + R_g = 0.06 m): the paper's vote takes the candidate nearest
    S_1, inside its circle (N9, 0.048 m); with grasp_clear_of_circles the winner is the best candidate outside it."""
    x = np.linspace(-0.3, 0.3, 40)
    nodes = np.column_stack([x, -0.04 * (1 - np.exp(-(x + 0.3) / 0.03)), np.full(40, 0.003)])
    task = task_from([slot(sx, 0.0) for sx in (-0.15, 0.0, 0.15)], nodes)
    plain = plan_single_grasp(task, design, USB6)
    clear = plan_single_grasp(task, design, USB6, PlannerSettings(grasp_clear_of_circles=True))
    r_c = plain.preprocessing.collision_radius_m[0]
    distance = {n: d for n, d in zip(plain.vote.candidates, plain.vote.distance_m)}
    assert distance[plain.vote.node_index] < r_c <= distance[clear.vote.node_index]
    assert all(distance[n] < r_c for n in plain.vote.candidates if n > clear.vote.node_index)


def test_adjust_rounds_run_out():
    task = task_from(
        [slot(-0.15, 0.0)], [(-0.3, 0.0, 0.003), (-0.16, 0.01, 0.003), (0.0, 0.0, 0.003), (0.1, 0.0, 0.003)]
    )
    first = preprocess(task, 0.037, adjust_round=0, max_rounds=3)
    assert first.adjustments and not first.clear
    last = preprocess(task, 0.037, adjust_round=3, max_rounds=3)
    assert last.adjustments == () and last.inside == ((1, 2),) and not last.clear


def test_a_round_that_did_not_move_the_cable_is_not_asked_again():
    """The nearest node, 0.01 m from the slot's centre, was asked out to R_c; perceived after the round, the plan
    asks again only if it came at least min_progress of the way (here R_c = R_s + 0.037)."""
    nodes = [(-0.3, 0.0, 0.003), (-0.16, 0.01, 0.003), (0.0, 0.0, 0.003), (0.1, 0.0, 0.003)]
    first = preprocess(task_from([slot(-0.15, 0.0)], nodes), 0.037, adjust_round=0, max_rounds=3)
    (step,) = first.adjustments
    for moved, stalled in ((0.1, True), (0.3, False)):  # the nearest node moved outwards by this share of |T|
        x, y = np.array([-0.16, 0.01]) + moved * np.asarray(step.translation_m[:2])  # along T, which is radial
        after = task_from([slot(-0.15, 0.0)], [nodes[0], (x, y, 0.003), *nodes[2:]])
        assert adjust_progress(first, after.node_array, after.slot_centres) == pytest.approx(moved, abs=0.02)
        again = preprocess(after, 0.037, adjust_round=1, max_rounds=3, previous=first, min_progress=0.25)
        assert again.stalled is stalled and bool(again.adjustments) is not stalled and not again.clear
    assert not preprocess(after, 0.037, adjust_round=1, max_rounds=3, previous=first, min_progress=0.0).stalled


def test_a_stalled_plan_routes_and_says_so(design):
    task = task_from(
        [slot(-0.15, 0.0), slot(0.0, 0.0)],
        [(-0.3, 0.0, 0.003), (-0.2, -0.02, 0.003), (-0.15, -0.03, 0.003), (-0.05, -0.1, 0.003), (0.1, -0.1, 0.003)],
    )
    first = plan_single_grasp(task, design, USB6)
    again = plan_single_grasp(task, design, USB6, adjust_round=1, previous=first.preprocessing)  # nothing moved
    assert first.adjust_steps and not again.adjust_steps and again.preprocessing.stalled
    assert again.to_dict()["next"] == "route" and Plan.from_json(again.to_json()) == again


# --- hand: R_g and strokes --------------------------------------------------------------------------

def test_footprint_radius_by_hand(design):
    # the default set (R_i 14.5, t_tip 1.2): d_open = 2*14.5 + 6 + 2*5 = 45; across 22.5 + 6 (mount) + 7.5 (pad) = 36;
    # along max(26, 27) / 2 = 13.5.
    hand = hand_parameters(design, USB6, 0.1, PlannerSettings())
    assert hand.open_stroke_mm == 45.0
    assert footprint_radius_mm(design, 45.0) == pytest.approx(math.hypot(36.0, 13.5), rel=1e-12)
    assert hand.r_g_m == pytest.approx(math.hypot(36.0, 13.5) / 1000, rel=1e-12)
    assert hand.w_g_m == pytest.approx(0.026) and hand.h_g_m == pytest.approx(0.0157)


def test_slack_stroke_is_the_target_angle_inside_the_window():
    # mu 0.5: theta = 30 + 10 = 40 deg, d = 2 R_i - (2 R_i - D_c) cos(theta) = 26 - 20 cos 40.
    stroke, theta = slack_stroke_mm(13.0, 6.0, PlannerSettings())
    assert stroke == pytest.approx(26 - 20 * math.cos(math.radians(40)), rel=1e-12)
    assert theta == pytest.approx(40.0, rel=1e-9) and math.sin(math.radians(theta)) > 0.5
    # mu 1: theta would be 100 deg, capped at 90 (d = 26), then clipped to 26 - 0.1 * 20 = 24.
    stroke, _ = slack_stroke_mm(13.0, 6.0, PlannerSettings(mu=1.0))
    assert stroke == pytest.approx(24.0, rel=1e-12)


def test_tight_stroke_squeezes_within_the_gripper_force_range(design):
    hand = hand_parameters(design, USB6, 0.1, PlannerSettings())
    model = TightModel.for_cable(USB6, design.span_mm, design.gripper.force_max_n)
    force, capped = model.squeeze_force_n(hand.tight_stroke_mm, USB6.diameter_mm)
    assert hand.tight_stroke_mm < USB6.diameter_mm
    # 2 x N_p of 0.1 m of 38 g/m cable is far below the gripper's 10 N minimum, so the squeeze is 10 N.
    assert float(force) == pytest.approx(design.gripper.force_min_n, rel=1e-6) and not capped
    strong = hand_parameters(design, USB6, 0.1, PlannerSettings(tight_safety_factor=1e5))
    assert strong.tight_force_n == pytest.approx(design.gripper.force_max_n, rel=1e-6)
    assert strong.tight_stroke_mm < hand.tight_stroke_mm


def test_cable_too_wide_for_the_nails_is_a_planning_error(design):
    with pytest.raises(PlanningError, match="cradle"):
        hand_parameters(replace(design, inner_radius_mm=11.0, cable_diameter_range_mm=(4.0, 20.0)),
                        load_cable("nylon-rope-24mm"), 0.1, PlannerSettings())  # a cable beyond the design's range


# --- offsets, G points, arc -------------------------------------------------------------------------

def test_offsets_and_guide_points_by_hand():
    task = line_task(n_slots=2)
    d_h, d_v = slot_offsets(task, 0.026, 0.0146, 0.01)
    # d^h = (0.013 + 0.02 + 0.01) O = 0.043 x; d^v = (0.0073 + 0.011 + 0.01) z = 0.0283 z.
    np.testing.assert_allclose(d_h, [[0.043, 0, 0]] * 2, atol=1e-15)
    np.testing.assert_allclose(d_v, [[0, 0, 0.0283]] * 2, atol=1e-15)
    g, centres = guide_points(task, d_h, d_v)
    np.testing.assert_allclose(g[0], task.fixed_end_m)
    np.testing.assert_allclose(g[1], (-0.15 + 0.043, 0.0, 0.011 + 0.0283), atol=1e-15)
    np.testing.assert_allclose(centres[1], (-0.15 + 0.043, 0.0, 0.011), atol=1e-15)  # C_2 = S_1 + d^h_1


def test_insert_arc_by_hand():
    # Centre (0, 0, 0), start (0.3, 0, 0.4): r = 0.5; down to z = 0.3: ends at (0.4, 0, 0.3).
    arc = Insert(
        slot=1, stroke_mm=5.0, centre_m=(0.0, 0.0, 0.0), start_m=(0.3, 0.0, 0.4), end_height_m=0.3, arc_step_deg=1.0
    )
    points = arc.arc_points()
    np.testing.assert_allclose(points[-1], (0.4, 0.0, 0.3), atol=1e-12)
    step = math.degrees(math.atan2(0.4, 0.3) - math.atan2(0.3, 0.4))
    assert len(points) == math.ceil(step) + 1


def test_growing_insert_arc_by_hand():
    # r from 0.5 at the start to 0.52 at the end (linear in the angle); down to z = 0.3: ends at
    # (sqrt(0.52^2 - 0.3^2), 0, 0.3).
    arc = Insert(slot=1, stroke_mm=5.0, centre_m=(0.0, 0.0, 0.0), start_m=(0.3, 0.0, 0.4), end_height_m=0.3,
                 arc_step_deg=1.0, radius_growth_m=0.02)
    points = arc.arc_points()
    np.testing.assert_allclose(points[0], (0.3, 0.0, 0.4), atol=1e-15)
    np.testing.assert_allclose(points[-1], (math.sqrt(0.52**2 - 0.09), 0.0, 0.3), atol=1e-12)
    phi = np.arctan2(points[:, 2], points[:, 0])
    np.testing.assert_allclose(
        np.linalg.norm(points, axis=1), 0.5 + 0.02 * (phi[0] - phi) / (phi[0] - phi[-1]), atol=1e-12
    )


def test_held_stretch_excess_is_the_s_curves_length_beyond_its_span():
    assert held_stretch_excess_m(0.27, 0.0) == pytest.approx(0.0, abs=1e-12)
    # small height: 1/2 int z'^2 over the cubic z = h (3 s^2 - 2 s^3) is 0.6 h^2 / L (a half cosine: pi^2 / 16 = 0.617)
    assert held_stretch_excess_m(0.27, 0.01) == pytest.approx(0.6 * 0.01**2 / 0.27, rel=2e-3)
    assert held_stretch_excess_m(0.27, 0.05) == pytest.approx(0.6 * 0.05**2 / 0.27, rel=0.05)
    assert held_stretch_excess_m(0.27, -0.05) == pytest.approx(held_stretch_excess_m(0.27, 0.05), rel=1e-9)
    with pytest.raises(PlanningError, match="span"):
        held_stretch_excess_m(0.0, 0.05)


def test_insert_radius_grows_by_the_held_stretchs_excess(design):
    plan = plan_single_grasp(line_task(), design, USB6)
    flat = plan_single_grasp(line_task(), design, USB6, PlannerSettings(insert_growth_scale=0.0))
    inserts = [p for p in plan.routing.primitives if p.name == "insert"]
    circles = [p for p in flat.routing.primitives if p.name == "insert"]
    assert len(inserts) == 3
    for insert, circle in zip(inserts, circles):
        start, centre = np.array(insert.start_m), np.array(insert.centre_m)
        excess = held_stretch_excess_m(float(np.linalg.norm(start[:2] - centre[:2])), start[2] - centre[2])
        assert excess > 0.003  # the G points stand 29 mm above their centres, 0.14-0.2 m away
        assert insert.radius_growth_m == pytest.approx(excess, rel=1e-12)
        points = insert.arc_points()
        distances = np.linalg.norm(points - centre, axis=1)
        assert distances[0] == pytest.approx(insert.radius_m, rel=1e-12)
        assert distances[-1] == pytest.approx(insert.radius_m + excess, rel=1e-12)
        assert np.all(np.diff(distances) > 0)
        assert points[-1][2] == pytest.approx(insert.end_height_m, abs=1e-12)
        # the paper's circle without the growth: same start, same centre, constant radius
        assert circle.radius_growth_m == 0.0 and circle.start_m == insert.start_m and circle.centre_m == insert.centre_m
        np.testing.assert_allclose(np.linalg.norm(circle.arc_points() - centre, axis=1), circle.radius_m, rtol=1e-12)


def test_a_level_stretch_leaves_the_circle():
    # G_j level with its centre: no S, no excess, the paper's circle
    insert = _insert(
        1,
        np.array([0.0, 0.0, 0.04]),
        np.array([0.2, 0.0, 0.04]),
        0.02,
        SimpleNamespace(tight_stroke_mm=5.0),
        PlannerSettings(),
    )
    assert insert.radius_growth_m == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(np.linalg.norm(insert.arc_points() - insert.centre_m, axis=1), 0.2, rtol=1e-12)


def test_segment_duration_takes_the_slowest_axis():
    a = (np.zeros(3), 0.0, 10.0, TRAVEL)
    assert segment_duration(a, (np.array([0.1, 0, 0]), 0.0, 10.0, TRAVEL), {TRAVEL: 0.1}, 1.0, 50.0) == pytest.approx(
        1.0
    )
    assert segment_duration(a, (np.array([0.1, 0, 0]), 2.0, 10.0, TRAVEL), {TRAVEL: 0.1}, 1.0, 50.0) == pytest.approx(
        2.0
    )
    assert segment_duration(a, (np.zeros(3), 0.0, 35.0, APPROACH), {APPROACH: 0.05}, 1.0, 50.0) == pytest.approx(0.5)


def test_yaw_is_a_line_angle_and_the_tool_frame_points_down():
    assert line_yaw((-1.0, 0.0)) == pytest.approx(0.0, abs=1e-15)
    assert line_yaw((0.0, -1.0)) == pytest.approx(math.pi / 2)
    assert nearest_line_yaw(0.1, 3.0) == pytest.approx(0.1 + math.pi)
    rotation = tool_rotation(0.3)
    np.testing.assert_allclose(rotation[:, 2], (0, 0, -1))
    np.testing.assert_allclose(rotation[:, 1], (math.cos(0.3), math.sin(0.3), 0))
    assert np.linalg.det(rotation) == pytest.approx(1.0)


# --- the plan ---------------------------------------------------------------------------------------

def test_grasp_descends_open_to_the_table_then_closes_to_slack_and_lifts(design):
    plan = plan_single_grasp(line_task(), design, USB6)
    w, hand = plan.routing.waypoints, plan.hand
    rows = [n for n, p in enumerate(w.primitive) if p == 0]
    z = [w.position_m[n][2] for n in rows]
    strokes = [w.stroke_mm[n] for n in rows]
    assert z == pytest.approx([hand.h_g_m + 0.08, hand.h_g_m, hand.h_g_m, hand.h_g_m + 0.03])
    assert strokes == [hand.open_stroke_mm] * 2 + [hand.slack_stroke_mm] * 2
    node = line_task().nodes[plan.vote.node_index - 1]
    assert w.position_m[rows[1]][:2] == pytest.approx(node[:2])
    assert hand.open_stroke_mm > 2 * design.inner_radius_mm + USB6.diameter_mm  # tips clear the cable


def test_every_primitive_records_its_mode_and_stroke(design):
    plan = plan_single_grasp(line_task(), design, USB6)
    records = plan.to_dict()["primitives"]
    modes = {r["name"]: (r["mode"], r["stroke_mm"]) for r in records}
    hand = plan.hand
    assert modes["insert"] == ("tight", hand.tight_stroke_mm)
    assert modes["guide"] == modes["offset"] == modes["grasp"] == ("slack", hand.slack_stroke_mm)
    assert modes["release"] == ("release", design.max_stroke_mm)  # the routing release opens fully
    assert sum(r["duration_s"] for r in records) == pytest.approx(plan.routing.duration_s)
    w = plan.routing.waypoints
    for n, primitive in enumerate(plan.routing.primitives):  # waypoints inside a primitive carry its stroke
        if primitive.name in ("guide", "insert"):
            assert {w.stroke_mm[i] for i, p in enumerate(w.primitive) if p == n} == {primitive.stroke_mm}


def test_plan_json_round_trip_with_adjust_steps(design):
    task = task_from(
        [slot(-0.15, 0.0), slot(0.0, 0.0)],
        [(-0.3, 0.0, 0.003), (-0.2, -0.02, 0.003), (-0.15, -0.03, 0.003), (-0.05, -0.1, 0.003), (0.1, -0.1, 0.003)],
    )
    plan = plan_single_grasp(task, design, USB6)
    assert plan.adjust_steps and [p.name for p in plan.adjust_steps[0].primitives] == ["grasp", "adjust", "release"]
    data = plan.to_dict()
    assert data["next"] == "adjust" and data["preprocessing"]["clear"] is False
    assert set(data["preprocessing"]["adjustments"][0]) >= {"slot", "closest_node", "adjust_node", "translation_m"}
    assert Plan.from_json(plan.to_json()) == plan
    with pytest.raises(InputFileError, match="schema"):
        Plan.from_dict({**data, "schema": "nailkit.plan/0"})


def test_plan_json_has_the_documented_keys(design):
    data = plan_single_grasp(line_task(), design, USB6).to_dict()
    assert data["schema"] == "nailkit.plan/1"
    assert set(data["grasp"]) >= {"node_index", "candidates", "votes", "d_norm", "theta_norm"}
    assert set(data["preprocessing"]) >= {"collision_radius_m", "r_s_m", "r_g_m", "adjustments", "clear"}
    assert set(data["offsets"]) == {"w_g_m", "h_g_m", "delta_m", "w_s_m", "h_s_m"}
    assert len(data["G_m"]) == 4
    for record in data["primitives"]:
        assert set(record) >= {"name", "slot", "mode", "stroke_mm", "waypoints_m", "duration_s"}


def test_delta_moves_the_guide_points(design):
    paper = PlannerSettings(insert_max_shift_m=0.0, insert_max_turn_rad=0.0)
    near = plan_single_grasp(line_task(), design, USB6, replace(paper, delta_m=0.0))
    far = plan_single_grasp(line_task(), design, USB6, replace(paper, delta_m=0.02))
    np.testing.assert_allclose(np.subtract(far.g_m[1], near.g_m[1]), (0.02, 0.0, 0.02), atol=1e-15)


def test_bad_tasks_are_refused(design):
    with pytest.raises(PlanningError, match="zero slots"):
        plan_single_grasp(replace(line_task(), slots=()), design, USB6)
    task = line_task()
    with pytest.raises(PlanningError, match="at least 2"):
        plan_single_grasp(replace(task, nodes=task.nodes[:1], directions=task.directions[:1]), design, USB6)
    with pytest.raises(PlanningError, match="wider than every slot"):
        plan_single_grasp(task, design, load_cable("pvc-hose-14mm"))
    narrow = replace(task, slots=(task.slots[0], replace(task.slots[1], inner_width_m=0.005)))
    check_cable_fits(narrow, 0.006)  # one narrow reading is not refused (noise underestimates channels)
    data = task.to_dict()
    data["nodes"][3][0] = float("nan")
    with pytest.raises(InputFileError, match="non-finite"):
        task_from_document({"estimate": data})
    with pytest.raises(InputFileError, match="nodes"):
        task_from_document({k: v for k, v in task.to_dict().items() if k != "nodes"})


def test_planning_never_imports_mujoco():
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys, pkgutil, importlib, nailkit.planning as p\n"
            "for m in pkgutil.iter_modules(p.__path__): importlib.import_module('nailkit.planning.' + m.name)\n"
            "import nailkit.commands.plan\n"
            "print('mujoco' in sys.modules)")
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root,
                         env={**os.environ, "PYTHONPATH": str(root)})
    assert out.stdout.strip() == "False"


def test_waypoints_interpolate_linearly_between_their_times(design):
    w = plan_single_grasp(line_task(), design, USB6).routing.waypoints
    n = len(w) // 2
    state, primitive = w.at(w.t_s[n])
    np.testing.assert_allclose(state.position, w.position_m[n], atol=1e-15)
    assert (state.yaw, state.stroke, primitive) == (w.yaw_rad[n], w.stroke_mm[n], w.primitive[n])
    middle, primitive = w.at(0.5 * (w.t_s[n] + w.t_s[n + 1]))
    np.testing.assert_allclose(middle.position, 0.5 * (np.add(w.position_m[n], w.position_m[n + 1])), atol=1e-12)
    assert (
        middle.stroke == pytest.approx(0.5 * (w.stroke_mm[n] + w.stroke_mm[n + 1])) and primitive == w.primitive[n + 1]
    )


def test_the_climb_after_an_insert_stops_short_of_the_next_slot():
    from nailkit.planning.single_grasp import climb_length_m

    x = np.array([1.0, 0.0, 0.0])
    assert climb_length_m((0, 0, 0), x, (0.3, 0.0, 0.0), 0.1, 0.1) == pytest.approx(0.1)  # far enough
    assert climb_length_m((0, 0, 0), x, (0.15, 0.0, 0.0), 0.1, 0.1) == pytest.approx(0.05)  # stops 0.1 before it
    assert climb_length_m((0, 0, 0), x, (0.1, 0.06, 0.0), 0.1, 0.1) == pytest.approx(0.1 - 0.08)  # passes beside it
    assert climb_length_m((0, 0, 0), x, (0.05, 0.0, 0.0), 0.1, 0.1) == 0.0  # already too near: straight up
    assert climb_length_m((0, 0, 0), x, (-0.15, 0.0, 0.0), 0.1, 0.1) == pytest.approx(0.1)  # behind the start


# --- the climb from a seated slot --------------------------------------------------------------------

HOSE14, HOSE20 = load_cable("pvc-hose-14mm"), load_cable("pvc-hose-20mm")
CLIP14 = dict(length_m=0.054, width_m=0.028, height_m=0.032, inner_width_m=0.018)
CLIP28 = dict(length_m=0.07, width_m=0.04, height_m=0.04, inner_width_m=0.028)


def _hose_task(spacing_m: float, clip=CLIP14, diameter_m=0.014):
    nodes = line_task().node_array
    return task_from([slot(-0.15 + k * spacing_m, 0.0, **clip) for k in range(3)], nodes, cable_diameter_m=diameter_m)


def _climb(plan, j: int, spacing_m: float = 0.15):
    """(start, via points (n, 3), the slot j-1 exit (2,), the climb's unit direction (3,)) of the offset to slot j."""
    primitives = list(plan.routing.primitives)
    n = next(i for i, p in enumerate(primitives) if p.name == "offset" and p.slot == j)
    start = primitives[n - 1].arc_points()[-1]
    via = np.array(primitives[n].via_m)
    before = plan.routing.primitives[n - 1]
    exit_xy = np.array([-0.15 + (j - 2) * spacing_m + plan.w_s_m[j - 2] / 2, 0.0]) if before.name == "insert" else None
    u = (via[-2] - start) * (1.0, 1.0, 0.0)
    return start, via, exit_xy, u / np.linalg.norm(u)


def _cantilever_force_n(points, start, exit_xy, u, half_nail_m, ei):
    span = (points[:, :2] - exit_xy) @ u[:2] - half_nail_m
    return 3 * ei * (points[:, 2] - start[2]) / span**3


def test_the_climb_from_a_seated_slot_bends_a_stiff_cable_no_harder_than_its_limit(design):
    plan = plan_single_grasp(_hose_task(0.25, CLIP28, 0.02), design, HOSE20)
    limit, ei = plan.settings.climb_tension_limit_n, HOSE20.bending_stiffness_nm2
    start, via, exit_xy, u = _climb(plan, 2, 0.25)
    offset = next(p for p in plan.routing.primitives if p.name == "offset" and p.slot == 2)
    assert offset.tension_limit_n == limit
    top = plan.g_m[2][2] + plan.tcp_above_g_m
    assert via[-1][2] == pytest.approx(top, abs=1e-12) and np.all(np.diff(via[:, 2]) > 0)
    forces = _cantilever_force_n(via, start, exit_xy, u, plan.hand.w_g_m / 2, ei)
    assert forces.max() <= limit * (1 + 1e-9)
    # the straight line the climb took before, up over 2 |C_2 - S_1|, bends it harder than the limit on the way
    run = 2 * np.linalg.norm(np.array(plan.arc_centre_m[1][:2]) - (-0.15, 0.0))
    line = start + np.linspace(0, 1, 50)[1:, None] * (run * u + (0.0, 0.0, via[-1][2] - start[2]))
    assert _cantilever_force_n(line, start, exit_xy, u, plan.hand.w_g_m / 2, ei).max() > 1.5 * limit  # 19.6 N


def test_a_limp_cable_climbs_on_the_straight_line(design):
    plan = plan_single_grasp(line_task(), design, USB6)
    for j in (2, 3):
        start, via, _, _ = _climb(plan, j)
        rel = via - start
        cross = np.cross(rel, rel[-1])
        np.testing.assert_allclose(cross, 0.0, atol=1e-12)  # every via point on the line from the start to the top
        assert np.all(np.diff(np.linalg.norm(rel, axis=1)) > 0)


def test_the_climb_keeps_clear_of_the_next_slot_until_it_is_at_the_guide_height(design):
    plan = plan_single_grasp(_hose_task(0.15), design, HOSE14)
    keep_out = slot_radius_m(CLIP14["length_m"], CLIP14["width_m"]) + plan.hand.r_g_m
    for j in (2, 3):
        start, via, _, _ = _climb(plan, j)
        top = plan.g_m[j][2] + plan.tcp_above_g_m
        low = via[via[:, 2] < top - 1e-9]
        centre = np.array([-0.15 + (j - 1) * 0.15, 0.0])
        assert np.all(np.linalg.norm(low[:, :2] - centre, axis=1) >= keep_out - 1e-9)


def test_the_footprint_run_ends_where_the_hands_rectangle_comes_within_the_margin_of_the_slots():
    from nailkit.planning.single_grasp import footprint_run_m

    clip = SimpleNamespace(length_m=0.075, width_m=0.052)
    x, run = (1.0, 0.0, 0.0), lambda centre, axis=(1.0, 0.0), yaw=0.0: footprint_run_m(
        (0, 0, 0), x, yaw, 0.0135, 0.0245, clip, centre, axis, 0.01)
    assert run((0.2, 0.0)) == pytest.approx(0.2 - 0.0375 - 0.01 - 0.0135)  # ahead on the line: front to back
    assert run((0.2, 0.0), (0.0, 1.0)) == pytest.approx(0.2 - 0.026 - 0.01 - 0.0135)  # the slot turned across
    assert run((0.2, 0.0), yaw=math.pi / 2) == pytest.approx(0.2 - 0.0375 - 0.01 - 0.0245)  # the hand turned
    assert run((0.2, 0.0245 + 0.026 + 0.01 + 1e-4)) == math.inf  # passes beside it
    assert run((0.2, 0.0245 + 0.026 + 0.01 - 1e-3)) == pytest.approx(0.2 - 0.0375 - 0.01 - 0.0135)  # grazes it
    assert run((-0.2, 0.0)) == math.inf  # behind the start
    assert run((0.03, 0.0)) == 0.0  # already within the margin: straight up


def test_the_footprint_climb_runs_farther_than_the_circles_and_keeps_the_hand_clear_of_the_next_slot(design):
    task = _hose_task(0.15)
    circles = plan_single_grasp(task, design, HOSE14)
    footprints = plan_single_grasp(task, design, HOSE14, PlannerSettings(climb_keep_out="footprints"))
    hand, delta = footprints.hand, footprints.settings.delta_m
    for j in (2, 3):
        start, via, _, _ = _climb(footprints, j)
        _, via_circles, _, _ = _climb(circles, j)
        run, run_circles = (np.linalg.norm(v[-1][:2] - start[:2]) for v in (via, via_circles))
        assert run > run_circles + 0.015  # 29 against 11 mm (slot 2), 45 against 22 mm (slot 3)
        top = footprints.g_m[j][2] + footprints.tcp_above_g_m
        # every point below the guide height: the slot's footprint (along x) grown by delta stays clear of the hand's
        # rectangle (the jaw length along x, the slack stroke across)
        low = via[via[:, 2] < top - 1e-9]
        front = low[:, 0] + hand.jaw_length_m / 2
        assert np.all(front <= -0.15 + (j - 1) * 0.15 - CLIP14["length_m"] / 2 - delta + 1e-9)
    with pytest.raises(DesignError, match="climb_keep_out"):
        PlannerSettings(climb_keep_out="squares").validate()
