"""Shared MuJoCo builders: cable catalogue, table, rigid and flexible cables, health checks."""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from nailkit.errors import DesignError, SimulationError, UnknownNameError
from nailkit.sim.cable import ContactSettings, add_flex_cable, add_rigid_cable, cable_mass_kg, flex_vertices
from nailkit.cables import cable_catalogue, load_cable
from nailkit.sim.contacts import JawContact, mean_inclination_deg
from nailkit.sim.health import ensure_healthy, problems
from nailkit.sim.scene import ROLLING_FRICTION, TORSIONAL_FRICTION, PhysicsSettings, add_table, new_spec

PAPER_CABLES = {
    "usb-4mm": 4, "usb-6mm": 6, "pvc-hose-14mm": 14, "pvc-hose-20mm": 20, "nylon-rope-4mm": 4,
    "nylon-rope-8mm": 8, "nylon-rope-14mm": 14, "nylon-rope-20mm": 20, "nylon-rope-24mm": 24,
}


def test_catalogue_covers_the_paper_cables():
    catalogue = cable_catalogue()
    assert {name: c.diameter_mm for name, c in catalogue.items() if name in PAPER_CABLES} == PAPER_CABLES
    with pytest.raises(UnknownNameError, match="usb-4mm"):
        load_cable("garden-hose")


def test_rigid_cable_has_catalogue_mass():
    cable = load_cable("pvc-hose-14mm")
    spec = new_spec()
    add_rigid_cable(spec, cable, 0.2, pos_m=(0, 0, 0.05))
    model = spec.compile()
    assert model.body("cable").mass[0] == pytest.approx(cable_mass_kg(cable, 0.2), rel=1e-9)
    assert cable_mass_kg(cable, 0.2) == pytest.approx(0.095 * 0.2)


def test_contact_settings_reach_every_geom_and_the_flex():
    contact = ContactSettings(condim=4, friction=0.7, solref=(0.004, 0.9))
    spec = new_spec(PhysicsSettings(integrator="discrete"))
    add_table(spec, friction=0.7)
    add_rigid_cable(spec, load_cable("usb-6mm"), 0.1, pos_m=(0, 0, 0.05), contact=contact)
    add_flex_cable(
        spec,
        load_cable("usb-6mm"),
        np.array([[0, 0.1 + 0.01 * i, 0.01] for i in range(3)]),
        contact=contact,
        name="rope",
    )
    model = spec.compile()
    expected = [0.7, TORSIONAL_FRICTION, ROLLING_FRICTION]
    for geom in ("table", "cable_geom"):
        assert np.allclose(model.geom(geom).friction, expected)
    assert np.allclose(model.flex_friction[0], expected) and model.flex_condim[0] == 4
    assert model.geom("cable_geom").condim[0] == 4 and np.allclose(model.geom("cable_geom").solref, [0.004, 0.9])


def test_flex_cable_rests_on_the_table_with_its_end_clamped():
    cable = load_cable("usb-6mm")
    spec = new_spec(PhysicsSettings(integrator="discrete"))
    add_table(spec)
    radius = cable.diameter_mm / 2000
    points = np.stack([np.linspace(0, 0.4, 21), 0.04 * np.sin(np.linspace(0, 3, 21)), np.full(21, radius + 0.0005)], 1)
    flex = add_flex_cable(spec, cable, points, pin_first_end=True)
    model = spec.compile()
    data = mujoco.MjData(model)
    for _ in range(500):
        mujoco.mj_step(model, data)
    ensure_healthy(model, data, "flex cable settle")
    vertices = flex_vertices(model, data, flex)
    assert np.allclose(vertices[:2], points[:2], atol=1e-9)  # clamped end stays put
    assert np.all(np.abs(vertices[2:, 2] - radius) < 1e-3)  # lies on the table
    total_mass = model.body_mass[1:].sum()
    assert total_mass == pytest.approx(cable_mass_kg(cable, 0.4), rel=0.2)  # pinned points' share is dropped


def test_health_reports_non_finite_state():
    spec = new_spec()
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0])
    model = spec.compile()
    data = mujoco.MjData(model)
    assert problems(model, data) == []
    data.qvel[0] = np.nan
    mujoco.mj_step(model, data)
    assert problems(model, data)
    with pytest.raises(SimulationError, match="unit test"):
        ensure_healthy(model, data, "unit test")


def test_mean_inclination_weights_the_jaws_by_normal_force():
    def jaw(normal_sum, nx, nz):
        norm = math.hypot(nx, nz)
        return JawContact(1, normal_sum, (0.0, 0.0, 0.0), (nx / norm, 0.0, nz / norm), 0.0)

    at_30, at_60 = jaw(1.0, 1.0, math.tan(math.radians(30))), jaw(3.0, -1.0, math.tan(math.radians(60)))
    assert mean_inclination_deg({"A": at_30, "B": at_60}) == pytest.approx(0.25 * 30 + 0.75 * 60)
    assert mean_inclination_deg({"A": at_30, "B": jaw(0.0, 1.0, 0.0)}) == pytest.approx(30.0)
    assert math.isnan(
        mean_inclination_deg({"A": jaw(0.0, 1.0, 1.0), "B": jaw(0.0, 1.0, 0.0)})
    )  # np.average: ZeroDivisionError


@pytest.mark.parametrize("value", [0.0, -4.0, math.nan, math.inf, True])
def test_cable_type_needs_finite_positive_sizes(value):
    with pytest.raises(DesignError, match="cable usb-6mm.diameter_mm = .*: must be a finite number > 0"):
        dataclasses.replace(load_cable("usb-6mm"), diameter_mm=value)  # a cable type checks itself as it is built
