"""The model at one stroke, as ``nailkit force`` reports it: mode, geometry, forces, squeeze, strength.

:class:`ForceQuery` gathers what a user gives (a design or a radius, a catalogue cable or a
diameter, a weight, overrides of the squeeze figures); :func:`force_report` assembles the
tight-mode model, the safety factor of the design's nail and the "gripper cannot hold" check,
and returns one JSON-ready dict. Quantities that are undefined, or not computable from what was
given, are None and the reason is in ``notes``. Units: mm, N, g, MPa.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from nailkit.errors import DesignError
from nailkit.model.force import DEFAULT_LIFTED_LENGTH_MM, cable_weight_n
from nailkit.model.grasp import DEFAULT_MU, SLACK, TIGHT, grasp_state
from nailkit.model.tight import TightModel

DEFAULT_POISSON = 0.4
"""Cable Poisson's ratio of the squeeze model when neither a catalogue cable nor a value is given."""


@dataclass(frozen=True)
class ForceQuery:
    """One stroke of one nail on one cable; None fields come from the design or cable, or are unknown."""

    stroke_mm: float
    """Jaw-plane separation d, mm."""
    design: object = None
    """A :class:`~nailkit.geometry.design.NailDesign` (R_i, gripper, span, strength), or None."""
    inner_radius_mm: float | None = None
    """R_i without a design, mm."""
    cable: object = None
    """A catalogue :class:`~nailkit.cables.CableType` (diameter, density, modulus, construction), or None."""
    cable_diameter_mm: float | None = None
    """D_c without a catalogue cable, mm."""
    gripper: object = None
    """A :class:`~nailkit.geometry.design.GripperProfile` (force limit); None: the design's."""
    mass_g: float | None = None
    """Lifted cable mass m, g (instead of a linear density)."""
    linear_density_g_per_m: float | None = None
    """Linear density rho_l, g/m; None: the catalogue cable's."""
    lifted_length_mm: float | None = None
    """Lifted length L with a linear density, mm; None: :data:`~nailkit.model.force.DEFAULT_LIFTED_LENGTH_MM`, noted."""
    mu: float = DEFAULT_MU
    """Friction of the flat gripper compared."""
    gripped_length_mm: float | None = None
    """Cable length squeezed in the tight mode, mm; None: the design's nail-set span."""
    cable_modulus_mpa: float | None = None
    """Cable Young's modulus of the squeeze model, MPa; None: the catalogue cable's."""
    cable_poisson: float | None = None
    """Cable Poisson's ratio; None: the catalogue cable's, else :data:`DEFAULT_POISSON`."""

    @property
    def radius_mm(self) -> float:
        return self.design.inner_radius_mm if self.design is not None else self.inner_radius_mm

    @property
    def diameter_mm(self) -> float:
        return self.cable.diameter_mm if self.cable is not None else self.cable_diameter_mm

    @property
    def resolved_gripper(self):
        return self.gripper if self.gripper is not None else getattr(self.design, "gripper", None)


def lifted_weight_n(query: ForceQuery, notes: list[str]) -> float | None:
    """The lifted weight m g (N) from a mass or a linear density and length; None (noted) if neither."""
    if query.mass_g is not None:
        if query.lifted_length_mm is not None:
            raise DesignError(
                "lifted_length_mm", query.lifted_length_mm, "not used with --mass (the mass is the lifted mass)"
            )
        return cable_weight_n(mass_g=query.mass_g)
    density = query.linear_density_g_per_m
    if density is None:
        density = getattr(query.cable, "linear_density_g_per_m", None)
    if density is None:
        notes.append("no weight: give --mass, or --linear-density with --lifted-length, for forces")
        return None
    length = query.lifted_length_mm
    if length is None:
        length = DEFAULT_LIFTED_LENGTH_MM
        notes.append(f"lifted length L = {length:g} mm assumed (the paper gives none): set --lifted-length, or --mass")
    return cable_weight_n(linear_density_g_per_m=density, lifted_length_mm=length)


def tight_model(query: ForceQuery, notes: list[str]) -> TightModel | None:
    """The squeeze model of the query's cable and gripper; None (noted) when a figure is missing.

    A catalogue cable brings its construction (solid, hollow, braided); a bare diameter is
    taken as a solid cylinder.
    """
    cable, gripper = query.cable, query.resolved_gripper
    modulus = (
        query.cable_modulus_mpa if query.cable_modulus_mpa is not None else getattr(cable, "youngs_modulus_mpa", None)
    )
    poisson = query.cable_poisson if query.cable_poisson is not None else getattr(cable, "poisson", DEFAULT_POISSON)
    length = query.gripped_length_mm if query.gripped_length_mm is not None else getattr(query.design, "span_mm", None)
    missing = [flag for flag, value in (("--cable-modulus or --cable", modulus), ("--gripper", gripper),
                                        ("--gripped-length", length)) if value is None]
    if missing:
        notes.append("tight-mode force needs " + ", ".join(missing))
        return None
    if cable is None:
        return TightModel(modulus, poisson, length, gripper.force_max_n)
    return TightModel(
        modulus, poisson, length, gripper.force_max_n, cable.construction, cable.bore_mm, cable.packing_fraction
    )


def _squeeze_entry(model: TightModel | None, report: dict, notes: list[str]) -> dict | None:
    """What the tight-mode force is: which model, an estimate, capped or outside the model's validity."""
    if model is None or report["mode"] != "tight":
        return None
    capped, valid = report["tight_force_capped"], report["tight_force_within_validity"]
    entry = {
        "construction": model.construction,
        "model": model.model_name,
        "estimate": True,
        "capped_by_gripper": bool(capped),
        "within_validity": bool(valid),
        "force_max_N": model.force_max_n,
    }
    notes.append(f"squeeze force: an estimate ({model.model_name})")
    if capped:
        notes.append(
            f"squeeze force capped at the gripper's force limit {model.force_max_n:g} N: the jaws stall at a larger "
            "stroke"
        )
    elif not valid:
        notes.append("squeeze force outside the model's validity range (see nailkit.model.tight): a rough figure")
    return entry


def force_report(query: ForceQuery) -> dict:
    """The JSON-ready report of ``nailkit force`` for one query."""
    from nailkit.geometry.profile import Profile
    from nailkit.model.strength import nail_stress

    notes: list[str] = []
    design, cable, gripper = query.design, query.cable, query.resolved_gripper
    inner_radius, diameter = query.radius_mm, query.diameter_mm
    weight = lifted_weight_n(query, notes)
    model = tight_model(query, notes)
    state = grasp_state(query.stroke_mm, inner_radius, diameter, weight_n=weight, mu=query.mu, tight=model)
    report = state.record()
    mode = int(state.mode_code)
    report.update(
        design=design.name if design else None,
        cable=cable.name if cable else None,
        gripper=gripper.name if gripper else None,
        force_max_N=gripper.force_max_n if gripper else None,
        slack_window_mm=[diameter, 2 * inner_radius],
        squeeze=_squeeze_entry(model, report, notes),
        jaw_force_exceeds_gripper=None,
        safety_factor=None,
    )
    jaw = report["jaw_force_N"]
    if gripper is not None and (jaw is not None or report["diverged"]):
        report["jaw_force_exceeds_gripper"] = bool(report["diverged"] or jaw > gripper.force_max_n)
        if report["jaw_force_exceeds_gripper"] and mode == SLACK:
            notes.append("the gripper cannot hold this stroke: the cable would push the jaws open to a larger stroke")
    if report["diverged"]:
        notes.append("d = D_c: the slack-mode force diverges (N_c -> +inf)")
    if design is not None and report["n_c_N"] is not None:
        theta = 0.0 if mode == TIGHT else float(state.theta_rad)
        stress = nail_stress(Profile.from_design(design), design.width_mm, theta, report["n_c_N"])
        value = float(stress.safety_factor(design.material.yield_strength_mpa))
        report["safety_factor"] = value if math.isfinite(value) else None
    if mode != SLACK:
        notes.append(f"{report['mode']} mode: theta and the cradle geometry are defined only in the slack window")
    report["notes"] = notes
    return report
