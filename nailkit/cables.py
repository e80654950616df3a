"""The cable catalogue (``sim/cables.toml``): diameter, linear density, stiffness, colour.

Values are documented estimates in the TOML; users copy and edit it. Units: mm, g/m, MPa.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from nailkit.catalogue import build_entries, lookup, shipped_dir, shipped_once, table_catalogue
from nailkit.checks import Validated, require_poisson, require_positive
from nailkit.errors import DesignError
from nailkit.units import mm_to_m, mpa_to_pa

RIGIDITY_CLASSES = ("low", "medium", "high")
CONSTRUCTIONS = ("solid", "hollow", "braided")
"""How a cable resists squeezing (:mod:`nailkit.model.tight` has one squeeze model per construction)."""
DEFAULT_CONSTRUCTION = "solid"
PAPER_KEYS = ("paper_success", "paper_trials", "paper_failures_a", "paper_failures_b")
"""Catalogue fields of the paper's real-robot result (Table I), all or none per cable."""


@dataclass(frozen=True)
class PaperResult:
    """The paper's real-robot routing result for one cable (CaRoBio, Table I)."""

    success: int
    """Successful trials."""
    trials: int
    """Trials run."""
    failures_a: int
    """Failures A: the cable got folded."""
    failures_b: int
    """Failures B: the cable was not aligned with a slot."""

    def validate(self, cable: str) -> "PaperResult":
        for attr in ("success", "trials", "failures_a", "failures_b"):
            value = getattr(self, attr)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= 0):
                raise DesignError(f"cable {cable}.paper_{attr}", value, "must be an integer >= 0")
        if self.success + self.failures_a + self.failures_b > self.trials:
            raise DesignError(f"cable {cable}.paper_trials", self.trials,
                              "must be at least paper_success + paper_failures_a + paper_failures_b")
        return self


@dataclass(frozen=True)
class CableType(Validated):
    """One catalogue cable."""

    name: str
    """Catalogue name, e.g. "usb-4mm"."""
    category: str
    """The paper's category, e.g. "USB cable"."""
    diameter_mm: float
    """Outer diameter D_c, mm."""
    linear_density_g_per_m: float
    """Mass per length rho_l, g/m."""
    youngs_modulus_mpa: float
    """Effective bending Young's modulus, MPa."""
    poisson: float
    """Poisson's ratio (sets the twist stiffness)."""
    rigidity: str
    """The paper's rigidity class: low, medium or high."""
    rgba: tuple[float, float, float, float]
    """Render colour."""
    paper: PaperResult | None = None
    """The paper's real-robot result for this cable, if it has one (reference only)."""
    construction: str = DEFAULT_CONSTRUCTION
    """One of :data:`CONSTRUCTIONS`: solid (jacketed conductors), hollow (a hose), braided (a rope)."""
    bore_mm: float | None = None
    """Inner diameter of a hollow cable, mm (required for "hollow", else unused)."""
    packing_fraction: float | None = None
    """Fibre volume fraction of a braided rope, in (0, 1) (required for "braided", else unused)."""

    @property
    def radius_mm(self) -> float:
        return self.diameter_mm / 2

    @property
    def bending_stiffness_nm2(self) -> float:
        """EI = E pi D^4 / 64, the solid section the effective modulus is defined on, N m^2."""
        return mpa_to_pa(self.youngs_modulus_mpa) * math.pi * mm_to_m(self.diameter_mm) ** 4 / 64

    def validate(self) -> "CableType":
        for attr in ("diameter_mm", "linear_density_g_per_m", "youngs_modulus_mpa"):
            require_positive(f"cable {self.name}.{attr}", getattr(self, attr))
        require_poisson(f"cable {self.name}.poisson", self.poisson)
        if self.rigidity not in RIGIDITY_CLASSES:
            raise DesignError(f"cable {self.name}.rigidity", self.rigidity, f"must be one of {RIGIDITY_CLASSES}")
        if self.paper is not None:
            self.paper.validate(self.name)
        if self.construction not in CONSTRUCTIONS:
            raise DesignError(f"cable {self.name}.construction", self.construction, f"must be one of {CONSTRUCTIONS}")
        if self.construction == "hollow" and not (self.bore_mm is not None and 0 < self.bore_mm < self.diameter_mm):
            raise DesignError(
                f"cable {self.name}.bore_mm", self.bore_mm,
                f"a hollow cable needs 0 < bore_mm < diameter_mm = {self.diameter_mm:g}",
            )
        if self.construction == "braided" and not (self.packing_fraction is not None and 0 < self.packing_fraction < 1):
            raise DesignError(
                f"cable {self.name}.packing_fraction", self.packing_fraction,
                "a braided cable needs a packing fraction in (0, 1)",
            )
        return self


@shipped_once
def cable_catalogue(path: str | Path | None = None) -> dict[str, CableType]:
    """All cables of a catalogue file (default: the shipped ``sim/cables.toml``), by name."""
    path = Path(path) if path is not None else shipped_dir("sim") / "cables.toml"
    return build_entries("cable", path, table_catalogue("cable", path), _cable_from_row)


def _cable_from_row(name: str, row: dict) -> CableType:
    return CableType(
        name=name,
        category=str(row.get("category", "")),
        diameter_mm=float(row["diameter_mm"]),
        linear_density_g_per_m=float(row["linear_density_g_per_m"]),
        youngs_modulus_mpa=float(row["youngs_modulus_mpa"]),
        poisson=float(row.get("poisson", 0.3)),
        rigidity=str(row.get("rigidity", "medium")),
        rgba=tuple(float(c) for c in row.get("rgba", (0.9, 0.3, 0.1, 1.0))),
        paper=_paper_from_row(name, row),
        **{key: (str(row[key]) if key == "construction" else float(row[key]))
           for key in ("construction", "bore_mm", "packing_fraction") if key in row},
    )


def _paper_from_row(name: str, row: dict) -> PaperResult | None:
    present = [k for k in PAPER_KEYS if k in row]
    if not present:
        return None
    if len(present) != len(PAPER_KEYS):
        missing = [k for k in PAPER_KEYS if k not in row]
        raise DesignError(f"cable {name}.{missing[0]}", None, f"is needed with {', '.join(present)} (all of "
                          f"{', '.join(PAPER_KEYS)} or none)")
    return PaperResult(*(row[k] for k in PAPER_KEYS))


def load_cable(name: str, path: str | Path | None = None) -> CableType:
    """One cable by name (unknown names list the known ones)."""
    return lookup("cable", cable_catalogue(path), name)
