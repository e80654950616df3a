"""The slot catalogue (``sim/slots.toml``): channel clips standing on the table, in mm.

Two kinds, one data type: ``open`` (a U channel that holds a cable by its weight alone) and
``clip`` (the same channel with two one-way hinged lips: a cable pressed down swings them
aside with a small force, a cable pulled up turns them against their stops). Read by the
simulator (its builder in :mod:`nailkit.sim.slots`), perception, the planner and the benchmark.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nailkit.catalogue import build_entries, lookup, shipped_dir, shipped_once, table_catalogue
from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError

FIT_CLEARANCE_MM = 2.0
"""A cable of diameter D fits a slot whose inner width is at least D + this, mm."""
RETAIN_OVERLAP_MM = 3.0
"""A clip retains a cable of diameter D when D is at least its lips' rest gap + this, mm."""
SLOT_KINDS = ("open", "clip")
"""``open``: a U channel; ``clip``: a U channel with one-way hinged retaining lips."""
DEFAULT_SERIES = "standard"
"""Series of a catalogue slot that names none."""
LIP_FIELDS = ("lip_hinge_mm", "lip_reach_mm", "lip_angle_deg", "lip_thickness_mm", "lip_span_mm",
              "lip_rest_force_n", "lip_stiffness_n_per_m", "lip_damping_n_s_per_m")
"""Catalogue fields of the lips, given for a ``clip`` and only for a clip."""
LIP_ANGLE_RANGE_DEG = (10.0, 45.0)
"""Allowed rest angle of a lip below the horizontal, deg: steep enough to funnel a cable pressed from above,
shallow enough that a cable pushed up from below turns the lip against its stop instead of opening it."""


@dataclass(frozen=True)
class Lips:
    """The two one-way lips (barbs) of a ``clip``, one per wall, mirror images, mm / N / s.

    Each lip is a thin flap on a hinge along the channel at ``hinge_mm`` above the table on its
    wall's inner face. At rest it points inward and down at ``angle_deg`` below the horizontal,
    held there by a weak torsion spring against the hinge's stop. A cable pressed from above
    swings the flaps down towards their walls with a small force and passes between their tips;
    a cable pushed up from below turns them against the stop, so the retention comes from the
    stop and the flaps' geometry, not from the spring. Spring figures are at the flap's tip.
    """

    hinge_mm: float
    """Height of the hinge above the table, mm (on the wall's inner face)."""
    reach_mm: float
    """Length of the flap from its hinge to its tip, mm."""
    angle_deg: float
    """Rest angle of the flap below the horizontal, deg (in :data:`LIP_ANGLE_RANGE_DEG`)."""
    thickness_mm: float
    """Thickness of the flap, mm."""
    span_mm: float
    """Length of each flap along the channel axis, mm (centred on the clip)."""
    rest_force_n: float
    """Spring force at the flap's tip at rest (against its stop), N."""
    stiffness_n_per_m: float
    """Spring stiffness at the flap's tip, N/m of tip travel."""
    damping_n_s_per_m: float
    """Viscous damping at the flap's tip, N s/m."""

    @property
    def protrusion_mm(self) -> float:
        """How far each flap's tip reaches into the channel at rest, mm."""
        return self.reach_mm * math.cos(math.radians(self.angle_deg))

    @property
    def height_mm(self) -> float:
        """The lip line: height of the flaps' lowest point at rest above the table, mm; a seated cable's
        top is below it."""
        a = math.radians(self.angle_deg)
        return self.hinge_mm - self.reach_mm * math.sin(a) - self.thickness_mm / 2 * math.cos(a)

    @property
    def open_force_n(self) -> float:
        """Spring force at the tip of a flap swung down flat against its wall, N."""
        travel_mm = self.reach_mm * math.radians(90.0 - self.angle_deg)
        return self.rest_force_n + self.stiffness_n_per_m * travel_mm * 1e-3


@dataclass(frozen=True)
class SlotType(Validated):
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
    series: str = DEFAULT_SERIES
    """The catalogue series a layout draws from (``LayoutRules.slot_series``): sizes of one family of fixtures."""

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
            return (f"the lips' rest gap {self.rest_gap_mm:.2f} mm does not retain a {cable_diameter_mm:g} mm cable "
                    f"(needs a cable of >= {self.rest_gap_mm + RETAIN_OVERLAP_MM:.2f} mm)")
        if self.lips is not None and self.base_thickness_mm + cable_diameter_mm >= self.lips.height_mm:
            return (f"the lip line at {self.lips.height_mm:.1f} mm is below the top of a seated "
                    f"{cable_diameter_mm:g} mm cable ({self.base_thickness_mm + cable_diameter_mm:g} mm)")
        return None

    def validate(self) -> "SlotType":
        for attr in ("inner_width_mm", "wall_height_mm", "wall_thickness_mm", "base_thickness_mm", "length_mm"):
            require_positive(f"slot {self.name}.{attr}", getattr(self, attr))
        if self.base_thickness_mm >= self.wall_height_mm:
            raise DesignError(f"slot {self.name}.base_thickness_mm", self.base_thickness_mm,
                              f"must be below wall_height_mm = {self.wall_height_mm}")
        if self.length_mm < 1.4 * self.outer_width_mm:
            raise DesignError(
                f"slot {self.name}.length_mm", self.length_mm,
                f"must be >= 1.4 x outer width = {1.4 * self.outer_width_mm:g} (channel axis = major axis)",
            )
        if self.kind not in SLOT_KINDS:
            raise DesignError(f"slot {self.name}.kind", self.kind, f"must be one of {', '.join(SLOT_KINDS)}")
        if not (isinstance(self.series, str) and self.series):
            raise DesignError(f"slot {self.name}.series", self.series, "must be a non-empty name")
        if (self.kind == "clip") != (self.lips is not None):
            raise DesignError(f"slot {self.name}.kind", self.kind, "a clip needs lips and an open slot has none")
        if self.lips is not None:
            self._validate_lips(self.lips)
        return self

    def _validate_lips(self, lips: Lips) -> None:
        where = f"slot {self.name}"
        for attr in ("hinge_mm", "reach_mm", "thickness_mm", "span_mm", "rest_force_n", "stiffness_n_per_m",
                     "damping_n_s_per_m"):
            require_positive(f"{where}.lip_{attr}", getattr(lips, attr))
        low, high = LIP_ANGLE_RANGE_DEG
        if not low <= lips.angle_deg <= high:
            raise DesignError(f"{where}.lip_angle_deg", lips.angle_deg, f"must lie in {low:g}..{high:g} deg")
        if lips.protrusion_mm > self.inner_width_mm / 2 - 0.25:
            raise DesignError(f"{where}.lip_reach_mm", lips.reach_mm, "must leave a rest gap of >= 0.5 mm")
        if lips.span_mm > self.length_mm:
            raise DesignError(f"{where}.lip_span_mm", lips.span_mm, f"must be <= length_mm = {self.length_mm:g}")
        if lips.hinge_mm + lips.thickness_mm / 2 > self.wall_height_mm:
            raise DesignError(f"{where}.lip_hinge_mm", lips.hinge_mm,
                              f"puts the lips above the wall tops ({self.wall_height_mm:g} mm)")
        if lips.hinge_mm - lips.reach_mm <= self.base_thickness_mm:
            raise DesignError(f"{where}.lip_hinge_mm", lips.hinge_mm,
                              f"leaves no room to swing a {lips.reach_mm:g} mm lip down above the base")


@shipped_once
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
        series=row.get("series", DEFAULT_SERIES),
    )


def load_slot(name: str, path: str | Path | None = None) -> SlotType:
    """One slot type by name (unknown names list the known ones)."""
    return lookup("slot", slot_catalogue(path), name)


# --- footprint geometry (one home: the planner, the layout sampler, the scorer and the figures use these) -----------

def slot_radius_m(length_m: float, width_m: float) -> float:
    """R_s: half the diagonal of a slot's length x (outer) width footprint, m."""
    return 0.5 * float(np.hypot(length_m, width_m))


def footprint_frame(centre_m, axis) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A slot footprint's centre (2,), unit axis (2,) and unit lateral (2,, the axis turned +90 deg) on the table,
    from its centre and channel axis (only their x, y count), m."""
    direction = np.array([axis[0], axis[1]], dtype=float)
    norm = np.linalg.norm(direction)
    if not norm > 0:
        raise DesignError("slot axis", tuple(axis), "must have a horizontal component")
    direction /= norm
    return np.array([centre_m[0], centre_m[1]], dtype=float), direction, np.array([-direction[1], direction[0]])


def footprint_outline_m(centre_m, axis, length_m: float, width_m: float) -> np.ndarray:
    """The closed outline (5, 2) of a ``length_m`` x ``width_m`` footprint about ``centre_m`` along ``axis``, m."""
    centre, along, lateral = footprint_frame(centre_m, axis)
    return np.array([centre + a * length_m / 2 * along + b * width_m / 2 * lateral
                     for a, b in ((1, 1), (-1, 1), (-1, -1), (1, -1), (1, 1))])
