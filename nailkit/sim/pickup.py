"""Pick a cable up off the table with the design's nails or with flat pads.

The cable lies on the table (z = 0) along y under the gripper. The hand on its lift mount
(:func:`~nailkit.sim.gripper.lift_mount_spec`) starts open above it and runs the phases
settle, descend (until its nails or pads touch the table), close, after-close, lift
(``lift_mm``) and hold (:func:`~nailkit.sim.control.run_phases`). The nails close to a slack-mode
stroke chosen from the model's contact angle (position control); flat pads close with a set
force (force control), so :func:`flat_force_search` can find the smallest force that holds.

Success: the grasped section (the rigid cable, or the flex vertices between the nails) ends
at least half the lift above the table, both jaws still touch it, and it slipped less than
``slip_tolerance_mm`` relative to the gripper from the end of closing to the end of the hold.
Forces are normal forces on the cable per jaw (N); the peak contact penetration (mm) is
MuJoCo's soft-contact depth, a squeeze proxy rather than the cable's true deformation.
A MuJoCo warning or NaN ends the run as a failure with the reason.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np

from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError, SimulationError
from nailkit.geometry.design import NailDesign
from nailkit.geometry.profile import Profile
from nailkit.model.contact import stroke_for_angle_mm
from nailkit.model.grasp import check_nails_hold
from nailkit.model.force import parallel_force_n, slack_force_n
from nailkit.sim.cable import (
    CABLE_MODELS,
    ContactSettings,
    FlexSettings,
    add_flex_cable,
    add_rigid_cable,
    cable_mass_kg,
    check_cable_size,
    straight_cable_points_m,
)
from nailkit.cables import CableType
from nailkit.sim.contacts import CableContactReader, mean_inclination_deg, touching
from nailkit.sim.control import Phase, run_phases
from nailkit.sim.gripper import HAND_PREFIX, PAD_KINDS, HandControl, HandSettings, jaw_geom_ids, lift_mount_spec
from nailkit.sim.health import compile_spec
from nailkit.files import json_safe
from nailkit.polyline import segment_lengths
from nailkit.sim.scene import PhysicsSettings, add_light, add_table, new_spec
from nailkit.units import kg_to_g, m_to_mm, mm_to_m, weight_n

GRIPPER_PREFIX = "gripper/"
"""Name prefix of the lift mount in the pickup scene."""
HAND = GRIPPER_PREFIX + HAND_PREFIX
"""Full name prefix of the hand in the pickup scene."""
APPROACH_CHECK_EVERY = 1
"""Steps between health checks (and table-touch tests) while settling and descending."""
GRASP_CHECK_EVERY = 20
"""Steps between health checks from closing to the end of the hold."""


@dataclass(frozen=True)
class PickupSettings(Validated):
    """How a pickup is simulated (mm, s, N, deg)."""

    cable_model: str = "flex"
    """"flex" (MuJoCo 4 flexcomp rod) or "rigid" (a free capsule)."""
    cable_length_mm: float = 200.0
    """Cable length on the table, mm."""
    friction: float = 0.5
    """Friction coefficient of every contact (cable, nails or pads, table)."""
    grasp_theta_deg: float = 60.0
    """Nails: close to the slack stroke whose model contact angle is this, deg."""
    open_margin_mm: float = 3.0
    """Clearance between the open nail tips (or pads) and the cable on each side, mm."""
    approach_mm: float = 10.0
    """Start height of the nail tips above the table, mm."""
    descend_speed_mm_s: float = 40.0
    """Lowering speed, mm/s."""
    backoff_mm: float = 0.3
    """After touching the table the gripper rises this much before closing, so light pads are
    not held back by table friction (the nail tips still pass under the cable), mm."""
    settle_s: float = 0.3
    """Time for the cable to come to rest on the table before the gripper moves, s."""
    close_s: float = 0.6
    """Closing time (nails: stroke ramp; pads: the force is applied this long), s."""
    after_close_s: float = 0.3
    """Wait after closing, s."""
    lift_mm: float = 50.0
    """Lift height, mm."""
    lift_s: float = 1.0
    """Lift duration, s."""
    hold_s: float = 1.0
    """Hold at the top, s."""
    max_closing_speed_mm_s: float | None = None
    """Nails: largest closing speed of the stroke, mm/s, on top of the ramp (None: the ramp alone;
    a low value closes gently, so the closing transient pushes less, see the hand's
    :attr:`~nailkit.sim.gripper.HandSettings.max_closing_speed_mm_s`)."""
    pad_close_speed_mm_s: float = 10.0
    """Flat pads: free closing speed under the closing force (sets the jaws' viscous damping
    to force / speed, so the impact on the cable stays small), mm/s."""
    slip_tolerance_mm: float = 2.0
    """Largest slip of the cable relative to the gripper that still counts as held, mm."""
    timestep_s: float = 0.001
    """Integration step, s."""
    noslip_iterations: int = 0
    """MuJoCo no-slip solver iterations (removes the creep of soft friction; rigid cable only:
    flex contacts do not support it)."""
    solref: tuple[float, float] = ContactSettings.solref
    """Contact solref of every contact."""
    solimp: tuple[float, float, float, float, float] = ContactSettings.solimp
    """Contact solimp of every contact."""
    flex_segment_mm: float = 4.0
    """Flex cable edge length, mm."""
    flex_damping_s: float = 0.01
    """Rayleigh damping of the flex elasticity, s."""
    facet_angle_deg: float | None = 1.0
    """Nail collision facet angle, deg (None: the design's). 1 deg keeps the contact-angle error
    within 0.5 deg and runs the flex pickup ~2.5x faster than 0.4 deg."""
    clamp_first_end: bool = False
    """Flex cable only: pin its first end (y < 0) to the world, as the routing world's clamp does,
    so the gripper lifts the middle of a cable held at one end."""

    def validate(self) -> "PickupSettings":
        if self.cable_model not in CABLE_MODELS:
            raise DesignError("cable_model", self.cable_model, f"must be one of {CABLE_MODELS}")
        if not (0 < self.friction <= 1.5):
            raise DesignError("friction", self.friction, "must lie in (0, 1.5]")
        if not (0 < self.grasp_theta_deg < 90):
            raise DesignError("grasp_theta_deg", self.grasp_theta_deg, "must lie in (0, 90)")
        for name in ("cable_length_mm", "lift_mm", "lift_s", "hold_s", "close_s", "timestep_s", "descend_speed_mm_s",
                     "pad_close_speed_mm_s", "flex_segment_mm"):
            require_positive(name, getattr(self, name))
        for name in ("flex_damping_s", "backoff_mm", "settle_s", "after_close_s", "open_margin_mm", "approach_mm"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise DesignError(name, value, "must be a finite number >= 0")
        if self.max_closing_speed_mm_s is not None:
            require_positive("max_closing_speed_mm_s", self.max_closing_speed_mm_s)
        check_cable_size(self.cable_length_mm, self.flex_segment_mm if self.cable_model == "flex" else None)
        if self.clamp_first_end and self.cable_model != "flex":
            raise DesignError("clamp_first_end", True, 'needs cable_model = "flex" (a rigid cable has no end to pin)')
        return self

    @property
    def contact(self) -> ContactSettings:
        return ContactSettings(condim=3, friction=self.friction, solref=self.solref, solimp=self.solimp)


@dataclass(frozen=True)
class PickupResult:
    """One pickup (mm, N, g, s)."""

    design: str
    """Design name."""
    cable: str
    """Catalogue cable name."""
    gripper: str
    """"nails" or "flat"."""
    cable_model: str
    """"flex" or "rigid"."""
    success: bool
    """Lifted and held."""
    reason: str
    """Why it failed ("" on success)."""
    lifted: bool
    """The grasped section ended at least half the lift above the table."""
    held: bool
    """Both jaws touched the cable at the end and it slipped less than the tolerance."""
    slip_mm: float
    """Carriage rise minus grasped-section rise, end of closing to end of hold."""
    stroke_mm: float
    """Final jaw-plane separation."""
    grasp_stroke_mm: float
    """Nails: the commanded slack stroke (NaN for pads)."""
    closing_force_n: float
    """Pads: the commanded squeeze per jaw (NaN for nails)."""
    peak_normal_force_n: float
    """Largest normal force of one jaw on the cable during the run."""
    holding_normal_force_n: float
    """Mean normal force per jaw over the last 20 % of the hold."""
    peak_penetration_mm: float
    """Deepest jaw-cable penetration during the run (squeeze proxy)."""
    theta_sim_deg: float
    """Contact angle at the end of the hold (mean normal of both jaws, from horizontal)."""
    carried_weight_n: float
    """Vertical force of both jaws on the cable at the end of the hold."""
    lifted_length_mm: float
    """Cable length off the table (more than 1 mm up) at the end."""
    cable_shift_mm: float
    """Sideways (x) displacement of the grasped section from the gripper's centre line at the end."""
    cable_mass_g: float
    """Mass of the whole cable, g."""
    model_force_n: float
    """Nails: N_c(grasp stroke) for the carried weight; pads: N_p = W / (2 mu) for the carried weight."""
    sim_time_s: float
    """Simulated time, s."""
    wall_time_s: float
    """Wall-clock time of the stepping loop, s."""

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.nan

    def to_dict(self) -> dict:
        return json_safe({**asdict(self), "real_time_factor": self.real_time_factor})


@dataclass
class _Scene:
    model: mujoco.MjModel
    data: mujoco.MjData
    jaw_geoms: dict
    cable_geoms: np.ndarray
    contacts: CableContactReader
    table_geom: int
    lift_qpos: int
    jaw_qpos: tuple[int, int]
    actuators: dict


def _open_stroke_mm(design: NailDesign, cable: CableType, pads: str, settings: PickupSettings) -> float:
    if pads == "flat":
        stroke = cable.diameter_mm + 2 * settings.open_margin_mm
    else:
        stroke = 2 * (design.inner_radius_mm + cable.radius_mm + settings.open_margin_mm)
    if stroke > design.max_stroke_mm:
        raise DesignError(
            "cable_diameter_mm", cable.diameter_mm,
            f"needs an opening {stroke:g} mm above the usable stroke {design.max_stroke_mm:g}",
        )
    return stroke


def _build_scene(
    design: NailDesign, cable: CableType, pads: str, settings: PickupSettings, hand: HandSettings
) -> _Scene:
    """The compiled pickup scene; the hand starts with its nail tips ``approach_mm`` above the table."""
    flex = settings.cable_model == "flex"
    physics = PhysicsSettings(
        timestep_s=settings.timestep_s,
        integrator="discrete" if flex else "implicitfast",
        noslip_iterations=0 if flex else settings.noslip_iterations,
    )
    spec = new_spec(physics, f"nailkit_pickup_{design.name}")
    add_table(spec, friction=settings.friction)
    add_light(spec)
    contact = settings.contact
    spec.geom("table").solref = list(settings.solref)
    spec.geom("table").solimp = list(settings.solimp)
    length = mm_to_m(settings.cable_length_mm)
    z_cable = mm_to_m(cable.radius_mm + 0.05)
    if flex:
        points = straight_cable_points_m(length, mm_to_m(settings.flex_segment_mm), z_m=z_cable)
        add_flex_cable(spec, cable, points, pin_first_end=settings.clamp_first_end, contact=contact,
                       flex=FlexSettings(damping_s=settings.flex_damping_s))
    else:
        add_rigid_cable(spec, cable, length, pos_m=(0.0, 0.0, z_cable), axis="y", contact=contact, shape="capsule")
    o_height_mm = Profile.from_design(design).height_mm + settings.approach_mm
    frame = spec.worldbody.add_frame(pos=[0.0, 0.0, mm_to_m(o_height_mm)])
    spec.attach(lift_mount_spec(design, pads, contact, hand, facet_angle_deg=settings.facet_angle_deg), frame=frame,
                prefix=GRIPPER_PREFIX)
    model = compile_spec(spec, "pickup scene")
    data = mujoco.MjData(model)
    cable_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "cable")
    cable_geoms = np.flatnonzero(model.geom_bodyid == cable_body) if cable_body >= 0 else np.array([], int)
    jaw_geoms = jaw_geom_ids(model, HAND)
    scene = _Scene(
        model=model, data=data,
        jaw_geoms=jaw_geoms,
        cable_geoms=cable_geoms,
        contacts=CableContactReader(model, jaw_geoms, cable_geoms),
        table_geom=model.geom("table").id,
        lift_qpos=model.jnt_qposadr[model.joint(GRIPPER_PREFIX + "lift").id],
        jaw_qpos=tuple(model.jnt_qposadr[model.joint(HAND + f"jaw_{j}/slide").id] for j in "ab"),
        actuators={"lift": model.actuator(GRIPPER_PREFIX + "lift").id,
                   **{name: model.actuator(HAND + name).id for name in ("jaw_a", "jaw_b")}},
    )
    return scene


def _section_positions(scene: _Scene, design: NailDesign) -> np.ndarray:
    """Positions (N, 3) of the grasped section, m: the capsule's ends and centre, or the flex vertices between the
    nails."""
    if len(scene.cable_geoms):
        return _capsule_points(scene, 3)
    vertices = scene.data.flexvert_xpos
    inside = np.abs(vertices[:, 1]) <= mm_to_m(design.span_mm / 2)
    return vertices[inside] if inside.any() else vertices


def _cable_points(scene: _Scene) -> np.ndarray:
    """All cable points (N, 3), m (the capsule's axis sampled, or the flex vertices)."""
    if len(scene.cable_geoms):
        return _capsule_points(scene, 51)
    return np.array(scene.data.flexvert_xpos)


def _capsule_points(scene: _Scene, count: int) -> np.ndarray:
    """``count`` points (count, 3) evenly along the rigid cable's straight part, ends included, m."""
    geom = scene.cable_geoms[0]
    half_axis = scene.data.geom_xmat[geom].reshape(3, 3)[:, 2] * scene.model.geom_size[geom][1]
    return scene.data.geom_xpos[geom] + np.linspace(-1, 1, count)[:, None] * half_axis


def _lifted_length_mm(points: np.ndarray, radius_m: float) -> float:
    up = points[:, 2] - radius_m > mm_to_m(1.0)
    segments = segment_lengths(points)
    return float(m_to_mm(np.sum(segments[up[:-1] & up[1:]])))


def run_pickup(
    design: NailDesign,
    cable: CableType,
    settings: PickupSettings = PickupSettings(),
    pads: str = "nails",
    closing_force_n: float | None = None,
) -> PickupResult:
    """Simulate one pickup; ``closing_force_n`` (N per jaw) is required for flat pads."""
    if pads not in PAD_KINDS:
        raise DesignError("gripper", pads, f"must be one of {PAD_KINDS}")
    if pads == "flat" and not (closing_force_n and closing_force_n > 0):
        raise DesignError("closing_force_n", closing_force_n, "flat pads need a closing force > 0")
    if pads == "nails" and closing_force_n is not None:
        raise DesignError("closing_force_n", closing_force_n, "applies to flat pads only (nails close to a stroke)")
    grasp_stroke = math.nan
    if pads == "nails":
        check_nails_hold(design, cable)
        grasp_stroke = float(stroke_for_angle_mm(design.inner_radius_mm, cable.diameter_mm, settings.grasp_theta_deg))
        hand = HandSettings(jaw_control="position", max_closing_speed_mm_s=settings.max_closing_speed_mm_s)
    else:
        if closing_force_n > design.gripper.force_max_n:
            raise DesignError(
                "closing_force_n", closing_force_n, f"must not exceed the gripper's {design.gripper.force_max_n:g} N"
            )
        hand = HandSettings(
            jaw_control="force", jaw_joint_damping_n_s_per_m=closing_force_n / mm_to_m(settings.pad_close_speed_mm_s)
        )
    task = _Task(design, cable, pads, settings, grasp_stroke, closing_force_n)
    open_stroke = _open_stroke_mm(design, cable, pads, settings)
    scene = _build_scene(design, cable, pads, settings, hand)
    model, data = scene.model, scene.data
    half_open = mm_to_m(open_stroke / 2)
    data.qpos[scene.jaw_qpos[0]], data.qpos[scene.jaw_qpos[1]] = -half_open, half_open
    jaws = HandControl(model, design, HAND, hand) if pads == "nails" else None
    if jaws is not None:
        jaws.set_jaw_targets(data, half_open)
    mujoco.mj_forward(model, data)
    record = _Record()
    started = time.perf_counter()
    try:
        phases = _phases(task, scene, record, half_open, jaws)
        timeline = run_phases(model, data, phases, f"pickup of {cable.name} with {pads}")
        if timeline.failure is not None:
            record.reason = timeline.failure.reason
    except SimulationError as exc:
        record.reason = ", ".join(exc.problems) or str(exc)
    record.wall_s = time.perf_counter() - started
    return _evaluate(task, scene, record)


@dataclass(frozen=True)
class _Task:
    """What one pickup picks up, and how."""

    design: NailDesign
    """The nail design."""
    cable: CableType
    """The cable picked up."""
    pads: str
    """"nails" or "flat"."""
    settings: PickupSettings
    """How the pickup is simulated."""
    grasp_stroke_mm: float
    """Nails: the slack stroke closed to, mm (NaN for pads)."""
    closing_force_n: float | None
    """Pads: the squeeze per jaw, N (None for nails)."""


@dataclass
class _Record:
    """What a pickup measured while it ran (filled in by the phases' callbacks)."""

    reason: str = ""
    """Why the run ended early ("" if it did not)."""
    start_rel_m: float | None = None
    """Grasped section height minus carriage height at the start of the lift, m."""
    peak_force_n: float = 0.0
    """Largest normal force of one jaw on the cable so far, N."""
    peak_depth_mm: float = 0.0
    """Deepest jaw-cable penetration so far, mm."""
    hold_forces_n: list[float] = field(default_factory=list)
    """Mean normal force per jaw at each step of the last 20 % of the hold, N."""
    wall_s: float = 0.0
    """Wall-clock time of the stepping, s."""


@dataclass
class _Grasp:
    """Times and heights fixed as the phases begin (s, m)."""

    close_start_s: float = math.nan
    """Start of the close phase (the table touch), s."""
    lift_start_s: float = math.nan
    """Start of the lift phase, s."""
    lift_hold_m: float = math.nan
    """Lift target while closing: the touch height plus the back-off, m."""


def _phases(task: _Task, scene: _Scene, record: _Record, half_open_m: float, hand: HandControl | None) -> list[Phase]:
    """The pickup as phases: settle, descend, close, after-close, lift, hold (``hand``: the nails' stroke control)."""
    settings, model, data = task.settings, scene.model, scene.data
    lift, jaws = scene.actuators["lift"], (scene.actuators["jaw_a"], scene.actuators["jaw_b"])
    gripper_geoms = np.concatenate(list(scene.jaw_geoms.values()))
    table = np.array([scene.table_geom])
    grasp = _Grasp()

    def descend(t: float, start: float) -> None:
        data.ctrl[lift] = -mm_to_m(settings.descend_speed_mm_s) * (t - start)

    def begin_close(start: float) -> None:
        grasp.close_start_s = start
        grasp.lift_hold_m = float(data.qpos[scene.lift_qpos]) + mm_to_m(settings.backoff_mm)
        data.ctrl[lift] = grasp.lift_hold_m

    def close(t: float, start: float) -> None:
        if hand is not None:
            fraction = _smoothstep((t - grasp.close_start_s) / settings.close_s)
            hand.command_half_stroke(data, half_open_m + fraction * (mm_to_m(task.grasp_stroke_mm / 2) - half_open_m))
        else:
            data.ctrl[jaws[0]] = data.ctrl[jaws[1]] = -task.closing_force_n

    def begin_lift(start: float) -> None:
        grasp.lift_start_s = start
        record.start_rel_m = _relative_height(scene, task.design)

    def raise_carriage(t: float, start: float) -> None:
        rise = mm_to_m(settings.lift_mm) * _smoothstep((t - grasp.lift_start_s) / settings.lift_s)
        data.ctrl[lift] = grasp.lift_hold_m + rise

    def observe(t: float, start: float) -> list[float]:
        contacts = scene.contacts(data)
        per_jaw = [contacts[j].normal_sum_n for j in "AB"]
        record.peak_force_n = max(record.peak_force_n, *per_jaw)
        record.peak_depth_mm = max(record.peak_depth_mm, contacts["A"].penetration_mm, contacts["B"].penetration_mm)
        return per_jaw

    def observe_hold(t: float, start: float) -> None:
        per_jaw = observe(t, start)
        if t >= start + settings.hold_s - 0.2 * settings.hold_s:
            record.hold_forces_n.append(0.5 * sum(per_jaw))

    grasping = dict(check_every=GRASP_CHECK_EVERY, after_step=observe)
    return [
        Phase("settle", duration_s=settings.settle_s, check_every=APPROACH_CHECK_EVERY),
        Phase("descend", command=descend, until=lambda: touching(model, data, gripper_geoms, table),
              timeout_s=mm_to_m(settings.approach_mm + 2.0) / mm_to_m(settings.descend_speed_mm_s),
              timeout_reason="the gripper never touched the table", check_every=APPROACH_CHECK_EVERY),
        Phase("close", command=close, duration_s=settings.close_s, enter=begin_close, **grasping),
        Phase("after-close", command=close, duration_s=settings.after_close_s, **grasping),
        Phase("lift", command=raise_carriage, duration_s=settings.lift_s, enter=begin_lift, **grasping),
        Phase("hold", command=raise_carriage, duration_s=settings.hold_s, check_every=GRASP_CHECK_EVERY,
              after_step=observe_hold),
    ]


def _smoothstep(fraction: float) -> float:
    """0 -> 1 with zero slope at both ends (peak acceleration 6 / T^2 of the move)."""
    f = min(1.0, max(0.0, fraction))
    return f * f * (3 - 2 * f)


def _relative_height(scene: _Scene, design: NailDesign) -> float:
    """Mean height of the grasped section minus the carriage height, m."""
    return float(np.mean(_section_positions(scene, design)[:, 2]) - scene.data.qpos[scene.lift_qpos])


def _evaluate(task: _Task, scene: _Scene, record: _Record) -> PickupResult:
    design, cable, pads, settings = task.design, task.cable, task.pads, task.settings
    reason, start_rel, grasp_stroke, closing_force = (
        record.reason, record.start_rel_m, task.grasp_stroke_mm, task.closing_force_n,
    )
    peak_force, peak_depth, hold_forces, wall = (
        record.peak_force_n, record.peak_depth_mm, record.hold_forces_n, record.wall_s,
    )
    model, data = scene.model, scene.data
    mujoco.mj_forward(model, data)
    contacts = scene.contacts(data)
    section = _section_positions(scene, design)
    radius = mm_to_m(cable.radius_mm)
    healthy = not reason
    lifted = healthy and float(np.min(section[:, 2]) - radius) > mm_to_m(settings.lift_mm / 2)
    slip = math.nan if start_rel is None or not healthy else float(m_to_mm(start_rel - _relative_height(scene, design)))
    touching = contacts["A"].count > 0 and contacts["B"].count > 0
    held = healthy and touching and abs(slip) <= settings.slip_tolerance_mm
    if healthy and not lifted:
        reason = "the cable stayed on the table" if not touching else "the grasped cable did not rise with the gripper"
    elif healthy and not held:
        reason = "not held: " + ("the cable slipped %.1f mm" % slip if touching else "a jaw lost contact")
    carried = contacts["A"].force_n[2] + contacts["B"].force_n[2] if touching else 0.0
    stroke = float(m_to_mm(data.qpos[scene.jaw_qpos[1]] - data.qpos[scene.jaw_qpos[0]]))
    theta = mean_inclination_deg(contacts) if touching else math.nan
    if pads == "nails":
        model_force = float(slack_force_n(grasp_stroke, design.inner_radius_mm, cable.diameter_mm, carried))
    else:
        model_force = float(parallel_force_n(carried, settings.friction))
    return PickupResult(
        design=design.name, cable=cable.name, gripper=pads, cable_model=settings.cable_model,
        success=bool(lifted and held), reason=reason, lifted=bool(lifted), held=bool(held), slip_mm=slip,
        stroke_mm=stroke, grasp_stroke_mm=grasp_stroke,
        closing_force_n=math.nan if closing_force is None else float(closing_force),
        peak_normal_force_n=float(peak_force),
        holding_normal_force_n=float(np.mean(hold_forces)) if hold_forces else math.nan,
        peak_penetration_mm=float(peak_depth), theta_sim_deg=theta, carried_weight_n=float(carried),
        lifted_length_mm=_lifted_length_mm(_cable_points(scene), radius) if healthy else math.nan,
        cable_shift_mm=float(m_to_mm(np.mean(section[:, 0]))) if healthy else math.nan,
        cable_mass_g=float(kg_to_g(cable_mass_kg(cable, mm_to_m(settings.cable_length_mm)))),
        model_force_n=model_force, sim_time_s=float(data.time), wall_time_s=wall,
    )


@dataclass(frozen=True)
class FlatSearch:
    """The smallest squeeze per jaw that lifts and holds the cable with flat pads."""

    min_force_n: float
    """Smallest closing force found to hold (NaN if even the gripper's largest force fails)."""
    n_p_n: float
    """N_p = W / (2 mu) for the weight W the pads carried at that force (nominal weight if none)."""
    weight_n: float
    """The weight used for N_p, N."""
    gripper: str
    """The gripper's display name, e.g. "Robotiq 2F-140"."""
    settable_min_n: float
    """The gripper's smallest settable closing force (its profile's force_min_n), N."""
    tried: list[PickupResult]
    """Every pickup tried, in order."""

    @property
    def ratio(self) -> float:
        """min_force / N_p (the physical result)."""
        return self.min_force_n / self.n_p_n

    @property
    def below_settable(self) -> bool:
        """The smallest holding force lies below the gripper's smallest settable force."""
        return bool(self.min_force_n < self.settable_min_n)

    @property
    def squeeze_n(self) -> float:
        """What the real gripper would squeeze with: max(min_force, smallest settable force), N (NaN if none held)."""
        return max(self.min_force_n, self.settable_min_n) if math.isfinite(self.min_force_n) else math.nan

    @property
    def squeeze_ratio(self) -> float:
        """squeeze / N_p."""
        return self.squeeze_n / self.n_p_n

    def to_dict(self) -> dict:
        return json_safe({
            "min_force_n": self.min_force_n, "n_p_n": self.n_p_n, "weight_n": self.weight_n,
            "ratio": self.ratio, "gripper": self.gripper, "settable_min_n": self.settable_min_n,
            "below_settable": self.below_settable, "squeeze_n": self.squeeze_n, "squeeze_ratio": self.squeeze_ratio,
            "tried": [r.to_dict() for r in self.tried],
        })


def flat_force_search(
    design: NailDesign,
    cable: CableType,
    settings: PickupSettings = PickupSettings(),
    rel_tolerance: float = 0.05,
    max_runs: int = 16,
) -> FlatSearch:
    """Bisect (geometrically) the flat pads' closing force between a failing and a holding one.

    The search is physical: it may go below the gripper's smallest settable force, which the
    result reports alongside (:attr:`FlatSearch.squeeze_n`).
    """
    nominal = float(weight_n(cable_mass_kg(cable, mm_to_m(settings.cable_length_mm))))
    n_p0 = float(parallel_force_n(nominal, settings.friction))
    tried: list[PickupResult] = []
    gripper = dict(gripper=design.gripper.display_name, settable_min_n=float(design.gripper.force_min_n), tried=tried)

    def attempt(force: float) -> PickupResult:
        result = run_pickup(design, cable, settings, "flat", force)
        tried.append(result)
        return result

    f_max = design.gripper.force_max_n
    low, high = 0.25 * n_p0, min(4.0 * n_p0, f_max)
    while attempt(high).success is False:
        if high >= f_max or len(tried) >= max_runs:
            return FlatSearch(math.nan, n_p0, nominal, **gripper)
        low, high = high, min(4 * high, f_max)
    best = tried[-1]
    while len(tried) < max_runs and attempt(low).success:
        best, high, low = tried[-1], low, low / 4
    while high / low > 1 + rel_tolerance and len(tried) < max_runs:
        middle = math.sqrt(low * high)
        result = attempt(middle)
        if result.success:
            best, high = result, middle
        else:
            low = middle
    weight = best.carried_weight_n if best.carried_weight_n > 0 else nominal
    return FlatSearch(high, float(parallel_force_n(weight, settings.friction)), weight, **gripper)
