"""The flex cable bends as its catalogue EI says, and its rest shape is the shape it is built in."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from nailkit.cables import cable_catalogue, load_cable
from nailkit.sim.cable import FlexSettings, add_flex_cable, flex_vertices
from nailkit.sim.health import ensure_healthy
from nailkit.sim.scene import PhysicsSettings, new_spec
from nailkit.units import g_to_kg, weight_n

SEGMENTS = 30
"""Edges of the cantilever: the discrete rod's sag exceeds the beam's by about 2.4 / SEGMENTS."""
SAG_OVER_LENGTH = 0.03
"""Beam sag / length the cantilever is sized for (small deflection, where beam theory holds)."""


def settled_flex(cable, points_m: np.ndarray, gravity: bool, duration_s: float) -> np.ndarray:
    """Vertices (N, 3) of a flex cable built through ``points_m``, first edge pinned, after ``duration_s``, m."""
    spec = new_spec(PhysicsSettings(integrator="discrete", timestep_s=0.001), model_name="bending")
    if not gravity:
        spec.option.gravity = [0.0, 0.0, 0.0]
    flex = add_flex_cable(spec, cable, points_m, pin_first_end=True, flex=FlexSettings(damping_s=0.002))
    model = spec.compile()
    data = mujoco.MjData(model)
    for _ in range(round(duration_s / model.opt.timestep)):
        mujoco.mj_step(model, data)
    ensure_healthy(model, data, "flex bending")
    return flex_vertices(model, data, flex)


@pytest.mark.parametrize("name", sorted(cable_catalogue()))
def test_cantilever_sags_as_its_catalogue_stiffness_says(name):
    cable = load_cable(name)
    stiffness = cable.bending_stiffness_nm2
    load = weight_n(g_to_kg(cable.linear_density_g_per_m))  # N/m
    length = (8 * stiffness * SAG_OVER_LENGTH / load) ** (1 / 3)  # beam sag w L^4 / 8 EI = 3 % of L
    edge = length / SEGMENTS
    x = (np.arange(SEGMENTS + 2) - 1) * edge  # vertices 0 and 1 pinned: the clamp at x = 0
    points = np.stack([x, np.zeros_like(x), np.full_like(x, 0.5)], axis=1)
    vertices = settled_flex(cable, points, gravity=True, duration_s=3.0)
    sag = 0.5 - vertices[-1, 2]
    beam = load * length**4 / (8 * stiffness)
    assert sag / beam == pytest.approx(1 + 2.4 / SEGMENTS, abs=0.03)


def test_cable_keeps_the_shape_it_was_built_in_as_its_rest_shape():
    """MuJoCo's flex takes its built shape as stress-free: the routing world's cable is relaxed as laid
    on the table, and keeps that curvature when lifted (docs/experiments/cable-stiffness-shape-memory.md)."""
    angle = np.linspace(0, np.pi / 2, 31)
    radius = 0.2
    arc = np.stack([radius * np.sin(angle), radius * (1 - np.cos(angle)), np.full_like(angle, 0.5)], axis=1)
    vertices = settled_flex(load_cable("usb-6mm"), arc, gravity=False, duration_s=1.0)
    assert np.abs(vertices - arc).max() < 1e-4
