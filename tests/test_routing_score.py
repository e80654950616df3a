"""The ground-truth routing scorer against hand-built centrelines and a settled routing world."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings as hsettings, strategies as st

from provenance_checks import assert_names_versions
from nailkit.errors import DesignError, InputFileError
from nailkit.files import json_safe
from nailkit.polyline import arc_lengths, polyline_length, resample_uniform
from nailkit.routing.record import DesignRef, TrialMetrics, TrialRecord, make_record, rescore, summary_text
from nailkit.routing.score import FOLDED, MISALIGNED, OTHER, ScoreSettings, TrialEvent, score, score_truth
from nailkit.routing_world.scenario import Scenario
from nailkit.routing_world.world import SlotTruth, WorldTruth, build_world
from nailkit.slots import load_slot
from nailkit.units import mm_to_m

D = 0.006  # usb-6mm
R = D / 2
SLOT = load_slot("clip-8mm")
FLOOR = mm_to_m(SLOT.base_thickness_mm)
IN_SLOT_Z = FLOOR + R  # resting on the base plate
TABLE_Z = R


def slot(x: float, y: float, yaw_deg: float) -> SlotTruth:
    yaw = math.radians(yaw_deg)
    height = mm_to_m(SLOT.wall_height_mm)
    return SlotTruth(slot_type=SLOT.name, centre_m=(x, y, height / 2), axis=(math.cos(yaw), math.sin(yaw), 0.0),
                     length_m=mm_to_m(SLOT.length_mm), width_m=mm_to_m(SLOT.outer_width_mm),
                     inner_width_m=mm_to_m(SLOT.inner_width_mm), height_m=height)


SLOTS = (slot(0.12, 0.0, 0.0), slot(0.26, 0.05, 20.0), slot(0.40, 0.02, -15.0))
FIXED = np.array([0.0, 0.0, TABLE_Z])


def through(s: SlotTruth, z: float = IN_SLOT_Z, lateral: float = 0.0) -> list[np.ndarray]:
    """Collinear waypoints running along a slot's axis, well beyond both ends."""
    c = np.array([s.centre_m[0], s.centre_m[1], z])
    a = np.asarray(s.axis)
    side = np.array([-a[1], a[0], 0.0]) * lateral
    return [c + side + k * a for k in (-(s.length_m / 2 + 0.03), -(s.length_m / 2 + 0.015),
                                       s.length_m / 2 + 0.015, s.length_m / 2 + 0.03)]


def smooth(waypoints, iterations: int = 5) -> np.ndarray:
    """Chaikin corner cutting (ends kept): a smooth cable through the waypoints' corners."""
    points = np.asarray(waypoints, dtype=float)
    for _ in range(iterations):
        q = 0.75 * points[:-1] + 0.25 * points[1:]
        r = 0.25 * points[:-1] + 0.75 * points[1:]
        points = np.vstack([points[:1], np.column_stack([q, r]).reshape(-1, 3), points[-1:]])
    return points


def routed_cable(order=(0, 1, 2), modify=None) -> np.ndarray:
    """A cable from the fixed end through the slots in ``order``; ``modify(j)`` may replace slot j's waypoints."""
    way = [FIXED, FIXED + [0.03, 0, 0]]
    for j in order:
        way += modify(j) if modify and modify(j) is not None else through(SLOTS[j])
    tail = way[-1] + 0.05 * (way[-1] - way[-2]) / np.linalg.norm(way[-1] - way[-2])
    return smooth(way + [tail * [1, 1, 0] + [0, 0, TABLE_Z]])


def test_cable_inside_every_slot_in_order_succeeds():
    result = score(routed_cable(), SLOTS, D, FIXED)
    assert result.success and result.failure is None and result.failure_reason is None
    assert result.slots_routed == 3 and result.folds == ()
    for s in result.slots:
        assert s.routed and s.inside_fraction == pytest.approx(1.0)
        assert abs(s.lateral_offset_mm) < 1e-6
    starts = [s.arc_interval_m[0] for s in result.slots]
    assert starts == sorted(starts)
    for s in result.slots:  # the stretch spans the slot's length along the cable
        assert s.arc_interval_m[1] - s.arc_interval_m[0] == pytest.approx(SLOT.length_mm / 1000, abs=1e-6)


def test_reversed_centreline_is_oriented_by_the_fixed_end():
    forward = score(routed_cable(), SLOTS, D, FIXED)
    backward = score(routed_cable()[::-1], SLOTS, D, FIXED)
    assert backward.success
    assert np.allclose([s.arc_interval_m for s in backward.slots], [s.arc_interval_m for s in forward.slots], atol=1e-9)


def test_same_stretches_in_the_wrong_order_are_misaligned_out_of_order():
    # over the top to slot 2, around the outside back to slot 1, then slot 3: no crossing, no fold
    def t(x, y):
        return np.array([x, y, TABLE_Z])
    way = [FIXED, t(0.03, 0.0), t(0.06, 0.12), t(0.20, 0.12), *through(SLOTS[1]), t(0.42, 0.12), t(0.58, 0.10),
           t(0.58, -0.08), t(0.05, -0.08), t(0.0, -0.03), *through(SLOTS[0]), *through(SLOTS[2]), t(0.50, -0.01)]
    result = score(smooth(way), SLOTS, D, FIXED)
    assert not result.success and result.folds == ()
    assert all(s.routed for s in result.slots)
    assert result.failure_reason == MISALIGNED and result.failure.kind == "out_of_order"
    assert result.failure.evidence["order_along_cable"] == [2, 1, 3]
    assert result.slots_routed == 2  # slots 1 and 3 (or 2 and 3) in order


def test_one_slot_missed_is_misaligned_naming_the_slot():
    def beside(j):
        return through(SLOTS[j], z=TABLE_Z, lateral=0.03) if j == 1 else None
    result = score(routed_cable(modify=beside), SLOTS, D, FIXED)
    assert not result.success and result.failure_reason == MISALIGNED
    assert result.failure.kind == "missed_slot" and result.failure.evidence["slot"] == 2
    assert result.failure.evidence["missed_slots"] == [2]
    assert result.slots_routed == 2
    missed = result.slots[1]
    assert not missed.routed and missed.inside_fraction == 0.0 and missed.arc_interval_m is None
    assert missed.lateral_offset_mm == pytest.approx(30.0, abs=1.0)  # nearest cable point, 30 mm to the left
    assert "slot 2" in result.failure.text


def test_cable_resting_on_the_wall_tops_is_not_inside():
    def on_top(j):
        return through(SLOTS[j], z=SLOTS[j].height_m + R) if j == 2 else None
    result = score(routed_cable(modify=on_top), SLOTS, D, FIXED)
    assert result.failure_reason == MISALIGNED and result.failure.evidence["slot"] == 3
    assert result.slots[2].inside_fraction == 0.0 and result.slots[2].lateral_offset_mm == pytest.approx(0.0, abs=1e-6)


def test_lateral_offset_and_the_wall_clearance():
    inner_gap_mm = SLOT.inner_width_mm / 2 - 1000 * R  # 1 mm between the cable and each wall
    def shifted(j):
        return through(SLOTS[j], lateral=mm_to_m(0.8 * inner_gap_mm)) if j == 0 else None
    result = score(routed_cable(modify=shifted), SLOTS, D, FIXED)
    assert result.success and result.slots[0].lateral_offset_mm == pytest.approx(0.8 * inner_gap_mm, abs=1e-6)
    beyond_mm = 1000 * ScoreSettings().tolerance_m(R) + 0.5  # into the wall beyond the penetration allowance
    def into_wall(j):
        return through(SLOTS[j], lateral=mm_to_m(-inner_gap_mm - beyond_mm)) if j == 0 else None
    result = score(routed_cable(modify=into_wall), SLOTS, D, FIXED)
    assert not result.slots[0].routed and result.failure.evidence["slot"] == 1


HOSE = "pvc-hose-20mm"
HOSE_SLOT = load_slot("clip-28mm")


def _hose_slot() -> SlotTruth:
    height = mm_to_m(HOSE_SLOT.wall_height_mm)
    return SlotTruth(slot_type=HOSE_SLOT.name, centre_m=(0.0, 0.0, height / 2), axis=(1.0, 0.0, 0.0),
                     length_m=mm_to_m(HOSE_SLOT.length_mm), width_m=mm_to_m(HOSE_SLOT.outer_width_mm),
                     inner_width_m=mm_to_m(HOSE_SLOT.inner_width_mm), height_m=height)


def _hose_line(sink_mm: float = 0.0, into_wall_mm: float = 0.0) -> np.ndarray:
    """A straight 20 mm hose centreline along the hose slot's axis, sunk into its floor and pushed into its wall."""
    r = mm_to_m(10.0)
    z = mm_to_m(HOSE_SLOT.base_thickness_mm) + r - mm_to_m(sink_mm)
    y = mm_to_m(HOSE_SLOT.inner_width_mm) / 2 - r + mm_to_m(into_wall_mm)
    x = np.linspace(-0.2, 0.2, 161)
    return np.column_stack([x, np.full_like(x, y), np.full_like(x, z)])


@pytest.mark.parametrize("sink_mm, into_wall_mm, routed", [
    (0.0, 0.0, True), (3.5, 0.0, True), (0.0, 3.5, True), (4.9, 4.9, True),  # penetration within half a radius
    (5.5, 0.0, False), (0.0, 5.5, False),  # deeper than half the 10 mm radius: through the floor / the wall
])
def test_the_penetration_allowance_scales_with_the_cable_radius(sink_mm, into_wall_mm, routed):
    slot_ = _hose_slot()
    result = score(_hose_line(sink_mm, into_wall_mm), [slot_], 0.020, (-0.2, 0.0, 0.0))
    assert result.slots[0].routed is routed
    # the allowance before it scaled (0.5 mm) scored every stretch sunk by more than 0.5 mm as outside
    before = ScoreSettings(penetration_radii=0.0)
    assert score(_hose_line(sink_mm, into_wall_mm), [slot_], 0.020, (-0.2, 0.0, 0.0), settings=before).slots[0].routed \
        is (sink_mm <= 0.5 and into_wall_mm <= 0.5)


def test_penetration_allowance_settings():
    assert ScoreSettings().tolerance_m(0.010) == pytest.approx(0.005)
    assert ScoreSettings().tolerance_m(0.0005) == pytest.approx(mm_to_m(0.5))  # never below tolerance_mm
    with pytest.raises(DesignError, match="penetration_radii"):
        ScoreSettings(penetration_radii=1.5).validate()
    legacy = {k: v for k, v in ScoreSettings().to_dict().items() if k != "penetration_radii"}
    assert ScoreSettings.from_dict(legacy).penetration_radii == 0.0  # a record from before: scored without it


def test_a_heavy_hose_pressed_into_an_open_slot_in_mujoco_is_routed():
    """A pvc-hose-20mm lying along an open clip-28mm, pressed down into its floor and sideways into a wall by 20 N
    (as a clip's lips press it), sinks by more than the old 0.5 mm allowance; the scorer still counts it inside."""
    import mujoco

    from nailkit.sim.cable import flex_vertices
    from nailkit.sim.health import compile_spec
    from nailkit.routing_world.scenario import Layout, SlotPlacement
    from nailkit.routing_world.world import CABLE_NAME, settle, slot_truth, world_spec

    scenario = Scenario(seed=0, cable=HOSE, n_slots=1, slot_types=(HOSE_SLOT.name,))
    r, floor = mm_to_m(10.0), mm_to_m(HOSE_SLOT.base_thickness_mm)
    x = np.linspace(-0.25, 0.20, 31)
    points = np.column_stack([x, np.zeros_like(x), np.full_like(x, floor + r + 0.0005)])
    layout = Layout(fixed_end_m=tuple(points[0]), clamp_yaw_rad=0.0,
                    slots=(SlotPlacement(HOSE_SLOT.name, (0.0, 0.0), 0.0),),
                    cable_points_m=tuple(map(tuple, points)), cable_length_m=0.45)
    model = compile_spec(world_spec(scenario, layout), "pressed hose")
    data = mujoco.MjData(model)
    settle(model, data, 1.0, "settling the hose")
    flex = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, f"{CABLE_NAME}_flex")
    bodies = model.flex_vertbodyid[model.flex_vertadr[flex]:model.flex_vertadr[flex] + model.flex_vertnum[flex]]
    vertices = flex_vertices(model, data, f"{CABLE_NAME}_flex")
    pressed = np.flatnonzero(np.abs(vertices[:, 0]) <= 0.03)
    truth = slot_truth(layout)
    for push in ((0.0, 0.0, -20.0), (0.0, 12.0, -12.0)):  # N over the pressed stretch: into the floor, into a wall
        data.xfrc_applied[:] = 0.0
        data.xfrc_applied[bodies[pressed], :3] = np.array(push) / len(pressed)
        settle(model, data, 1.5, "pressing the hose")
        vertices = flex_vertices(model, data, f"{CABLE_NAME}_flex")
        inside = vertices[np.abs(vertices[:, 0]) <= 0.03]
        sink = floor + r - inside[:, 2].min()
        into_wall = np.abs(inside[:, 1]).max() - (mm_to_m(HOSE_SLOT.inner_width_mm) / 2 - r)
        assert max(sink, into_wall) > mm_to_m(1.0), (sink, into_wall)  # soft contacts: well past the old 0.5 mm
        assert score(vertices, truth, 2 * r, points[0]).slots[0].routed
        before = ScoreSettings(penetration_radii=0.0)  # the 0.5 mm allowance alone
        assert not score(vertices, truth, 2 * r, points[0], settings=before).slots[0].routed


def test_partial_stretch_fraction_and_the_settable_threshold():
    # inside for the first half of slot 2, then lifted over the wall tops
    def half(j):
        if j != 1:
            return None
        s = SLOTS[1]
        low, high = through(s), through(s, z=s.height_m + R + 0.01)
        a = np.asarray(s.axis)
        centre = np.array([s.centre_m[0], s.centre_m[1], 0.0])
        return low[:2] + [centre + [0, 0, IN_SLOT_Z], centre + 0.002 * a + [0, 0, high[0][2]]] + high[2:]
    cable = routed_cable(modify=half)
    result = score(cable, SLOTS, D, FIXED)
    fraction = result.slots[1].inside_fraction
    assert 0.45 < fraction < 0.6 and result.failure.kind == "missed_slot"
    assert result.failure.evidence["inside_fraction"] == pytest.approx(fraction)
    assert score(cable, SLOTS, D, FIXED, settings=ScoreSettings(min_inside_fraction=0.4)).success


def hairpin(start, length_in=0.10, length_back=0.06) -> tuple[np.ndarray, float]:
    """A cable running +x then folding back on itself (legs D apart); returns it and the fold's arc length."""
    start = np.asarray(start, dtype=float)
    leg = np.linspace(0, length_in, 41)
    turn = np.linspace(-math.pi / 2, math.pi / 2, 13)
    out = start + np.column_stack([leg, np.zeros_like(leg), np.zeros_like(leg)])
    tip = out[-1] + np.column_stack([R * np.cos(turn), R + R * np.sin(turn), 0 * turn])
    back = tip[-1] - np.column_stack([np.linspace(0, length_back, 25), np.zeros(25), np.zeros(25)])
    points = np.vstack([out, tip[1:], back[1:]])
    return points, length_in + math.pi * R / 2


def test_hairpin_is_folded_with_its_arc_length():
    cable, fold_arc = hairpin(FIXED)
    result = score(cable, SLOTS, D, FIXED)
    assert result.failure_reason == FOLDED
    turns = [f for f in result.folds if f.kind == "turn"]
    assert len(turns) == 1 and turns[0].arc_length_m == pytest.approx(fold_arc, abs=D)
    assert turns[0].angle_deg > 170
    assert any(f.kind == "self_contact" for f in result.folds)  # the legs touch
    assert result.failure.evidence["arc_length_m"] == pytest.approx(result.folds[0].arc_length_m)


def test_kink_sharper_than_the_threshold_is_a_turn_fold_only():
    def kink(angle_deg):
        a = math.radians(180 - angle_deg)  # direction change angle_deg
        return np.array([FIXED, FIXED + [0.1, 0, 0], FIXED + [0.1 - 0.1 * math.cos(a), 0.1 * math.sin(a), 0]])
    sharp = score(kink(150), SLOTS, D, FIXED)
    assert [f.kind for f in sharp.folds] == ["turn"] and sharp.failure.kind == "turn"
    assert sharp.folds[0].angle_deg == pytest.approx(150, abs=1.0)
    assert sharp.folds[0].arc_length_m == pytest.approx(0.1, abs=D)
    gentle = score(kink(100), SLOTS, D, FIXED)
    assert gentle.folds == () and gentle.failure_reason == MISALIGNED


def test_self_crossing_stack_is_folded():
    # along x, then a wide loop (radius 40 mm) that crosses over the first stretch, one diameter up
    s = np.linspace(0, 2 * math.pi, 120)
    loop = np.column_stack([0.15 + 0.04 * np.sin(s), 0.04 - 0.04 * np.cos(s), TABLE_Z + D * (s / (2 * math.pi))])
    straight = np.column_stack([np.linspace(0, 0.15, 30), np.zeros(30), np.full(30, TABLE_Z)])
    exit_leg = np.column_stack([np.linspace(0.15, 0.3, 30), np.zeros(30), np.full(30, TABLE_Z + D)])
    # the loop returns over the straight leg at x = 0.15; cross the straight leg again beyond the loop
    cable = np.vstack([straight, loop[1:], exit_leg[1:]])
    result = score(cable, SLOTS, D, FIXED)
    assert result.failure_reason == FOLDED and result.failure.kind == "self_contact"
    assert {f.kind for f in result.folds} == {"self_contact"}
    fold = result.folds[0]
    assert fold.distance_m <= 1.1 * D and fold.other_arc_length_m - fold.arc_length_m > 5 * D


def test_event_is_reason_other_with_its_primitive():
    event = TrialEvent("grasp_lost", "guide_2", "no jaw contact for 0.2 s", time_s=3.4)
    result = score(routed_cable(), SLOTS, D, FIXED, event=event)
    assert not result.success and result.failure_reason == OTHER
    assert result.failure.primitive == "guide_2" and result.failure.kind == "grasp_lost"
    assert result.failure.evidence["event"]["time_s"] == 3.4
    with pytest.raises(DesignError, match="event kind"):
        TrialEvent("gremlins", "insert_1")


def test_score_is_robust_to_resampling():
    cable = routed_cable()
    base = score(cable, SLOTS, D, FIXED)
    flex_like = resample_uniform(cable, 0.015)  # the world's 15 mm flex vertex spacing
    for variant in (resample_uniform(cable, 0.0007), flex_like):
        other = score(variant, SLOTS, D, FIXED)
        assert other.success == base.success and other.slots_routed == base.slots_routed
        assert [s.inside_fraction for s in other.slots] == pytest.approx(
            [s.inside_fraction for s in base.slots], abs=0.02
        )
    pin, _ = hairpin(FIXED)
    assert score(resample_uniform(pin, 0.002), SLOTS, D, FIXED).failure_reason == FOLDED


def test_bad_inputs_name_the_parameter():
    with pytest.raises(DesignError, match="centreline"):
        score(np.zeros((1, 3)), SLOTS, D)
    with pytest.raises(DesignError, match="min_inside_fraction"):
        score(routed_cable(), SLOTS, D, settings=ScoreSettings(min_inside_fraction=1.5))
    with pytest.raises(DesignError, match="floors_m"):
        score(routed_cable(), SLOTS, D, floors_m=[0.005])


def test_polyline_resampling_helpers():
    points = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.05, 0]])
    assert arc_lengths(points) == pytest.approx([0, 0.1, 0.15])
    dense = resample_uniform(points, 0.01)
    assert len(dense) == 16 and np.allclose(dense[[0, -1]], points[[0, -1]])
    assert np.allclose(np.diff(arc_lengths(dense)), 0.01)
    assert polyline_length(resample_uniform(points, 0.04)) <= 0.15 + 1e-12


@pytest.fixture(scope="module")
def settled_world():
    return build_world(Scenario(seed=3, n_slots=2))


def test_settled_world_cable_on_the_table_is_misaligned(settled_world):
    truth = settled_world.truth
    result = score_truth(truth)
    assert not result.success and result.failure_reason == MISALIGNED
    assert result.failure.kind == "missed_slot" and result.failure.evidence["slot"] == 1
    assert result.slots_routed == 0 and result.folds == ()
    assert all(s.inside_fraction == 0.0 for s in result.slots)
    # the same cable laid into the slots by hand scores a success: the slots' truth is usable as is
    way = [np.asarray(truth.fixed_end_m), np.asarray(truth.fixed_end_m) + 0.03 * np.asarray(truth.slots[0].axis)]
    for s in truth.slots:
        floor = mm_to_m(load_slot(s.slot_type).base_thickness_mm)
        way += through(s, z=floor + truth.cable_diameter_m / 2)
    laid = score(smooth(way), truth.slots, truth.cable_diameter_m, truth.fixed_end_m)
    assert laid.success, laid.failure


def rotate_scene(slots, cable, angle: float, shift):
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    def move(p):
        return rot @ np.asarray(p, dtype=float) + [shift[0], shift[1], 0.0]
    new_slots = [dataclasses.replace(t, centre_m=tuple(move(t.centre_m)), axis=tuple(rot @ np.asarray(t.axis)))
                 for t in slots]
    return new_slots, np.asarray(cable) @ rot.T + [shift[0], shift[1], 0.0], move(FIXED)


SCENES = {"routed": routed_cable(), "hairpin": hairpin(FIXED)[0],
          "missed": routed_cable(modify=lambda j: through(SLOTS[j], z=TABLE_Z, lateral=0.03) if j == 1 else None)}


@hsettings(max_examples=30, deadline=None)
@given(name=st.sampled_from(sorted(SCENES)), angle=st.floats(-math.pi, math.pi),
       dx=st.floats(-2.0, 2.0), dy=st.floats(-2.0, 2.0))
def test_score_is_invariant_to_moving_the_scene_in_the_table_plane(name, angle, dx, dy):
    base = score(SCENES[name], SLOTS, D, FIXED)
    slots, cable, fixed = rotate_scene(SLOTS, SCENES[name], angle, (dx, dy))
    moved = score(cable, slots, D, fixed)
    assert (moved.success, moved.failure_reason, moved.slots_routed) == (
        base.success, base.failure_reason, base.slots_routed,
    )
    assert [s.inside_fraction for s in moved.slots] == pytest.approx([s.inside_fraction for s in base.slots], abs=1e-6)
    assert [s.lateral_offset_mm for s in moved.slots] == pytest.approx(
        [s.lateral_offset_mm for s in base.slots], abs=1e-4
    )
    assert [f.arc_length_m for f in moved.folds] == pytest.approx([f.arc_length_m for f in base.folds], abs=1e-6)


# --- the trial record -----------------------------------------------------------------------

def hand_truth(cable) -> WorldTruth:
    return WorldTruth(slots=SLOTS, centreline_m=np.asarray(cable), fixed_end_m=tuple(FIXED),
                      cable_length_m=polyline_length(cable), cable_diameter_m=D)


METRICS = TrialMetrics(n_grasps=1, peak_squeeze_N=4.2, peak_jaw_force_N=6.5, peak_tension_N=math.nan, sim_time_s=12.0,
                       wall_time_s=8.0, phase_peak_tension_N={"insert_1": 3.5, "offset_2": 14.0},
                       tension_overruns=({"phase": "offset_2", "peak_n": 14.0, "limit_n": 10.0},))


@pytest.mark.parametrize("case", ["routed", "hairpin", "missed", "event"])
def test_record_json_round_trip_rescores_to_the_same_result(case, tmp_path):
    event = TrialEvent("ik_unreachable", "insert_3", "residual 4 mm") if case == "event" else None
    cable = SCENES["routed" if case == "event" else case]
    record = make_record(seed=7, cable="usb-6mm", design=DesignRef("default", "ab" * 32), robot="ur10",
                         truth=hand_truth(cable), metrics=METRICS, noise="l515", event=event)
    path = tmp_path / "trial.json"
    record.write(path)
    values = json.loads(path.read_text())
    for key in (
        "seed", "cable", "design", "robot", "strategy", "success", "failure_reason", "failure_detail",
        "failure_primitive", "slots_routed", "n_grasps", "peak_squeeze_N", "peak_jaw_force_N", "peak_tension_N",
        "sim_time_s", "wall_time_s", "real_time_factor", "per_slot", "final_centreline_m", "slots_truth",
        "schema_version",
    ):
        assert key in values, key
    assert values["peak_tension_N"] is None and values["real_time_factor"] == 1.5  # NaN -> null
    assert set(values["per_slot"][0]) >= {"inside_fraction", "lateral_offset_mm"}
    assert set(values["slots_truth"][0]) >= {"centre_m", "axis", "length_m", "inner_width_m", "height_m", "floor_m"}
    assert_names_versions(values["provenance"])
    assert values["digest"] is None  # not from a benchmark
    assert values["phase_peak_tension_N"] == {"insert_1": 3.5, "offset_2": 14.0}
    assert values["tension_overruns"] == [{"phase": "offset_2", "peak_n": 14.0, "limit_n": 10.0}]
    assert "offset_2: peak cable tension 14.0 N above its planned limit 10 N" in summary_text(record)
    back = TrialRecord.read(path)
    assert back.to_dict() == record.to_dict()
    rescored = rescore(back)
    assert (rescored.success, rescored.failure_reason, rescored.slots_routed) == \
        (values["success"], values["failure_reason"], values["slots_routed"])
    assert [s.inside_fraction for s in rescored.slots] == [p["inside_fraction"] for p in values["per_slot"]]
    assert (None if rescored.failure is None else json_safe(rescored.failure.to_dict())) == values["failure_detail"]
    expected = {"routed": None, "hairpin": FOLDED, "missed": MISALIGNED, "event": OTHER}[case]
    assert values["failure_reason"] == expected
    if case == "event":
        assert values["failure_primitive"] == "insert_3" and values["failure_detail"]["kind"] == "ik_unreachable"


def test_record_of_a_settled_world_and_bad_files(settled_world, tmp_path):
    record = make_record(seed=3, cable="usb-6mm", design=DesignRef("default"), robot="floating",
                         truth=settled_world.truth, metrics=METRICS, noise="none")
    assert record.failure_reason == MISALIGNED and record.failure_detail["evidence"]["slot"] == 1
    assert rescore(TrialRecord.from_json(record.to_json())).failure_reason == MISALIGNED
    values = record.to_dict()
    with pytest.raises(InputFileError, match="schema_version"):
        TrialRecord.from_dict({**values, "schema_version": 99})
    with pytest.raises(InputFileError, match="slots_truth"):
        TrialRecord.from_dict({k: v for k, v in values.items() if k != "slots_truth"})
    with pytest.raises(InputFileError, match="failure_reason"):
        TrialRecord.from_dict({**values, "failure_reason": "bad luck"})
    with pytest.raises(InputFileError, match="not JSON"):
        TrialRecord.from_json("{")
    with pytest.raises(DesignError, match="robot"):
        make_record(seed=3, cable="usb-6mm", design=DesignRef("default"), robot="scara",
                    truth=settled_world.truth, metrics=METRICS, noise="none")
