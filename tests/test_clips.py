"""Retaining clips: the catalogue's kinds, and a seated stretch held by one-way hinged lips in real MuJoCo."""

from __future__ import annotations

import math

import pytest

from nailkit.cables import cable_catalogue, load_cable
from nailkit.errors import DesignError
from nailkit.geometry.design import default_design
from nailkit.geometry.profile import Profile
from nailkit.planning.settings import PlannerSettings
from nailkit.sim.clip_rig import (RigSettings, insertion_force, lever_out_moment, lift, lift_holds, pullout_force,
                                  seated_rig)
from nailkit.slots import LIP_FIELDS, SLOT_KINDS, load_slot, slot_catalogue

SNAP = """
[snap-test]
kind = "{kind}"
inner_width_mm = 8.0
wall_height_mm = 22.0
wall_thickness_mm = 5.0
base_thickness_mm = 5.0
length_mm = 40.0
{lips}
"""
LIPS = {"lip_hinge_mm": 20.0, "lip_reach_mm": 3.4641, "lip_angle_deg": 30.0, "lip_thickness_mm": 0.8,
        "lip_span_mm": 24.0, "lip_rest_force_n": 0.1, "lip_stiffness_n_per_m": 30.0, "lip_damping_n_s_per_m": 0.3}
PINNED = RigSettings(cable_length_m=0.2, pin_first_end=True)


def _catalogue(tmp_path, kind="clip", drop=None, **changes):
    lips = {k: v for k, v in {**LIPS, **changes}.items() if k != drop}
    path = tmp_path / "slots.toml"
    path.write_text(SNAP.format(kind=kind, lips="\n".join(f"{k} = {v}" for k, v in lips.items())))
    return path


def test_catalogue_kinds_and_every_cable_has_a_retaining_clip():
    catalogue = slot_catalogue()
    assert {s.kind for s in catalogue.values()} == set(SLOT_KINDS)
    assert all((s.kind == "clip") == (s.lips is not None) for s in catalogue.values())
    for cable in cable_catalogue().values():
        clips = [s for s in catalogue.values() if s.kind == "clip" and s.fits(cable.diameter_mm)]
        assert clips, cable.name
        assert all(s.rest_gap_mm < cable.diameter_mm <= s.inner_width_mm - 2.0 for s in clips)
    for series in {s.series for s in catalogue.values()}:  # every series retains every catalogue cable
        assert all(any(s.series == series and s.kind == "clip" and s.fits(c.diameter_mm) for s in catalogue.values())
                   for c in cable_catalogue().values()), series
    wide = load_slot("snap-34mm")
    assert wide.fits(24.0) and wide.inner_width_mm - 24.0 >= 2 * (load_slot("clip-28mm").inner_width_mm - 24.0)


def test_catalogue_loads_a_clip_and_refuses_bad_kinds_naming_the_field(tmp_path):
    slot = slot_catalogue(_catalogue(tmp_path))["snap-test"]
    assert slot.kind == "clip" and slot.lips.stiffness_n_per_m == 30.0
    assert slot.rest_gap_mm == pytest.approx(2.0, abs=1e-3)
    assert slot.lips.height_mm == pytest.approx(20.0 - 3.4641 / 2 - 0.4 * 0.75 ** 0.5)
    with pytest.raises(DesignError, match=r"snap-test\.kind.*open, clip"):
        slot_catalogue(_catalogue(tmp_path, kind="latch"))
    with pytest.raises(DesignError, match=r"snap-test\.lip_rest_force_n.*needed"):
        slot_catalogue(_catalogue(tmp_path, drop="lip_rest_force_n"))
    with pytest.raises(DesignError, match=r"snap-test\.lip_hinge_mm.*open"):
        slot_catalogue(_catalogue(tmp_path, kind="open"))
    with pytest.raises(DesignError, match=r"snap-test\.lip_stiffness_n_per_m"):
        slot_catalogue(_catalogue(tmp_path, lip_stiffness_n_per_m=-5.0))
    with pytest.raises(DesignError, match=r"snap-test\.lip_hinge_mm.*wall tops"):
        slot_catalogue(_catalogue(tmp_path, lip_hinge_mm=21.9))
    with pytest.raises(DesignError, match=r"snap-test\.lip_angle_deg.*10..45"):
        slot_catalogue(_catalogue(tmp_path, lip_angle_deg=60.0))
    with pytest.raises(DesignError, match=r"snap-test\.lip_reach_mm.*rest gap"):
        slot_catalogue(_catalogue(tmp_path, lip_reach_mm=4.5))
    assert set(LIP_FIELDS) == set(LIPS)


def test_a_seated_stretch_stays_in_its_clip_under_a_1_n_lift_and_not_in_an_open_channel():
    cable = load_cable("usb-6mm")
    held, top = lift_holds(load_slot("snap-8mm"), cable, 1.0, settings=PINNED)
    assert held, f"the clip let the stretch rise to {top * 1e3:.1f} mm"
    held, top = lift_holds(load_slot("clip-8mm"), cable, 1.0, settings=PINNED)
    assert not held and top > 0.03  # the same lift takes it out of the open channel of the same width


def test_without_the_hinges_stops_the_same_lift_takes_the_stretch_out_of_the_clip():
    """The retention is the stops' (one-way), not the weak springs': free the lips to swing up and it is gone."""
    slot = load_slot("snap-8mm")
    rig = seated_rig(slot, load_cable("usb-6mm"), PINNED)
    for name in ("slot_lip_left_hinge", "slot_lip_right_hinge"):  # may swing up until they point straight up
        rig.model.jnt_range[rig.model.joint(name).id, 0] = -math.radians(90.0 + slot.lips.angle_deg)
    held, top = lift(rig, 1.0)
    assert not held and top > 0.03


def test_the_deep_series_lip_line_stands_above_a_cable_held_at_the_nails_root():
    """At an insert's end the tight nails hold the cable at their root, the TCP, h_g + 2 mm above the table
    (docs/experiments/held-cable-height.md): a deep clip's lip line stands 3 mm above the top of every cable it
    takes, held there; a standard one below the 6 mm USB cable's."""
    held_mm = Profile.from_design(default_design()).height_mm + PlannerSettings().insert_tip_clearance_m * 1e3
    for slot in (s for s in slot_catalogue().values() if s.series == "deep"):
        for cable in (c for c in cable_catalogue().values() if slot.fits(c.diameter_mm)):
            assert slot.lips.height_mm >= held_mm + cable.diameter_mm / 2 + 3.0 - 0.5, (slot.name, cable.name)
    assert load_slot("snap-8mm").lips.height_mm < held_mm + 6.0 / 2


def test_the_roomy_series_lip_line_stands_above_the_centre_of_its_thinnest_cable_held_at_the_nails_root():
    """The roomy clips' longer flaps reach lower than the standard ones': their walls and hinges stand higher, so that
    the thinnest cable a roomy clip takes, held at the nails' root at an insert's end, has its centre below the lip
    line and is pressed past the flaps' tips (docs/experiments/grip-force.md)."""
    held_mm = Profile.from_design(default_design()).height_mm + PlannerSettings().insert_tip_clearance_m * 1e3
    for slot in (s for s in slot_catalogue().values() if s.series == "roomy"):
        thinnest = min(c.diameter_mm for c in cable_catalogue().values() if slot.fits(c.diameter_mm))
        assert slot.lips.height_mm >= held_mm + thinnest / 2, (slot.name, thinnest)


@pytest.mark.parametrize("slot, cable", [("snap-6mm", "usb-4mm"), ("snap-8mm", "usb-6mm"), ("deep-8mm", "usb-6mm")])
def test_a_stretch_pressed_from_above_with_a_small_force_snaps_in_and_needs_far_more_to_come_out(slot, cable):
    """One-way: the light USB stretches, which the paper's insert presses with a few tenths of a newton,
    go in with under 0.5 N (their weight alone is enough here), the lips snap back onto their stops,
    and the same clip holds them against over 3 N from below."""
    result = insertion_force(load_slot(slot), load_cable(cable))
    assert result.seated and result.peak_force_n < 0.5 and result.lip_open_deg < 2.0, result
    out = pullout_force(load_slot(slot), load_cable(cable))
    assert out is None or out > 3.0, out


def test_a_lift_past_the_exit_levers_a_thick_stretch_out_that_a_lift_at_its_middle_does_not():
    """The 34 mm clip holds a 20 mm rope against 40 N at its middle, but a lift 30 mm past its exit, far end pinned,
    levers it out at about 1 N m (docs/experiments/thick-lever-out.md); the 14 mm hose in its clip stays in."""
    slot = load_slot("roomy-34mm")
    assert pullout_force(slot, load_cable("nylon-rope-20mm")) is None
    moment = lever_out_moment(slot, load_cable("nylon-rope-20mm"))
    assert moment is not None and 0.5 < moment < 1.5, moment
    assert lever_out_moment(load_slot("roomy-21mm"), load_cable("pvc-hose-14mm")) is None


@pytest.mark.parametrize("cable, slot, noise", [("usb-6mm", "snap-8mm", "none"),
                                                ("nylon-rope-24mm", "snap-34mm", "l515")])
def test_perception_finds_clip_centres_and_axes_and_takes_the_hidden_channel_from_the_catalogue(cable, slot, noise):
    import numpy as np

    from nailkit.perception.evaluate import score_world
    from nailkit.perception.pipeline import perceive
    from nailkit.perception.segmentation import ColourContrastSegmenter
    from nailkit.routing_world.scenario import Scenario
    from nailkit.routing_world.world import build_world

    scenario = Scenario(seed=3, cable=cable, n_slots=3, slot_types=(slot,), noise=noise)
    world = build_world(scenario)
    frame = world.observe()
    segmenter = ColourContrastSegmenter(scenario.cable_type().rgba[:3])
    perception = perceive(frame.rgb, frame.depth_m, frame.camera, segmenter, world.clamp_rgb, n_slots=3)
    score = score_world(perception.config, world.truth)
    assert max(score.slot_centre_errors_m) <= 0.003 and max(score.slot_axis_errors_deg) <= 1.0
    inner = load_slot(slot).inner_width_mm / 1000
    assert [s.inner_width_m for s in perception.config.slots] == pytest.approx([inner] * 3)
    assert np.all(np.array([s.width_m for s in perception.config.slots]) > inner)


def test_a_clip_refuses_cables_too_wide_for_its_channel_or_too_thin_for_its_lips():
    snap = load_slot("snap-8mm")  # 8 mm channel, 1.9 mm rest gap
    assert snap.fits(6.0) and snap.fit_problem(6.0) is None
    assert "too narrow" in snap.fit_problem(7.0)
    assert "rest gap" in snap.fit_problem(4.0) and load_slot("clip-8mm").fits(4.0)


def test_a_clip_refuses_a_cable_whose_seated_top_would_stand_above_its_lip_line(tmp_path):
    low = slot_catalogue(_catalogue(tmp_path, lip_hinge_mm=12.5))["snap-test"]  # lip line 10.4 mm, floor 5 mm
    assert "lip line" in low.fit_problem(6.0)
    assert slot_catalogue(_catalogue(tmp_path))["snap-test"].fits(6.0)
