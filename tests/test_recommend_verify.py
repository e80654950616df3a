"""``nailkit recommend --verify``: pickups of a long cable clamped at one end, at the set point."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from nailkit.cables import cable_catalogue, load_cable
from nailkit.errors import DesignError
from nailkit.geometry.design import load_gripper
from nailkit.model.recommend import recommend
from nailkit.sim.pickup import PickupSettings
from nailkit.sim.verify import VERIFY_CABLE_LENGTH_MM, verify_design, verify_lines, verify_settings


def test_verify_settings_clamp_a_long_flexible_cable():
    settings = verify_settings()
    assert settings.clamp_first_end and settings.cable_model == "flex"
    assert settings.cable_length_mm == VERIFY_CABLE_LENGTH_MM >= 600
    with pytest.raises(DesignError, match="at least 600"):
        verify_settings(cable_length_mm=400.0)
    with pytest.raises(DesignError, match="clamp_first_end"):
        PickupSettings(cable_model="rigid", clamp_first_end=True).validate()


def test_clamped_end_is_pinned_to_the_world(design):
    import mujoco

    from nailkit.sim.gripper import HandSettings
    from nailkit.sim.pickup import _build_scene

    settings = verify_settings(cable_length_mm=600.0)
    hand = HandSettings(jaw_control="position")
    scene = _build_scene(design, load_cable("usb-6mm"), "nails", settings, hand)
    model = scene.model
    flex = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, "cable_flex")
    start = model.flex_vertadr[flex]
    bodies = model.flex_vertbodyid[start:start + model.flex_vertnum[flex]]
    assert bodies[0] == 0 and bodies[1] == 0  # the first edge belongs to the world: clamped
    assert np.all(bodies[2:] > 0)
    loose = _build_scene(
        design, load_cable("usb-6mm"), "nails", dataclasses.replace(settings, clamp_first_end=False), hand
    )
    assert np.all(loose.model.flex_vertbodyid > 0)


@pytest.mark.slow
def test_verify_picks_up_a_medium_cable_at_its_set_point():
    cables = tuple(cable_catalogue().values())
    rec = recommend(load_gripper("robotiq-2f140"), cables)
    fit = next(f for f in rec.choice.fits if f.cable == "usb-6mm")
    rows = verify_design(rec.design("rec"), [fit], cables)
    row = rows[0]
    assert row.success, row.reason
    assert row.set_point_mm == pytest.approx(fit.set_point_mm, abs=1e-6)
    assert abs(row.theta_sim_deg - fit.theta_deg) < 3.0 and row.peak_normal_force_n > 0
    assert "1 of 1 picked up" in "\n".join(verify_lines(rows))
