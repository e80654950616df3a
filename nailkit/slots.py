"""The slot catalogue (``sim/slots.toml``): U-shaped channel clips, in mm.

Read by the simulator (its builders in :mod:`nailkit.sim.slots`), the planner and the benchmark.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from nailkit.catalogue import build_entries, lookup, shipped_dir, table_catalogue
from nailkit.checks import require_positive
from nailkit.errors import DesignError

FIT_CLEARANCE_MM = 2.0
"""A cable of diameter D fits a slot whose inner width is at least D + this, mm."""


@dataclass(frozen=True)
class SlotType:
    """One catalogue slot (U-shaped channel clip)."""

    name: str
    """Catalogue name, e.g. "clip-8mm"."""
    inner_width_mm: float
    """Clear channel width between the walls, mm."""
    wall_height_mm: float
    """Height of the wall tops above the table (slot height h_s), mm."""
    wall_thickness_mm: float
    """Thickness of each side wall, mm."""
    base_thickness_mm: float
    """Thickness of the base plate under the channel, mm."""
    length_mm: float
    """Length along the channel axis, mm."""
    rgba: tuple[float, float, float, float]
    """Render colour."""

    @property
    def outer_width_mm(self) -> float:
        """Width across the channel including both walls, mm."""
        return self.inner_width_mm + 2 * self.wall_thickness_mm

    def fits(self, cable_diameter_mm: float) -> bool:
        """True if a cable of this diameter fits the channel with :data:`FIT_CLEARANCE_MM`."""
        return self.inner_width_mm >= cable_diameter_mm + FIT_CLEARANCE_MM

    def validate(self) -> "SlotType":
        for attr in ("inner_width_mm", "wall_height_mm", "wall_thickness_mm", "base_thickness_mm", "length_mm"):
            require_positive(f"slot {self.name}.{attr}", getattr(self, attr))
        if self.base_thickness_mm >= self.wall_height_mm:
            raise DesignError(f"slot {self.name}.base_thickness_mm", self.base_thickness_mm,
                              f"must be below wall_height_mm = {self.wall_height_mm}")
        if self.length_mm < 1.4 * self.outer_width_mm:
            raise DesignError(f"slot {self.name}.length_mm", self.length_mm,
                              f"must be >= 1.4 x outer width = {1.4 * self.outer_width_mm:g} (channel axis = major axis)")
        return self


def slot_catalogue(path: str | Path | None = None) -> dict[str, SlotType]:
    """All slots of a catalogue file (default: the shipped ``sim/slots.toml``), by name."""
    path = Path(path) if path is not None else shipped_dir("sim") / "slots.toml"
    return build_entries("slot", path, table_catalogue("slot", path), _slot_from_row)


def _slot_from_row(name: str, row: dict) -> SlotType:
    return SlotType(
        name=name,
        inner_width_mm=float(row["inner_width_mm"]),
        wall_height_mm=float(row["wall_height_mm"]),
        wall_thickness_mm=float(row["wall_thickness_mm"]),
        base_thickness_mm=float(row["base_thickness_mm"]),
        length_mm=float(row["length_mm"]),
        rgba=tuple(float(c) for c in row.get("rgba", (0.93, 0.91, 0.86, 1.0))),
    ).validate()


def load_slot(name: str, path: str | Path | None = None) -> SlotType:
    """One slot type by name (unknown names list the known ones)."""
    return lookup("slot", slot_catalogue(path), name)
