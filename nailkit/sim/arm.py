"""A UR10-like 6-DoF arm built with MjSpec from the published UR10 DH table (SI units).

Kinematics: standard Denavit-Hartenberg, ``T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, with
Universal Robots' UR10 parameters (d1 0.1273, a2 -0.612, a3 -0.5723, d4 0.163941, d5 0.1157,
d6 0.0922 m; alpha = pi/2, 0, 0, pi/2, -pi/2, 0). Each link body's frame is the DH frame
{i-1} turned by q_i, so the hinge of joint i is the body's z axis and the compiled model's
forward kinematics equals :func:`dh_flange_pose` exactly. The ``flange`` body is the DH frame
{6}: the tool flange, z out of the flange. Hands attach there with
``spec.attach(hand, frame=spec.body(prefix + "flange").add_frame(), prefix="hand/")``
(:func:`flange_frame`).

Dynamics: the published link masses (7.1, 12.7, 4.27, 2.0, 2.0, 0.365 kg) spread over each
link's primitive collision geoms by volume (MuJoCo derives the inertia from the geoms),
gravity compensation on every link routed through the actuators (``actuatorgravcomp``, so the
UR joint torque ratings 330/330/150/56/56/56 N m bound gravity compensation plus servo
effort), rotor armature and a little joint damping, and one joint position actuator per joint.
Arm geoms collide with the world (table, slots, cable, hand) but not with each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from nailkit.checks import Validated, as_float_array, require_positive, require_positive_array
from nailkit.errors import DesignError
from nailkit.sim.scene import rotation_z

JOINT_NAMES = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
"""Joint (and position actuator) names, base to flange."""
LINK_NAMES = ("shoulder", "upper_arm", "forearm", "wrist_1_link", "wrist_2_link", "wrist_3_link")
"""Body of each joint (the link it moves)."""
ARM_PREFIX = "arm/"
"""Default name prefix of the attached arm."""
FLANGE = "flange"
"""Body name of the tool flange (DH frame 6)."""
CAMERA_MOUNT = "camera_mount"
"""Body name of the wrist camera mount (its frame is the camera's optical frame, see ArmSettings)."""
MUJOCO_CAMERA_QUAT_IN_MOUNT = (0.0, 1.0, 0.0, 0.0)
"""Quaternion of a MuJoCo camera (looking along its -z, y up) added on the mount body so that it
looks along the mount's optical z with image "down" along the mount's y: a half turn about x."""
FLANGE_DISC_MASS_KG = 0.01
"""Mass of the flange disc, kg (taken from the wrist 3 link's published mass)."""
ARM_CONTYPE = 1
"""Arm geoms' contype: they touch everything whose conaffinity has bit 0 (the table, slots, cable, hand)."""
ARM_CONAFFINITY = 2
"""Arm geoms' conaffinity: bit 1 only, so arm geoms (contype 1) never collide with each other."""


def _six(name: str, values) -> None:
    if len(values) != 6:
        raise DesignError(name, values, "needs one value per joint (6)")


@dataclass(frozen=True)
class ArmSettings(Validated):
    """The UR10-like arm (SI units; per-joint tuples in the order of JOINT_NAMES)."""

    d_m: tuple[float, ...] = (0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922)
    """DH offsets d_i along z_{i-1}, m (UR10)."""
    a_m: tuple[float, ...] = (0.0, -0.612, -0.5723, 0.0, 0.0, 0.0)
    """DH lengths a_i along x_i, m (UR10)."""
    alpha_rad: tuple[float, ...] = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
    """DH twists alpha_i about x_i, rad (UR10)."""
    link_mass_kg: tuple[float, ...] = (7.1, 12.7, 4.27, 2.0, 2.0, 0.365)
    """Mass of each link, kg (UR10)."""
    max_speed_rad_s: tuple[float, ...] = tuple(math.radians(v) for v in (120, 120, 180, 180, 180, 180))
    """Joint speed limits, rad/s (UR10: 120 deg/s base and shoulder, 180 deg/s the others)."""
    joint_limit_rad: tuple[float, ...] = (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)
    """Symmetric joint range +/- this, rad (UR: +/-360 deg; the elbow limited to +/-180 deg)."""
    torque_limit_n_m: tuple[float, ...] = (330.0, 330.0, 150.0, 56.0, 56.0, 56.0)
    """Actuator torque limit, N m (UR joint sizes 4, 4, 3, 2, 2, 2), including gravity compensation."""
    kp_n_m_per_rad: tuple[float, ...] = (40000.0, 40000.0, 20000.0, 4000.0, 4000.0, 4000.0)
    """Position gain of each joint servo, N m/rad (an uncompensated 1 kg held 1.1 m out sags the TCP about 0.6 mm)."""
    kv_n_m_s_per_rad: tuple[float, ...] = (1200.0, 1200.0, 450.0, 60.0, 60.0, 60.0)
    """Velocity gain of each joint servo, N m s/rad (near critical damping with the armature and links)."""
    armature_kg_m2: tuple[float, ...] = (2.0, 2.0, 1.0, 0.2, 0.2, 0.2)
    """Reflected rotor inertia of each joint (harmonic drive, ratio about 100), kg m^2."""
    damping_n_m_s_per_rad: tuple[float, ...] = (5.0, 5.0, 3.0, 1.0, 1.0, 1.0)
    """Viscous joint damping, N m s/rad."""
    shoulder_offset_m: float = 0.176
    """Offset of the upper arm tube along the shoulder axis (geometry only), m."""
    elbow_offset_m: float = 0.05
    """Offset of the forearm tube along the elbow axis (geometry only), m."""
    link_radius_m: tuple[float, ...] = (0.075, 0.065, 0.05, 0.046, 0.046, 0.0375)
    """Radius of each link's collision primitives, m."""
    base_radius_m: float = 0.09
    """Radius of the base housing and its pedestal, m."""
    pedestal_height_m: float = 0.7
    """Length of the pedestal column below the base plate (a static geom), m; 0 for none."""
    flange_radius_m: float = 0.0315
    """Radius of the tool flange disc (ISO 9409-1-50), m."""
    flange_gap_m: float = 0.003
    """Axial gap between the wrist 3 housing and the flange face plane, m (so a hand attached to the flange never
    touches it)."""
    camera_mount_pos_m: tuple[float, float, float] = (0.0, -0.095, 0.035)
    """Optical centre of the wrist camera in the flange frame, m (beside the hand, on its -y side)."""
    camera_mount_quat: tuple[float, float, float, float] = (
        math.cos(math.radians(7.5)),
        math.sin(math.radians(7.5)),
        0.0,
        0.0,
    )
    """Orientation (w, x, y, z) of the camera's optical frame (x right, y down, z forward) in the flange frame:
    turned 15 deg about flange x, away from the hand, so that jaws reaching 0.23 m below the flange
    stay outside the camera's 55 deg vertical field of view."""

    def validate(self) -> "ArmSettings":
        for name in ("d_m", "a_m", "alpha_rad", "link_mass_kg", "max_speed_rad_s", "joint_limit_rad",
                     "torque_limit_n_m", "kp_n_m_per_rad", "kv_n_m_s_per_rad", "armature_kg_m2",
                     "damping_n_m_s_per_rad", "link_radius_m"):
            _six(name, getattr(self, name))
        for name in ("link_mass_kg", "max_speed_rad_s", "joint_limit_rad", "torque_limit_n_m",
                     "kp_n_m_per_rad", "link_radius_m"):
            require_positive_array(name, getattr(self, name))
        for name in ("kv_n_m_s_per_rad", "armature_kg_m2", "damping_n_m_s_per_rad"):
            if not np.all(as_float_array(name, getattr(self, name)) >= 0):
                raise DesignError(name, getattr(self, name), "every value must be >= 0")
        for name in ("base_radius_m", "flange_radius_m", "flange_gap_m"):
            require_positive(name, getattr(self, name))
        return self


@dataclass(frozen=True)
class BasePlacement:
    """Where the arm's base frame (DH frame 0, z up) stands in the world, m / rad."""

    pos_m: tuple[float, float, float] = (0.0, -0.6, 0.0)
    """Base frame origin in the world, m (the result of ``ik.place_base`` for the default workspace:
    0.35 m behind its near edge, on its centre line, the base plate level with the table top)."""
    yaw_rad: float = -math.pi / 2
    """Rotation of the base about world z, rad (-pi/2: the stretched arm at q = 0 points along +y, over the table)."""

    def transform(self) -> np.ndarray:
        """Homogeneous 4 x 4 transform from the base frame to the world."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        t = np.eye(4)
        t[:2, :2] = [[c, -s], [s, c]]
        t[:3, 3] = self.pos_m
        return t


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH link transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` (4 x 4)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def dh_flange_pose(settings: ArmSettings, q) -> np.ndarray:
    """Pose (4 x 4) of the flange (DH frame 6) in the base frame at joint angles ``q`` (rad), numpy only."""
    pose = np.eye(4)
    for theta, d, a, alpha in zip(q, settings.d_m, settings.a_m, settings.alpha_rad):
        pose = pose @ dh_transform(theta, d, a, alpha)
    return pose


def _rotation_x(angle_rad: float) -> list[float]:
    return [math.cos(angle_rad / 2), math.sin(angle_rad / 2), 0.0, 0.0]


def _link_geoms(s: ArmSettings) -> list[list[tuple[int, tuple[float, ...], float]]]:
    """Per link: (geom type, fromto in the link body frame, radius) of its collision primitives."""
    cyl, cap = mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE
    r = s.link_radius_m
    d1, a2, a3, d4, d5, d6 = s.d_m[0], s.a_m[1], s.a_m[2], s.d_m[3], s.d_m[4], s.d_m[5]
    so, eo = s.shoulder_offset_m, s.elbow_offset_m
    return [
        # shoulder: the base joint's housing up to the shoulder axis (body -y), and the shoulder housing.
        [(cyl, (0, 0, 0.02, 0, 0, d1), r[0]), (cyl, (0, r[0], d1, 0, -so + r[1], d1), r[0])],
        # upper arm: the tube from the shoulder to the elbow, offset along the joint axis.
        [(cap, (0, 0, so, a2, 0, so), r[1]), (cyl, (a2, 0, so + r[1], a2, 0, eo - r[2]), r[2] + 0.01)],
        # forearm: the tube from the elbow to wrist 1.
        [(cap, (0, 0, eo, a3, 0, eo), r[2])],
        # wrist 1: housing along the wrist 1 axis, up to wrist 2.
        [(cyl, (0, 0, eo - r[3], 0, 0, d4 + r[4]), r[3])],
        # wrist 2: housing along the wrist 2 axis, up to wrist 3.
        [(cyl, (0, 0, -r[4], 0, 0, d5 - r[5]), r[4])],
        # wrist 3: housing along the wrist 3 axis, stopping short of the flange face (z = d6).
        [(cyl, (0, 0, -r[5], 0, 0, d6 - s.flange_gap_m - 0.005), r[5])],
    ]


def _volume(kind: int, fromto: tuple[float, ...], radius: float) -> float:
    length = float(np.linalg.norm(np.subtract(fromto[3:], fromto[:3])))
    volume = math.pi * radius**2 * length
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        volume += 4.0 / 3.0 * math.pi * radius**3
    return volume


def _add_primitives(body: mujoco.MjsBody, prims, mass_kg: float, name: str, rgba) -> None:
    volumes = [_volume(*p) for p in prims]
    for k, ((kind, fromto, radius), volume) in enumerate(zip(prims, volumes)):
        body.add_geom(
            name=f"{name}_geom{k}", type=kind, fromto=list(map(float, fromto)), size=[radius, 0, 0],
            mass=mass_kg * volume / sum(volumes), contype=ARM_CONTYPE, conaffinity=ARM_CONAFFINITY, rgba=list(rgba),
        )


def arm_spec(settings: ArmSettings = ArmSettings()) -> mujoco.MjSpec:
    """The arm as an uncompiled spec, its base frame at the spec's origin (attach with :func:`add_arm`).

    Bodies ``base`` (static), ``shoulder`` ... ``wrist_3_link`` (joints and position actuators
    named by :data:`JOINT_NAMES`, ctrl = joint target, rad), ``flange`` (DH frame 6) and
    ``camera_mount`` (a child of the flange at ``settings.camera_mount_pos_m``).
    """
    s = settings
    spec = mujoco.MjSpec()
    spec.modelname = "ur10_like"
    spec.compiler.degree = False
    grey, blue = (0.7, 0.72, 0.75, 1.0), (0.35, 0.55, 0.8, 1.0)
    base = spec.worldbody.add_body(name="base")
    static = dict(
        contype=ARM_CONTYPE, conaffinity=ARM_CONAFFINITY, rgba=list(grey), type=mujoco.mjtGeom.mjGEOM_CYLINDER
    )
    base.add_geom(name="base_geom", fromto=[0, 0, 0, 0, 0, 0.02], size=[s.base_radius_m, 0, 0], **static)
    if s.pedestal_height_m > 0:
        base.add_geom(
            name="pedestal", fromto=[0, 0, -s.pedestal_height_m, 0, 0, 0], size=[s.base_radius_m, 0, 0], **static
        )
    parent, pos, quat = base, [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]
    for i, (joint, link, prims) in enumerate(zip(JOINT_NAMES, LINK_NAMES, _link_geoms(s))):
        body = parent.add_body(name=link, pos=pos, quat=quat, gravcomp=1.0)
        limit = s.joint_limit_rad[i]
        body.add_joint(
            name=joint, type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1], range=[-limit, limit],
            armature=s.armature_kg_m2[i], damping=[s.damping_n_m_s_per_rad[i], 0, 0], actgravcomp=1,
        )
        mass = s.link_mass_kg[i] - (FLANGE_DISC_MASS_KG if i == 5 else 0.0)
        _add_primitives(body, prims, mass, link, blue if i in (1, 2) else grey)
        actuator = spec.add_actuator(name=joint, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=s.kp_n_m_per_rad[i], kv=s.kv_n_m_s_per_rad[i])
        actuator.forcelimited = True
        actuator.forcerange = [-s.torque_limit_n_m[i], s.torque_limit_n_m[i]]
        parent = body
        pos, quat = [s.a_m[i], 0.0, s.d_m[i]], _rotation_x(s.alpha_rad[i])
    flange = parent.add_body(name=FLANGE, pos=pos, quat=quat)
    flange.add_geom(
        name="flange_disc",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        fromto=[0, 0, -s.flange_gap_m, 0, 0, 0],
        size=[s.flange_radius_m, 0, 0],
        mass=FLANGE_DISC_MASS_KG,
        contype=ARM_CONTYPE,
        conaffinity=ARM_CONAFFINITY,
        rgba=list(grey),
    )
    flange.add_body(name=CAMERA_MOUNT, pos=list(s.camera_mount_pos_m), quat=list(s.camera_mount_quat))
    return spec


def add_arm(
    spec: mujoco.MjSpec,
    settings: ArmSettings = ArmSettings(),
    placement: BasePlacement = BasePlacement(),
    prefix: str = ARM_PREFIX,
    q_home=None,
) -> mujoco.MjsBody:
    """Attach the arm to ``spec``'s world at ``placement`` with ``prefix``; returns its flange body.

    At ``qpos0`` (all joints 0) the arm lies stretched at shoulder height, over the table, and
    its servos hold 0: start a scene from a rest pose with :func:`set_joint_state`, or give
    ``q_home`` (rad, e.g. ``ik.home_pose``) to add a keyframe ``<prefix>home`` (arm qpos and
    set points) for ``mujoco.mj_resetDataKeyframe``.
    """
    arm = arm_spec(settings)
    if q_home is not None:
        q = [float(v) for v in np.asarray(q_home, dtype=float).reshape(len(JOINT_NAMES))]
        arm.add_key(name="home", qpos=q, ctrl=q)
    frame = spec.worldbody.add_frame(pos=list(placement.pos_m), quat=rotation_z(placement.yaw_rad).tolist())
    spec.attach(arm, frame=frame, prefix=prefix)
    return spec.body(prefix + FLANGE)


def flange_frame(
    spec: mujoco.MjSpec, prefix: str = ARM_PREFIX, pos_m=(0.0, 0.0, 0.0), quat=(1.0, 0.0, 0.0, 0.0)
) -> mujoco.MjsFrame:
    """A new frame on the attached arm's flange (offset in the flange frame) to attach a hand or payload at."""
    return spec.body(prefix + FLANGE).add_frame(pos=list(pos_m), quat=list(quat))


def payload_spec(mass_kg: float, half_size_m=(0.04, 0.04, 0.1)) -> mujoco.MjSpec:
    """A box of ``mass_kg`` hanging from its attach frame along +z (a dummy tool for tests and benchmarks)."""
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="payload")
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(half_size_m), pos=[0, 0, half_size_m[2]], mass=mass_kg)
    return spec


def set_joint_state(model: mujoco.MjModel, data: mujoco.MjData, q, prefix: str = ARM_PREFIX) -> None:
    """Set up the arm at rest at ``q`` (qpos, zero qvel, actuator set points) and run mj_forward.

    For building a scene's initial state only; during a trial the arm moves through its actuators.
    """
    joints = [model.joint(prefix + n) for n in JOINT_NAMES]
    data.qpos[[j.qposadr[0] for j in joints]] = q
    data.qvel[[j.dofadr[0] for j in joints]] = 0.0
    data.ctrl[[model.actuator(prefix + n).id for n in JOINT_NAMES]] = q
    mujoco.mj_forward(model, data)
