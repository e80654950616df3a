"""Validate the slack-mode force model N_c(d) against simulated contact forces.

At each stroke d of the slack window the design's nails stand fixed in the world
(:func:`~nailkit.sim.gripper.fixture_spec`); a cable is dropped into the cradle from just above
the model's position, settles, and the normal contact forces are summed per jaw (both nails of
jaw A, the nail of jaw B) with ``mujoco.mj_contactForce`` (contact frame, rotated to world with
``contact.frame``). The contact angle is the inclination from horizontal of each jaw's
force-weighted mean contact normal. Both are compared with
:func:`~nailkit.model.force.slack_force_n` and :func:`~nailkit.model.contact.contact_angle`.

Cables:

* ``rigid`` (the paper's assumption): a capsule of the cable's diameter, straight part L, mass
  rho_l L, on two slide joints (x and z). This is the model's planar static problem made
  well-posed: a frictionless cylinder is otherwise free to slide along and spin about its axis
  and to tilt in the neutral directions. A capsule rather than a cylinder because MuJoCo
  collides capsule-box pairs analytically (segment-box distance, clean normals), whereas
  cylinder-box pairs go through general convex collision (GJK/EPA), which returns spurious
  contacts with wrong normals at the shared edges of adjacent facet boxes.
* ``flex``: a free MuJoCo 4 flexcomp cable (elastic rod + inextensible edges) of length L laid
  across the nails; it droops over the nails, so both its contact angle and the share of each
  nail differ from the rigid model, and the "lifted length" is the whole hanging cable.

A simulation that warns, goes non-finite or does not settle is reported as a failed row with
the reason, never silently. Units: mm, N, degrees in rows; SI inside MuJoCo.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import mujoco
import numpy as np

from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError, SimulationError
from nailkit.geometry.design import NailDesign
from nailkit.model.contact import cable_center, contact_angle
from nailkit.model.force import slack_force_n
from nailkit.model.grasp import check_nails_hold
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
from nailkit.cables import CableType, cable_catalogue
from nailkit.sim.contacts import cable_contacts, mean_inclination_deg
from nailkit.sim.gripper import fixture_spec, jaw_geom_ids
from nailkit.sim.control import step_until
from nailkit.sim.health import compile_spec
from nailkit.files import json_safe
from nailkit.sim.scene import PhysicsSettings
from nailkit.units import kg_to_g, m_to_mm, mm_to_m, rad_to_deg, weight_n

BANDS = (("theta>=20", 20.0, 0.01), ("10<=theta<20", 10.0, 0.03), ("theta<10", -math.inf, None))
"""Acceptance bands of the model contact angle: (name, lower bound deg, |rel_err| tolerance)."""
THETA_TOLERANCE_DEG = 0.5
"""Acceptance on |theta_sim - theta_model| (bands with a force tolerance only)."""
SETTLE_CHECK_EVERY = 10
"""Steps between two rest (and health) checks while the cable settles."""


@dataclass(frozen=True)
class ValidationSettings(Validated):
    """How the force validation is simulated."""

    cable_model: str = "rigid"
    """"rigid" (capsule on x/z slides) or "flex" (free flexcomp rod)."""
    friction: float = 0.0
    """Cable/nail friction coefficient; 0 is frictionless (condim 1, the paper's assumption)."""
    cable_length_mm: float = 100.0
    """Cable length L, mm (the rigid capsule's straight part)."""
    rigid_shape: str = "capsule"
    """Rigid cable geom: "capsule" (analytic capsule-box contacts) or "cylinder" (general
    convex collision, kept to reproduce why it is not the default)."""
    facet_angle_deg: float | None = None
    """Facet angle of the nail collision boxes, deg (default: the design's)."""
    solref: tuple[float, float] = (0.001, 1.0)
    """Contact solref (time constant s, damping ratio) of cable and nails: stiff (MuJoCo needs the
    time constant >= 2 timesteps)."""
    solimp: tuple[float, float, float, float, float] = (0.9999, 0.9999, 1e-4, 0.5, 2.0)
    """Frictionless contact solimp of cable and nails: the largest impedance MuJoCo allows. It
    keeps the static penetration (~0.01 um) small enough that the different loads of jaw A's
    nails (half each) and jaw B's nail do not shift the cable off centre, which near
    theta = 90 deg would skew the load split between the jaws (amplified by tan(theta))."""
    frictional_solimp: tuple[float, float, float, float, float] = (0.99, 0.999, 1e-4, 0.5, 2.0)
    """Contact solimp when friction > 0 (with impedance 0.9999 frictional contacts chatter)."""
    timestep_s: float = 0.0005
    """Integration step, s."""
    drop_mm: float = 0.3
    """Start height of the cable above the model's equilibrium, mm."""
    settle_min_s: float = 0.05
    """Shortest settle, s."""
    settle_max_s: float = 1.0
    """Longest settle; not at rest by then is a failed row, s."""
    rest_speed_m_s: float = 1e-5
    """The cable is at rest when every dof speed is below this, m/s."""
    drag_per_s: float = 60.0
    """Settling aid: a force -rate * mass * velocity on every cable translation dof, 1/s (like
    air drag; it damps the swing of hanging flex ends and vanishes at rest)."""
    flex_segment_mm: float = 2.0
    """Flex cable: target edge length, mm (well below a nail width)."""
    flex_damping_s: float = 0.01
    """Flex cable: Rayleigh damping of the elasticity, s."""

    def validate(self) -> "ValidationSettings":
        if self.cable_model not in CABLE_MODELS:
            raise DesignError("cable_model", self.cable_model, f"must be one of {CABLE_MODELS}")
        if not (math.isfinite(self.friction) and 0 <= self.friction <= 1.5):
            raise DesignError("friction", self.friction, "must lie in [0, 1.5]")
        for name in ("cable_length_mm", "timestep_s", "settle_max_s", "rest_speed_m_s", "flex_segment_mm"):
            require_positive(name, getattr(self, name))
        check_cable_size(self.cable_length_mm, self.flex_segment_mm if self.cable_model == "flex" else None)
        return self

    @property
    def contact(self) -> ContactSettings:
        """Contact parameters of cable and nails (condim 1 when frictionless)."""
        return ContactSettings(
            condim=1 if self.friction == 0 else 3,
            friction=self.friction,
            solref=self.solref,
            solimp=self.solimp if self.friction == 0 else self.frictional_solimp,
        )


@dataclass(frozen=True)
class ForceRow:
    """One stroke of a validation sweep (mm, N, deg). Failed rows carry NaN measurements."""

    stroke_mm: float
    """Stroke d: separation of the jaw planes, mm."""
    theta_model_deg: float
    """Model contact angle theta(d), deg."""
    theta_sim_deg: float
    """Simulated contact angle: force-weighted mean contact normal of both jaws, deg."""
    n_model_N: float
    """Model N_c(d) per jaw for the simulated cable's weight, N."""
    n_sim_a_N: float
    """Sum of the normal forces of jaw A's two nails, N."""
    n_sim_b_N: float
    """Normal force of jaw B's nail, N."""
    rel_err: float
    """The worse jaw's (N_sim / N_model - 1), signed."""
    rel_err_a: float
    """Jaw A: N_sim_a / N_model - 1."""
    rel_err_b: float
    """Jaw B: N_sim_b / N_model - 1."""
    theta_err_deg: float
    """theta_sim - theta_model."""
    band: str
    """Acceptance band of theta_model (see :data:`BANDS`)."""
    within_tolerance: bool | None
    """Force and angle within the band's tolerance; None in the band without one; False if failed."""
    ok: bool
    """The simulation settled healthy."""
    reason: str = ""
    """Why the row failed (warning, NaN, not settled, no contact)."""
    settle_time_s: float = math.nan
    """Simulated time until the cable was at rest, s."""
    penetration_mm: float = math.nan
    """Deepest nail-cable penetration."""
    n_contacts: int = 0
    """Active nail-cable contacts."""
    weight_N: float = math.nan
    """Weight of the simulated cable, N."""
    vertical_sum_N: float = math.nan
    """Vertical force of both jaws on the cable (normal + friction): equals the weight at rest."""
    cable_center_mm: tuple[float, float] = (math.nan, math.nan)
    """Simulated cable centre (x, z) at the nails' mid plane, mm."""
    cable_center_model_mm: tuple[float, float] = (math.nan, math.nan)
    """Model cable centre (d/2, y_c), mm."""


@dataclass(frozen=True)
class ValidationResult:
    """A sweep: its rows and what was simulated."""

    design: str
    """Design name."""
    inner_radius_mm: float
    """The design's R_i, mm."""
    cable: CableType
    """The simulated cable."""
    cable_mass_g: float
    """rho_l L, g."""
    settings: ValidationSettings
    """Settings used (facet angle resolved)."""
    rows: list[ForceRow] = field(default_factory=list)
    """One row per stroke."""

    def to_dict(self) -> dict:
        settings = asdict(self.settings)
        settings.update(
            design=self.design,
            inner_radius_mm=self.inner_radius_mm,
            cable=self.cable.name,
            cable_diameter_mm=self.cable.diameter_mm,
            linear_density_g_per_m=self.cable.linear_density_g_per_m,
            youngs_modulus_mpa=self.cable.youngs_modulus_mpa,
            cable_mass_g=self.cable_mass_g,
            condim=self.settings.contact.condim,
        )
        return json_safe(
            {"settings": settings, "summary": summarize(self.rows), "rows": [asdict(r) for r in self.rows]}
        )


def band_of(theta_deg: float) -> tuple[str, float | None]:
    """Acceptance band name and |rel_err| tolerance of a model contact angle (deg)."""
    for name, lower, tolerance in BANDS:
        if theta_deg >= lower:
            return name, tolerance
    return BANDS[-1][0], None


def summarize(rows: list[ForceRow]) -> dict:
    """Per band: row count, max |rel_err|, max |theta_err| and whether all passed; plus failures."""
    summary = {"failed": [r.stroke_mm for r in rows if not r.ok]}
    for name, _, tolerance in BANDS:
        band = [r for r in rows if r.band == name]
        good = [r for r in band if r.ok]
        summary[name] = {
            "rows": len(band),
            "max_abs_rel_err": max((abs(r.rel_err) for r in good), default=None),
            "max_abs_theta_err_deg": max((abs(r.theta_err_deg) for r in good), default=None),
            "tolerance": tolerance,
            "pass": None if tolerance is None or not band else all(r.within_tolerance for r in band),
        }
    return summary


def cable_for_diameter(diameter_mm: float) -> CableType:
    """The catalogue cable of this diameter, or the nearest one rescaled (density ~ D^2, same E)."""
    require_positive("cable_diameter_mm", diameter_mm)
    cables = list(cable_catalogue().values())
    nearest = min(cables, key=lambda c: abs(c.diameter_mm - diameter_mm))
    if nearest.diameter_mm == diameter_mm:
        return nearest
    scale = (diameter_mm / nearest.diameter_mm) ** 2
    return replace(
        nearest,
        name=f"{nearest.name}-scaled-{diameter_mm:g}mm",
        diameter_mm=float(diameter_mm),
        linear_density_g_per_m=nearest.linear_density_g_per_m * scale,
    )


def slack_strokes_mm(inner_radius_mm: float, cable_diameter_mm: float, count: int) -> np.ndarray:
    """``count`` strokes evenly inside the open slack window (D_c, 2 R_i), mm."""
    if count < 1:
        raise DesignError("strokes", count, "must be at least 1")
    low, high = cable_diameter_mm, 2 * inner_radius_mm
    return low + (high - low) * np.arange(1, count + 1) / (count + 1)


def validation_fixture(
    design: NailDesign, stroke_mm: float, settings: ValidationSettings = ValidationSettings()
) -> mujoco.MjSpec:
    """The fixture (both jaws fixed, planes at x = 0 and x = d) with the validation's contact and solver settings."""
    physics = PhysicsSettings(
        timestep_s=settings.timestep_s,
        integrator="discrete" if settings.cable_model == "flex" else "implicitfast",
        iterations=100,
    )
    spec = fixture_spec(design, stroke_mm, settings.contact, physics, facet_angle_deg=settings.facet_angle_deg)
    spec.option.tolerance = 1e-10
    return spec


def _build(design: NailDesign, cable: CableType, stroke_mm: float, settings: ValidationSettings):
    """Compiled fixture with the cable above its model position; returns (model, data)."""
    contact = settings.contact
    spec = validation_fixture(design, stroke_mm, settings)
    x_mm, z_mm = cable_center(stroke_mm, design.inner_radius_mm, cable.diameter_mm)
    start = (mm_to_m(x_mm), 0.0, mm_to_m(z_mm + settings.drop_mm))
    length = mm_to_m(settings.cable_length_mm)
    if settings.cable_model == "rigid":
        body = add_rigid_cable(
            spec, cable, length, pos_m=start, axis="y", contact=contact, shape=settings.rigid_shape, free=False
        )
        for axis, name in (([1, 0, 0], "x"), ([0, 0, 1], "z")):
            body.add_joint(name=f"cable_{name}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
    else:
        points = straight_cable_points_m(length, mm_to_m(settings.flex_segment_mm), x_m=start[0], z_m=start[2])
        add_flex_cable(spec, cable, points, contact=contact, flex=FlexSettings(damping_s=settings.flex_damping_s))
    model = compile_spec(spec, f"force-validation fixture at stroke {stroke_mm:g} mm")
    return model, mujoco.MjData(model)


def translation_dofs(model: mujoco.MjModel) -> np.ndarray:
    """Dof indices of the slide joints (cable translations; flex twist hinges are left out)."""
    return np.array(
        [model.jnt_dofadr[j] for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE]
    )


def _cable_mass_kg(model: mujoco.MjModel, jaw_geoms: dict[str, np.ndarray]) -> float:
    """Mass of every body but the jaws (the cable: capsule, or flex vertex and twist bodies), kg."""
    jaw_bodies = {int(model.geom_bodyid[ids[0]]) for ids in jaw_geoms.values()}
    return float(sum(model.body_mass[b] for b in range(model.nbody) if b not in jaw_bodies))


def _settle(
    model: mujoco.MjModel, data: mujoco.MjData, settings: ValidationSettings, context: str
) -> tuple[float, str]:
    """Step until the translations are at rest; returns (time s, failure reason or "").

    Rest and health are checked every :data:`SETTLE_CHECK_EVERY` steps. A drag force
    -rate * mass * v on each translation dof (explicit) speeds the settling up; it is removed
    before returning, so measured forces carry none of it.
    """
    dofs = translation_dofs(model)
    drag = settings.drag_per_s * model.body_mass[model.dof_bodyid[dofs]]

    def apply_drag() -> None:
        data.qfrc_applied[dofs] = -drag * data.qvel[dofs]

    def at_rest() -> bool:
        return data.time >= settings.settle_min_s and np.abs(data.qvel[dofs]).max() < settings.rest_speed_m_s

    try:
        stepped = step_until(model, data, context, until=at_rest, duration_s=settings.settle_max_s,
                             check_every=SETTLE_CHECK_EVERY, before_step=apply_drag)
        reason = "" if stepped.met else (f"not at rest after {settings.settle_max_s:g} s "
                                         f"(max speed {np.abs(data.qvel[dofs]).max():.2e} m/s)")
    except SimulationError as exc:
        reason = ", ".join(exc.problems)
    finally:
        data.qfrc_applied[:] = 0.0
    return data.time, reason


def _failed_row(stroke_mm, theta_model, n_model, band, reason, time_s=math.nan) -> ForceRow:
    nan = math.nan
    return ForceRow(
        stroke_mm=float(stroke_mm), theta_model_deg=theta_model, theta_sim_deg=nan, n_model_N=n_model,
        n_sim_a_N=nan, n_sim_b_N=nan, rel_err=nan, rel_err_a=nan, rel_err_b=nan, theta_err_deg=nan,
        band=band, within_tolerance=False, ok=False, reason=reason, settle_time_s=time_s,
    )


def simulate_stroke(design: NailDesign, cable: CableType, stroke_mm: float, settings: ValidationSettings) -> ForceRow:
    """Settle the cable at one stroke and compare its contact forces with the model."""
    r_i, d_c = design.inner_radius_mm, cable.diameter_mm
    theta_model = float(rad_to_deg(contact_angle(stroke_mm, r_i, d_c)))
    band, tolerance = band_of(theta_model)
    model, data = _build(design, cable, stroke_mm, settings)
    jaw_geoms = jaw_geom_ids(model)
    mass = _cable_mass_kg(model, jaw_geoms)
    n_model = float(slack_force_n(stroke_mm, r_i, d_c, weight_n(mass)))
    time_s, reason = _settle(model, data, settings, f"settling the cable at stroke {stroke_mm:g} mm")
    mujoco.mj_forward(model, data)
    found = cable_contacts(model, data, jaw_geoms)
    if not (found["A"].count and found["B"].count) and (not reason or reason.startswith("not at rest")):
        reason = "; ".join(filter(None, [reason, "cable not held by both jaws (slid or fell out)"]))
    if reason:
        return _failed_row(stroke_mm, theta_model, n_model, band, reason, time_s)
    n_a, n_b = found["A"].normal_sum_n, found["B"].normal_sum_n
    theta_sim = mean_inclination_deg(found)
    rel_a, rel_b = n_a / n_model - 1, n_b / n_model - 1
    rel = rel_a if abs(rel_a) >= abs(rel_b) else rel_b
    theta_err = theta_sim - theta_model
    within = None if tolerance is None else bool(abs(rel) <= tolerance and abs(theta_err) <= THETA_TOLERANCE_DEG)
    center = _cable_center_mm(model, data, settings.cable_model)
    model_center = cable_center(stroke_mm, r_i, d_c)
    return ForceRow(
        stroke_mm=float(stroke_mm), theta_model_deg=theta_model, theta_sim_deg=theta_sim, n_model_N=n_model,
        n_sim_a_N=n_a, n_sim_b_N=n_b, rel_err=rel, rel_err_a=rel_a, rel_err_b=rel_b, theta_err_deg=theta_err,
        band=band, within_tolerance=within, ok=True, settle_time_s=time_s,
        penetration_mm=max(found["A"].penetration_mm, found["B"].penetration_mm),
        n_contacts=found["A"].count + found["B"].count,
        weight_N=float(weight_n(mass)),
        vertical_sum_N=found["A"].force_n[2] + found["B"].force_n[2],
        cable_center_mm=center, cable_center_model_mm=(float(model_center[0]), float(model_center[1])),
    )


def _cable_center_mm(model: mujoco.MjModel, data: mujoco.MjData, cable_model: str) -> tuple[float, float]:
    """Cable centre (x, z) at y = 0, mm: the capsule's body, or the flex vertex nearest y = 0."""
    if cable_model == "rigid":
        position = data.xpos[model.body("cable").id]
    else:
        vertices = data.flexvert_xpos
        position = vertices[np.argmin(np.abs(vertices[:, 1]))]
    return float(m_to_mm(position[0])), float(m_to_mm(position[2]))


def validate_force(
    design: NailDesign,
    cable: CableType,
    strokes_mm=None,
    count: int = 10,
    settings: ValidationSettings = ValidationSettings(),
) -> ValidationResult:
    """Sweep strokes (default: ``count`` evenly inside the slack window) and compare with the model."""
    if settings.facet_angle_deg is None:
        settings = replace(settings, facet_angle_deg=design.facet_angle_deg)
    check_nails_hold(design, cable)
    strokes = (
        slack_strokes_mm(design.inner_radius_mm, cable.diameter_mm, count)
        if strokes_mm is None
        else np.asarray(strokes_mm, float)
    )
    rows = [simulate_stroke(design, cable, float(d), settings) for d in strokes]
    mass_g = kg_to_g(cable_mass_kg(cable, mm_to_m(settings.cable_length_mm)))
    return ValidationResult(design.name, design.inner_radius_mm, cable, mass_g, settings, rows)
