"""The declared layouts of sim/scenarios.toml (issue 21, decision 1): each keeps its promises.

paper: slot 1 within +-30 deg of the clamp direction, each next slot within +-30 deg of the previous
slot's axis, every axis within +-15 deg of the line from its previous anchor; the anchor-angle sweep:
every axis at exactly its angle; wide-turns: today's default distribution, layout for layout.
Angles, spacing and table limits are recomputed here from the sampled layouts.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math

import numpy as np
import pytest

from nailkit.errors import DesignError, InputFileError
from nailkit.routing_world.scenario import (
    DEFAULT_LAYOUT,
    LayoutRules,
    Scenario,
    collision_circle_m,
    declared_layout,
    declared_layouts,
)
from nailkit.slots import load_slot, slot_catalogue
from nailkit.units import mm_to_m

SWEEP = (0, 10, 20, 30, 45, 60)
MEDIUM_HIGH = ("usb-4mm", "usb-6mm", "pvc-hose-14mm", "pvc-hose-20mm", "nylon-rope-14mm", "nylon-rope-20mm",
               "nylon-rope-24mm")


def _wrap_deg(angle_rad: float) -> float:
    return math.degrees(math.atan2(math.sin(angle_rad), math.cos(angle_rad)))


def _direction(vector) -> float:
    return math.atan2(vector[1], vector[0])


def _exit(slot) -> np.ndarray:
    length = mm_to_m(load_slot(slot.slot_type).length_mm)
    return np.asarray(slot.centre_xy_m) + 0.5 * length * np.array([math.cos(slot.yaw_rad), math.sin(slot.yaw_rad)])


def _corners(slot) -> np.ndarray:
    catalogue = load_slot(slot.slot_type)
    half = np.array([mm_to_m(catalogue.length_mm), mm_to_m(catalogue.outer_width_mm)]) / 2
    c, s = math.cos(slot.yaw_rad), math.sin(slot.yaw_rad)
    local = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * half
    return np.asarray(slot.centre_xy_m) + local @ np.array([[c, s], [-s, c]])


def _anchored_angles(layout):
    """Per slot: (placement heading from its anchor minus the reference direction, axis minus the anchor line), deg."""
    anchor, reference, out = np.asarray(layout.fixed_end_m[:2]), layout.clamp_yaw_rad, []
    for slot in layout.slots:
        line = _direction(np.asarray(slot.centre_xy_m) - anchor)
        out.append((_wrap_deg(line - reference), _wrap_deg(slot.yaw_rad - line)))
        anchor, reference = _exit(slot), slot.yaw_rad
    return out


def _assert_common_promises(scenario: Scenario, layout) -> None:
    """Spacing, step out, table limits, clamp distance and the near-slot choice."""
    rules, ws = scenario.rules, scenario.workspace
    fixed = np.asarray(layout.fixed_end_m[:2])
    centres = np.array([s.centre_xy_m for s in layout.slots])
    distance = np.linalg.norm(centres - fixed, axis=1)
    assert np.all(np.diff(distance) >= mm_to_m(rules.slot_step_out_mm) - 1e-9)
    gaps = np.linalg.norm(centres[:, None] - centres[None], axis=2) + np.eye(len(centres))
    assert gaps.min() >= mm_to_m(rules.slot_spacing_mm) - 1e-9
    for slot in layout.slots:
        corners = _corners(slot)
        assert np.all(corners >= [ws.x_range_m[0] + 0.02, ws.y_range_m[0] + 0.02] - np.array(1e-9))
        assert np.all(corners <= [ws.x_range_m[1] - 0.02, ws.y_range_m[1] - 0.02] + np.array(1e-9))
    points = layout.points[:, :2]
    if scenario.near_slot is not None:
        margin = rules.near_circle_margin_mm if scenario.near_slot else rules.clear_circle_margin_mm
        inside = [np.linalg.norm(points - s.centre_xy_m, axis=1).min() < collision_circle_m(s, margin)
                  for s in layout.slots]
        assert any(inside) == scenario.near_slot


def test_every_declared_layout_is_described_and_paper_is_the_default():
    layouts = declared_layouts()
    assert DEFAULT_LAYOUT == "paper"
    assert {"paper", "wide-turns", *(f"anchor-{a}" for a in SWEEP)} <= set(layouts)
    for layout in layouts.values():
        assert len(layout.description) > 80
        layout.rules.validate()
    paper = layouts["paper"]
    assert paper.near_share == 0.3 and paper.cables == MEDIUM_HIGH and paper.seeds == 5
    assert paper.rules == dataclasses.replace(LayoutRules(), route_model="anchors", first_turn_deg=30.0,
                                              route_turn_deg=30.0, axis_spread_deg=15.0, clear_circle_margin_mm=50.0,
                                              slot_kind="clip")
    assert layouts["wide-turns"].rules == LayoutRules() and layouts["wide-turns"].near_share is None
    for angle in SWEEP:
        point = layouts[f"anchor-{angle}"]
        assert point.rules.anchor_angle_deg == angle and point.seeds >= 1 and point.cables == MEDIUM_HIGH
        assert dataclasses.replace(point.rules, anchor_angle_deg=None, axis_spread_deg=15.0) == paper.rules


def _digest(layout) -> str:
    blob = json.dumps([np.round(layout.fixed_end_m, 6).tolist(), round(layout.clamp_yaw_rad, 6),
                       [(s.slot_type, np.round(s.centre_xy_m, 6).tolist(), round(s.yaw_rad, 6)) for s in layout.slots],
                       round(layout.cable_length_m, 6), np.round(layout.points, 6).tolist()])
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


# Recorded on main 26cf71f, before the declared layouts: `Scenario(seed, cable, n_slots=3).layout()`.
MAIN_LAYOUTS = {
    "usb-6mm/1": "1a8caed121ffb3b9", "usb-6mm/2": "645b079b829b50b0", "usb-6mm/3": "744ad537f2db4c40",
    "pvc-hose-20mm/1": "0f11083d1e7e2209", "pvc-hose-20mm/2": "004849149a7b1f89", "pvc-hose-20mm/3": "25d2ce658f067dd5",
    "nylon-rope-24mm/1": "1c4417dae5ad89a0", "nylon-rope-24mm/2": "c0ecd50f1dc98ca5",
    "nylon-rope-24mm/3": "1df094413af9d189",
}


def test_wide_turns_gives_the_layouts_of_main_before_the_declared_layouts():
    wide = declared_layout("wide-turns")
    for key, digest in MAIN_LAYOUTS.items():
        cable, seed = key.split("/")
        assert _digest(wide.scenario(int(seed), cable, 3, "l515").layout()) == digest, key
    # near-slot and clear scenes too (Scenario's own near_slot)
    for seed, near, digest in ((4, False, "d02b816a3fef15b3"), (5, True, "e2fd563fc1366584")):
        assert _digest(Scenario(seed=seed, cable="usb-4mm", n_slots=2, noise="none", near_slot=near).layout()) == digest


@pytest.mark.parametrize("cable", ["usb-6mm", "pvc-hose-20mm", "nylon-rope-24mm"])
def test_paper_layout_keeps_its_promises(cable):
    paper = declared_layout("paper")
    near = []
    for seed in range(1, 6):
        scenario = paper.scenario(seed, cable, 3, "l515")
        layout = scenario.layout()
        _assert_common_promises(scenario, layout)
        near.append(scenario.near_slot)
        for j, (heading, axis) in enumerate(_anchored_angles(layout)):
            assert abs(heading) <= 30.0 + 1e-6, (seed, j)  # slot 1 from the clamp direction, then the previous axis
            assert abs(axis) <= 15.0 + 1e-6, (seed, j)  # the axis from the line from the previous anchor
    assert near == [False, False, True, False, False]  # seeds 1-5 at near share 0.3


def test_wide_turns_is_harsher_than_paper():
    """The stress set turns its axes away from the anchor lines far beyond the paper layout's 15 deg."""
    wide = declared_layout("wide-turns")
    layouts = [wide.scenario(seed, "usb-6mm", 3, "l515").layout() for seed in range(1, 9)]
    angles = [abs(axis) for layout in layouts for _, axis in _anchored_angles(layout)]
    assert max(angles) > 30.0


def test_paper_gentle_lays_the_cable_no_tighter_than_its_bend_radius():
    """The gentle layout keeps the paper layout's slot rules; its cable's sharpest bend is 150 mm or wider, where
    the paper layout's reaches the 60 mm floor."""
    def sharpest_radius_mm(layout) -> float:
        p = layout.points[:, :2]
        heading = np.unwrap(np.arctan2(np.diff(p[:, 1]), np.diff(p[:, 0])))
        steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
        return float(1e3 / np.max(np.abs(np.diff(heading)) / (0.5 * (steps[1:] + steps[:-1]))))

    gentle, paper = declared_layout("paper-gentle"), declared_layout("paper")
    assert dataclasses.replace(gentle.rules, cable_bend_radius_mm=None) == paper.rules
    for seed in (1, 3):
        scenario = gentle.scenario(seed, "usb-6mm", 3, "l515")
        layout = scenario.layout()
        _assert_common_promises(scenario, layout)
        assert sharpest_radius_mm(layout) >= 150.0 * 0.99
    assert min(sharpest_radius_mm(paper.scenario(seed, "usb-6mm", 3, "l515").layout()) for seed in (1, 3)) < 120.0


@pytest.mark.parametrize("angle", SWEEP)
def test_anchor_angle_sweep_sets_every_axis_at_its_angle(angle):
    point = declared_layout(f"anchor-{angle}")
    for cable in ("usb-6mm", "pvc-hose-20mm"):
        for seed in (1, 2):
            scenario = point.scenario(seed, cable, 3, "l515")
            assert scenario.near_slot is False
            layout = scenario.layout()
            _assert_common_promises(scenario, layout)
            for heading, axis in _anchored_angles(layout):
                assert abs(heading) <= 30.0 + 1e-6
                assert abs(axis) == pytest.approx(angle, abs=1e-6)


def test_a_layout_that_cannot_be_placed_is_reported_not_redrawn_at_another_angle(monkeypatch):
    import nailkit.routing_world.scenario as scenario_module
    from nailkit.errors import SimulationError

    monkeypatch.setattr(scenario_module, "MAX_TRIES", 20)
    rules = dataclasses.replace(declared_layout("anchor-60").rules, slot_spacing_mm=400.0)  # no room on the table
    with pytest.raises(SimulationError, match="no valid layout .*anchor angle 60 deg"):
        Scenario(seed=1, cable="usb-6mm", n_slots=3, rules=rules).layout()


def test_slot_kind_selects_the_catalogue_slots():
    assert {s.kind for s in slot_catalogue().values()} == {"open", "clip"}
    rules = dataclasses.replace(LayoutRules(), slot_kind="no-such-kind")
    with pytest.raises(DesignError, match="no catalogue slot of kind 'no-such-kind'"):
        Scenario(seed=1, cable="usb-6mm", n_slots=2, rules=rules).layout()
    layout = Scenario(seed=1, cable="usb-6mm", n_slots=3, rules=declared_layout("paper").rules).layout()
    assert all(load_slot(s.slot_type).kind == "clip" for s in layout.slots)
    wide = Scenario(seed=1, cable="usb-6mm", n_slots=3, rules=declared_layout("wide-turns").rules).layout()
    assert all(load_slot(s.slot_type).kind == "open" for s in wide.slots)


@pytest.mark.parametrize("cable", ["usb-4mm", "usb-6mm", "nylon-rope-8mm", "pvc-hose-14mm", "nylon-rope-24mm"])
def test_slot_series_selects_the_catalogue_slots(cable):
    for layout, series in (("paper", "standard"), ("paper-deep", "deep")):
        scene = Scenario(seed=2, cable=cable, n_slots=3, rules=declared_layout(layout).rules).layout()
        assert {load_slot(s.slot_type).series for s in scene.slots} == {series}, layout
    rules = dataclasses.replace(declared_layout("paper").rules, slot_series="no-such-series")
    with pytest.raises(DesignError, match="no catalogue slot of kind 'clip' in series 'no-such-series'"):
        Scenario(seed=1, cable=cable, n_slots=2, rules=rules).layout()


@pytest.mark.parametrize("rules, field", [
    (dict(route_model="spiral"), "route_model"),
    (dict(anchor_angle_deg=10.0), "anchor_angle_deg"),  # needs route_model = "anchors"
    (dict(route_model="anchors", anchor_angle_deg=95.0), "anchor_angle_deg"),
    (dict(first_turn_deg=200.0), "first_turn_deg"),
    (dict(slot_kind=""), "slot_kind"),
    (dict(slot_series=""), "slot_series"),
    (dict(cable_bend_radius_mm=0.0), "cable_bend_radius_mm"),
])
def test_bad_layout_rules_name_the_field(rules, field):
    with pytest.raises(DesignError, match=field):
        dataclasses.replace(LayoutRules(), **rules).validate()


def test_declared_layout_file_refuses_unknown_keys_and_bad_values(tmp_path):
    path = tmp_path / "scenarios.toml"
    path.write_text('[layout.x]\ndescription = "d"\n[layout.x.rules]\nroute_modle = "anchors"\n')
    with pytest.raises(InputFileError, match="did you mean 'route_model'"):
        declared_layouts(path)
    path.write_text('[layout.x]\ndescription = "d"\n[layout.x.rules]\nroute_turn_deg = "wide"\n')
    with pytest.raises(DesignError, match="layout.x.rules.route_turn_deg"):
        declared_layouts(path)
    path.write_text('[layout.x]\ndescription = "d"\nnear_shares = 0.3\n')
    with pytest.raises(InputFileError, match="did you mean 'near_share'"):
        declared_layouts(path)
