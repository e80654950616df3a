"""Tight grasp mode (stroke d < D_c): the squeeze force of a cable pressed between the jaws.

Every figure here is an **estimate**: one model per cable construction (``construction`` in
the cable catalogue), with compression delta = D_c - d (mm), line load P (N/mm) along the
gripped length L_g, squeeze force per side F = P L_g capped by the gripper's force limit (a
gripper cannot squeeze harder than ``force_max_n``: it stalls at a larger stroke).

* ``solid`` (jacketed conductors): plane-strain Hertz line contact of a homogeneous elastic
  cylinder of radius R = D_c / 2 between two rigid flat plates (Johnson, *Contact Mechanics*,
  1985, ch. 5; Roark gives the same form with a slightly different constant in place of -1).
  With E* = E / (1 - nu^2) and contact half-width a = sqrt(4 P R / (pi E*)),

      delta = (2 P / (pi E*)) (2 ln(4 R / a) - 1),
      inverse: y = -W_-1(-e delta / (8 R)),  P = (4 pi E* R / e) exp(-y)   (W_-1: Lambert W).

  Hertz needs a contact small next to the radius: valid while a <= 0.3 R (about 10 %
  compression, :data:`HERTZ_MAX_HALF_WIDTH`); beyond it the figure is flagged, and beyond
  delta = 8 R / e^2 (0.54 D_c) the formula has no answer and the force is the gripper's limit.
* ``hollow`` (a hose of bore D_i): thin-ring bending of the wall. A ring of mean radius
  R_m = (D_c + D_i) / 4 pinched by two opposite line loads P shortens its loaded diameter by
  delta = 0.1488 P R_m^3 / (E_w I) (Roark's *Formulas for Stress and Strain*, thin ring under
  diametral compression), I = t^3 / 12 per unit length for the wall t = (D_c - D_i) / 2. The
  catalogue's modulus is a solid-section bending figure (E pi D_c^4 / 64 = the measured EI), so
  the wall's own modulus is E_w = E D_c^4 / (D_c^4 - D_i^4). Linear ring theory holds for small
  deflections: valid while delta <= 10 % of the mean diameter 2 R_m; once delta reaches the bore
  the walls meet and the force is the gripper's limit.
* ``braided`` (a rope, fibre packing fraction phi_0): a stated empirical estimate. A braid has
  no hoop continuity, so its fibres are taken as independent springs, an elastic (Winkler)
  foundation of depth R per side with the catalogue's effective modulus E as transverse
  modulus (Johnson 1985, sec. 4.3): each plate sinks delta/2 into its half over |x| <= sqrt(R delta),

      P = (2/3) E delta^(3/2) / sqrt(R).

  It holds until the braid is packed solid: the cross-section shrinks as D_c (D_c - delta), so
  phi = phi_0 D_c / (D_c - delta) reaches the close packing of parallel fibres pi / (2 sqrt 3)
  at delta_max = D_c (1 - phi_0 / 0.907); beyond it the force is the gripper's limit.

Common assumptions (state them when you quote a number): the catalogue's moduli are
bending-derived figures, so a radial stiffness is good to a factor of a few; the nails and
mount are rigid next to the cable (PETG ~2 GPa); linear elasticity. Units: mm, N, MPa (= N/mm^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nailkit.cables import CONSTRUCTIONS, DEFAULT_CONSTRUCTION
from nailkit.checks import require_poisson, require_positive_array
from nailkit.errors import DesignError

MAX_RELATIVE_COMPRESSION = 4.0 / math.e**2
"""Largest delta / D_c the Hertz cylinder model reaches (8R/e^2 over 2R), about 0.54."""
HERTZ_MAX_HALF_WIDTH = 0.3
"""Hertz validity: contact half-width a at most this fraction of the cable radius."""
RING_MAX_RELATIVE_DEFLECTION = 0.1
"""Thin-ring validity: delta at most this fraction of the mean diameter."""
RING_COEFFICIENT = 0.1488
"""Roark: loaded-diameter change of a thin ring under two opposite line loads, delta E I / (P R^3)."""
CLOSE_PACKING = math.pi / (2.0 * math.sqrt(3.0))
"""Largest packing fraction of parallel round fibres (hexagonal), about 0.907."""
MODEL_NAMES = {
    "solid": "Hertz line contact of a solid cylinder",
    "hollow": "thin-ring bending of the hose wall (Roark)",
    "braided": "elastic-foundation estimate of a braided rope",
}
"""Short name of the squeeze model of each construction."""


def line_load_n_per_mm(compression_mm, cable_diameter_mm, youngs_modulus_mpa, poisson) -> np.ndarray:
    """Line load P (N/mm) that shortens a cylinder's diameter by ``compression_mm``.

    Vectorised; 0 at zero compression, NaN for negative compression or beyond the model's range
    (compression > 0.54 D_c).
    """
    from scipy.special import lambertw  # lazy: keeps ``nailkit --help`` fast

    delta, d_c, e_mod, nu = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (compression_mm, cable_diameter_mm, youngs_modulus_mpa, poisson))
    )
    radius = d_c / 2
    e_star = e_mod / (1.0 - nu**2)
    z = -math.e * delta / (8.0 * radius)
    in_range = (delta > 0) & (z >= -1.0 / math.e)
    y = np.full(delta.shape, np.nan)
    y[in_range] = -lambertw(z[in_range], k=-1).real
    load = 4.0 * math.pi * e_star * radius / math.e * np.exp(-y)
    return np.where(delta == 0, 0.0, load)


def compression_mm(line_load, cable_diameter_mm, youngs_modulus_mpa, poisson) -> np.ndarray:
    """Forward model: diameter decrease (mm) of the cylinder under line load P (N/mm)."""
    p, d_c, e_mod, nu = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (line_load, cable_diameter_mm, youngs_modulus_mpa, poisson))
    )
    radius = d_c / 2
    e_star = e_mod / (1.0 - nu**2)
    with np.errstate(divide="ignore", invalid="ignore"):
        half_width = hertz_half_width_mm(p, d_c, e_mod, nu)
        delta = 2.0 * p / (math.pi * e_star) * (2.0 * np.log(4.0 * radius / half_width) - 1.0)
    return np.where(p == 0, 0.0, delta)


def hertz_half_width_mm(line_load, cable_diameter_mm, youngs_modulus_mpa, poisson) -> np.ndarray:
    """Hertz contact half-width a = sqrt(4 P R / (pi E*)), mm."""
    p, d_c, e_mod, nu = (
        np.asarray(v, dtype=float) for v in (line_load, cable_diameter_mm, youngs_modulus_mpa, poisson)
    )
    return np.sqrt(4.0 * p * (d_c / 2) * (1.0 - nu**2) / (math.pi * e_mod))


def ring_line_load_n_per_mm(compression_mm, cable_diameter_mm, bore_mm, youngs_modulus_mpa) -> np.ndarray:
    """Hollow cable: line load P (N/mm) that shortens the loaded diameter by ``compression_mm`` (linear ring)."""
    delta, d_o, d_i, e_mod = (
        np.asarray(v, dtype=float) for v in (compression_mm, cable_diameter_mm, bore_mm, youngs_modulus_mpa)
    )
    wall = (d_o - d_i) / 2
    mean_radius = (d_o + d_i) / 4
    wall_modulus = e_mod * d_o**4 / (d_o**4 - d_i**4)
    return delta * wall_modulus * (wall**3 / 12.0) / (RING_COEFFICIENT * mean_radius**3)


def foundation_line_load_n_per_mm(compression_mm, cable_diameter_mm, youngs_modulus_mpa) -> np.ndarray:
    """Braided cable: elastic-foundation line load P = (2/3) E delta^1.5 / sqrt(R), N/mm."""
    delta, d_c, e_mod = (np.asarray(v, dtype=float) for v in (compression_mm, cable_diameter_mm, youngs_modulus_mpa))
    with np.errstate(invalid="ignore"):
        return (2.0 / 3.0) * e_mod * delta**1.5 / np.sqrt(d_c / 2)


@dataclass(frozen=True)
class Squeeze:
    """The squeeze-force estimate at a set of tight strokes (arrays in the broadcast shape)."""

    force_n: np.ndarray
    """Squeeze force per side, N (the model's estimate, or the gripper's limit where capped)."""
    capped: np.ndarray
    """True where the gripper's force limit, or the end of the model's range, decided the force."""
    within_validity: np.ndarray
    """True where the compression lies inside the model's stated validity range."""


@dataclass(frozen=True)
class TightModel:
    """Cable and gripper figures the tight-mode squeeze force needs."""

    youngs_modulus_mpa: float
    """Cable Young's modulus E, MPa (the cable catalogue's effective modulus)."""
    poisson: float
    """Cable Poisson's ratio nu, in [0, 0.5)."""
    gripped_length_mm: float
    """Cable length L_g squeezed between the jaws, mm (a nail set's span 3*width + 2*clearance)."""
    force_max_n: float
    """The gripper's largest grip force, N: the squeeze force never exceeds it."""
    construction: str = DEFAULT_CONSTRUCTION
    """Cable construction, one of :data:`nailkit.cables.CONSTRUCTIONS`: picks the squeeze model."""
    bore_mm: float | None = None
    """Inner diameter of a hollow cable, mm."""
    packing_fraction: float | None = None
    """Fibre packing fraction of a braided cable."""

    def __post_init__(self) -> None:
        for name in ("youngs_modulus_mpa", "gripped_length_mm", "force_max_n"):
            require_positive_array(name, getattr(self, name))
        require_poisson("poisson", self.poisson)
        if self.construction not in CONSTRUCTIONS:
            raise DesignError("construction", self.construction, f"must be one of {CONSTRUCTIONS}")
        if self.construction == "hollow":
            require_positive_array("bore_mm", self.bore_mm if self.bore_mm is not None else math.nan)
        if self.construction == "braided" and not (
            self.packing_fraction is not None and 0 < self.packing_fraction < CLOSE_PACKING
        ):
            raise DesignError("packing_fraction", self.packing_fraction, f"must lie in (0, {CLOSE_PACKING:.3f})")

    @classmethod
    def for_cable(cls, cable, gripped_length_mm: float, force_max_n: float) -> "TightModel":
        """From a :class:`nailkit.cables.CableType`: its modulus, Poisson's ratio and construction."""
        return cls(cable.youngs_modulus_mpa, cable.poisson, gripped_length_mm, force_max_n,
                   cable.construction, cable.bore_mm, cable.packing_fraction)

    @property
    def model_name(self) -> str:
        """Short name of the squeeze model (:data:`MODEL_NAMES`)."""
        return MODEL_NAMES[self.construction]

    def squeeze(self, stroke_mm, cable_diameter_mm) -> Squeeze:
        """The squeeze estimate at jaw separation d for compression D_c - d.

        Zero compression (d = D_c) gives 0; d > D_c is not a tight grasp and gives NaN.
        """
        d, d_c = np.broadcast_arrays(np.asarray(stroke_mm, dtype=float), np.asarray(cable_diameter_mm, dtype=float))
        delta = np.where(d_c - d >= 0, d_c - d, np.nan)
        load, in_range, valid = self._line_load(delta, d_c)
        force = load * self.gripped_length_mm
        tight = delta >= 0
        capped = tight & (~in_range | ~(force <= self.force_max_n))
        force = np.where(capped, self.force_max_n, force)
        return Squeeze(force_n=force, capped=capped, within_validity=tight & in_range & valid & ~capped)

    def _line_load(self, delta: np.ndarray, d_c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(P N/mm, inside the model's range, inside its validity) for compression delta."""
        e_mod = self.youngs_modulus_mpa
        with np.errstate(invalid="ignore"):
            if self.construction == "hollow":
                bore = self.bore_mm
                load = ring_line_load_n_per_mm(delta, d_c, bore, e_mod)
                return load, delta < bore, delta <= RING_MAX_RELATIVE_DEFLECTION * (d_c + bore) / 2
            if self.construction == "braided":
                limit = d_c * (1.0 - self.packing_fraction / CLOSE_PACKING)
                return foundation_line_load_n_per_mm(delta, d_c, e_mod), delta <= limit, delta <= limit
            load = line_load_n_per_mm(delta, d_c, e_mod, self.poisson)
            half_width = hertz_half_width_mm(load, d_c, e_mod, self.poisson)
            return load, np.isfinite(load), half_width <= HERTZ_MAX_HALF_WIDTH * d_c / 2

    def compression_for_force_mm(self, force_n, cable_diameter_mm) -> np.ndarray:
        """The inverse of :meth:`squeeze`: the compression D_c - d (mm) at which the model squeezes ``force_n``.

        Clipped to the end of the model's range (Hertz: 0.54 D_c; hollow: the bore; braided:
        the packed-solid compression), where the gripper's limit takes over.
        """
        load, d_c = np.broadcast_arrays(np.asarray(force_n, dtype=float) / self.gripped_length_mm,
                                        np.asarray(cable_diameter_mm, dtype=float))
        e_mod = self.youngs_modulus_mpa
        if self.construction == "hollow":
            per_mm = ring_line_load_n_per_mm(1.0, d_c, self.bore_mm, e_mod)
            return np.minimum(load / per_mm, self.bore_mm)
        if self.construction == "braided":
            delta = (1.5 * load * np.sqrt(d_c / 2) / e_mod) ** (2.0 / 3.0)
            return np.minimum(delta, d_c * (1.0 - self.packing_fraction / CLOSE_PACKING))
        return np.minimum(compression_mm(load, d_c, e_mod, self.poisson), MAX_RELATIVE_COMPRESSION * d_c)

    def squeeze_force_n(self, stroke_mm, cable_diameter_mm) -> tuple[np.ndarray, np.ndarray]:
        """(force per side N, capped flag) of :meth:`squeeze`."""
        result = self.squeeze(stroke_mm, cable_diameter_mm)
        return result.force_n, result.capped
