"""The pick-and-place baseline planner: hand-computed grasp node and placement, squeeze, heights, JSON, CLI."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_plan_cli import _run, perceived  # noqa: F401 (a fixture)
from test_planning_tasks import PROPERTY, line_task, random_tasks, slot, task_from

from nailkit.cables import cable_catalogue, load_cable
from nailkit.cli import main
from nailkit.errors import DesignError, InputFileError, PlanningError
from nailkit.geometry.design import default_design, design_names, load_design
from nailkit.model.tight import TightModel
from nailkit.frames import tool_rotation
from nailkit.planning.hand import flat_pad_parameters, pinch_force_n, tight_stroke_mm
from nailkit.planning.pick_and_place import place_yaw, plan_pick_and_place
from nailkit.planning.plan import PickAndPlacePlan, Plan, plan_from_dict, plan_from_json
from nailkit.planning.settings import PickAndPlaceSettings, PlannerSettings
from nailkit.planning.single_grasp import plan_single_grasp

USB6 = load_cable("usb-6mm")


def straight_task(axis=(1.0, 0.0, 0.0)) -> object:
    """One clip-8mm slot at (-0.15, 0.05) (axis ``axis``); a straight cable along y = 0, nodes every 20 mm from the
    fixed end."""
    x = np.arange(31) * 0.02 - 0.3
    nodes = np.column_stack([x, np.zeros_like(x), np.full_like(x, 0.003)])
    return task_from([slot(-0.15, 0.05, axis=axis)], nodes)


def _pad_bottoms(plan) -> np.ndarray:
    return plan.routing.waypoints.positions()[:, 2] - plan.hand.pad_depth_m


# --- hand-computed cases ------------------------------------------------------------------------

def test_grasp_node_and_placement_by_hand(design):
    plan = plan_pick_and_place(straight_task(), design, USB6, 1)
    # Default design: jaw length max(span 26, pad 27) = 27 mm, h_g = 14.5 + 1.2 mm; clip 40 mm long, 22 mm high.
    b = 0.0135 + 0.020 + 0.010
    assert plan.beyond_m == pytest.approx(b, abs=1e-15)
    np.testing.assert_allclose(plan.place_point_m, (-0.15 + b, 0.05, 0.011), atol=1e-15)
    hold = 0.0157 + 0.001 - 0.003  # pinched centre below the TCP: h_g + pad clearance - D_c / 2
    carry = 0.022 + 0.030 + 0.0157  # pad bottoms 30 mm above the wall tops
    assert plan.hold_depth_m == pytest.approx(hold, abs=1e-15) and plan.carry_height_m == pytest.approx(
        carry, abs=1e-15
    )
    laid = math.sqrt(0.13**2 + 0.05**2 + 0.008**2) + 0.020 + b  # fixed end -> slot entry, then along the channel to P
    carried = math.sqrt((0.15 + b) ** 2 + 0.05**2 + (carry - hold - 0.003) ** 2)  # fixed end -> P at the carry height
    assert carried > laid and plan.taut_length_m == pytest.approx(carried, rel=1e-12)
    target = 1.05 * carried  # 0.2166 m: the first node at or beyond is N_12 (arc 0.22 m)
    assert plan.target_arc_m == pytest.approx(target, rel=1e-12)
    assert plan.node_index == 12 and plan.node_arc_m == pytest.approx(0.22, abs=1e-12)
    names = [(p.name, p.mode) for p in plan.routing.primitives]
    assert names == [("grasp", "tight"), ("place", "tight"), ("release", "release")]


def test_taut_lay_takes_up_the_grasped_nodes_excess_along_the_axis(design):
    """By hand (the case above): N_12 at arc 0.22 m against the target 0.2166 m; with taut_lay the place point moves
    on along the axis until the carried length (the larger) is 0.22 / 1.05, and stops short of another slot's circle."""
    plain = plan_pick_and_place(straight_task(), design, USB6, 1)
    settings = replace(PickAndPlaceSettings(), taut_lay=True)
    taut = plan_pick_and_place(straight_task(), design, USB6, 1, settings)
    assert taut.node_index == plain.node_index and taut.target_arc_m == plain.target_arc_m
    extend = taut.beyond_m - plain.beyond_m
    assert extend > 0.001
    np.testing.assert_allclose(np.subtract(taut.place_point_m, plain.place_point_m), (extend, 0.0, 0.0), atol=1e-12)
    hold, carry = taut.hold_depth_m, taut.carry_height_m
    carried = math.sqrt((0.15 + taut.beyond_m) ** 2 + 0.05**2 + (carry - hold - 0.003) ** 2)
    assert carried == pytest.approx(0.22 / 1.05, abs=1e-6)
    # A second slot on the axis ahead: the place point stays outside its collision circle (R_s + R_g = 46.9 mm).
    blocked = task_from([slot(-0.15, 0.05), slot(-0.15 + plain.beyond_m + 0.0479, 0.05)], straight_task().node_array)
    near = plan_pick_and_place(blocked, design, USB6, 1, settings)
    assert near.beyond_m - plain.beyond_m == pytest.approx(0.001, abs=2e-4)


def test_grasp_skips_nodes_where_the_pads_would_come_down_on_a_slot(design):
    # R_c = R_s + R_g = hypot(40, 16) / 2 + hypot(16 / 2 + 6 + 7.5, 27 / 2) mm = 46.9 mm about a second slot at
    # (-0.08, 0.02): N_12..N_14 (x = -0.08, -0.06, -0.04) lie inside it, N_15 (x = -0.02, 63 mm away) is clear.
    task = task_from([slot(-0.15, 0.05), slot(-0.08, 0.02)], straight_task().node_array)
    plan = plan_pick_and_place(task, design, USB6, 1)
    assert plan.node_index == 15 and plan.grasp_clear
    assert plan.hand.r_g_m == pytest.approx(math.hypot(0.0215, 0.0135), rel=1e-12)
    assert plan_pick_and_place(straight_task(), design, USB6, 1).grasp_clear


def test_the_grasped_point_ends_beyond_the_slot_on_its_axis_with_the_axis_yaw(design):
    for axis in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (math.cos(2.5), math.sin(2.5), 0.0)):
        task = straight_task(axis)
        plan = plan_pick_and_place(task, design, USB6, 1)
        grasp, place, release = plan.routing.primitives
        node = task.node_array[plan.node_index - 1]
        np.testing.assert_allclose(grasp.position_m[:2], node[:2], atol=1e-15)  # the TCP over the grasped node
        offset = np.subtract(place.position_m[:2], task.slots[0].centre_m[:2])
        np.testing.assert_allclose(offset, plan.beyond_m * np.array(axis[:2]), atol=1e-12)  # on the axis, b beyond S_j
        tool_y = tool_rotation(place.yaw_rad)[:, 1]
        assert abs(abs(np.dot(tool_y, axis)) - 1) < 1e-12  # yaw parallel to the slot axis
        # The wrist turn carries the grasped direction V (+x here) onto +O_j, never onto -O_j (a fold).
        turn = place.yaw_rad - grasp.yaw_rad
        v = task.direction_array[plan.node_index - 1]
        turned = (math.cos(turn) * v[0] - math.sin(turn) * v[1], math.sin(turn) * v[0] + math.cos(turn) * v[1])
        np.testing.assert_allclose(turned, axis[:2], atol=1e-12)
        assert release.lift_to_m == pytest.approx(place.position_m[2] + plan.settings.approach_height_m)


def test_place_yaw_turns_the_short_way_onto_the_oriented_axis():
    assert place_yaw(0.0, (1.0, 0.0), (0.0, 1.0)) == pytest.approx(math.pi / 2)
    assert abs(place_yaw(0.0, (1.0, 0.0), (-1.0, 0.0))) == pytest.approx(math.pi)  # a line-nearest yaw would keep 0
    assert place_yaw(math.pi / 2 - 0.1, (0.0, -1.0), (1.0, 0.0)) == pytest.approx(math.pi - 0.1)


def test_later_slots_anchor_at_the_previous_slot_exit(design):
    task = line_task()
    first, second = (plan_pick_and_place(task, design, USB6, j) for j in (1, 2))
    np.testing.assert_allclose(first.anchor_m, task.fixed_end_m)
    np.testing.assert_allclose(second.anchor_m, (-0.15 + 0.02, 0.0, 0.011), atol=1e-15)  # S_1 + w_s / 2 O_1
    assert second.anchor_offset_m > 0.09  # this static scene's cable never went through slot 1
    assert second.node_index > first.node_index and second.node_arc_m >= second.target_arc_m


def test_pinch_squeezes_at_least_the_smallest_settable_force():
    for name in design_names():
        design = load_design(name)
        for cable_name in cable_catalogue():
            cable = load_cable(cable_name)
            hand = flat_pad_parameters(design, cable, 0.2, 0.05, PickAndPlaceSettings())
            model = TightModel.for_cable(cable, design.span_mm, design.gripper.force_max_n)
            force, _ = model.squeeze_force_n(hand.tight_stroke_mm, cable.diameter_mm)
            assert hand.tight_stroke_mm < cable.diameter_mm
            assert design.gripper.force_min_n <= float(force) == hand.tight_force_n <= design.gripper.force_max_n
            assert hand.open_stroke_mm == pytest.approx(cable.diameter_mm + 10.0)  # flat pads: D_c + 2 x 5 mm


def test_pinch_is_sized_by_the_carry_rule_of_the_settings_docstring(design):
    """F = k [P / (2 mu) + M / (mu L_jaw / 2) + P], P = rho_l g L (1 + a / g), M = rho_l g L^2 / 8 + 3 EI h / L^2."""
    settings = PickAndPlaceSettings()
    hose = load_cable("pvc-hose-20mm")
    length, drop, jaw = 0.25, 0.07, 0.027  # the shipped design's jaw: its 27 mm fingertip pad
    w = 0.185 * 9.80665
    pull = w * length * (1 + settings.carry_acceleration_m_s2 / 9.80665)
    moment = w * length**2 / 8 + 3 * hose.bending_stiffness_nm2 * drop / length**2
    expected = settings.pinch_safety_factor * (pull / (2 * settings.mu) + moment / (settings.mu * jaw / 2) + pull)
    assert pinch_force_n(design, hose, length, drop, settings) == pytest.approx(expected, rel=1e-12)
    assert 50 < expected  # the stiff hose's bending, not its weight, sets it: far above the weight-only sizing
    weight_only = tight_stroke_mm(design, hose, length, settings)[1]
    assert weight_only == pytest.approx(design.gripper.force_min_n)  # the weight alone: 10 N
    held = flat_pad_parameters(design, hose, length, drop, settings)
    assert held.tight_force_n == pytest.approx(design.gripper.force_max_n)  # clipped into the gripper's range
    light = flat_pad_parameters(design, load_cable("usb-4mm"), length, drop, settings)
    assert light.tight_force_n == pytest.approx(design.gripper.force_min_n)  # light and limp: the least force
    stiffer = [pinch_force_n(design, hose, length, h, settings) for h in (0.0, 0.05, 0.1)]
    assert stiffer == sorted(stiffer) and stiffer[0] < stiffer[-1]  # a higher carry bends the held stretch more


def test_plan_squeeze_grows_with_the_carry_height(design):
    task, strict = straight_task(), PickAndPlaceSettings(pinch_safety_factor=20.0)  # above the 10 N floor
    low = plan_pick_and_place(task, design, USB6, 1, strict)
    high = plan_pick_and_place(task, design, USB6, 1, replace(strict, carry_clearance_m=0.1))
    assert high.carry_height_m > low.carry_height_m and high.hand.tight_force_n > low.hand.tight_force_n
    drop = low.carry_height_m - low.hold_depth_m - low.table_height_m - USB6.diameter_mm / 2000
    assert low.hand.tight_force_n == pytest.approx(
        pinch_force_n(design, USB6, low.node_arc_m - low.anchor_arc_m, drop, strict), rel=1e-6)
    assert low.hand.tight_force_n > design.gripper.force_min_n


def test_pinch_safety_factor_below_one_is_refused():
    with pytest.raises(DesignError, match="pinch_safety_factor"):
        PickAndPlaceSettings(pinch_safety_factor=0.5).validate()


def test_pads_stay_just_above_the_table_and_every_waypoint_above_it(design):
    plan = plan_pick_and_place(straight_task(), design, USB6, 1)
    bottoms = _pad_bottoms(plan)
    assert bottoms.min() == pytest.approx(0.001, abs=1e-15)  # the pinch: pad bottoms 1 mm above the table
    low_slot = slot(-0.15, 0.05, height_m=0.004)  # a slot lower than the cable's radius: the cable rests on the table
    task = task_from([low_slot], straight_task().node_array)
    low = plan_pick_and_place(task, design, USB6, 1)
    assert low.place_point_m[2] == pytest.approx(0.003) and _pad_bottoms(low).min() >= 0.001 - 1e-15


def test_a_grasp_node_perceived_held_up_is_pinched_where_it_is(design):
    """N_11..N_14 (about the grasped node of the hand-computed case) perceived 40 mm up: the pads' bottoms come down to
    raised_pad_margin_m below the grasped node's underside, and the carry stays lift_m above the pinch; 10 mm up
    (a resting cable's height misjudged) the pinch is the table's."""
    flat = plan_pick_and_place(straight_task(), design, USB6, 1)
    margin = PickAndPlaceSettings().raised_pad_margin_m
    for rise, held_up in ((0.040, True), (0.010, False)):
        nodes = straight_task().node_array.copy()
        nodes[10:14, 2] += rise  # N_11..N_14
        plan = plan_pick_and_place(task_from([slot(-0.15, 0.05)], nodes), design, USB6, 1)
        grasp = plan.routing.primitives[0]
        assert 11 <= plan.node_index <= 14  # the rise lengthens the chain: N_11 may now reach the target
        if held_up:
            underside = 0.003 + rise - 0.003  # the node's perceived height less D_c / 2
            assert grasp.position_m[2] - plan.hand.pad_depth_m == pytest.approx(underside - margin, abs=1e-12)
            assert plan.carry_height_m >= grasp.position_m[2] + PickAndPlaceSettings().lift_m - 1e-12
        else:
            assert grasp.position_m[2] == flat.routing.primitives[0].position_m[2]


def test_bad_slot_index_short_cable_and_high_pads_are_refused(design):
    task = straight_task()
    for bad in (0, 2, 1.0, True):
        with pytest.raises(DesignError, match="slot_index"):
            plan_pick_and_place(task, design, USB6, bad)
    short = task_from([slot(-0.15, 0.05)], task.node_array[:8])
    with pytest.raises(PlanningError, match="slot 1: the perceived cable ends 0.140 m .* shorter than the 0.206 m"):
        plan_pick_and_place(short, design, USB6, 1)
    just = task_from([slot(-0.15, 0.05)], np.vstack([task.node_array[:11], [-0.09, 0.0, 0.003]]))  # ends at 0.21 m
    plan = plan_pick_and_place(just, design, USB6, 1)  # taut 0.206 m reached, not the 5 % slack: the last node
    assert plan.node_index == 12 and plan.taut_length_m < plan.node_arc_m < plan.target_arc_m
    with pytest.raises(DesignError, match="pad_table_clearance_m"):
        plan_pick_and_place(task, design, USB6, 1, PickAndPlaceSettings(pad_table_clearance_m=0.003))
    with pytest.raises(DesignError, match="slack_fraction"):
        plan_pick_and_place(task, design, USB6, 1, PickAndPlaceSettings(slack_fraction=1.5))


def test_a_chain_cut_at_the_image_edge_is_placed_alike_and_too_short_a_one_says_so(design):
    task = straight_task()
    seen = replace(task, free_end_seen=False)  # the same chain, ending where the cable left the image
    assert plan_pick_and_place(seen, design, USB6, 1).routing == plan_pick_and_place(task, design, USB6, 1).routing
    short = replace(task_from([slot(-0.15, 0.05)], task.node_array[:8]), free_end_seen=False)
    with pytest.raises(PlanningError, match="0.140 m .* out of the image; its free end is out of view.* 0.206 m"):
        plan_pick_and_place(short, design, USB6, 1)
    with pytest.raises(PlanningError, match="single-grasp plan needs the whole cable"):
        plan_single_grasp(seen, design, USB6)


def test_json_round_trip_and_strategy_dispatch(design):
    plan = plan_pick_and_place(line_task(), design, USB6, 2, PickAndPlaceSettings(delta_m=0.02))
    data = json.loads(plan.to_json())
    assert data["schema"] == "nailkit.plan/1" and data["strategy"] == "pick-and-place" and data["next"] == "route"
    assert {"grasp", "place", "offsets", "strokes_mm", "hand", "settings", "primitives", "waypoints"} <= set(data)
    assert data["grasp"]["node_index"] == plan.node_index and data["place"]["pads"] == "flat"
    assert [p["mode"] for p in data["primitives"]] == ["tight", "tight", "release"]
    assert data["primitives"][0]["stroke_mm"] == data["strokes_mm"]["tight"] < USB6.diameter_mm
    assert PickAndPlacePlan.from_json(plan.to_json()) == plan == plan_from_json(plan.to_json())
    single = plan_single_grasp(line_task(), design, USB6)
    assert json.loads(single.to_json())["strategy"] == "single-grasp" and plan_from_json(single.to_json()) == single
    legacy = {k: v for k, v in single.to_dict().items() if k != "strategy"}  # plans written before the key existed
    assert plan_from_dict(legacy) == single
    with pytest.raises(InputFileError, match="strategy"):
        Plan.from_dict(data)
    with pytest.raises(InputFileError, match="unknown strategy"):
        plan_from_dict({**data, "strategy": "teleport"})


# --- properties ---------------------------------------------------------------------------------

def _expected_target(task, design, j: int, settings) -> tuple[float, float, float]:
    """(anchor arc, taut length, target arc) re-derived from the rule in the module docstring."""
    axes = np.array([s.axis[:2] for s in task.slots])
    axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    chain = np.vstack([task.fixed_end_m, task.node_array])
    arcs = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(chain, axis=0), axis=1))])
    if j == 1:
        a, s_a = np.array(task.fixed_end_m), 0.0
    else:  # the chain point nearest to the exit of slot j-1
        prev = task.slots[j - 2]
        a = np.array([*(np.array(prev.centre_m[:2]) + prev.length_m / 2 * axes[j - 2]), prev.centre_m[2]])
        p, seg = chain[:-1], np.diff(chain, axis=0)
        t = np.clip(np.sum((a - p) * seg, axis=1) / np.maximum(np.sum(seg**2, axis=1), 1e-30), 0, 1)
        n = int(np.argmin(np.linalg.norm(p + t[:, None] * seg - a, axis=1)))
        s_a = arcs[n] + t[n] * np.linalg.norm(seg[n])
    s = task.slots[j - 1]
    b = max(design.span_mm, design.gripper.pad_width_mm) / 2e3 + s.length_m / 2 + settings.delta_m
    centre = np.array(s.centre_m)
    entry = np.array([*(centre[:2] - s.length_m / 2 * axes[j - 1]), centre[2]])
    laid = np.linalg.norm(entry - a) + s.length_m / 2 + b
    clear, radius = settings.pad_table_clearance_m, USB6.diameter_mm / 2e3  # table at z = 0
    carried_z = (
        max(max(x.height_m for x in task.slots) + settings.carry_clearance_m, clear + settings.lift_m) - clear + radius
    )
    carried = np.linalg.norm(np.array([*(centre[:2] + b * axes[j - 1]), carried_z]) - a)
    taut = max(laid, carried)
    return s_a, taut, s_a + (1 + settings.slack_fraction) * taut


def _clear(task, plan, n: int) -> bool:
    """Node n (0-based) outside every slot's circle R_s + R_g."""
    return all(np.hypot(*(task.node_array[n][:2] - np.array(s.centre_m[:2]))) >= 0.5 * np.hypot(s.length_m, s.width_m)
               + plan.hand.r_g_m for s in task.slots)


@PROPERTY
@given(random_tasks(), st.integers(1, 3))
def test_pick_and_place_properties(task, j):
    design, settings = default_design(), PickAndPlaceSettings()
    j = min(j, len(task.slots))
    s_a, taut, target = _expected_target(task, design, j, settings)
    chain = np.vstack([task.fixed_end_m, task.node_array])
    arcs = np.cumsum(np.linalg.norm(np.diff(chain, axis=0), axis=1))
    try:
        plan = plan_pick_and_place(task, design, USB6, j, settings)
    except PlanningError as exc:
        assert "perceived cable ends" in str(exc) and arcs[-1] < s_a + taut + 1e-9
        return
    # (1e-6: the polyline projection counts a zero-length segment, fixed end = N_1, as TOL.direction long)
    assert plan.anchor_arc_m == pytest.approx(s_a, abs=1e-6) and plan.target_arc_m == pytest.approx(target, abs=1e-6)
    g = plan.node_index - 1
    reached = [n for n in range(len(arcs)) if arcs[n] >= plan.target_arc_m]
    clear = [n for n in reached if _clear(task, plan, n)]
    assert plan.grasp_clear == _clear(task, plan, g)
    if reached:  # the first clear node at or beyond the target, or the first such node when none is clear ...
        assert g == (clear[0] if clear else reached[0])
    else:  # ... or the last node, still beyond the taut length
        assert g == len(arcs) - 1 and arcs[g] >= plan.anchor_arc_m + plan.taut_length_m
    assert plan.node_arc_m > plan.anchor_arc_m  # on the free side
    w = plan.routing.waypoints
    assert np.all(np.diff(w.t_s) > 0)
    assert _pad_bottoms(plan).min() >= plan.table_height_m + settings.pad_table_clearance_m - 1e-12
    assert w.positions()[:, 2].min() > plan.table_height_m
    # The open jaws at the release lie wholly beyond slot j's end face, delta clear of it.
    slot_j = task.slots[j - 1]
    axis = np.array(slot_j.axis[:2]) / np.linalg.norm(slot_j.axis[:2])
    offset = np.subtract(plan.place_point_m[:2], slot_j.centre_m[:2])
    assert abs(axis[0] * offset[1] - axis[1] * offset[0]) < 1e-12  # on the slot axis
    assert np.dot(offset, axis) - plan.hand.jaw_length_m / 2 - slot_j.length_m / 2 == pytest.approx(
        settings.delta_m, abs=1e-12
    )
    grasp, place, _ = plan.routing.primitives
    v, turn = task.direction_array[g][:2], place.yaw_rad - grasp.yaw_rad  # the wrist turn takes V onto +O_j
    np.testing.assert_allclose(np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]]) @ v
                               / np.linalg.norm(v), axis, atol=1e-9)
    assert PickAndPlacePlan.from_json(plan.to_json()) == plan


# --- CLI ----------------------------------------------------------------------------------------

def test_cli_pick_and_place_of_a_perceive_output(perceived, tmp_path):  # noqa: F811 (the fixture)
    plot, script = tmp_path / "pnp.png", tmp_path / "pnp.script"
    for j in (1, 2, 3):
        code, text = _run(["plan", "--task", str(perceived), "--strategy", "pick-and-place", "--slot", str(j), "--json",
                           "--plot", str(plot), "--urscript", str(script)])
        assert code == 0
        plan = plan_from_json(text)
        assert isinstance(plan, PickAndPlacePlan) and plan.slot == j and plan.cable == "usb-6mm"
        assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and plot.stat().st_size > 10_000
        assert script.read_text().count("movel(p[") == len(plan.routing.waypoints) - 2  # the two pure gripper steps
    code, text = _run(["plan", "--task", str(perceived), "--strategy", "pick-and-place", "--delta", "20"])
    assert code == 0 and "slot 1 of 3" in text and "routing: grasp place release" in text
    _, default = _run(["plan", "--task", str(perceived), "--json"])
    assert json.loads(default)["strategy"] == "single-grasp"


@pytest.mark.parametrize("argv, message", [
    (["--strategy", "pick-and-place", "--slot", "4"], "slot_index = 4"),
    (["--strategy", "pick-and-place", "--adjust-round", "1"], "--adjust-round"),
    (["--slot", "2"], "pick-and-place only"),
    (["--strategy", "pick-and-place", "--cable", "pvc-hose-20mm"], "wider than every slot"),
])
def test_cli_bad_input_is_one_line_and_exit_2(argv, message, tmp_path, capsys):
    path = tmp_path / "task.json"
    path.write_text(json.dumps(line_task().to_dict()))
    assert main(["plan", "--task", str(path), *(["--cable", "usb-6mm"] if "--cable" not in argv else []), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("nailkit plan: error:") and message in err


def test_settings_round_trip_and_inherit_the_planner_defaults():
    settings = replace(PickAndPlaceSettings(), delta_m=0.02, slack_fraction=0.1)
    assert PickAndPlaceSettings.from_dict(settings.to_dict()) == settings
    assert PickAndPlaceSettings().approach_speed_m_s == PlannerSettings().approach_speed_m_s  # one default, inherited
