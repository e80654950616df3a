"""Tight grasp mode (stroke d < D_c): the squeeze force of a cable pressed between the jaws.

Model: plane-strain Hertz line contact of a solid elastic cylinder of radius R = D_c / 2
pressed between two rigid flat plates, the jaw faces (the classical estimate, cf. Johnson,
*Contact Mechanics*, 1985, ch. 5; handbooks such as Roark's give the same form with a slightly
different constant in place of -1). With
line load P (N/mm), plane-strain modulus E* = E / (1 - nu^2) and contact half-width
a = sqrt(4 P R / (pi E*)), the decrease of the diameter is

    delta = (2 P / (pi E*)) (2 ln(4 R / a) - 1),        delta = D_c - d  (mm).

Eliminating a gives the closed-form inverse (W_-1: lower branch of the Lambert W function)

    y = -W_-1(-e delta / (8 R)),      P = (4 pi E* R / e) exp(-y),

valid on the stiffening branch a < 4R/e, i.e. delta <= 8 R / e^2 (about 0.54 D_c). The
squeeze force per side is F = P L_g over the gripped length L_g, capped by the gripper's force
limit: a gripper cannot squeeze harder than ``force_max_n``, it stalls at a larger stroke.

Assumptions (state them when you quote a number): the cable is a homogeneous solid cylinder
with the catalogue's effective Young's modulus (for real cables a bending-derived figure, so
the radial stiffness is an estimate within a factor of a few); the nails and mount are rigid
next to the cable (PETG ~2 GPa against a cable <= 60 MPa); linear elasticity (strains of a few
tens of percent are beyond it); beyond delta = 8R/e^2 the model has no finite answer and the
force is taken as the gripper's limit (flagged as capped). Units: mm, N, MPa (= N/mm^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nailkit.checks import require_positive_array
from nailkit.errors import DesignError

MAX_RELATIVE_COMPRESSION = 4.0 / math.e**2
"""Largest delta / D_c the Hertz cylinder model reaches (8R/e^2 over 2R), about 0.54."""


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
        half_width = np.sqrt(4.0 * p * radius / (math.pi * e_star))
        delta = 2.0 * p / (math.pi * e_star) * (2.0 * np.log(4.0 * radius / half_width) - 1.0)
    return np.where(p == 0, 0.0, delta)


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

    def __post_init__(self) -> None:
        for name in ("youngs_modulus_mpa", "gripped_length_mm", "force_max_n"):
            require_positive_array(name, getattr(self, name))
        if not (isinstance(self.poisson, (int, float)) and 0 <= self.poisson < 0.5):
            raise DesignError("poisson", self.poisson, "must lie in [0, 0.5)")

    @classmethod
    def for_cable(cls, cable, gripped_length_mm: float, force_max_n: float) -> "TightModel":
        """From a :class:`nailkit.cables.CableType` (or anything with its two fields)."""
        return cls(cable.youngs_modulus_mpa, cable.poisson, gripped_length_mm, force_max_n)

    def squeeze_force_n(self, stroke_mm, cable_diameter_mm) -> tuple[np.ndarray, np.ndarray]:
        """(force per side N, capped flag) at jaw separation d for compression D_c - d.

        The force is the Hertz estimate times L_g, limited to ``force_max_n``; ``capped`` marks
        where the limit (or the end of the model's range) decided it. Zero compression (d = D_c)
        gives 0; d > D_c is not a tight grasp and gives NaN.
        """
        d, d_c = np.broadcast_arrays(np.asarray(stroke_mm, dtype=float), np.asarray(cable_diameter_mm, dtype=float))
        delta = d_c - d
        load = line_load_n_per_mm(np.where(delta >= 0, delta, np.nan), d_c, self.youngs_modulus_mpa, self.poisson)
        force = load * self.gripped_length_mm
        capped = (delta >= 0) & ~(force <= self.force_max_n)
        return np.where(capped, self.force_max_n, force), capped
