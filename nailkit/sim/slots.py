"""MjSpec builder of a slot of the catalogue (:mod:`nailkit.slots`): open channel or retaining clip.

A slot stands on the table (z = 0): a base plate and two side walls, all boxes, in a static
body. A ``clip`` adds its two one-way lips: one thin flap per wall in a child body on a hinge
along the channel at the wall's inner face, pointing inward and down at rest. A torsion spring
(stiffness and preload stated at the flap's tip) holds it against the hinge's lower limit, the
stop. Pressed down, the cable swings the flaps down towards their walls and passes between their
tips; once it is below them they swing back, and a cable pulled up meets their undersides, which
turns them against the stop. Nothing holds the cable but these contacts and joint limits. A flap
reaches into its wall and never collides with its own slot.
Local frame: x along the channel axis, y across it, z up, the origin the centre of the
footprint on the table. Catalogue units are mm; the builder works in SI.
"""

from __future__ import annotations

import math

import numpy as np

from nailkit.slots import Lips, SlotType
from nailkit.units import mm_to_m

LIP_MASS_KG = 0.0005
"""Mass of each flap, kg (half a gram of moulded plastic)."""
LIP_TIP_MASS_KG = 0.005
"""Effective mass of each flap at its tip (the hinge's armature / reach^2), kg: keeps the flaps' natural
period above 20 simulator steps and their stop firm under a light cable's push."""
LIP_FRICTION = 0.3
"""Sliding friction of the flaps (smooth moulded faces), given to the cable contact by geom priority."""
LIP_SOLREF = (0.004, 1.0)
"""Contact solref of the flaps (time constant s, damping ratio)."""
LIP_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
"""Contact solimp of the flaps: the cable's own (:class:`nailkit.sim.cable.ContactSettings`), so that
the cable pushes the flaps away rather than sinking into them."""
LIP_STOP_SOLREF = (0.004, 1.0)
"""solref of each flap's stop (the hinge's limit)."""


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


def lip_pose_m(slot: SlotType, side: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """One flap at rest: hinge point (3,), box centre relative to the hinge (3,), half-sizes (3,), m,
    and the box's tilt about x, rad (its local y runs from the hinge to the tip).

    ``side`` +1 is the left wall (+y), -1 the right.
    """
    lips: Lips = slot.lips
    reach = mm_to_m(lips.reach_mm)
    a = math.radians(lips.angle_deg)
    hinge = np.array([0.0, side * mm_to_m(slot.inner_width_mm) / 2, mm_to_m(lips.hinge_mm)])
    direction = np.array([0.0, -side * math.cos(a), -math.sin(a)])  # inward and down
    half = np.array([mm_to_m(lips.span_mm) / 2, reach / 2, mm_to_m(lips.thickness_mm) / 2])
    return hinge, direction * reach / 2, half, math.atan2(direction[2], direction[1])


def slot_spec(slot: SlotType, friction: float = 0.5):
    """A spec holding one static body ``"slot"`` with the channel's boxes (slot frame), and for a
    clip its lips: bodies ``lip_left`` / ``lip_right`` with hinges ``lip_left_hinge`` / ``lip_right_hinge``
    (0 at rest against the stop, positive swinging the tip down towards the wall, rad)."""
    import mujoco

    from nailkit.sim.scene import friction_coefficients

    spec = mujoco.MjSpec()
    spec.compiler.degree = False  # the lips' hinge range and spring reference are in rad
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
    hinge, centre, half, tilt = lip_pose_m(slot, side)
    reach = mm_to_m(lips.reach_mm)
    stiffness = lips.stiffness_n_per_m * reach ** 2          # N m/rad, from the tip's N/m
    lip = slot_body.add_body(name=f"lip_{label}", pos=hinge.tolist())
    # positive angle swings the tip down towards the wall; 0 is the stop
    joint = lip.add_joint(name=f"lip_{label}_hinge", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[float(side), 0.0, 0.0])
    joint.range = [0.0, math.radians(90.0 - lips.angle_deg)]
    joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    joint.stiffness = [stiffness, 0.0, 0.0]  # linear spring (MuJoCo 4: polynomial coefficients)
    joint.springref = -lips.rest_force_n * reach / stiffness
    joint.damping = [lips.damping_n_s_per_m * reach ** 2, 0.0, 0.0]
    joint.armature = LIP_TIP_MASS_KG * reach ** 2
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

    frame = spec.worldbody.add_frame(
        pos=[float(pos_xy_m[0]), float(pos_xy_m[1]), 0.0], quat=rotation_z(yaw_rad).tolist()
    )
    spec.attach(slot_spec(slot), frame=frame, prefix=prefix)
    return spec.body(f"{prefix}slot")
