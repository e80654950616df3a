"""MjSpec builder of a slot of the catalogue (:mod:`nailkit.slots`): open channel or retaining clip.

A slot stands on the table (z = 0): a base plate and two side walls, all boxes, in a static
body. A ``clip`` adds its two lips: one box per wall in a child body on a slide joint across
the channel (stiffness at the lip = the joint stiffness, N/m; sprung inward against the joint's
lower limit, the stop, with the catalogue's preload; a lip reaches into its wall and never
collides with its own slot). Pressed down, the cable pushes the lips
apart on their entry faces; once it is below the lip line they spring back above it, and a
cable pulled up meets their retaining faces. Nothing holds the cable but these contacts.
Local frame: x along the channel axis, y across it, z up, the origin the centre of the
footprint on the table. Catalogue units are mm; the builder works in SI.
"""

from __future__ import annotations

import math

import numpy as np

from nailkit.slots import Lips, SlotType
from nailkit.units import mm_to_m

LIP_MASS_KG = 0.002
"""Mass of each lip, kg (a few grams of moulded plastic)."""
LIP_ARMATURE_KG = 0.003
"""Armature of each lip's slide (reflected inertia of its spring), kg: keeps the lips' natural
period above 10 simulator steps at the catalogue stiffnesses."""
LIP_FRICTION = 0.3
"""Sliding friction of the lips (smooth moulded faces), given to the cable contact by geom priority."""
LIP_SOLREF = (0.004, 1.0)
"""Contact solref of the lips (time constant s, damping ratio)."""
LIP_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
"""Contact solimp of the lips: the cable's own (:class:`nailkit.sim.cable.ContactSettings`), so that
the cable pushes the lips away rather than sinking into them."""
LIP_STOP_SOLREF = (0.004, 1.0)
"""solref of each lip's stop (the slide's limit), stiff enough that the preload barely moves it."""


def slot_boxes_m(slot: SlotType) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The channel's static boxes as (name, centre (3,), half-sizes (3,)) in the slot frame, m."""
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


def lip_box_m(slot: SlotType, side: int) -> tuple[np.ndarray, np.ndarray, float]:
    """One lip's box at rest: centre (3,), half-sizes (3,), m, and its tilt about x, rad.

    ``side`` +1 is the left wall (+y), -1 the right. The box's inner edge is the lip line; its
    faces from there are the entry face (up to the wall at ``entry_deg``) and the retaining face
    (down to the wall at 90 - ``entry_deg``), both meeting the wall's inner face.
    """
    lips: Lips = slot.lips
    p = mm_to_m(lips.protrusion_mm)
    e = math.radians(lips.entry_deg)
    edge = np.array([side * (mm_to_m(slot.inner_width_mm) / 2 - p), mm_to_m(lips.height_mm)])
    entry = np.array([side * math.cos(e), math.sin(e)]) * p / math.cos(e)      # to the wall, upward
    retain = np.array([side * math.sin(e), -math.cos(e)]) * p / math.sin(e)    # to the wall, downward
    centre_yz = edge + (entry + retain) / 2
    half = np.array([mm_to_m(lips.length_mm) / 2, p / math.cos(e) / 2, p / math.sin(e) / 2])
    return np.array([0.0, *centre_yz]), half, side * e


def slot_spec(slot: SlotType, friction: float = 0.5):
    """A spec holding one static body ``"slot"`` with the channel's boxes (slot frame), and for a
    clip its lips: bodies ``lip_left`` / ``lip_right`` with slide joints ``lip_left_slide`` / ``lip_right_slide``
    (0 at rest against the stop, positive towards the wall, m)."""
    import mujoco

    from nailkit.sim.scene import friction_coefficients

    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="slot")
    for name, centre, half in slot_boxes_m(slot):
        body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=centre.tolist(), size=half.tolist(),
                      friction=friction_coefficients(friction), rgba=list(slot.rgba))
    if slot.lips is not None:
        for label, side in (("left", 1), ("right", -1)):
            _add_lip(body, slot, label, side)
            # the slot body is welded to the world, where MuJoCo's parent-child filter does not act
            spec.add_exclude(bodyname1="slot", bodyname2=f"lip_{label}")
    return spec


def _add_lip(slot_body, slot: SlotType, label: str, side: int) -> None:
    import mujoco

    from nailkit.sim.scene import friction_coefficients

    lips = slot.lips
    centre, half, tilt = lip_box_m(slot, side)
    lip = slot_body.add_body(name=f"lip_{label}")
    joint = lip.add_joint(name=f"lip_{label}_slide", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0.0, float(side), 0.0])
    joint.range = [0.0, mm_to_m(lips.protrusion_mm)]
    joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    joint.stiffness = [lips.stiffness_n_per_m, 0.0, 0.0]  # linear spring (MuJoCo 4: polynomial coefficients)
    joint.springref = -mm_to_m(lips.preload_mm)
    joint.damping = [lips.damping_n_s_per_m, 0.0, 0.0]
    joint.armature = LIP_ARMATURE_KG
    joint.solref_limit = list(LIP_STOP_SOLREF)
    lip.add_geom(name=f"lip_{label}", type=mujoco.mjtGeom.mjGEOM_BOX, pos=centre.tolist(), size=half.tolist(),
                 quat=[math.cos(tilt / 2), math.sin(tilt / 2), 0.0, 0.0], mass=LIP_MASS_KG,
                 contype=1, conaffinity=0,  # touches the cable and the nails, never the other lip
                 friction=friction_coefficients(LIP_FRICTION), solref=list(LIP_SOLREF), solimp=list(LIP_SOLIMP),
                 priority=1, rgba=list(slot.rgba))


def add_slot(spec, slot: SlotType, pos_xy_m, yaw_rad: float, prefix: str):
    """Attach a slot standing on the table at ``pos_xy_m`` with its channel axis at ``yaw_rad``.

    Names get ``prefix`` (e.g. ``"slot1_"``: body ``slot1_slot``); returns the attached body.
    """
    from nailkit.sim.scene import rotation_z

    frame = spec.worldbody.add_frame(pos=[float(pos_xy_m[0]), float(pos_xy_m[1]), 0.0], quat=rotation_z(yaw_rad).tolist())
    spec.attach(slot_spec(slot), frame=frame, prefix=prefix)
    return spec.body(f"{prefix}slot")
