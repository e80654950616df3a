"""Printable files of a 2+1 nail set: building the set, the manifest and report, writing the set.

:func:`build_nail_set` makes every file in memory (parts, clearance, printability,
manifest); :func:`export_design` then writes the whole set into a temporary folder and moves
it into place only once every file is written (:func:`nailkit.files.staged_folder`), so an
error leaves an earlier export untouched and an invalid design writes nothing. The file formats are
:mod:`nailkit.geometry.formats`; the
same inputs and library versions give byte-identical part files (the manifest also names the
code revision and library versions that made them, :func:`nailkit.provenance.provenance`). Lengths are mm, masses g.

Files per design: ``jaw_a.*`` and ``jaw_b.*`` (the printable parts, in their part frames,
see :mod:`nailkit.geometry.cad`), ``assembly_d<stroke>mm.stl`` (both parts in the common
frame at one stroke), ``nail_profile_frame.stl`` (one nail alone in the profile frame, for
verification), ``report.txt`` (the human summary) and ``manifest.json``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nailkit import __version__
from nailkit.catalogue import catalogue_entry_path, shipped_dir
from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError, InputFileError, UnknownNameError
from nailkit.files import atomic_write, staged_folder
from nailkit.interrupts import deferred
from nailkit.provenance import provenance
from nailkit.geometry.cad import (
    GENERATOR_VERSION,
    CadSettings,
    assembly_transform,
    fastening_holes,
)
from nailkit.geometry.clearance import ClearanceSettings
from nailkit.geometry.design import NOMINAL_NOTE, NailDesign
from nailkit.geometry.formats import step_bytes, stl_bytes, threemf_bytes

FORMATS = ("stl", "step", "3mf")
"""Part file formats :func:`export_design` can write."""

MANIFEST = "manifest.json"
REPORT = "report.txt"
PROFILE_NAIL = "nail_profile_frame.stl"

_PART_FILES = {"A": "jaw_a", "B": "jaw_b"}
_FACE_ON_BED = {
    "-x": "back of the mount plate (gripper side) on the bed, nails pointing up",
    "+x": "front (nail tips) on the bed",
    "-y": "nail bottoms on the bed",
    "+y": "top edge of the mount plate on the bed",
    "-z": "side (cable-axis end) on the bed",
    "+z": "side (cable-axis end) on the bed",
}


@dataclass(frozen=True)
class Tessellation:
    """Explicit meshing tolerances of the STL / 3MF / check meshes."""

    linear_tolerance_mm: float = 0.01
    """Largest chord deviation of a curved face (the screw holes), mm."""
    angular_tolerance_deg: float = 5.0
    """Largest angle between neighbouring facets of a curved face, degrees."""


@dataclass(frozen=True)
class ExportOptions(Validated):
    """What :func:`build_nail_set` makes and how finely."""

    formats: tuple[str, ...] = FORMATS
    """Part formats, a subset of :data:`FORMATS`."""
    stroke_mm: float | None = None
    """Stroke of the assembly preview, mm; None: the design's smallest cable diameter."""
    tessellation: Tessellation = field(default_factory=Tessellation)
    """Meshing tolerances."""
    cad: CadSettings = field(default_factory=CadSettings)
    """CAD resolution and mount rules."""
    clearance: ClearanceSettings = field(default_factory=ClearanceSettings)
    """d_min search settings."""

    def validate(self) -> "ExportOptions":
        unknown = [f for f in self.formats if f not in FORMATS]
        if unknown or not self.formats:
            raise DesignError("format", ",".join(self.formats), f"must be a non-empty list of {', '.join(FORMATS)}")
        tess = self.tessellation
        for name in ("linear_tolerance_mm", "angular_tolerance_deg"):
            require_positive(name, getattr(tess, name))
        return self


@dataclass(frozen=True)
class NailSet:
    """Every output file of one design, in memory, plus the manifest."""

    files: dict[str, bytes]
    """File name -> content, manifest.json included."""
    manifest: dict
    """The manifest (what manifest.json holds)."""


# --- writing the set --------------------------------------------------------------------------------


def write_files(out_dir: Path, files: dict[str, bytes], replaces: set[str] = frozenset()) -> list[Path]:
    """Write the whole set into ``out_dir``: every file, or on a failure or interrupt none (``out_dir`` stays as it
    was).

    The files are written into a staging folder that takes the place of ``out_dir`` once all
    succeeded (:func:`nailkit.files.staged_folder`); files named in ``replaces`` are dropped,
    other files already there are kept.
    """
    out_dir = Path(out_dir)
    with staged_folder(out_dir, replaces=replaces) as stage:
        for name, data in files.items():
            atomic_write(stage / name, data)
    return [out_dir / name for name in files]


# --- inputs fingerprint -------------------------------------------------------------------------


def _file_sha256(path: Path | None) -> str | None:
    return None if path is None else hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _gripper_toml(design: NailDesign) -> Path | None:
    try:
        return catalogue_entry_path("gripper", "designs", "grippers", design.gripper.name)
    except UnknownNameError:
        return None


def inputs_digest(design: NailDesign, design_toml: Path | None = None) -> str:
    """sha256 over what the files are made from: design TOML, gripper TOML, material, screw, generator version.

    The parsed design (every field, gripper and material included) is hashed too, so a
    design built in code without a TOML still has a fingerprint. Catalogue entries the CAD
    looks up while building (the fastening screw of ``designs/materials/fasteners.toml``)
    enter as their resolved values, so an edit of another screw size leaves the digest alone.
    """
    payload = {
        "generator_version": GENERATOR_VERSION,
        "design": dataclasses.asdict(design),
        "design_toml_sha256": _file_sha256(design_toml),
        "gripper_toml_sha256": _file_sha256(_gripper_toml(design)),
        "material": dataclasses.asdict(design.material),
        "screw": dataclasses.asdict(design.gripper.fastening.screw_size()),
    }
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()


# --- building the set -----------------------------------------------------------------------------


def _r(value: float, digits: int = 4) -> float:
    return round(float(value), digits)


def _mesh_entry(mesh, density_g_cm3: float) -> dict:
    lo, hi = mesh.bounds
    volume = float(mesh.volume)
    return {
        "watertight": bool(mesh.is_watertight and mesh.is_winding_consistent),
        "bodies": int(mesh.body_count),
        "triangles": int(len(mesh.faces)),
        "volume_mm3": _r(volume, 3),
        "bounding_box_mm": [[_r(v) for v in lo], [_r(v) for v in hi]],
        "size_mm": [_r(v) for v in hi - lo],
        "mass_g": _r(volume * density_g_cm3 / 1000.0, 3),
    }


def assembly_name(stroke_mm: float) -> str:
    """File name of the assembly preview at a stroke, e.g. ``assembly_d4mm.stl``."""
    return f"assembly_d{stroke_mm:g}mm.stl"


def build_nail_set(
    design: NailDesign, options: ExportOptions = ExportOptions(), design_toml: Path | None = None
) -> NailSet:
    """Validate, build, check and serialise a design's nail set, all in memory (no files written)."""
    import trimesh

    from nailkit.geometry import cad
    from nailkit.geometry.clearance import clearance, to_manifold
    from nailkit.geometry.printability import PrintLimits
    from nailkit.geometry.profile import Profile

    holes = fastening_holes(design, options.cad)
    if options.stroke_mm is not None:
        _check_stroke(options.stroke_mm, None, design.max_stroke_mm)  # the upper limit before the slow part
    tess = options.tessellation
    solids = cad.jaw_parts(design, options.cad)
    meshes = {jaw: cad.tessellate(s, tess.linear_tolerance_mm, tess.angular_tolerance_deg) for jaw, s in solids.items()}
    gap = clearance(design, to_manifold(*meshes["A"]), to_manifold(*meshes["B"]), options.clearance)
    stroke = design.cable_diameter_range_mm[0] if options.stroke_mm is None else float(options.stroke_mm)
    _check_stroke(stroke, gap.d_min_mm, design.max_stroke_mm)

    limits = PrintLimits(nozzle_mm=design.nozzle_mm, printer_volume_mm=tuple(design.printer_volume_mm))
    files: dict[str, bytes] = {}
    parts: dict[str, dict] = {}
    for jaw, (vertices, faces) in meshes.items():
        mesh = trimesh.Trimesh(vertices, faces, process=False)
        part_files, parts[_PART_FILES[jaw]] = _printable_part(jaw, solids[jaw], mesh, design, options.formats, limits)
        files.update(part_files)

    profile = Profile.from_design(design)
    nail_v, nail_f = cad.tessellate(
        cad.nail_solid(profile, design.width_mm, options.cad), tess.linear_tolerance_mm, tess.angular_tolerance_deg
    )
    files[PROFILE_NAIL] = stl_bytes(nail_v, nail_f, "nail_profile_frame")
    parts["nail_profile_frame"] = {
        "role": "reference: one nail alone in the profile frame (x >= 0, z in [0, width]), for verification; "
        "not a printable part",
        "files": {"stl": PROFILE_NAIL},
        **_mesh_entry(trimesh.Trimesh(nail_v, nail_f, process=False), design.material.density_g_cm3),
    }
    assembly = assembly_name(stroke)
    files[assembly] = stl_bytes(*_assembly_mesh(meshes, stroke, design.span_mm), "assembly")

    manifest = {
        "nailkit_version": __version__,
        "generator_version": GENERATOR_VERSION,
        "inputs_sha256": inputs_digest(design, design_toml),
        "design": _design_entry(design, design_toml),
        "frames": {
            "part": "x toward the opposite jaw from the jaw plane x = 0, y up from the pad's bottom edge, "
            "z along the cable axis with the nail span in [0, span]; mm",
            "profile": "origin at the tangent point of the inner arc and the jaw plane; x toward the opposite jaw, "
            "y up, z along the cable; mm",
            "assembly": "jaw A's part frame; jaw B turned half a revolution about x = d/2, z = span/2",
        },
        "fastening": _fastening_entry(design, holes),
        "notes": _notes(
            design, holes, [p["print_orientation"]["down"] for p in parts.values() if "print_orientation" in p]
        ),
        "clearance": {
            "d_min_mm": _r(gap.d_min_mm, 3),
            "max_stroke_mm": _r(gap.max_stroke_mm, 3),
            "smallest_cable_mm": design.cable_diameter_range_mm[0],
            "strokes_checked": gap.strokes_checked,
            "scan_step_mm": gap.settings.scan_step_mm,
            "tolerance_mm": gap.settings.tolerance_mm,
            "method": "manifold3d intersection volume of the two jaw parts, scanned from the largest stroke "
            "down to pads touching, then bisected; no intersection at any scanned stroke from d_min up",
        },
        "parts": parts,
        "assembly": {"stroke_mm": stroke, "file": assembly},
        "tessellation": dataclasses.asdict(tess),
        "cad": dataclasses.asdict(options.cad),
        "provenance": provenance(),
    }
    files[REPORT] = ("\n".join(summary_lines(manifest)) + "\n").encode()
    manifest["files"] = {
        name: {"sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data)} for name, data in sorted(files.items())
    }
    text = json.dumps(manifest, indent=2) + "\n"
    files[MANIFEST] = text.encode()
    return NailSet(files=files, manifest=json.loads(text))  # plain JSON types, as on disk


def _strongest_nails(mesh, limits) -> dict:
    """The orientation that lays each nail's profile in the layer plane (z down), for comparison."""
    from nailkit.geometry.printability import orientation_of

    z_down = orientation_of(mesh, "-z", limits)
    return {
        "down": "-z",
        "overhang_area_mm2": _r(z_down.overhang_area_mm2, 3),
        "why": "the nails bend in the x-y plane; with z down every layer holds the whole profile, so bending "
        "stresses run along the layers instead of across them (needs support under the overhang)",
    }


def _printable_part(jaw: str, solid, mesh, design: NailDesign, formats, limits) -> tuple[dict[str, bytes], dict]:
    """Files (name -> bytes) and manifest entry of one jaw part, with its printability report."""
    from nailkit.geometry.printability import check_mesh

    base = _PART_FILES[jaw]
    report = check_mesh(mesh, limits)
    down = report.orientation.down
    files = {}
    for fmt in formats:
        if fmt == "stl":
            data = stl_bytes(mesh.vertices, mesh.faces, base)
        elif fmt == "step":
            data = step_bytes(solid, base)
        else:
            data = threemf_bytes(mesh.vertices, mesh.faces, base, np.array(report.orientation.rotation))
        files[f"{base}.{fmt}"] = data
    entry = {
        "jaw": jaw,
        "nails": 2 if jaw == "A" else 1,
        "files": {fmt: f"{base}.{fmt}" for fmt in formats},
        **_mesh_entry(mesh, design.material.density_g_cm3),
        "printability": report.to_dict(),
        "print_orientation": {
            "down": down,
            "description": _FACE_ON_BED[down],
            "rotation": [list(row) for row in report.orientation.rotation],
            "overhang_area_mm2": _r(report.orientation.overhang_area_mm2, 3),
            "note": "the 3MF build transform already applies this orientation",
            "strongest_nails": _strongest_nails(mesh, limits),
        },
    }
    return files, entry


def _assembly_mesh(
    meshes: dict[str, tuple[np.ndarray, np.ndarray]], stroke_mm: float, span_mm: float
) -> tuple[np.ndarray, np.ndarray]:
    """Both jaw parts placed in the common frame at a stroke: (vertices, faces)."""
    vertices, faces, offset = [], [], 0
    for jaw, (v, f) in meshes.items():
        matrix = assembly_transform(jaw, stroke_mm, span_mm)
        vertices.append(v @ matrix[:3, :3].T + matrix[:3, 3])
        faces.append(f + offset)
        offset += len(v)
    return np.vstack(vertices), np.vstack(faces)


def _check_stroke(stroke_mm: float, d_min_mm: float | None, high_mm: float) -> None:
    """The preview stroke must lie in [d_min, usable stroke]; with d_min unknown, check the rest."""
    low = -math.inf if d_min_mm is None else d_min_mm
    if not (math.isfinite(stroke_mm) and low <= stroke_mm <= high_mm):
        d_min = "d_min" if d_min_mm is None else f"d_min = {d_min_mm:.2f}"
        raise DesignError("stroke_mm", stroke_mm, f"the preview stroke must lie in [{d_min}, {high_mm:g}] mm")


def _design_entry(design: NailDesign, design_toml: Path | None) -> dict:
    entry = dataclasses.asdict(design)
    entry["span_mm"] = design.span_mm
    entry["max_stroke_mm"] = design.max_stroke_mm
    if design_toml is not None:
        path = Path(design_toml).resolve()
        root = shipped_dir("designs").parent
        entry["source"] = str(path.relative_to(root)) if path.is_relative_to(root) else path.name
    return entry


def _fastening_entry(design: NailDesign, holes) -> dict:
    fast = design.gripper.fastening
    return {
        "screw": fast.screw,
        "kind": fast.kind,
        "nominal": fast.nominal,
        "note": NOMINAL_NOTE if fast.nominal else "from the gripper's drawing",
        "holes": [
            {
                "pad_zy_mm": list(spec),
                **{k: _r(v) if isinstance(v, float) else v for k, v in dataclasses.asdict(hole).items()},
                "socket_head_protrusion_mm": _r(hole.head_protrusion_mm("socket")),
                "button_head_protrusion_mm": _r(hole.head_protrusion_mm("button")),
            }
            for spec, hole in zip(fast.holes_mm, holes)
        ],
    }


def _notes(design: NailDesign, holes, downs: list[str]) -> list[str]:
    notes = []
    if design.gripper.fastening.nominal:
        notes.append(f"Fastening ({design.gripper.display_name}): {NOMINAL_NOTE}.")
    proud = max((h.head_protrusion_mm("socket") for h in holes), default=0.0)
    if proud > 0:
        button = max(h.head_protrusion_mm("button") for h in holes)
        notes.append(
            f"An ISO 4762 socket head stands {proud:.1f} mm proud of the jaw plane in the counterbore; an ISO 7380 "
            + (f"button head {button:.2f} mm." if button > 0 else "button head sits below it.")
        )
    if any(down[1] != "z" for down in downs):
        notes.append(
            "Print orientation: the recommended one needs no support but stacks layers across the nails' bending "
            "sections (FDM's weak direction); for grip forces near the gripper's maximum print z down "
            "(parts' print_orientation.strongest_nails) with support."
        )
    notes.append(f"Masses assume a solid print in {design.material.name} ({design.material.density_g_cm3:g} g/cm^3).")
    return notes


def summary_lines(manifest: dict) -> list[str]:
    """A short human summary of a manifest (what ``nailkit design`` prints and report.txt holds)."""
    d = manifest["design"]
    gap = manifest["clearance"]
    lines = [
        f"design {d['name']}: {d['gripper']['display_name']}, R_i {d['inner_radius_mm']:g} mm, R_o "
        f"{d['outer_radius_mm']:g} mm, "
        f"tip {d['tip_thickness_mm']:g} mm, nails {d['width_mm']:g} mm wide, clearance {d['clearance_mm']:g} mm, "
        f"{d['material']['name']}, cables {d['cable_diameter_range_mm'][0]:g}-{d['cable_diameter_range_mm'][1]:g} mm",
        f"d_min {gap['d_min_mm']:.2f} mm (parts never intersect from there to the {gap['max_stroke_mm']:g} mm stroke; "
        f"smallest cable {gap['smallest_cable_mm']:g} mm)",
    ]
    for name, part in manifest["parts"].items():
        if "printability" not in part:
            lines.append(f"{name}: {part['volume_mm3']:.0f} mm^3, reference geometry")
            continue
        pr = part["printability"]
        failed = [k for k, c in pr["checks"].items() if not c["passed"]]
        verdict = "printable" if not failed else "FAILS " + ", ".join(failed)
        lines.append(
            f"{name}: {part['volume_mm3']:.0f} mm^3, {part['mass_g']:.1f} g, min wall {pr['min_wall_mm']:.2f} mm, "
            f"print {part['print_orientation']['down']} down ({part['print_orientation']['description']}), "
            f"overhang {pr['orientation']['overhang_area_mm2']:.1f} mm^2: {verdict}"
        )
    lines.extend(f"note: {n}" for n in manifest["notes"])
    return lines


def write_nail_set(out_dir: str | Path, nail_set: NailSet) -> None:
    """Write a built set into ``out_dir``; files an earlier manifest there listed but this set lacks are removed."""
    write_files(Path(out_dir), nail_set.files, replaces=previous_files(Path(out_dir)))


def export_design(
    design: NailDesign,
    out_dir: str | Path,
    options: ExportOptions = ExportOptions(),
    design_toml: Path | None = None,
) -> dict:
    """Build the nail set and write it into ``out_dir``; returns the manifest (nothing written on error).

    SIGINT / SIGTERM during the build are held until it ends (then nothing is written): an
    exception raised inside OCCT or manifold3d calls can crash the process.
    """
    with deferred():
        nail_set = build_nail_set(design, options, design_toml)
    write_nail_set(out_dir, nail_set)
    return nail_set.manifest


def remove_export(out_dir: Path) -> bool:
    """Delete an earlier export (the files its manifest lists, the manifest, the folder if then empty).

    Folders without a nailkit manifest are left alone; returns True if something was removed.
    """
    files = previous_files(out_dir)
    if not files:
        return False
    for name in files | {MANIFEST}:
        with contextlib.suppress(FileNotFoundError):
            (out_dir / name).unlink()
    with contextlib.suppress(OSError):
        out_dir.rmdir()
    return True


def read_manifest(out_dir: str | Path) -> dict | None:
    """The manifest in ``out_dir``, or None if there is none, it is unreadable or not a regular file (a FIFO would
    block)."""
    from nailkit.input_files import read_input_text

    try:
        return json.loads(read_input_text(Path(out_dir) / MANIFEST, "a JSON file"))
    except (InputFileError, ValueError):
        return None


def previous_files(out_dir: Path) -> set[str]:
    """Names of the files an earlier export into ``out_dir`` listed in its manifest."""
    manifest = read_manifest(out_dir)
    if not manifest or not isinstance(manifest.get("files"), dict):
        return set()
    return {name for name in manifest["files"] if "/" not in name and not name.startswith(".")}
