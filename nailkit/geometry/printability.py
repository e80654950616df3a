"""Printability checks of any triangle mesh (mm): the same checks for our parts and a user's STL.

Checks, each pass/fail with its value and limit:

* ``watertight``: every edge shared by exactly two faces, with consistent winding.
* ``single_body``: one connected body.
* ``volume``: positive enclosed volume.
* ``min_wall``: minimum wall thickness at least ``wall_nozzles`` nozzle widths (fails on a
  mesh that is not watertight, where walls are not defined). Method: draw
  ``wall_samples`` points on the surface, area-weighted, with a seeded generator; from each,
  cast a ray along the inward face normal and take the distance to the first face it
  reaches (Moller-Trumbore, brute force within a spatial grid of cells). A hit counts as a
  wall only when the exit face opposes the entry face (the exit face's outward normal within
  ``opposing_angle_deg`` of the ray), which drops the grazing hits that rays from next to a
  convex edge make; walls thicker than ``wall_cap_mm`` are not resolved. The result is a
  sampled estimate: features narrower than the sample spacing can be missed.
* ``fits_printer``: bounding box, in the recommended orientation (either way round on the
  bed), within the printer's build volume.
* ``overhang``: in the recommended orientation, the area of faces that look down steeper
  than ``overhang_angle_deg`` from vertical (bed faces excluded) is at most
  ``overhang_area_fraction`` of the surface.

The recommended orientation is the axis-aligned one (which body axis points down to the bed)
with the least overhang area; ties go to the lower part, then the larger bed contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nailkit.catalogue import lookup
from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError, InputFileError, UnknownNameError
from nailkit.tolerances import TOL

ROTATIONS: dict[str, tuple[tuple[float, ...], ...]] = {
    "-z": ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    "+z": ((1, 0, 0), (0, -1, 0), (0, 0, -1)),
    "-x": ((0, 0, -1), (0, 1, 0), (1, 0, 0)),
    "+x": ((0, 0, 1), (0, 1, 0), (-1, 0, 0)),
    "-y": ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
    "+y": ((1, 0, 0), (0, 0, 1), (0, -1, 0)),
}
"""Rotation (row-major 3x3) that puts the named body axis straight down onto the bed (-z)."""


@dataclass(frozen=True)
class PrintLimits(Validated):
    """Printer and check settings (mm and degrees)."""

    nozzle_mm: float = 0.4
    """Nozzle diameter (one extrusion width)."""
    printer_volume_mm: tuple[float, float, float] = (220.0, 220.0, 250.0)
    """Build volume x, y (bed) and z (height)."""
    wall_nozzles: float = 2.0
    """Thinnest wall allowed, in nozzle widths (two perimeters)."""
    overhang_angle_deg: float = 45.0
    """Faces that look down steeper than this from vertical need support."""
    overhang_area_fraction: float = 0.01
    """Largest share of the surface that may overhang for the check to pass."""
    wall_samples: int = 4000
    """Surface samples of the wall-thickness estimate."""
    wall_cap_mm: float = 10.0
    """Walls thicker than this are reported as this (rays stop here)."""
    opposing_angle_deg: float = 60.0
    """A ray hit is a wall when the exit face's normal is within this angle of the ray."""
    bed_tolerance_mm: float = 0.01
    """Faces this close to the lowest point are on the bed."""
    seed: int = 0
    """Seed of the surface sampling."""

    def validate(self) -> "PrintLimits":
        require_positive("nozzle_mm", self.nozzle_mm)
        if len(self.printer_volume_mm) != 3 or not all(math.isfinite(v) and v > 0 for v in self.printer_volume_mm):
            raise DesignError("printer_volume_mm", list(self.printer_volume_mm), "needs three finite sizes > 0 (x y z)")
        if self.wall_samples < 1:
            raise DesignError("wall_samples", self.wall_samples, "must be at least 1")
        return self

    @property
    def min_wall_mm(self) -> float:
        """Thinnest wall allowed, mm."""
        return self.wall_nozzles * self.nozzle_mm


@dataclass(frozen=True)
class CheckResult:
    """One printability check."""

    name: str
    """Check name, e.g. "min_wall"."""
    passed: bool
    """True when the mesh meets the limit."""
    value: float | int | bool
    """Measured value (mm, mm^2, mm^3, count or flag)."""
    limit: str
    """The limit it was held against, in words."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "passed", bool(self.passed))


@dataclass(frozen=True)
class Orientation:
    """A print orientation: which body axis points down to the bed."""

    down: str
    """Body axis on the bed side, one of -x +x -y +y -z +z."""
    rotation: tuple[tuple[float, ...], ...]
    """Rotation (3x3) from the part frame to the print frame (bed = -z)."""
    overhang_area_mm2: float
    """Area of faces steeper than the overhang angle, bed faces excluded, mm^2."""
    height_mm: float
    """Print height, mm."""
    bed_area_mm2: float
    """Area of the faces resting on the bed, mm^2."""


@dataclass(frozen=True)
class PrintabilityReport:
    """Result of :func:`check_mesh`."""

    checks: tuple[CheckResult, ...]
    """The checks, in a fixed order."""
    orientation: Orientation
    """Recommended print orientation."""
    volume_mm3: float
    """Enclosed volume, mm^3."""
    area_mm2: float
    """Surface area, mm^2."""
    bounding_box_mm: tuple[tuple[float, float, float], tuple[float, float, float]]
    """(min, max) corners in the mesh's own frame, mm."""
    min_wall_mm: float
    """Thinnest wall found (capped at ``wall_cap_mm``), mm."""
    min_wall_at_mm: tuple[float, float, float] | None
    """Surface point where the thinnest wall starts, mm (None if no wall was resolved)."""
    limits: PrintLimits = field(default_factory=PrintLimits)
    """Settings the checks used."""

    @property
    def passed(self) -> bool:
        """True when every check passed."""
        return all(c.passed for c in self.checks)

    def check(self, name: str) -> CheckResult:
        """The check called ``name``."""
        for c in self.checks:
            if c.name == name:
                return c
        raise UnknownNameError("printability check", name, [c.name for c in self.checks])

    def to_dict(self) -> dict:
        """A JSON-ready dict (mm, mm^2, mm^3)."""
        return {
            "passed": self.passed,
            "checks": {c.name: {"passed": c.passed, "value": _plain(c.value), "limit": c.limit} for c in self.checks},
            "volume_mm3": round(self.volume_mm3, 3),
            "area_mm2": round(self.area_mm2, 3),
            "bounding_box_mm": [[round(v, 4) for v in corner] for corner in self.bounding_box_mm],
            "min_wall_mm": round(self.min_wall_mm, 4),
            "min_wall_at_mm": None if self.min_wall_at_mm is None else [round(v, 3) for v in self.min_wall_at_mm],
            "orientation": {
                "down": self.orientation.down,
                "rotation": [list(row) for row in self.orientation.rotation],
                "overhang_area_mm2": round(self.orientation.overhang_area_mm2, 3),
                "height_mm": round(self.orientation.height_mm, 4),
                "bed_area_mm2": round(self.orientation.bed_area_mm2, 3),
            },
            "settings": {
                "nozzle_mm": self.limits.nozzle_mm,
                "printer_volume_mm": list(self.limits.printer_volume_mm),
                "min_wall_mm": self.limits.min_wall_mm,
                "overhang_angle_deg": self.limits.overhang_angle_deg,
                "wall_samples": self.limits.wall_samples,
                "seed": self.limits.seed,
            },
        }


def _plain(value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    return round(float(value), 4)


# --- mesh I/O --------------------------------------------------------------------------------


def load_mesh(path: str | Path):
    """Read an STL or 3MF file (mm) as a trimesh.Trimesh; unreadable files raise InputFileError."""
    import trimesh

    path = Path(path)
    if not path.is_file():
        raise InputFileError(f"{path}: file not found")
    suffix = path.suffix.lower()
    try:
        if suffix == ".3mf":
            from nailkit.geometry.formats import read_3mf

            vertices, faces = read_3mf(path)
            return trimesh.Trimesh(vertices, faces, process=True)
        if suffix == ".stl":
            mesh = trimesh.load_mesh(path, file_type="stl", process=True)
        else:
            raise InputFileError(f"{path}: expected an .stl or .3mf file")
    except InputFileError:
        raise
    except Exception as exc:  # trimesh raises many kinds on a corrupt file
        raise InputFileError(f"{path}: not a readable mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputFileError(f"{path}: no triangles found")
    if not float(mesh.area) > 0:
        raise InputFileError(f"{path}: every triangle has zero area")
    return mesh


# --- wall thickness ----------------------------------------------------------------------------


def _moller_trumbore(
    tri: np.ndarray, origins: np.ndarray, dirs: np.ndarray, t_min: float
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest hit distance (R,) and triangle index (R,) of rays against triangles (T, 3, 3)."""
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    p = np.cross(dirs[:, None, :], e2[None, :, :])
    det = np.einsum("tk,rtk->rt", e1, p)
    ok = np.abs(det) > TOL.zero
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = origins[:, None, :] - tri[None, :, 0]
    u = np.einsum("rtk,rtk->rt", s, p) * inv
    q = np.cross(s, e1[None, :, :])
    v = np.einsum("rk,rtk->rt", dirs, q) * inv
    t = np.einsum("tk,rtk->rt", e2, q) * inv
    hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > t_min)
    t = np.where(hit, t, np.inf)
    index = np.argmin(t, axis=1)
    return t[np.arange(len(t)), index], index


def first_hits(
    triangles: np.ndarray, origins: np.ndarray, dirs: np.ndarray, max_distance: float
) -> tuple[np.ndarray, np.ndarray]:
    """First triangle each ray meets within ``max_distance``: distances (inf if none) and indices (-1).

    Rays are grouped by a grid of cells ``max_distance`` wide; each group is tested against
    the triangles whose bounding boxes overlap the group's ray segments.
    """
    n = len(origins)
    dist, index = np.full(n, np.inf), np.full(n, -1)
    if n == 0:
        return dist, index
    tri_lo, tri_hi = triangles.min(axis=1), triangles.max(axis=1)
    ends = origins + dirs * max_distance
    seg_lo, seg_hi = np.minimum(origins, ends), np.maximum(origins, ends)
    cells = np.floor((origins - origins.min(axis=0)) / max_distance).astype(np.int64)
    _, group = np.unique(cells, axis=0, return_inverse=True)
    group = group.reshape(-1)
    for g in range(group.max() + 1):
        rays = np.nonzero(group == g)[0]
        lo, hi = seg_lo[rays].min(axis=0), seg_hi[rays].max(axis=0)
        cand = np.nonzero(np.all(tri_lo <= hi, axis=1) & np.all(tri_hi >= lo, axis=1))[0]
        if len(cand) == 0:
            continue
        step = max(1, 2_000_000 // len(cand))
        for start in range(0, len(rays), step):
            chunk = rays[start : start + step]
            d, i = _moller_trumbore(triangles[cand], origins[chunk], dirs[chunk], 0.0)
            found = d <= max_distance
            dist[chunk] = np.where(found, d, np.inf)
            index[chunk] = np.where(found, cand[i], -1)
    return dist, index


def wall_thickness(mesh, limits: PrintLimits = PrintLimits()) -> tuple[np.ndarray, np.ndarray]:
    """Sampled wall thickness (mm, capped at ``wall_cap_mm``) and the sample points (see module doc)."""
    import trimesh.sample

    points, faces = trimesh.sample.sample_surface(mesh, limits.wall_samples, seed=limits.seed)
    inward = -mesh.face_normals[faces]
    offset = TOL.ray_offset * max(1.0, float(np.max(mesh.extents)))
    dist, hit = first_hits(mesh.triangles, points + inward * offset, inward, limits.wall_cap_mm)
    found = hit >= 0
    opposing = np.zeros(len(points), dtype=bool)
    opposing[found] = np.einsum("ij,ij->i", mesh.face_normals[hit[found]], inward[found]) >= math.cos(
        math.radians(limits.opposing_angle_deg)
    )
    thickness = np.where(found & opposing, dist + offset, limits.wall_cap_mm)
    return np.minimum(thickness, limits.wall_cap_mm), points


# --- orientation -----------------------------------------------------------------------------


def orientation_of(mesh, down: str, limits: PrintLimits = PrintLimits()) -> Orientation:
    """Overhang area, height and bed contact when body axis ``down`` points to the bed."""
    rotation = np.array(lookup("print orientation", ROTATIONS, down), dtype=float)
    normals = mesh.face_normals @ rotation.T
    heights = (mesh.vertices @ rotation.T)[:, 2]
    face_low = heights[mesh.faces]
    on_bed = np.all(face_low <= heights.min() + limits.bed_tolerance_mm, axis=1)
    areas = mesh.area_faces
    looks_down = -normals[:, 2] > math.cos(math.radians(limits.overhang_angle_deg))
    return Orientation(
        down=down,
        rotation=tuple(tuple(float(v) for v in row) for row in rotation),
        overhang_area_mm2=float(areas[looks_down & ~on_bed].sum()),
        height_mm=float(heights.max() - heights.min()),
        bed_area_mm2=float(areas[on_bed & looks_down].sum()),
    )


def best_orientation(mesh, limits: PrintLimits = PrintLimits()) -> Orientation:
    """The axis-aligned orientation with the least overhang (ties: lower, then more bed contact)."""
    options = [orientation_of(mesh, down, limits) for down in ROTATIONS]
    return min(options, key=lambda o: (round(o.overhang_area_mm2, 3), round(o.height_mm, 3), -o.bed_area_mm2))


def _fits(extents: np.ndarray, volume: tuple[float, float, float]) -> bool:
    x, y, z = extents
    bx, by, bz = volume
    return z <= bz and ((x <= bx and y <= by) or (y <= bx and x <= by))


# --- the report --------------------------------------------------------------------------------


def check_mesh(mesh, limits: PrintLimits = PrintLimits()) -> PrintabilityReport:
    """Run every printability check on a trimesh.Trimesh (mm).

    A mesh with no surface area raises :class:`InputFileError`; on an open (not watertight)
    mesh the wall thickness is not defined, so ``min_wall`` fails like ``volume``.
    """
    if len(mesh.faces) == 0 or not float(mesh.area) > 0:
        raise InputFileError("mesh has no surface area (no triangles, or all of zero area)")
    watertight = bool(mesh.is_watertight and mesh.is_winding_consistent)
    bodies = int(mesh.body_count)
    volume = float(mesh.volume) if watertight else 0.0
    orientation = best_orientation(mesh, limits)
    thickness, points = wall_thickness(mesh, limits)
    k = int(np.argmin(thickness))
    min_wall = float(thickness[k])
    at = tuple(float(v) for v in points[k]) if min_wall < limits.wall_cap_mm else None
    extents = np.ptp((mesh.vertices @ np.array(orientation.rotation).T), axis=0)
    fraction = orientation.overhang_area_mm2 / float(mesh.area)
    bx, by, bz = limits.printer_volume_mm
    checks = (
        CheckResult("watertight", watertight, watertight, "closed, consistently wound surface"),
        CheckResult("single_body", bodies == 1, bodies, "exactly 1 body"),
        CheckResult("volume", volume > 0, volume, "> 0 mm^3 (needs a watertight mesh)"),
        CheckResult(
            "min_wall",
            watertight and min_wall >= limits.min_wall_mm,
            min_wall,
            f">= {limits.min_wall_mm:g} mm ({limits.wall_nozzles:g} x {limits.nozzle_mm:g} mm nozzle; needs a "
            "watertight mesh)",
        ),
        CheckResult(
            "fits_printer",
            _fits(extents, limits.printer_volume_mm),
            float(max(extents)),
            f"within {bx:g} x {by:g} x {bz:g} mm, {orientation.down} down",
        ),
        CheckResult(
            "overhang",
            fraction <= limits.overhang_area_fraction,
            orientation.overhang_area_mm2,
            f"<= {100 * limits.overhang_area_fraction:g} % of the surface steeper than {limits.overhang_angle_deg:g} "
            f"deg, {orientation.down} down",
        ),
    )
    lo, hi = mesh.bounds
    return PrintabilityReport(
        checks=checks,
        orientation=orientation,
        volume_mm3=volume,
        area_mm2=float(mesh.area),
        bounding_box_mm=(tuple(float(v) for v in lo), tuple(float(v) for v in hi)),
        min_wall_mm=min_wall,
        min_wall_at_mm=at,
        limits=limits,
    )
