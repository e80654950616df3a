"""The pick-and-place baseline's flat pads: their own contact, and a hold through its pinch, lift and carry."""

import mujoco
import pytest

from nailkit.cables import cable_catalogue
from nailkit.errors import DesignError
from nailkit.geometry.design import default_design
from nailkit.routing.carry import carry_cable
from nailkit.sim.cable import ContactSettings
from nailkit.sim.gripper import PadSettings, hand_spec
from nailkit.sim.routing_scene import SceneSettings
from nailkit.sim.scenario import scenario_set

SLIP_MM = 3.0
"""Largest slip of the cable relative to the pads through the carry (along it, or out of the pads), mm."""
QUICK = "usb-6mm"
"""The one cable carried in the quick suite (today's one-box pad with the cable's contact loses it)."""
UNDER_SQUEEZED = {
    "nylon-rope-14mm": "slips 5.7 mm along the pads while lifting",
    "pvc-hose-14mm": "slips 4.5 mm along and 7 mm out of the pads",
    "pvc-hose-20mm": "lost during place_1",
    "nylon-rope-20mm": "lost during place_1",
    "nylon-rope-24mm": "lost during place_1",
}
"""Cables the pads do not hold within SLIP_MM at the baseline's squeeze (10 N, the gripper's least settable force;
the plan sizes it for the weight alone): the lifted cable's bending and its pull across the jaws (which takes
that much off the weaker jaw of a force-limited pair) exceed the pinch. At 40 N the 14 mm hose holds (0.7 mm);
the 20 mm hose and the thick ropes are no longer lost but still slip 5-11 mm (docs/experiments/rubber-pads.md).
The squeeze sizing is the planner's; strict, so that these fail loudly the day they hold."""


def _case(name: str):
    marks = [] if name == QUICK else [pytest.mark.slow]
    if name in UNDER_SQUEEZED:
        marks.append(pytest.mark.xfail(strict=True, reason=f"baseline's 10 N squeeze: {UNDER_SQUEEZED[name]}"))
    return pytest.param(name, marks=marks)


def _scene(cable: str):
    """The first scene of the routing benchmark set with this cable."""
    return next(s for s in scenario_set("routing-paper") if s.cable == cable)


def _geoms(pads: str, pad: PadSettings):
    model = hand_spec(default_design(), pads=pads, pad=pad).compile()
    return [model.geom(i) for i in range(model.ngeom)]


def test_the_pads_take_their_own_contact_and_the_nails_keep_theirs():
    pad = PadSettings()
    flat = _geoms("flat", pad)
    assert len(flat) == 2 * pad.pieces
    for geom in flat:
        assert geom.priority[0] == pad.contact.priority > 0
        assert geom.friction[0] == pytest.approx(pad.contact.friction)
        assert geom.solimp[:2] == pytest.approx(pad.contact.solimp[:2])
        assert geom.condim[0] == pad.contact.condim
    plain = ContactSettings()
    for geom in _geoms("nails", pad):  # the nails ignore the pad settings
        assert geom.priority[0] == 0 and geom.condim[0] == plain.condim
        assert geom.friction[0] == pytest.approx(plain.friction) and geom.solimp[:2] == pytest.approx(plain.solimp[:2])


def test_pad_pieces_must_be_a_positive_integer():
    with pytest.raises(DesignError, match="pieces"):
        PadSettings(pieces=0).validate()


@pytest.mark.parametrize("cable", [_case(name) for name in sorted(cable_catalogue())])
def test_flat_pads_hold_the_cable_through_the_baselines_carry(cable):
    result = carry_cable(_scene(cable), SceneSettings(pads="flat"))
    assert not result.event, result
    assert result.held_s > 1.0  # the lift and the travel with the wrist turn were measured
    assert result.max_slip_mm <= SLIP_MM, result
    assert result.max_offset_mm <= SLIP_MM, result


@pytest.mark.slow
def test_the_carry_test_fails_with_the_cables_own_contact_on_one_box():
    """Today's pad (one box, the default contact mixed with the cable's) loses the quick case's cable."""
    result = carry_cable(_scene(QUICK), SceneSettings(pads="flat", pad=PadSettings(ContactSettings(), 1)))
    assert not result.held(SLIP_MM)
