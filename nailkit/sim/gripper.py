"""MjSpec builders of the gripper: a design's 2+1 nails (or flat pads) on two jaws.

Frames. The nail profile frame (mm; x toward the opposite jaw, y up, z along the cable, each
nail spanning its z-slab of the 2+1 layout) maps to the world (m) as

    world x = profile x,   world y = profile z - span / 2,   world z = profile y,

i.e. profile (x, y, z) -> world (x, z, y), the 2+1 span centred on y = 0, the cable axis along
world y and gravity along -z. A jaw's body frame has its contact plane at x = 0 and the points
O at z = 0; jaw B's nails are mirrored in their body frame (x -> -x), so jaw A's body at x = 0
and jaw B's at x = d put the planes at x = 0 and x = d (the force-validation fixture).

The map swaps two axes (a reflection), but boxes are symmetric: a collision box rotated by
``a`` about profile z becomes one rotated by ``-a`` about world y (``+a`` when mirrored for jaw
B), its half sizes (chord, depth, width) becoming (chord, width, depth).

The hand (:func:`hand_spec`): both jaws and a site ``tcp`` at the tool centre point (the
midpoint between the jaw planes at the height of the points O). Its root frame has the tool
axes: z along the approach (from the mount towards the nail tips), x the closing direction
from jaw A to jaw B, y along the 2+1 span; the TCP lies :func:`tcp_depth_m` along +z from it.
Attached with an identity frame on an arm's flange whose z points out of the flange, tool z
continues the flange's z. A jaw body keeps its own frame (z up towards its mount, as above),
turned by pi about x in the hand.

Builders: :func:`jaw_spec` (one jaw, nails or a flat pad), :func:`hand_spec` (both jaws, on
slide joints with actuators, or fixed at a stroke), :func:`fixture_spec` (the hand fixed in
the world, planes at x = 0 and x = d), :func:`lift_mount_spec` (the hand on a carriage lifted
by a vertical slide, TCP at the carriage origin); they are joined with
``MjSpec.attach(prefix=...)``. :class:`HandControl` drives a compiled hand's jaws by stroke.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError
from nailkit.geometry.collision import CollisionBox, collision_boxes
from nailkit.geometry.design import NailDesign
from nailkit.geometry.layout import NailSlot, jaw_slots
from nailkit.geometry.profile import Profile
from nailkit.sim.cable import ContactSettings
from nailkit.sim.scene import PhysicsSettings, new_spec
from nailkit.units import m_to_mm, mm_to_m

PAD_KINDS = ("nails", "flat")
"""Jaw variants: the design's nails, or a flat pad of the same span (a plain parallel gripper)."""

JAW_PREFIX = {"A": "jaw_a/", "B": "jaw_b/"}
"""Name prefix of each attached jaw spec; its body is ``prefix + "jaw"``."""
HAND_PREFIX = "hand/"
"""Name prefix the fixture and the lift mount attach the hand with."""
TCP_SITE = "tcp"
"""Name of the hand's tool-centre-point site (frame: the tool axes)."""
TOOL_FLIP = (0.0, 1.0, 0.0, 0.0)
"""Rotation by pi about x (w, x, y, z): turns z up into the tool's z down (a world-aligned mount's frame)."""
_JAW_TURN = (0.0, -1.0, 0.0, 0.0)
"""The same rotation written with the opposite sign, so that TOOL_FLIP * _JAW_TURN is exactly the identity."""

NAIL_RGBA = (0.92, 0.90, 0.84, 1.0)
PAD_RGBA = (0.35, 0.36, 0.40, 1.0)


@dataclass(frozen=True)
class PadSettings(Validated):
    """The flat pads of the pick-and-place baseline's hand: rubber-like contact, split into pieces along the span.

    The contact (``priority`` above the cable's flex, the table's and the slots' 0) is taken by every contact of
    a pad instead of being mixed with the other side's; the nails' contact is not touched. ``pieces`` boxes side
    by side along the span collide each on their own (a box-capsule pair gives at most two contact points); with
    the routing world's 15 mm flex edges more pieces did not hold better (docs/experiments/rubber-pads.md).
    """

    contact: ContactSettings = ContactSettings(condim=4, friction=1.0, torsional_friction_m=0.01,
                                               solref=(-62500.0, -5000.0), solimp=(0.99, 0.9999, 0.001, 0.5, 2.0),
                                               priority=1)
    """Pad contact: friction 1.0 (rubber on PVC or nylon); torsional friction (condim 4) over a 10 mm patch
    radius; solref in MuJoCo's direct form (-stiffness 1/s^2, -damping 1/s): the stiffness of the standard
    (0.004 s, 1.0) it replaces, ten times its damping, because friction rows are damped only and creep at
    about R f / b under a steady load f (R the regulariser, b this damping); solimp 0.99 to 0.9999 (R scales
    with 1 - d; a harder onset ejects the cable while the jaws close). See docs/experiments/rubber-pads.md."""
    pieces: int = 1
    """Boxes the pad is split into along the span (each collides on its own)."""

    def validate(self) -> "PadSettings":
        if isinstance(self.pieces, bool) or not isinstance(self.pieces, int) or self.pieces < 1:
            raise DesignError("pieces", self.pieces, "must be an integer >= 1")
        return self


def _rotation_y(angle_rad: float) -> list[float]:
    """Unit quaternion (w, x, y, z) of a rotation about y."""
    return [math.cos(angle_rad / 2), 0.0, math.sin(angle_rad / 2), 0.0]


def box_pose_m(box: CollisionBox, slot: NailSlot, span_mm: float, jaw: str) -> tuple[list, list, list]:
    """World-frame (pos m, quat, half sizes m) of a profile-frame collision box in a jaw's body frame."""
    cx, cy, _ = box.center_mm
    hx, hy, hz = box.half_size_mm
    mirror = -1.0 if jaw == "B" else 1.0
    pos = [mm_to_m(mirror * cx), mm_to_m(slot.z_center_mm - span_mm / 2), mm_to_m(cy)]
    return pos, _rotation_y(-mirror * box.angle_rad), [mm_to_m(hx), mm_to_m(hz), mm_to_m(hy)]


def _check_jaw(jaw: str, pads: str) -> None:
    if jaw not in JAW_PREFIX:
        raise DesignError("jaw", jaw, 'must be "A" or "B"')
    if pads not in PAD_KINDS:
        raise DesignError("pads", pads, f"must be one of {PAD_KINDS}")


def jaw_spec(
    design: NailDesign,
    jaw: str,
    pads: str = "nails",
    contact: ContactSettings = ContactSettings(),
    facet_angle_deg: float | None = None,
    mass_kg: float = 0.1,
    pad: PadSettings | None = None,
) -> mujoco.MjSpec:
    """One jaw as a spec: body ``jaw`` whose contact plane is x = 0 and whose points O are at z = 0.

    ``pads="nails"``: the jaw's nails of the 2+1 layout as convex boxes from
    :func:`~nailkit.geometry.collision.collision_boxes` (facet ``facet_angle_deg``, default the
    design's), plus the mount plate above O (x in [-mount, 0], z in [0, pad height]).
    ``pads="flat"``: one flat box pad over the whole 2+1 span, its face on x = 0, from the nail
    tips' height (z = -(R_i + t_tip)) up to the pad height; with ``pad`` given, its ``pieces`` boxes
    side by side along the span (``pad0``, ``pad1``, ...) with its contact instead of ``contact``.
    Jaw B faces -x. The body carries an explicit mass (kg) so it can sit on a joint; geoms add none.
    """
    _check_jaw(jaw, pads)
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="jaw")
    body.explicitinertial = True
    body.mass = mass_kg
    body.inertia = [mass_kg * 1e-4] * 3
    contact_kw = contact.geom_kwargs()
    profile = Profile.from_design(design)
    mirror = -1.0 if jaw == "B" else 1.0
    span, mount = design.span_mm, design.mount_thickness_mm
    top = design.gripper.pad_height_mm
    if pads == "nails":
        facet = design.facet_angle_deg if facet_angle_deg is None else facet_angle_deg
        boxes = collision_boxes(profile, design.width_mm, facet, mount)
        for n, slot in enumerate(jaw_slots(design.width_mm, design.clearance_mm, jaw)):
            for k, box in enumerate(boxes):
                pos, quat, size = box_pose_m(box, slot, span, jaw)
                body.add_geom(
                    name=f"nail{n}_f{k}", type=mujoco.mjtGeom.mjGEOM_BOX, pos=pos, quat=quat, size=size,
                    rgba=list(NAIL_RGBA), **contact_kw,
                )
        bottom = 0.0
        name = "plate"
    else:
        bottom = -profile.height_mm
        name = "pad"
    pieces = 1
    if pads == "flat" and pad is not None:
        pieces, contact_kw = pad.pieces, pad.contact.geom_kwargs()
    piece = span / pieces
    for k in range(pieces):
        body.add_geom(
            name=name if pieces == 1 and pad is None else f"{name}{k}", type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=[mm_to_m(-mirror * mount / 2), mm_to_m((k + 0.5) * piece - span / 2), mm_to_m((top + bottom) / 2)],
            size=[mm_to_m(mount / 2), mm_to_m(piece / 2), mm_to_m((top - bottom) / 2)],
            rgba=list(PAD_RGBA), **contact_kw,
        )
    return spec


def _check_stroke(design: NailDesign, stroke_mm: float) -> None:
    if not (math.isfinite(stroke_mm) and 0 < stroke_mm <= design.max_stroke_mm):
        raise DesignError("stroke_mm", stroke_mm, f"must lie in (0, {design.max_stroke_mm:g}] (the usable stroke)")


JAW_CONTROLS = ("position", "force")


@dataclass(frozen=True)
class HandSettings(Validated):
    """Actuation and mounting of the simulated hand (SI unless named otherwise).

    Each jaw actuator acts on the half stroke s = d/2 (gear -1 on jaw A, +1 on jaw B). In
    "position" mode ctrl is the target half stroke (m), force-limited; in "force" mode ctrl is
    the force along s (N; negative closes), the squeeze of a force-controlled gripper.
    """

    jaw_control: str = "position"
    """"position" (a stroke target) or "force" (a closing force)."""
    jaw_kp_n_per_m: float = 5000.0
    """Position gain of each jaw's actuator, N/m."""
    jaw_damping_ratio: float = 1.0
    """Damping of each jaw's position actuator, as a ratio of critical (with the jaw mass)."""
    jaw_force_limit_n: float | None = None
    """Force limit of each jaw's actuator, N, within the gripper profile's settable range
    [force_min_n, force_max_n] (default: force_max_n)."""
    jaw_joint_damping_n_s_per_m: float = 2.0
    """Viscous damping of each jaw's slide, N s/m (no force at rest)."""
    jaw_mass_kg: float = 0.1
    """Mass of each jaw, kg."""
    palm_length_mm: float = 0.0
    """Distance from the root frame (the mounting face) to the top of the jaws along tool z, mm
    (an offset only: the gripper's body is not modelled)."""
    max_closing_speed_mm_s: float | None = None
    """Largest closing speed of the stroke that :class:`HandControl` commands, mm/s (None: no limit)."""

    def validate(self, design: NailDesign | None = None) -> "HandSettings":
        if self.jaw_control not in JAW_CONTROLS:
            raise DesignError("jaw_control", self.jaw_control, f"must be one of {JAW_CONTROLS}")
        for name in ("jaw_kp_n_per_m", "jaw_mass_kg"):
            require_positive(name, getattr(self, name))
        for name in ("jaw_damping_ratio", "jaw_joint_damping_n_s_per_m", "palm_length_mm"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise DesignError(name, value, "must be a finite number >= 0")
        if self.max_closing_speed_mm_s is not None:
            require_positive("max_closing_speed_mm_s", self.max_closing_speed_mm_s)
        limit = self.jaw_force_limit_n
        if design is not None and limit is not None:
            low, high = design.gripper.force_min_n, design.gripper.force_max_n
            if not (math.isfinite(limit) and low <= limit <= high and limit > 0):
                raise DesignError("jaw_force_limit_n", limit, f"must lie in the {design.gripper.display_name}'s "
                                  f"force range [{low:g}, {high:g}] N (and be > 0)")
        return self

    def force_limit_n(self, design: NailDesign) -> float:
        """The jaw actuators' force limit, N."""
        return design.gripper.force_max_n if self.jaw_force_limit_n is None else self.jaw_force_limit_n


@dataclass(frozen=True)
class LiftMount:
    """The pickup test's lift: a carriage on a vertical slide carrying the hand (SI)."""

    carriage_mass_kg: float = 0.5
    """Mass of the carriage that lifts the hand, kg."""
    lift_kp_n_per_m: float = 20000.0
    """Position gain of the lift actuator, N/m."""
    lift_force_limit_n: float = 200.0
    """Force limit of the lift actuator, N."""


def tcp_depth_m(design: NailDesign, settings: HandSettings = HandSettings()) -> float:
    """Distance from the hand's root frame to the TCP along tool z, m (palm plus the jaws' pad height)."""
    return mm_to_m(settings.palm_length_mm + design.gripper.pad_height_mm)


def hand_spec(
    design: NailDesign,
    pads: str = "nails",
    contact: ContactSettings = ContactSettings(),
    settings: HandSettings = HandSettings(),
    facet_angle_deg: float | None = None,
    stroke_mm: float | None = None,
    pad: PadSettings | None = None,
) -> mujoco.MjSpec:
    """The hand: both jaws and the ``tcp`` site, in the tool frame (see the module docstring).

    Without ``stroke_mm``: joint ``jaw_a/slide`` moves jaw A along tool x (qpos -d/2 for a stroke
    d), ``jaw_b/slide`` jaw B (+d/2), within the design's usable stroke; actuators ``jaw_a`` and
    ``jaw_b`` act on the half stroke (see :class:`HandSettings`), force-limited to the gripper's
    range; the jaws are gravity-compensated. With ``stroke_mm``: the jaws are fixed at that
    stroke (no joints, no actuators). ``pad``: the flat pads' pieces and contact (:func:`jaw_spec`).
    Attach it with ``MjSpec.attach(hand, frame=..., prefix=...)``.
    """
    settings.validate(design)
    if stroke_mm is not None:
        _check_stroke(design, stroke_mm)
    spec = mujoco.MjSpec()
    depth = tcp_depth_m(design, settings)
    half = mm_to_m(design.max_stroke_mm / 2)
    force_limit = settings.force_limit_n(design)
    jaw_kv = 2 * settings.jaw_damping_ratio * math.sqrt(settings.jaw_kp_n_per_m * settings.jaw_mass_kg)
    for jaw, limits, gear in (("A", (-half, 0.0), -1.0), ("B", (0.0, half), 1.0)):
        prefix = JAW_PREFIX[jaw]
        x = 0.0 if stroke_mm is None else gear * mm_to_m(stroke_mm) / 2
        spec.attach(
            jaw_spec(design, jaw, pads, contact, facet_angle_deg, settings.jaw_mass_kg, pad),
            frame=spec.worldbody.add_frame(pos=[x, 0.0, depth], quat=list(_JAW_TURN)), prefix=prefix,
        )
        if stroke_mm is not None:
            continue
        body = spec.body(prefix + "jaw")
        body.gravcomp = 1.0
        body.add_joint(
            name=prefix + "slide", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0], range=list(limits),
            damping=[settings.jaw_joint_damping_n_s_per_m, 0.0, 0.0],
        )
        actuator = spec.add_actuator(
            name=prefix.rstrip("/"), target=prefix + "slide", trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        actuator.gear = [gear, 0, 0, 0, 0, 0]
        if settings.jaw_control == "position":
            actuator.set_to_position(kp=settings.jaw_kp_n_per_m, kv=jaw_kv)
            actuator.forcelimited = True
            actuator.forcerange = [-force_limit, force_limit]
        else:
            actuator.set_to_motor()
            actuator.ctrllimited = True
            actuator.ctrlrange = [-force_limit, force_limit]
    spec.worldbody.add_site(name=TCP_SITE, pos=[0.0, 0.0, depth], size=[0.004, 0.004, 0.004], rgba=[0.9, 0.2, 0.2, 0.5],
                            group=4)
    spec.add_exclude(bodyname1=JAW_PREFIX["A"] + "jaw", bodyname2=JAW_PREFIX["B"] + "jaw")
    return spec


def fixture_spec(
    design: NailDesign,
    stroke_mm: float,
    contact: ContactSettings = ContactSettings(),
    physics: PhysicsSettings = PhysicsSettings(),
    pads: str = "nails",
    facet_angle_deg: float | None = None,
) -> mujoco.MjSpec:
    """The force-validation fixture: the hand fixed in the world, jaw planes at x = 0 and x = stroke.

    Bodies ``hand/jaw_a/jaw`` and ``hand/jaw_b/jaw``; the points O at z = 0, cable axis along y, gravity -z,
    SI units. No cable, no table.
    """
    _check_stroke(design, stroke_mm)
    spec = new_spec(physics, f"nailkit_fixture_{design.name}")
    hand = hand_spec(design, pads, contact, facet_angle_deg=facet_angle_deg, stroke_mm=stroke_mm)
    frame = spec.worldbody.add_frame(pos=[mm_to_m(stroke_mm) / 2, 0.0, tcp_depth_m(design)], quat=list(TOOL_FLIP))
    spec.attach(hand, frame=frame, prefix=HAND_PREFIX)
    return spec


def lift_mount_spec(
    design: NailDesign,
    pads: str = "nails",
    contact: ContactSettings = ContactSettings(),
    hand: HandSettings = HandSettings(),
    mount: LiftMount = LiftMount(),
    facet_angle_deg: float | None = None,
) -> mujoco.MjSpec:
    """The hand on a carriage lifted by a vertical slide ``lift``, the TCP at the carriage origin.

    The hand hangs tool z down, tool x along the mount's x, so jaw A's slide moves it along -x
    from the centre line and jaw B's along +x. ``lift`` is a position actuator on the carriage
    height (ctrl m); the carriage is gravity-compensated. The hand's names carry
    :data:`HAND_PREFIX`. Attach the spec with a prefix at the height of the points O.
    """
    spec = mujoco.MjSpec()
    carriage = spec.worldbody.add_body(name="carriage", gravcomp=1.0)
    carriage.explicitinertial = True
    carriage.mass = mount.carriage_mass_kg
    carriage.inertia = [mount.carriage_mass_kg * 1e-3] * 3
    carriage.add_joint(name="lift", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1])
    frame = carriage.add_frame(pos=[0.0, 0.0, tcp_depth_m(design, hand)], quat=list(TOOL_FLIP))
    spec.attach(hand_spec(design, pads, contact, hand, facet_angle_deg), frame=frame, prefix=HAND_PREFIX)
    lift_mass = mount.carriage_mass_kg + 2 * hand.jaw_mass_kg
    lift = spec.add_actuator(name="lift", target="lift", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    lift.set_to_position(kp=mount.lift_kp_n_per_m, kv=2 * math.sqrt(mount.lift_kp_n_per_m * lift_mass))
    lift.forcelimited = True
    lift.forcerange = [-mount.lift_force_limit_n, mount.lift_force_limit_n]
    return spec


def jaw_targets_m(design: NailDesign, stroke_mm: float) -> float:
    """The jaw actuators' position target (the half stroke, m; the same for both jaws) for a stroke in mm."""
    _check_stroke(design, stroke_mm)
    return mm_to_m(stroke_mm) / 2


class HandControl:
    """A compiled hand's jaws: read the stroke, command a stroke (closing rate-limited if the settings say so).

    ``prefix`` is the hand's full name prefix in the model (e.g. ``"gripper/"``). Position control
    only; call :meth:`command_stroke` before every step while a limited closing is under way.
    """

    def __init__(
        self, model: mujoco.MjModel, design: NailDesign, prefix: str = "", settings: HandSettings = HandSettings()
    ):
        if settings.jaw_control != "position":
            raise DesignError("jaw_control", settings.jaw_control, 'HandControl commands strokes: needs "position"')
        self.model, self.design, self.settings = model, design, settings
        self.actuators = tuple(model.actuator(prefix + JAW_PREFIX[j].rstrip("/")).id for j in "AB")
        self.qpos = tuple(int(model.jnt_qposadr[model.joint(prefix + JAW_PREFIX[j] + "slide").id]) for j in "AB")
        self.tcp_site = model.site(prefix + TCP_SITE).id
        self.geoms = jaw_geom_ids(model, prefix)

    def stroke_mm(self, data: mujoco.MjData) -> float:
        """The jaw-plane separation now, mm."""
        return float(m_to_mm(data.qpos[self.qpos[1]] - data.qpos[self.qpos[0]]))

    def set_jaw_targets(self, data: mujoco.MjData, half_stroke_m: float) -> None:
        """Set both jaw actuators' target to this half stroke, m."""
        data.ctrl[self.actuators[0]] = data.ctrl[self.actuators[1]] = half_stroke_m

    def place_open(self, data: mujoco.MjData, stroke_mm: float) -> None:
        """Put the jaws at ``stroke_mm`` (qpos) and command it (call before stepping, then ``mj_forward``)."""
        half = jaw_targets_m(self.design, stroke_mm)
        data.qpos[self.qpos[0]], data.qpos[self.qpos[1]] = -half, half
        self.set_jaw_targets(data, half)

    def window_holds(self, data: mujoco.MjData, points_m: np.ndarray) -> bool:
        """True if any of ``points_m`` ((N, 3) world, m: a cable's centreline) lies in the window the jaws close
        around: between the jaw planes, within the nail span, from the nail tips up to the pads' top (tool frame).

        With the jaws at a slack or tight stroke the nails close the window below, so a stretch in it is held even
        where it touches nothing (it slides between the plates). Flat pads (the same window) leave it open below: a
        cable they do not pinch falls out of it.
        """
        rotation = data.site_xmat[self.tcp_site].reshape(3, 3)
        tool = (np.asarray(points_m, dtype=float) - data.site_xpos[self.tcp_site]) @ rotation
        design = self.design
        inside = ((np.abs(tool[:, 0]) <= mm_to_m(self.stroke_mm(data)) / 2)
                  & (np.abs(tool[:, 1]) <= mm_to_m(design.span_mm) / 2)
                  & (tool[:, 2] <= mm_to_m(design.inner_radius_mm + design.tip_thickness_mm))
                  & (tool[:, 2] >= -mm_to_m(design.gripper.pad_height_mm)))
        return bool(inside.any())

    def command_stroke(self, data: mujoco.MjData, stroke_mm: float) -> float:
        """Command a stroke (mm), rate-limited as :meth:`command_half_stroke`; returns the half stroke commanded, m."""
        return self.command_half_stroke(data, jaw_targets_m(self.design, stroke_mm))

    def command_half_stroke(self, data: mujoco.MjData, half_stroke_m: float) -> float:
        """Command a half stroke (m). With a max closing speed the target closes by at most
        speed x timestep / 2 per call (opening is not limited). Returns the half stroke commanded, m."""
        target = half_stroke_m
        speed = self.settings.max_closing_speed_mm_s
        if speed is not None:
            current = float(data.ctrl[self.actuators[1]])
            target = max(target, current - mm_to_m(speed) / 2 * self.model.opt.timestep)
        self.set_jaw_targets(data, target)
        return target


def jaw_geom_ids(model: mujoco.MjModel, prefix: str = HAND_PREFIX) -> dict[str, np.ndarray]:
    """Geom ids of each jaw ("A", "B") in a compiled model; ``prefix`` is the hand's full name prefix."""
    ids = {}
    for jaw, jaw_prefix in JAW_PREFIX.items():
        body = model.body(prefix + jaw_prefix + "jaw").id
        ids[jaw] = np.flatnonzero(model.geom_bodyid == body)
    return ids
