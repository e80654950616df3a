"""Validated nail designs, gripper profiles and print materials.

All lengths are millimetres, forces newtons, densities g/cm^3. A design is a frozen
dataclass; :meth:`NailDesign.validate` raises :class:`~nailkit.errors.DesignError` naming
the parameter, its value and the limit. Designs are read from TOML (see ``designs/``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from nailkit.catalogue import (
    build_entries,
    catalogue_entry_path,
    catalogue_names,
    check_keys,
    lookup,
    read_toml,
    shipped_dir,
    table_catalogue,
)
from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError, InputFileError, NailkitError
from nailkit.geometry.printability import PrintLimits

NOMINAL_NOTE = "nominal, verify against your gripper's drawing"


@dataclass(frozen=True)
class Screw:
    """One metric screw size of the fastener catalogue (``designs/materials/fasteners.toml``), mm."""

    name: str
    """Size, e.g. "M4"."""
    clearance_mm: float
    """Through (clearance) hole diameter."""
    insert_pilot_mm: float
    """Heat-set insert pilot hole diameter."""
    head_diameter_mm: float
    """Socket-head diameter (counterbore sizing)."""
    socket_head_height_mm: float
    """ISO 4762 socket-head height."""
    button_head_height_mm: float
    """ISO 7380 button-head height."""

    def head_height_mm(self, head: str) -> float:
        """Height of a "socket" or "button" head, mm."""
        if head not in ("socket", "button"):
            raise DesignError("head", head, 'must be "socket" or "button"')
        return self.socket_head_height_mm if head == "socket" else self.button_head_height_mm


def screw_catalogue() -> dict[str, Screw]:
    """The shipped screw sizes by name."""
    path = shipped_dir("designs") / "materials" / "fasteners.toml"
    return build_entries("screw", path, table_catalogue("screw", path), _screw_from_row)


def _screw_from_row(name: str, row: dict[str, Any]) -> Screw:
    sizes = {f: require_positive(f"screw {name}.{f}", row[f]) for f in (
        "clearance_mm", "insert_pilot_mm", "head_diameter_mm", "socket_head_height_mm", "button_head_height_mm")}
    return Screw(name=name, **sizes)


def load_screw(name: str) -> Screw:
    """A shipped screw size by name (unknown names list the known ones)."""
    return lookup("screw", screw_catalogue(), name)


@dataclass(frozen=True)
class Fastening:
    """How a jaw mount fixes to the gripper's fingertip pad (often nominal: verify)."""

    screw: str
    """Screw size, one of M3, M4, M5."""
    kind: str
    """"clearance" (through hole, counterbored at the front) or "insert" (heat-set insert pocket)."""
    holes_mm: tuple[tuple[float, float], ...]
    """Hole centres (z, y) on the pad face: z from the pad's centre line, y up from its bottom edge, mm."""
    nominal: bool = True
    """True when the pattern is not from a published drawing."""

    def screw_size(self) -> Screw:
        """The catalogue entry of the screw."""
        return load_screw(self.screw)

    def hole_diameter_mm(self) -> float:
        """Drill diameter for the hole kind and screw size: clearance or insert pilot, mm."""
        screw = self.screw_size()
        return screw.clearance_mm if self.kind == "clearance" else screw.insert_pilot_mm

    def validate(self, prefix: str = "fastening") -> None:
        screws = screw_catalogue()
        if self.screw not in screws:
            raise DesignError(f"{prefix}.screw", self.screw, f"must be one of {sorted(screws)}")
        if self.kind not in ("clearance", "insert"):
            raise DesignError(f"{prefix}.kind", self.kind, 'must be "clearance" or "insert"')
        if not self.holes_mm:
            raise DesignError(f"{prefix}.holes_mm", list(self.holes_mm), "needs at least one hole")


@dataclass(frozen=True)
class GripperProfile(Validated):
    """A parallel-jaw gripper, as far as the nails care."""

    name: str
    """Catalogue name, e.g. "robotiq-2f140"."""
    display_name: str
    """Human name, e.g. "Robotiq 2F-140"."""
    stroke_mm: float
    """Maximum opening between the fingertip pads, mm."""
    force_min_n: float
    """Smallest settable grip force, N."""
    force_max_n: float
    """Largest grip force, N."""
    pad_width_mm: float
    """Pad size along the cable axis (z), mm."""
    pad_height_mm: float
    """Pad size along the finger (y, up), mm."""
    pad_thickness_mm: float
    """Pad thickness (x), mm."""
    fastening: Fastening
    """Pad fastening (hole pattern, screw)."""
    notes: str = ""
    """Free text, e.g. where the figures come from."""
    stroke_resolution_mm: float | None = None
    """Smallest commanded change of the opening (one position step), mm; None: not known.
    The TOML gives it as ``stroke_resolution_mm`` or as ``position_counts`` over ``stroke_mm``."""

    def validate(self) -> "GripperProfile":
        for attr in ("stroke_mm", "force_max_n", "pad_width_mm", "pad_height_mm", "pad_thickness_mm"):
            require_positive(f"gripper.{attr}", getattr(self, attr))
        if self.stroke_resolution_mm is not None:
            require_positive("gripper.stroke_resolution_mm", self.stroke_resolution_mm)
            if self.stroke_resolution_mm >= self.stroke_mm:
                raise DesignError("gripper.stroke_resolution_mm", self.stroke_resolution_mm,
                                  f"must be below the stroke {self.stroke_mm:g}")
        if not 0 <= self.force_min_n <= self.force_max_n:
            raise DesignError(
                "gripper.force_min_n", self.force_min_n, f"must lie in [0, force_max_n={self.force_max_n}]"
            )
        self.fastening.validate("gripper.fastening")
        for z, y in self.fastening.holes_mm:
            if abs(z) >= self.pad_width_mm / 2 or not 0 < y < self.pad_height_mm:
                raise DesignError("gripper.fastening.holes_mm", [z, y], "hole centre must lie on the pad")
        return self


@dataclass(frozen=True)
class Material:
    """A print material."""

    name: str
    """Catalogue name, e.g. "PETG"."""
    density_g_cm3: float
    """Density of the printed solid, g/cm^3."""
    yield_strength_mpa: float
    """Tensile (yield) strength of printed parts along the layers, MPa."""
    youngs_modulus_mpa: float
    """Young's modulus, MPa."""


@dataclass(frozen=True)
class NailDesign(Validated):
    """One 2+1 interleaved fingernail set for one gripper (all lengths mm)."""

    name: str
    """Design name (file stem of the TOML)."""
    gripper: GripperProfile
    """The gripper the set mounts on."""
    material: Material
    """Print material."""
    inner_radius_mm: float
    """R_i: radius of the inner contact arc, tangent to the jaw plane."""
    outer_radius_mm: float
    """R_o: radius of the outer arc; its centre stands directly above the inner arc's centre."""
    tip_thickness_mm: float
    """t_tip: nail thickness at the tip, where both arcs are horizontal."""
    width_mm: float
    """Width of one nail along the cable axis (z)."""
    clearance_mm: float
    """Gap along z between interleaved nails of opposite jaws."""
    mount_thickness_mm: float = field(default=5.0, kw_only=True)
    """Thickness (x) of the mount plate behind the jaw plane."""
    nozzle_mm: float = field(default=PrintLimits.nozzle_mm, kw_only=True)
    """Printer nozzle diameter."""
    cable_diameter_range_mm: tuple[float, float]
    """Smallest and largest cable diameter the set is meant for."""
    printer_volume_mm: tuple[float, float, float] = PrintLimits.printer_volume_mm
    """Printer build volume (x, y, z)."""
    description: str = ""
    """Free text."""
    facet_angle_deg: float = 0.4
    """Facet angle of the simulation collision pieces along the arcs, degrees."""

    @property
    def span_mm(self) -> float:
        """Total z extent of the three interleaved nails, mm."""
        return 3 * self.width_mm + 2 * self.clearance_mm

    @property
    def max_stroke_mm(self) -> float:
        """Largest jaw-plane separation: the gripper stroke less both mount plates, mm."""
        return self.gripper.stroke_mm - 2 * self.mount_thickness_mm

    def validate(self) -> "NailDesign":
        """Raise :class:`DesignError` on the first out-of-range parameter; return self (its gripper checked itself)."""
        for attr in (
            "inner_radius_mm",
            "outer_radius_mm",
            "tip_thickness_mm",
            "width_mm",
            "clearance_mm",
            "mount_thickness_mm",
            "nozzle_mm",
            "facet_angle_deg",
        ):
            require_positive(attr, getattr(self, attr))
        r_i, r_o, t = self.inner_radius_mm, self.outer_radius_mm, self.tip_thickness_mm
        if r_o <= r_i + t:
            raise DesignError("outer_radius_mm", r_o, f"must exceed inner_radius_mm + tip_thickness_mm = {r_i + t:g}")
        if t < 2 * self.nozzle_mm:
            raise DesignError("tip_thickness_mm", t, f"must be at least two nozzle widths = {2 * self.nozzle_mm:g}")
        if self.width_mm < 4 * self.nozzle_mm:
            raise DesignError(
                "width_mm", self.width_mm, f"must be at least four nozzle widths = {4 * self.nozzle_mm:g}"
            )
        if self.clearance_mm < 0.2:
            raise DesignError("clearance_mm", self.clearance_mm, "must be at least 0.2 so printed nails do not rub")
        if self.mount_thickness_mm < 2 * self.nozzle_mm + 1.0:
            raise DesignError(
                "mount_thickness_mm", self.mount_thickness_mm, f"must be at least {2 * self.nozzle_mm + 1.0:g}"
            )
        if self.facet_angle_deg > 10:
            raise DesignError("facet_angle_deg", self.facet_angle_deg, "must be at most 10")
        if self.span_mm > self.gripper.pad_width_mm:
            raise DesignError(
                "width_mm",
                self.width_mm,
                f"3*width_mm + 2*clearance_mm = {self.span_mm:g} must fit the pad width {self.gripper.pad_width_mm:g}",
            )
        d_lo, d_hi = self.cable_diameter_range_mm
        require_positive("cable_diameter_range_mm[0]", d_lo)
        require_positive("cable_diameter_range_mm[1]", d_hi)
        if d_hi < d_lo:
            raise DesignError("cable_diameter_range_mm", [d_lo, d_hi], "must be [smallest, largest]")
        if 2 * r_i <= d_hi:
            raise DesignError(
                "inner_radius_mm", r_i, f"2*inner_radius_mm must exceed the largest cable diameter {d_hi:g}"
            )
        if self.max_stroke_mm <= 2 * r_i:
            raise DesignError(
                "inner_radius_mm", r_i, f"2*inner_radius_mm must be below the usable stroke {self.max_stroke_mm:g}"
            )
        for axis, size in zip("xyz", self.printer_volume_mm):
            require_positive(f"printer_volume_mm.{axis}", size)
        return self


# --- catalogues -------------------------------------------------------------------------------


def gripper_names() -> list[str]:
    """Names of the shipped gripper profiles."""
    return catalogue_names("designs", "grippers")


def load_gripper(name: str) -> GripperProfile:
    """Load and validate a shipped gripper profile by name (unknown names list the known ones)."""
    data = read_toml(catalogue_entry_path("gripper", "designs", "grippers", name))
    return _gripper_from_dict(name, data)


def _gripper_from_dict(name: str, data: dict[str, Any]) -> GripperProfile:
    try:
        pad, fast = data["pad"], data["fastening"]
        fields = dict(
            name=name,
            display_name=data.get("display_name", name),
            stroke_mm=float(data["stroke_mm"]),
            force_min_n=float(data["force_min_n"]),
            force_max_n=float(data["force_max_n"]),
            pad_width_mm=float(pad["width_mm"]),
            pad_height_mm=float(pad["height_mm"]),
            pad_thickness_mm=float(pad["thickness_mm"]),
            fastening=Fastening(
                screw=str(fast["screw"]),
                kind=str(fast["kind"]),
                holes_mm=tuple((float(z), float(y)) for z, y in fast["holes_mm"]),
                nominal=bool(fast.get("nominal", True)),
            ),
            notes=data.get("notes", ""),
            stroke_resolution_mm=_stroke_resolution(name, data),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(f"gripper profile {name!r}: missing or malformed field {exc}") from None
    return GripperProfile(**fields)  # validated as it is built


def _stroke_resolution(name: str, data: dict[str, Any]) -> float | None:
    """One position step in mm: ``stroke_resolution_mm``, or ``stroke_mm / (position_counts - 1)``."""
    if "stroke_resolution_mm" in data and "position_counts" in data:
        raise InputFileError(f"gripper profile {name!r}: give stroke_resolution_mm or position_counts, not both")
    if "position_counts" in data:
        counts = data["position_counts"]
        if not isinstance(counts, int) or isinstance(counts, bool) or counts < 2:
            raise DesignError("gripper.position_counts", counts, "must be an integer >= 2")
        return float(data["stroke_mm"]) / (counts - 1)
    value = data.get("stroke_resolution_mm")
    return None if value is None else float(value)


def material_catalogue() -> dict[str, Material]:
    """The shipped print materials by name."""
    path = shipped_dir("designs") / "materials" / "materials.toml"
    return build_entries("material", path, table_catalogue("material", path), _material_from_row)


def _material_from_row(name: str, row: dict[str, Any]) -> Material:
    return Material(
        name=name,
        density_g_cm3=float(row["density_g_cm3"]),
        yield_strength_mpa=float(row["yield_strength_mpa"]),
        youngs_modulus_mpa=float(row["youngs_modulus_mpa"]),
    )


def load_material(name: str) -> Material:
    """A shipped print material by name (unknown names list the known ones)."""
    return lookup("material", material_catalogue(), name)


def design_names() -> list[str]:
    """Names of the shipped nail designs."""
    return catalogue_names("designs")


def shipped_design_path(name: str) -> Path:
    """Path of a shipped design TOML."""
    return catalogue_entry_path("design", "designs", "", name)


def _table(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    """``data[key]`` as a TOML table ({} when absent); anything else raises :class:`InputFileError`."""
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise InputFileError(f"{where}: [{key}] must be a table, got {value!r}")
    return value


def _numbers(name: str, value: Any, count: int, shape: str) -> tuple[Any, ...]:
    """A TOML array of ``count`` entries as a tuple; anything else raises :class:`DesignError`."""
    if not isinstance(value, (list, tuple)) or len(value) != count:
        raise DesignError(name, value, f"needs {shape}")
    return tuple(value)


DESIGN_KEYS: dict[str, Any] = {
    "description": str, "gripper": str, "material": str,
    "nail": {"inner_radius_mm": float, "outer_radius_mm": float, "tip_thickness_mm": float, "width_mm": float,
             "clearance_mm": float},
    "mount": {"thickness_mm": float},
    "print": {"nozzle_mm": float, "printer_volume_mm": list},
    "cables": {"diameter_range_mm": list},
    "simulation": {"facet_angle_deg": float},
}
"""The keys a design TOML may hold (tables as nested dicts); any other key is refused."""


def design_from_dict(name: str, data: dict[str, Any]) -> NailDesign:
    """Build and validate a design from its TOML table.

    A missing, malformed or unknown field raises :class:`InputFileError`, an out-of-range
    value :class:`DesignError`, an unknown gripper or material :class:`UnknownNameError`.
    """
    where = f"design {name!r}"
    check_keys(where, data, DESIGN_KEYS)
    try:
        nail = data["nail"]
        if not isinstance(nail, dict):
            raise InputFileError(f"{where}: [nail] must be a table, got {nail!r}")
        print_table = _table(data, "print", where)
        fields = dict(
            name=name,
            gripper=load_gripper(str(data["gripper"])),
            material=load_material(str(data.get("material", "PETG"))),
            inner_radius_mm=nail["inner_radius_mm"],
            outer_radius_mm=nail["outer_radius_mm"],
            tip_thickness_mm=nail["tip_thickness_mm"],
            width_mm=nail["width_mm"],
            clearance_mm=nail["clearance_mm"],
            mount_thickness_mm=_table(data, "mount", where).get("thickness_mm", NailDesign.mount_thickness_mm),
            nozzle_mm=print_table.get("nozzle_mm", NailDesign.nozzle_mm),
            printer_volume_mm=_numbers(
                "printer_volume_mm", print_table.get("printer_volume_mm", NailDesign.printer_volume_mm), 3, "[x, y, z]"
            ),
            cable_diameter_range_mm=_numbers(
                "cable_diameter_range_mm", _table(data, "cables", where)["diameter_range_mm"], 2, "[smallest, largest]"
            ),
            description=str(data.get("description", "")),
            facet_angle_deg=_table(data, "simulation", where).get("facet_angle_deg", NailDesign.facet_angle_deg),
        )
    except NailkitError:
        raise
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(f"{where}: missing or malformed field {exc}") from None
    return NailDesign(**fields)  # validated as it is built


def design_path(path_or_name: str | Path) -> Path:
    """The TOML file of a design: ``path_or_name`` itself if it ends in .toml or exists, else the shipped design."""
    path = Path(path_or_name)
    if path.suffix == ".toml" or path.exists():
        return path
    return shipped_design_path(str(path_or_name))


def load_design(path_or_name: str | Path) -> NailDesign:
    """Load and validate a design from a TOML path, or a shipped design by name."""
    path = design_path(path_or_name)
    return design_from_dict(path.stem, read_toml(path))


def default_design() -> NailDesign:
    """The shipped default design (Robotiq 2F-140, the paper's 4-24 mm cables)."""
    return load_design("robotiq-2f140-default")
