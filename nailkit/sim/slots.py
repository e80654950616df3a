"""MjSpec builder of a U-shaped channel clip of the slot catalogue (:mod:`nailkit.slots`).

A slot stands on the table (z = 0): a base plate and two side walls, all boxes, in a static
body. Its local frame has x along the channel axis, y across it and z up; the origin is the
centre of the footprint on the table. Catalogue units are mm; the builder works in SI.
"""

from __future__ import annotations

import numpy as np

from nailkit.slots import SlotType
from nailkit.units import mm_to_m


def slot_boxes_m(slot: SlotType) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The clip's boxes as (name, centre (3,), half-sizes (3,)) in the slot frame, m."""
    length = mm_to_m(slot.length_mm)
    inner = mm_to_m(slot.inner_width_mm)
    wall = mm_to_m(slot.wall_thickness_mm)
    height = mm_to_m(slot.wall_height_mm)
    base = mm_to_m(slot.base_thickness_mm)
    wall_y = inner / 2 + wall / 2
    return [
        ("base", np.array([0.0, 0.0, base / 2]), np.array([length / 2, inner / 2, base / 2])),
        ("wall_left", np.array([0.0, wall_y, height / 2]), np.array([length / 2, wall / 2, height / 2])),
        ("wall_right", np.array([0.0, -wall_y, height / 2]), np.array([length / 2, wall / 2, height / 2])),
    ]


def slot_spec(slot: SlotType, friction: float = 0.5):
    """A spec holding one static body ``"slot"`` with the clip's three box geoms (slot frame)."""
    import mujoco

    from nailkit.sim.scene import friction_coefficients

    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="slot")
    for name, centre, half in slot_boxes_m(slot):
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=centre.tolist(),
            size=half.tolist(),
            friction=friction_coefficients(friction),
            rgba=list(slot.rgba),
        )
    return spec


def add_slot(spec, slot: SlotType, pos_xy_m, yaw_rad: float, prefix: str):
    """Attach a slot standing on the table at ``pos_xy_m`` with its channel axis at ``yaw_rad``.

    Names get ``prefix`` (e.g. ``"slot1_"``: body ``slot1_slot``); returns the attached body.
    """
    from nailkit.sim.scene import rotation_z

    frame = spec.worldbody.add_frame(pos=[float(pos_xy_m[0]), float(pos_xy_m[1]), 0.0], quat=rotation_z(yaw_rad).tolist())
    spec.attach(slot_spec(slot), frame=frame, prefix=prefix)
    return spec.body(f"{prefix}slot")
