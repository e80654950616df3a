"""Which nail to print: the smallest nail whose slack window is robust for every cable of a set.

Criterion (lengths mm; d the jaw-plane separation, as in :mod:`nailkit.model.grasp`). A nail
(R_i, R_o, t_tip) on a gripper with usable stroke d_max and position step r serves a cable of
nominal diameter D when

1. **robust window**: some set point d_s keeps the contact angle in the band
   theta_lo <= theta <= theta_hi for every stroke in d_s +- n r (n = ``stroke_steps``) and every
   diameter in D (1 +- tol). The band's floor is sin(theta_lo) = mu + margin: below sin = mu the
   nail needs more squeeze than flat pads (N_c / N_p = mu / sin theta), so the nail would lose
   its point; the ceiling theta_hi keeps the contact on the arc, clear of the printed tip, and
   the set point away from the release edge d = 2 R_i. With cos(theta) = (2 R_i - d) / (2 R_i - D)
   the band is the stroke interval

       [2 R_i - (2 R_i - D(1 + tol)) cos theta_lo,  2 R_i - (2 R_i - D(1 - tol)) cos theta_hi]

   (the largest diameter sets the floor, the smallest the ceiling); its width W must reach
   2 n r, and the set point is its middle. The margin reported is the half-width in steps,
   W / (2 r): how many position steps of error each way the set point tolerates;
2. **approach clearance** (a constraint, not a score): the open jaws straddle the cable with
   both tips on the table, so d_max - 2 R_i >= D (1 + tol) + 2 e for a lateral positioning error e;
3. **strength**: the envelope safety factor (:func:`nailkit.model.strength.envelope_stress`, the
   gripper's largest force and the heaviest cable's weight) reaches ``min_safety_factor``.

Among the nails that serve every cable, the recommendation is the one of least nail height
h_g = R_i + t_tip: h_g enters the routing offsets (the slot approach d^v = (h_g/2 + h_s/2 + delta) e_z),
the gripper's outer radius R_g in the collision circles, and the nail's mass and lever arm.
Its R_o is the smallest (least material) that prints without support and passes the strength check. Condition 1 wants
a larger R_i (W grows as 2 R_i (cos theta_lo - cos theta_hi)), condition 2 a smaller one, so
per cable R_i lies in [R_window, R_approach] (closed forms in :func:`radius_limits_mm`); when
the set's intervals do not overlap no nail fits, and the report names the cables and the
constraint that breaks, with the best compromise (most cables served, then least h_g).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from nailkit.checks import Validated
from nailkit.errors import DesignError
from nailkit.geometry.cad import CadSettings
from nailkit.geometry.design import GripperProfile, NailDesign, design_from_dict
from nailkit.geometry.printability import PrintLimits
from nailkit.geometry.profile import Profile
from nailkit.model.force import DEFAULT_LIFTED_LENGTH_MM, cable_weight_n
from nailkit.model.strength import envelope_stress
from nailkit.model.sweep import inclusive_range


@dataclass(frozen=True)
class RecommendSettings(Validated):
    """The criterion's figures (mm, deg); each default is the one docs/model.md argues for."""

    mu: float = 0.7
    """Friction of the flat pads the nail must beat: the most demanding value of the sweep's default set."""
    sin_margin: float = 0.05
    """Band floor sin(theta_lo) = mu + this: the nail beats flat pads by at least this much."""
    max_contact_angle_deg: float = 80.0
    """Band ceiling theta_hi, deg: contact clear of the tip and of the release edge d = 2 R_i."""
    diameter_tolerance: float = 0.05
    """Relative cable diameter tolerance, +- (0.05: +-5 %)."""
    stroke_steps: float = 1.0
    """Set-point error the band must absorb, in gripper position steps each way."""
    positioning_error_mm: float = 5.0
    """Lateral gripper positioning error of the approach, mm (each side of the cable)."""
    min_safety_factor: float = 2.0
    """Smallest acceptable envelope safety factor of the nail."""
    lifted_length_mm: float = DEFAULT_LIFTED_LENGTH_MM
    """Lifted cable length whose weight the strength check carries, mm."""
    inner_radius_step_mm: float = 0.5
    """Spacing of the R_i candidates, mm."""
    tip_nozzles: tuple[float, ...] = (3.0, 4.0, 6.0, 8.0)
    """t_tip candidates in nozzle widths (3: the thinnest tip that is more than a two-perimeter shell)."""
    outer_offset_max_mm: float = 40.0
    """Largest R_o - (R_i + t_tip) searched for strength, mm."""
    outer_radius_step_mm: float = 1.0
    """Spacing of the R_o candidates, mm."""
    clearance_mm: float = 1.0
    """Gap between interleaved nails along the cable, mm."""
    max_width_mm: float = 8.0
    """Widest nail; narrower when three nails and two gaps do not fit the pad, mm."""

    def validate(self) -> "RecommendSettings":
        if not 0 < self.mu + self.sin_margin < math.sin(math.radians(self.max_contact_angle_deg)):
            raise DesignError(
                "mu", self.mu, f"mu + sin_margin must lie in (0, sin({self.max_contact_angle_deg:g} deg))"
            )
        if not 0 < self.max_contact_angle_deg < 90:
            raise DesignError("max_contact_angle_deg", self.max_contact_angle_deg, "must lie in (0, 90)")
        if not 0 <= self.diameter_tolerance < 0.5:
            raise DesignError("diameter_tolerance", self.diameter_tolerance, "must lie in [0, 0.5)")
        for name in ("stroke_steps", "positioning_error_mm", "sin_margin"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise DesignError(name, value, "must be a finite number >= 0")
        for name in ("min_safety_factor", "lifted_length_mm", "inner_radius_step_mm", "outer_offset_max_mm",
                     "outer_radius_step_mm", "clearance_mm", "max_width_mm"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise DesignError(name, value, "must be a finite number > 0")
        if not self.tip_nozzles or min(self.tip_nozzles) < 2:
            raise DesignError("tip_nozzles", list(self.tip_nozzles), "needs values of at least 2 nozzle widths")
        return self

    @property
    def band_cosines(self) -> tuple[float, float]:
        """(cos theta_lo, cos theta_hi) of the contact-angle band."""
        return math.sqrt(1.0 - (self.mu + self.sin_margin) ** 2), math.cos(math.radians(self.max_contact_angle_deg))


# --- the template design: everything but the nail radii -------------------------------------------


def template_table(gripper: GripperProfile, cables, settings: RecommendSettings, material: str | None = None) -> dict:
    """A design TOML table for ``gripper`` without the [nail] radii (``nailkit design`` fills the rest).

    Width: the smaller of ``max_width_mm`` and what three nails and two gaps leave of the pad
    (0.5 mm steps). Mount plate: a clearance-hole fastening sinks a socket head flush
    (head height + counterbore floor); an insert needs about its own diameter of depth plus
    the skin in front of it (pilot diameter + insert skin).
    """
    from nailkit.geometry.design import load_screw

    width = min(settings.max_width_mm, math.floor(2 * (gripper.pad_width_mm - 2 * settings.clearance_mm) / 3) / 2)
    if width <= 0:
        raise DesignError("gripper.pad_width_mm", gripper.pad_width_mm, "leaves no room for three nails")
    screw, cad = load_screw(gripper.fastening.screw), CadSettings()
    if gripper.fastening.kind == "clearance":
        mount = screw.socket_head_height_mm + cad.counterbore_floor_mm
    else:
        mount = screw.insert_pilot_mm + cad.insert_skin_mm
    diameters = [c.diameter_mm for c in cables]
    table = {
        "gripper": gripper.name,
        "nail": {"width_mm": width, "clearance_mm": settings.clearance_mm},
        "mount": {"thickness_mm": mount},
        "cables": {"diameter_range_mm": [min(diameters), max(diameters)]},
    }
    if material is not None:
        table["material"] = material
    return table


def design_table(template: dict, inner_radius_mm: float, outer_radius_mm: float, tip_thickness_mm: float) -> dict:
    """The template with the nail radii set."""
    nail = {
        "inner_radius_mm": inner_radius_mm,
        "outer_radius_mm": outer_radius_mm,
        "tip_thickness_mm": tip_thickness_mm,
        **template["nail"],
    }
    return {**template, "nail": nail}


# --- per cable -------------------------------------------------------------------------------------


def robust_window_mm(inner_radius_mm, cable_diameter_mm, settings: RecommendSettings) -> tuple[np.ndarray, np.ndarray]:
    """(lowest, highest) stroke of the contact-angle band over the diameter tolerance, mm (broadcast)."""
    r2 = 2.0 * np.asarray(inner_radius_mm, dtype=float)
    d_c = np.asarray(cable_diameter_mm, dtype=float)
    cos_lo, cos_hi = settings.band_cosines
    tol = settings.diameter_tolerance
    return r2 - (r2 - d_c * (1 + tol)) * cos_lo, r2 - (r2 - d_c * (1 - tol)) * cos_hi


def approach_clearance_mm(
    inner_radius_mm, cable_diameter_mm, max_stroke_mm: float, settings: RecommendSettings
) -> np.ndarray:
    """Spare opening of the open jaws over the cable, its tolerance and the positioning error, mm."""
    d_c = np.asarray(cable_diameter_mm, dtype=float)
    return (max_stroke_mm - 2.0 * np.asarray(inner_radius_mm, dtype=float)
            - d_c * (1 + settings.diameter_tolerance) - 2.0 * settings.positioning_error_mm)


def radius_limits_mm(
    cable_diameter_mm, step_mm: float, max_stroke_mm: float, settings: RecommendSettings
) -> tuple[np.ndarray, np.ndarray]:
    """(least R_i of a robust window, largest R_i of the approach clearance) per cable, mm."""
    d_c = np.asarray(cable_diameter_mm, dtype=float)
    cos_lo, cos_hi = settings.band_cosines
    tol = settings.diameter_tolerance
    need = 2.0 * settings.stroke_steps * step_mm
    window = (need + d_c * (1 + tol) * cos_lo - d_c * (1 - tol) * cos_hi) / (2.0 * (cos_lo - cos_hi))
    approach = (max_stroke_mm - d_c * (1 + tol) - 2.0 * settings.positioning_error_mm) / 2.0
    return window, approach


@dataclass(frozen=True)
class CableFit:
    """How one nail radius serves one cable (mm, deg)."""

    cable: str
    """Catalogue name."""
    diameter_mm: float
    """Nominal D_c."""
    window_mm: tuple[float, float]
    """Robust stroke band [lowest, highest] (empty when lowest > highest)."""
    set_point_mm: float
    """Middle of the band: the stroke to command."""
    theta_deg: float
    """Contact angle at the set point for the nominal diameter (NaN without a band)."""
    half_window_steps: float
    """Half the band width in position steps: the error each way the set point tolerates."""
    slack_window_steps: float
    """Width of the whole slack window (D_c, 2 R_i] in position steps."""
    approach_clearance_mm: float
    """Spare opening over cable, tolerance and positioning error (>= 0 passes)."""
    window_ok: bool
    """The band absorbs the required position steps."""
    approach_ok: bool
    """The open jaws clear the cable."""

    @property
    def ok(self) -> bool:
        return self.window_ok and self.approach_ok

    def problems(self, settings: RecommendSettings) -> list[str]:
        """What breaks, in words."""
        out = []
        if not self.window_ok:
            out.append(f"{self.cable}: robust window {max(self.half_window_steps, 0.0):.2f} steps each way "
                       f"< {settings.stroke_steps:g} needed")
        if not self.approach_ok:
            out.append(f"{self.cable}: approach clearance short by {-self.approach_clearance_mm:.1f} mm")
        return out

    def as_dict(self) -> dict:
        return {**self.__dict__, "window_mm": list(self.window_mm), "ok": self.ok}


def cable_fits(
    inner_radius_mm: float, cables, step_mm: float, max_stroke_mm: float, settings: RecommendSettings
) -> tuple[CableFit, ...]:
    """:class:`CableFit` of every cable at one R_i."""
    fits = []
    for cable in cables:
        d_c = cable.diameter_mm
        lo, hi = (float(v) for v in robust_window_mm(inner_radius_mm, d_c, settings))
        half = (hi - lo) / (2 * step_mm)
        set_point = 0.5 * (lo + hi)
        theta = (
            math.degrees(math.acos((2 * inner_radius_mm - set_point) / (2 * inner_radius_mm - d_c)))
            if half > 0
            else math.nan
        )
        clearance = float(approach_clearance_mm(inner_radius_mm, d_c, max_stroke_mm, settings))
        fits.append(CableFit(
            cable=cable.name, diameter_mm=d_c, window_mm=(lo, hi), set_point_mm=set_point, theta_deg=theta,
            half_window_steps=half, slack_window_steps=max(2 * inner_radius_mm - d_c, 0.0) / step_mm,
            approach_clearance_mm=clearance, window_ok=half >= settings.stroke_steps, approach_ok=clearance >= 0,
        ))
    return tuple(fits)


# --- candidates ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Candidate:
    """One nail of the search: R_i with its thinnest strong-enough tip and least R_o (mm)."""

    inner_radius_mm: float
    tip_thickness_mm: float
    outer_radius_mm: float
    safety_factor: float
    """Envelope safety factor of that nail."""
    strength_ok: bool
    fits: tuple[CableFit, ...]

    @property
    def nail_height_mm(self) -> float:
        """h_g = R_i + t_tip."""
        return self.inner_radius_mm + self.tip_thickness_mm

    @property
    def worst_half_window_steps(self) -> float:
        """The robust margin: least half-window over the cables, in position steps."""
        return min(f.half_window_steps for f in self.fits)

    @property
    def served(self) -> int:
        """Cables whose window and approach both pass (0 when the nail is too weak)."""
        return sum(f.ok for f in self.fits) if self.strength_ok else 0

    @property
    def meets_all(self) -> bool:
        return self.strength_ok and all(f.ok for f in self.fits)

    def problems(self, settings: RecommendSettings) -> list[str]:
        out = [p for f in self.fits for p in f.problems(settings)]
        if not self.strength_ok:
            out.append(f"strength: safety factor {self.safety_factor:.2f} < {settings.min_safety_factor:g}")
        return out

    def as_dict(self) -> dict:
        return {
            "inner_radius_mm": self.inner_radius_mm, "outer_radius_mm": self.outer_radius_mm,
            "tip_thickness_mm": self.tip_thickness_mm, "nail_height_mm": self.nail_height_mm,
            "safety_factor": self.safety_factor, "strength_ok": self.strength_ok,
            "worst_half_window_steps": self.worst_half_window_steps, "meets_all": self.meets_all,
            "cables": [f.as_dict() for f in self.fits],
        }


@dataclass(frozen=True)
class StrengthCase:
    """What the strength check of every candidate needs (mm, N, MPa)."""

    width_mm: float
    weight_n: float
    """Heaviest cable's weight over the lifted length."""
    force_max_n: float
    yield_strength_mpa: float
    nozzle_mm: float
    overhang_angle_deg: float
    """The printer's overhang limit: the outer arc must meet the jaw plane within it of vertical."""

    def safety_factor(self, inner_radius_mm: float, outer_radius_mm: float, tip_thickness_mm: float) -> float:
        profile = Profile(inner_radius_mm, outer_radius_mm, tip_thickness_mm)
        stress = envelope_stress(profile, self.width_mm, self.weight_n, self.force_max_n)
        return float(stress.safety_factor(self.yield_strength_mpa))


def printable_outer_radius_mm(inner_radius_mm: float, overhang_angle_deg: float | None = None) -> float:
    """Least R_o that prints mounted back down without support: R_i / cos(overhang limit), mm.

    The outer arc meets the jaw plane with its normal at R_i / R_o from the print's down direction.
    """
    angle = PrintLimits().overhang_angle_deg if overhang_angle_deg is None else overhang_angle_deg
    return inner_radius_mm / math.cos(math.radians(angle))


def strongest_enough(r_i: float, case: StrengthCase, settings: RecommendSettings) -> tuple[float, float, float, bool]:
    """(t_tip, R_o, safety factor, passes): the thinnest tip with the least R_o reaching the minimum.

    R_o starts where the nail prints without support mounted back down (nails up): the outer
    arc meets the jaw plane with its normal R_i / R_o from straight down, so R_o >= R_i / cos(overhang
    limit), about 1.41 R_i at 45 deg. Above that R_o is bisected on its grid (the safety factor
    grows with R_o: the nail thickens everywhere); if no tip passes, the thickest tip at the
    largest R_o is returned with ``passes`` False.
    """
    offsets = inclusive_range(
        settings.outer_radius_step_mm, settings.outer_offset_max_mm, settings.outer_radius_step_mm
    )
    printable = printable_outer_radius_mm(r_i, case.overhang_angle_deg)
    for nozzles in sorted(settings.tip_nozzles):
        tip = round(nozzles * case.nozzle_mm, 6)
        radii = r_i + tip + offsets
        radii = radii[radii >= printable] if (radii >= printable).any() else radii[-1:]
        passes = [
            case.safety_factor(r_i, float(r_o), tip) >= settings.min_safety_factor for r_o in (radii[0], radii[-1])
        ]
        if not passes[1]:
            continue
        lo, hi = (
            (-1, 0) if passes[0] else (0, len(radii) - 1)
        )  # radii[hi] passes; radii[lo] fails (or lies before the grid)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (
                (lo, mid)
                if case.safety_factor(r_i, float(radii[mid]), tip) >= settings.min_safety_factor
                else (mid, hi)
            )
        r_o = round(float(radii[hi]), 6)
        return tip, r_o, case.safety_factor(r_i, r_o, tip), True
    tip = round(max(settings.tip_nozzles) * case.nozzle_mm, 6)
    r_o = round(float(r_i + tip + offsets[-1]), 6)
    return tip, r_o, case.safety_factor(r_i, r_o, tip), False


@dataclass(frozen=True)
class Recommendation:
    """The search over R_i for a gripper and cable set, and its answer."""

    gripper: GripperProfile
    cables: tuple
    """The cable set (:class:`~nailkit.cables.CableType`)."""
    settings: RecommendSettings
    template: dict
    """The design table without radii (:func:`template_table`)."""
    max_stroke_mm: float
    """Usable jaw-plane separation, mm."""
    step_mm: float
    """Gripper position step, mm."""
    candidates: tuple[Candidate, ...]
    """Every R_i of the search, increasing."""
    choice: Candidate | None
    """The least-h_g candidate serving every cable, or None."""
    compromise: Candidate | None
    """Without a choice: most cables served, then least h_g."""
    window_radius_mm: np.ndarray = field(repr=False)
    """Per cable: least R_i of a robust window (closed form), mm."""
    approach_radius_mm: np.ndarray = field(repr=False)
    """Per cable: largest R_i of the approach clearance (closed form), mm."""

    @property
    def best(self) -> Candidate | None:
        return self.choice if self.choice is not None else self.compromise

    def why_none(self) -> list[str]:
        """Without a choice: the constraints that exclude one another, per cable, in words."""
        if self.choice is not None:
            return []
        lines = []
        k_win = int(np.argmax(self.window_radius_mm))
        k_app = int(np.argmin(self.approach_radius_mm))
        win, app = float(self.window_radius_mm[k_win]), float(self.approach_radius_mm[k_app])
        if win > app:
            lines.append(
                f"no nail fits: {self.cables[k_win].name} needs R_i >= {win:.2f} mm for a robust window of "
                f"+-{self.settings.stroke_steps:g} steps, but {self.cables[k_app].name} allows R_i <= {app:.2f} mm "
                f"for the approach clearance ({self.gripper.display_name}: usable stroke {self.max_stroke_mm:g} mm)"
            )
        else:
            lines.append(
                "no nail fits: the geometric limits overlap, but no nail in that range passes the strength check"
            )
        return lines

    def design(self, name: str, candidate: Candidate | None = None, description: str = "") -> NailDesign:
        """The validated :class:`NailDesign` of ``candidate`` (default: :attr:`best`)."""
        return design_from_dict(name, self.toml_table(candidate, description))

    def toml_table(self, candidate: Candidate | None = None, description: str = "") -> dict:
        """The design TOML table of ``candidate`` (default: :attr:`best`)."""
        pick = candidate if candidate is not None else self.best
        if pick is None:
            raise DesignError("cables", [c.name for c in self.cables], "no nail candidate to write")
        table = design_table(self.template, pick.inner_radius_mm, pick.outer_radius_mm, pick.tip_thickness_mm)
        return {"description": description, **table} if description else table

    def as_dict(self) -> dict:
        best = self.best
        return {
            "gripper": self.gripper.name,
            "cables": [c.name for c in self.cables],
            "settings": {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.settings.__dict__.items()},
            "max_stroke_mm": self.max_stroke_mm,
            "stroke_step_mm": self.step_mm,
            "found": self.choice is not None,
            "recommendation": best.as_dict() if best is not None else None,
            "problems": self.why_none()
            + (best.problems(self.settings) if best is not None and self.choice is None else []),
            "radius_limits_mm": {
                c.name: [float(w), float(a)]
                for c, w, a in zip(self.cables, self.window_radius_mm, self.approach_radius_mm)
            },
        }


def recommend(gripper: GripperProfile, cables, settings: RecommendSettings = RecommendSettings(),
              material: str | None = None) -> Recommendation:
    """Search R_i for the smallest nail serving every cable of ``cables`` on ``gripper`` (module docstring)."""
    cables = tuple(cables)
    if not cables:
        raise DesignError("cables", [], "needs at least one cable")
    if gripper.stroke_resolution_mm is None:
        raise DesignError("gripper.stroke_resolution_mm", None,
                          f"{gripper.name}: the gripper profile needs position_counts or stroke_resolution_mm")
    step = gripper.stroke_resolution_mm
    template = template_table(gripper, cables, settings, material)
    largest = max(c.diameter_mm for c in cables)
    base = _base_design(template, largest)
    max_stroke = base.max_stroke_mm
    case = StrengthCase(
        width_mm=base.width_mm,
        weight_n=heaviest_weight_n(cables, settings),
        force_max_n=gripper.force_max_n, yield_strength_mpa=base.material.yield_strength_mpa, nozzle_mm=base.nozzle_mm,
        overhang_angle_deg=PrintLimits().overhang_angle_deg,
    )
    rs = settings.inner_radius_step_mm
    first = (math.floor(largest / 2 / rs) + 1) * rs
    radii = [float(r) for r in inclusive_range(first, max(first, 0.5 * max_stroke - rs), rs) if 2 * r < max_stroke]
    candidates = []
    for r_i in radii:
        tip, r_o, sf, strong = strongest_enough(r_i, case, settings)
        candidates.append(Candidate(r_i, tip, r_o, sf, strong, cable_fits(r_i, cables, step, max_stroke, settings)))
    meeting = [c for c in candidates if c.meets_all]
    choice = min(meeting, key=lambda c: c.nail_height_mm) if meeting else None
    compromise = None
    if choice is None and candidates:
        compromise = min(candidates, key=lambda c: (-c.served, c.nail_height_mm))
    window, approach = radius_limits_mm([c.diameter_mm for c in cables], step, max_stroke, settings)
    return Recommendation(gripper, cables, settings, template, max_stroke, step, tuple(candidates), choice, compromise,
                          window, approach)


def heaviest_weight_n(cables, settings: RecommendSettings) -> float:
    """Weight of the heaviest cable over the lifted length, N: the strength check's load."""
    return max(
        cable_weight_n(linear_density_g_per_m=c.linear_density_g_per_m, lifted_length_mm=settings.lifted_length_mm)
        for c in cables
    )


def _base_design(template: dict, largest_mm: float) -> NailDesign:
    """Any valid design of the template (its width, mount, nozzle, material and usable stroke)."""
    r_i = 0.5 * largest_mm + 1.0
    return design_from_dict("template", design_table(template, r_i, r_i + 10.0, 2.0))
