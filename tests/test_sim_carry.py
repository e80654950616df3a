"""The pick-and-place baseline's flat pads: their own contact, and a hold through its pinch, lift and carry at the
planner's carry-sized squeeze."""

import pytest

from nailkit.cables import cable_catalogue
from nailkit.errors import DesignError
from nailkit.geometry.design import default_design
from nailkit.routing.carry import carry_cable
from nailkit.sim.cable import ContactSettings
from nailkit.sim.gripper import PadSettings, hand_spec
from nailkit.routing_world.routing_scene import SceneSettings
from nailkit.routing_world.scenario import scenario_set

SLIP_MM = 3.0
"""Largest slip of the cable relative to the pads through the carry (along it, or out of the pads), mm."""
QUICK = "usb-6mm"
"""The one cable carried in the quick suite (today's one-box pad with the cable's contact loses it)."""
CREEPING_ROPES_MM = {"nylon-rope-14mm": 4.0, "nylon-rope-20mm": 4.0, "nylon-rope-24mm": 4.0}
"""The thick braided ropes, held through the carry (no loss) at the planner's squeeze (asked 27, 112 and 125 N; the
simulated jaw servo delivers about 30-60 N of it) but creeping 3.1-3.5 mm along (20, 24 mm) or 3.1 mm out of the
pinch (14 mm) meanwhile: their measured bound, mm (docs/experiments/pick-and-place-squeeze.md). A limit of the
baseline's flat pads on these ropes as simulated, stated, not hidden: the bound fails if the creep grows."""


def _case(name: str):
    return pytest.param(name, marks=[] if name == QUICK else [pytest.mark.slow])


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
    """At the planner's own squeeze (sized for the carry, PickAndPlaceSettings), with its pinch, lift, carry and
    wrist turn: no cable is lost and none slips more than SLIP_MM (the thick ropes: their stated bound)."""
    result = carry_cable(_scene(cable), SceneSettings(pads="flat"))
    assert not result.event, result
    assert result.held_s > 1.0  # the lift and the travel with the wrist turn were measured
    tolerance = CREEPING_ROPES_MM.get(cable, SLIP_MM)
    assert result.max_slip_mm <= tolerance, result
    assert result.max_offset_mm <= tolerance, result


@pytest.mark.slow
def test_the_weight_only_squeeze_loses_the_stiff_hose():
    """The squeeze sized for the weight alone (10 N, the gripper's least force) loses the 20 mm hose in the carry,
    which the carry-sized squeeze holds: the planner's rule is what holds it."""
    result = carry_cable(_scene("pvc-hose-20mm"), SceneSettings(pads="flat"), squeeze_n=10.0)
    assert result.event.startswith("grasp_lost"), result


@pytest.mark.slow
def test_the_carry_test_fails_with_the_cables_own_contact_on_one_box():
    """Today's pad (one box, the default contact mixed with the cable's) loses the quick case's cable."""
    result = carry_cable(_scene(QUICK), SceneSettings(pads="flat", pad=PadSettings(ContactSettings(), 1)))
    assert not result.held(SLIP_MM)
