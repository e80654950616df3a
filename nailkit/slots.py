"""The slot catalogue (``sim/slots.toml``): channel clips standing on the table, in mm.

Two kinds, one data type: ``open`` (a U channel that holds a cable by its weight alone) and
``clip`` (the same channel with two sprung lips that the cable pushes apart when pressed down
and that close above it once it is seated below the lip line). Read by the simulator (its
builder in :mod:`nailkit.sim.slots`), perception, the planner and the benchmark.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from nailkit.catalogue import build_entries, lookup, shipped_dir, table_catalogue
from nailkit.checks import require_positive
from nailkit.errors import DesignError

FIT_CLEARANCE_MM = 2.0
"""A cable of diameter D fits a slot whose inner width is at least D + this, mm."""
RETAIN_OVERLAP_MM = 3.0
"""A clip retains a cable of diameter D when D is at least its lips' rest gap + this, mm."""
SLOT_KINDS = ("open", "clip")
"""``open``: a U channel; ``clip``: a U channel with sprung retaining lips."""
LIP_FIELDS = ("lip_protrusion_mm", "lip_height_mm", "lip_length_mm", "lip_entry_deg",
              "lip_stiffness_n_per_m", "lip_preload_mm", "lip_damping_n_s_per_m")
"""Catalogue fields of the lips, given for a ``clip`` and only for a clip."""


@dataclass(frozen=True)
class Lips:
    """The two sprung lips of a ``clip`` (one per wall, mirror images), mm / N / s.

    Each lip is a block on a slider across the channel, sprung inward against a stop. At rest
    its inner edge (the lip line) stands ``protrusion_mm`` inside the wall at ``height_mm``
    above the table; above that edge its entry face rises to the wall at ``entry_deg`` from the
    horizontal (the lead-in the cable pushes the lips apart on), below it the retaining face
    falls back to the wall at 90 - ``entry_deg`` (the face a seated cable pulled up meets).
    """

    protrusion_mm: float
    """How far each lip reaches into the channel at rest, mm (rest gap: inner width - 2 x this)."""
    height_mm: float
    """Height of the lips' inner edge (the lip line) above the table, mm."""
    length_mm: float
    """Length of each lip along the channel axis, mm (centred on the clip)."""
    entry_deg: float
    """Angle of the entry face from the horizontal, deg (the retaining face: 90 - this)."""
    stiffness_n_per_m: float
    """Spring stiffness of each lip at its tip, across the channel, N/m."""
    preload_mm: float
    """Spring compression at rest (held by the stop), mm: the rest force is stiffness x preload."""
    damping_n_s_per_m: float
    """Viscous damping of each lip's slider, N s/m."""

    @property
    def rest_force_n(self) -> float:
        """Spring force of one lip at rest (against its stop), N."""
        return self.stiffness_n_per_m * self.preload_mm * 1e-3

    @property
    def open_force_n(self) -> float:
        """Spring force of one lip pushed flush with its wall, N."""
        return self.stiffness_n_per_m * (self.preload_mm + self.protrusion_mm) * 1e-3

    @property
    def entry_rise_mm(self) -> float:
        """Height of the entry face above the lip line, mm."""
        return self.protrusion_mm * math.tan(math.radians(self.entry_deg))


@dataclass(frozen=True)
class SlotType:
    """One catalogue slot: a U channel clip, open or with retaining lips."""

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
    kind: str = "open"
    """One of :data:`SLOT_KINDS`."""
    lips: Lips | None = None
    """The retaining lips of a ``clip``; None for an ``open`` channel."""

    @property
    def outer_width_mm(self) -> float:
        """Width across the channel including both walls, mm."""
        return self.inner_width_mm + 2 * self.wall_thickness_mm

    @property
    def rest_gap_mm(self) -> float:
        """Clear width at the channel's narrowest point at rest, mm (between the lips of a clip)."""
        return self.inner_width_mm - (2 * self.lips.protrusion_mm if self.lips else 0.0)

    def fits(self, cable_diameter_mm: float) -> bool:
        """True if a cable of this diameter fits the channel with :data:`FIT_CLEARANCE_MM`
        and, for a clip, is wide enough for the lips to retain it (:data:`RETAIN_OVERLAP_MM`)."""
        return self.fit_problem(cable_diameter_mm) is None

    def fit_problem(self, cable_diameter_mm: float) -> str | None:
        """Why a cable of this diameter does not fit (a sentence), or None if it fits."""
        if self.inner_width_mm < cable_diameter_mm + FIT_CLEARANCE_MM:
            return (f"inner width {self.inner_width_mm:g} mm is too narrow for a {cable_diameter_mm:g} mm cable "
                    f"(needs {FIT_CLEARANCE_MM:g} mm of clearance)")
        if self.lips is not None and cable_diameter_mm < self.rest_gap_mm + RETAIN_OVERLAP_MM:
            return (f"the lips' rest gap {self.rest_gap_mm:g} mm does not retain a {cable_diameter_mm:g} mm cable "
                    f"(needs a cable of >= {self.rest_gap_mm + RETAIN_OVERLAP_MM:g} mm)")
        return None

    def validate(self) -> "SlotType":
        for attr in ("inner_width_mm", "wall_height_mm", "wall_thickness_mm", "base_thickness_mm", "length_mm"):
            require_positive(f"slot {self.name}.{attr}", getattr(self, attr))
        if self.base_thickness_mm >= self.wall_height_mm:
            raise DesignError(f"slot {self.name}.base_thickness_mm", self.base_thickness_mm,
                              f"must be below wall_height_mm = {self.wall_height_mm}")
        if self.length_mm < 1.4 * self.outer_width_mm:
            raise DesignError(f"slot {self.name}.length_mm", self.length_mm,
                              f"must be >= 1.4 x outer width = {1.4 * self.outer_width_mm:g} (channel axis = major axis)")
        if self.kind not in SLOT_KINDS:
            raise DesignError(f"slot {self.name}.kind", self.kind, f"must be one of {', '.join(SLOT_KINDS)}")
        if (self.kind == "clip") != (self.lips is not None):
            raise DesignError(f"slot {self.name}.kind", self.kind, "a clip needs lips and an open slot has none")
        if self.lips is not None:
            self._validate_lips(self.lips)
        return self

    def _validate_lips(self, lips: Lips) -> None:
        where = f"slot {self.name}"
        for attr in ("protrusion_mm", "height_mm", "length_mm", "stiffness_n_per_m", "preload_mm",
                     "damping_n_s_per_m"):
            require_positive(f"{where}.lip_{attr}", getattr(lips, attr))
        if not 30.0 <= lips.entry_deg <= 75.0:
            raise DesignError(f"{where}.lip_entry_deg", lips.entry_deg, "must lie in 30..75 deg")
        if lips.protrusion_mm > min(self.wall_thickness_mm, self.inner_width_mm / 2 - 0.5):
            raise DesignError(f"{where}.lip_protrusion_mm", lips.protrusion_mm,
                              "must be <= the wall thickness and leave a rest gap of >= 1 mm")
        if lips.length_mm > self.length_mm:
            raise DesignError(f"{where}.lip_length_mm", lips.length_mm, f"must be <= length_mm = {self.length_mm:g}")
        retain_face_drop = lips.protrusion_mm / math.tan(math.radians(lips.entry_deg))
        if lips.height_mm - retain_face_drop <= self.base_thickness_mm:
            raise DesignError(f"{where}.lip_height_mm", lips.height_mm,
                              f"must leave the lips' retaining face ({retain_face_drop:.1f} mm deep) above the base")
        if lips.height_mm + lips.entry_rise_mm > self.wall_height_mm:
            raise DesignError(f"{where}.lip_height_mm", lips.height_mm,
                              f"puts the lips' entry face ({lips.entry_rise_mm:.1f} mm tall) above the wall tops "
                              f"({self.wall_height_mm:g} mm)")


def slot_catalogue(path: str | Path | None = None) -> dict[str, SlotType]:
    """All slots of a catalogue file (default: the shipped ``sim/slots.toml``), by name."""
    path = Path(path) if path is not None else shipped_dir("sim") / "slots.toml"
    return build_entries("slot", path, table_catalogue("slot", path), _slot_from_row)


def _slot_from_row(name: str, row: dict) -> SlotType:
    kind = row.get("kind", "open")
    given = [f for f in LIP_FIELDS if f in row]
    if kind == "open" and given:
        raise DesignError(f"slot {name}.{given[0]}", row[given[0]], 'is for kind = "clip" only (this slot is "open")')
    lips = None
    if kind == "clip":
        missing = [f for f in LIP_FIELDS if f not in row]
        if missing:
            raise DesignError(f"slot {name}.{missing[0]}", None, 'is needed by kind = "clip"')
        lips = Lips(**{f.removeprefix("lip_"): float(row[f]) for f in LIP_FIELDS})
    return SlotType(
        name=name,
        inner_width_mm=float(row["inner_width_mm"]),
        wall_height_mm=float(row["wall_height_mm"]),
        wall_thickness_mm=float(row["wall_thickness_mm"]),
        base_thickness_mm=float(row["base_thickness_mm"]),
        length_mm=float(row["length_mm"]),
        rgba=tuple(float(c) for c in row.get("rgba", (0.93, 0.91, 0.86, 1.0))),
        kind=kind if isinstance(kind, str) else repr(kind),
        lips=lips,
    ).validate()


def load_slot(name: str, path: str | Path | None = None) -> SlotType:
    """One slot type by name (unknown names list the known ones)."""
    return lookup("slot", slot_catalogue(path), name)
