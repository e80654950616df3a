"""Per-jaw contact forces: the numpy extraction over data.contact equals the per-contact mj_contactForce walk."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from nailkit.sim import force_validation
from nailkit.sim.contacts import cable_contacts, cable_contacts_walk, touching
from nailkit.sim.force_validation import ValidationSettings, cable_for_diameter
from nailkit.sim.gripper import jaw_geom_ids


def _assert_same(fast, walk):
    assert fast.keys() == walk.keys()
    for jaw in fast:
        a, b = fast[jaw], walk[jaw]
        assert a.count == b.count
        assert a.normal_sum_n == pytest.approx(b.normal_sum_n, abs=1e-9)
        np.testing.assert_allclose(a.force_n, b.force_n, atol=1e-9)
        np.testing.assert_allclose(a.normal, b.normal, atol=1e-9)  # NaN == NaN here (no contact)
        assert a.penetration_mm == pytest.approx(b.penetration_mm, abs=1e-9)


@pytest.mark.parametrize("cable_model, friction, cone", [
    ("rigid", 0.0, "elliptic"),
    ("flex", 0.5, "elliptic"),
    ("flex", 0.5, "pyramidal"),
    ("rigid", 0.5, "pyramidal"),
])
def test_vectorised_jaw_forces_equal_the_mj_contact_force_walk(design, cable_model, friction, cone):
    settings = ValidationSettings(cable_model=cable_model, friction=friction, cable_length_mm=60.0)
    model, data = force_validation._build(design, cable_for_diameter(6.0), 16.0, settings)
    model.opt.cone = getattr(mujoco.mjtCone, f"mjCONE_{cone.upper()}")
    jaws = jaw_geom_ids(model)
    compared = 0
    for _ in range(6):
        for _ in range(40):
            mujoco.mj_step(model, data)
        mujoco.mj_forward(model, data)
        fast, walk = cable_contacts(model, data, jaws), cable_contacts_walk(model, data, jaws)
        _assert_same(fast, walk)
        compared += fast["A"].count + fast["B"].count
    assert compared > 0  # the cable did touch the nails
    if cable_model == "flex":
        assert np.any(data.contact.geom[:data.ncon] == -1)  # flex sides were in the comparison


def test_no_contacts_gives_empty_jaws(design):
    model, data = force_validation._build(design, cable_for_diameter(6.0), 16.0, ValidationSettings(drop_mm=5.0))
    mujoco.mj_forward(model, data)
    contacts = cable_contacts(model, data, jaw_geom_ids(model))
    assert all(c.count == 0 and c.normal_sum_n == 0.0 and math.isnan(c.inclination_deg) for c in contacts.values())
    assert not touching(model, data, jaw_geom_ids(model)["A"], jaw_geom_ids(model)["B"])
