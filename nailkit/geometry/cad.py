"""CadQuery solids of the 2+1 nail set: pure functions, parameters in, solids out (no file I/O).

Part frame of a jaw part (mm), the same for jaw A and jaw B (each in its own local frame, as
printed): the jaw plane is x = 0 with x toward the opposite jaw, y up from the bottom edge
of the gripper pad, z along the cable axis with the nail span in z in [0, span] (the layout
coordinates of :mod:`nailkit.geometry.layout`). Each part is

* a mount plate on the pad: x in [-mount_thickness, 0], y in [0, pad_height], z over the
  pad width, centred on the nail span;
* per nail, a root block behind the jaw plane, x in [-mount_thickness, 0], y in
  [-root_depth, 0], only within that nail's z-slab (so the opposite jaw's nail can pass);
* the nails, :meth:`Profile.outline` extruded along z over their slabs;
* the fastening holes of the gripper profile: clearance holes counterbored from the front
  face, or blind heat-set insert pilot holes from the back face.

At stroke d (jaw-plane separation) jaw A's part frame is the common frame and jaw B's part
is turned half a revolution about the vertical line x = d/2, z = span/2:
(x, y, z) -> (d - x, y, span - z). In the x-y plane that is the layout's mirror x -> d - x;
it is a rigid motion, as the real fingers are.

CadQuery is imported inside the functions, so importing this module is cheap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nailkit.checks import Validated
from nailkit.errors import DesignError, GeometryError, UnknownNameError
from nailkit.geometry.design import NailDesign, load_screw
from nailkit.geometry.layout import jaw_slots
from nailkit.geometry.profile import Profile
from nailkit.tolerances import TOL

GENERATOR_VERSION = "1"
"""Version of the generated geometry; bump it whenever a change here alters the parts."""

JAWS = ("A", "B")
"""The jaws: A carries two nails, B one."""
_OVERCUT_MM = 0.5
"""How far hole tools reach past the faces they open, mm (keeps the cuts clean)."""


@dataclass(frozen=True)
class CadSettings(Validated):
    """Resolution and mount rules of the CAD build (all mm unless stated)."""

    arc_step_deg: float = 1.0
    """Largest angle between neighbouring outline vertices along each arc, degrees."""
    counterbore_floor_mm: float = 2.0
    """Plate left under a counterbored screw head (at most half the plate is kept)."""
    insert_skin_mm: float = 1.0
    """Plate left in front of a blind insert pilot hole (at most half the plate is kept)."""
    hole_margin_nozzles: float = 2.0
    """Smallest plate rim around a hole or counterbore, in nozzle widths."""

    def validate(self) -> "CadSettings":
        if not 0 < self.arc_step_deg <= 15:
            raise DesignError("arc_step_deg", self.arc_step_deg, "must lie in (0, 15]")
        for name in ("counterbore_floor_mm", "insert_skin_mm", "hole_margin_nozzles"):
            if not getattr(self, name) > 0:
                raise DesignError(name, getattr(self, name), "must be > 0")
        return self


@dataclass(frozen=True)
class Hole:
    """One fastening hole in the mount plate, in the part frame (mm)."""

    z_mm: float
    """Centre along the cable axis (part frame)."""
    y_mm: float
    """Centre height above the pad's bottom edge."""
    kind: str
    """"clearance" (through, counterbored from the front face) or "insert" (blind, from the back)."""
    screw: str
    """Screw size, e.g. "M4"."""
    diameter_mm: float
    """Drill diameter: screw clearance or insert pilot."""
    depth_mm: float
    """Depth of the drilled hole from its entry face (the plate thickness when through)."""
    counterbore_diameter_mm: float = 0.0
    """Counterbore diameter at the front face, 0 when none."""
    counterbore_depth_mm: float = 0.0
    """Counterbore depth from the front face, 0 when none."""

    @property
    def outer_radius_mm(self) -> float:
        """Largest radius the hole opens in the plate, mm."""
        return 0.5 * max(self.diameter_mm, self.counterbore_diameter_mm)

    def head_protrusion_mm(self, head: str = "socket") -> float:
        """How far a "socket" (ISO 4762) or "button" (ISO 7380) head stands proud of the jaw plane, mm.

        0 for inserts (the screw comes from the gripper side).
        """
        if self.kind != "clearance":
            return 0.0
        height = load_screw(self.screw).head_height_mm(head)
        return max(0.0, height - self.counterbore_depth_mm)


def pad_z_range(design: NailDesign) -> tuple[float, float]:
    """z-range of the mount plate in the part frame: the pad width centred on the nail span, mm."""
    half = 0.5 * design.gripper.pad_width_mm
    return 0.5 * design.span_mm - half, 0.5 * design.span_mm + half


def fastening_holes(design: NailDesign, settings: CadSettings = CadSettings()) -> tuple[Hole, ...]:
    """The gripper's fastening holes on the mount plate; raises DesignError if one does not fit."""
    fast, t = design.gripper.fastening, design.mount_thickness_mm
    if fast.kind == "clearance":
        cb_depth = t - min(settings.counterbore_floor_mm, 0.5 * t)
        make = dict(
            depth_mm=t, counterbore_diameter_mm=fast.screw_size().head_diameter_mm, counterbore_depth_mm=cb_depth
        )
    else:
        make = dict(depth_mm=t - min(settings.insert_skin_mm, 0.5 * t))
    z_lo, z_hi = pad_z_range(design)
    z_mid = 0.5 * (z_lo + z_hi)
    diameter = fast.hole_diameter_mm()
    holes = tuple(Hole(z_mm=z_mid + z, y_mm=y, kind=fast.kind, screw=fast.screw, diameter_mm=diameter, **make)
                  for z, y in fast.holes_mm)
    margin = settings.hole_margin_nozzles * design.nozzle_mm
    for i, hole in enumerate(holes):
        rim = min(hole.z_mm - z_lo, z_hi - hole.z_mm, hole.y_mm, design.gripper.pad_height_mm - hole.y_mm)
        if rim - hole.outer_radius_mm < margin:
            raise DesignError(
                "gripper.fastening.holes_mm",
                list(fast.holes_mm[i]),
                f"a {2 * hole.outer_radius_mm:g} mm hole needs {margin:g} mm of plate to the pad edge",
            )
        for j, other in enumerate(holes[:i]):
            gap = (
                math.hypot(hole.z_mm - other.z_mm, hole.y_mm - other.y_mm)
                - hole.outer_radius_mm
                - other.outer_radius_mm
            )
            if gap < margin:
                raise DesignError(
                    "gripper.fastening.holes_mm",
                    [list(fast.holes_mm[j]), list(fast.holes_mm[i])],
                    f"holes need {margin:g} mm of plate between them",
                )
    return holes


def _prism(points_xy: np.ndarray, z0: float, z1: float):
    """A CadQuery solid: the closed polygon ``points_xy`` extruded from z0 to z1."""
    import cadquery as cq

    pts = [(float(x), float(y)) for x, y in points_xy]
    return cq.Workplane("XY", origin=(0.0, 0.0, z0)).polyline(pts).close().extrude(z1 - z0).val()


def nail_solid(profile: Profile, width_mm: float, settings: CadSettings = CadSettings()):
    """One nail alone in the profile frame: the outline (x >= 0) extruded over z in [0, width]."""
    return _prism(profile.outline(settings.arc_step_deg), 0.0, width_mm)


def _check_jaw(jaw: str) -> None:
    if jaw not in JAWS:
        raise UnknownNameError("jaw", jaw, JAWS)


def jaw_part(design: NailDesign, jaw: str, settings: CadSettings = CadSettings()):
    """The printable part of jaw "A" (two nails) or "B" (one nail) in its part frame."""
    import cadquery as cq

    _check_jaw(jaw)
    profile = Profile.from_design(design)
    t = design.mount_thickness_mm
    holes = fastening_holes(design, settings)
    # One slab section = root block behind the jaw plane + the nail in front of it.
    section = np.vstack([[(-t, 0.0), (-t, -profile.root_depth_mm)], profile.outline(settings.arc_step_deg)])
    z_lo, z_hi = pad_z_range(design)
    part = cq.Solid.makeBox(t, design.gripper.pad_height_mm, z_hi - z_lo, cq.Vector(-t, 0.0, z_lo))
    for slot in jaw_slots(design.width_mm, design.clearance_mm, jaw):
        part = part.fuse(_prism(section, slot.z0_mm, slot.z1_mm))
    part = part.clean()
    tools = [_hole_tool(hole, t) for hole in holes]
    if tools:
        part = part.cut(*tools).clean()
    return part


def _hole_tool(hole: Hole, t: float):
    """The solid removed from the plate by one hole (a compound of cylinders along x)."""
    import cadquery as cq

    along = cq.Vector(1.0, 0.0, 0.0)
    if hole.kind == "clearance":
        base = cq.Vector(-t - _OVERCUT_MM, hole.y_mm, hole.z_mm)
        drill = cq.Solid.makeCylinder(0.5 * hole.diameter_mm, t + 2 * _OVERCUT_MM, base, along)
        cb_base = cq.Vector(-hole.counterbore_depth_mm, hole.y_mm, hole.z_mm)
        cbore = cq.Solid.makeCylinder(
            0.5 * hole.counterbore_diameter_mm, hole.counterbore_depth_mm + _OVERCUT_MM, cb_base, along
        )
        return drill.fuse(cbore)
    base = cq.Vector(-t - _OVERCUT_MM, hole.y_mm, hole.z_mm)
    return cq.Solid.makeCylinder(0.5 * hole.diameter_mm, hole.depth_mm + _OVERCUT_MM, base, along)


def jaw_parts(design: NailDesign, settings: CadSettings = CadSettings()) -> dict[str, object]:
    """Both printable parts, {"A": solid, "B": solid}, each in its part frame."""
    return {jaw: jaw_part(design, jaw, settings) for jaw in ("A", "B")}


def assembly_transform(jaw: str, stroke_mm: float, span_mm: float) -> np.ndarray:
    """4x4 homogeneous transform from a jaw's part frame to the common frame at stroke d, mm.

    Jaw A: identity. Jaw B: half a turn about the line x = d/2, z = span/2.
    """
    _check_jaw(jaw)
    matrix = np.eye(4)
    if jaw == "B":
        matrix[0, 0] = matrix[2, 2] = -1.0
        matrix[0, 3], matrix[2, 3] = stroke_mm, span_mm
    return matrix


def tessellate(solid, linear_tolerance_mm: float, angular_tolerance_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh of a solid with shared vertices: (vertices (N, 3) mm, faces (M, 3) int).

    ``linear_tolerance_mm`` (absolute) bounds the chord deviation of curved faces,
    ``angular_tolerance_deg`` the angle between neighbouring facets. OCCT meshes each face
    on the shared edge polygons; coincident vertices are merged, so a closed solid gives a
    watertight, outward-wound mesh.
    """
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS

    for name, value in (("linear_tolerance_mm", linear_tolerance_mm), ("angular_tolerance_deg", angular_tolerance_deg)):
        if not (math.isfinite(value) and value > 0):
            raise DesignError(name, value, "the tessellation tolerance must be a finite number > 0")
    shape = solid.wrapped
    BRepMesh_IncrementalMesh(shape, linear_tolerance_mm, False, math.radians(angular_tolerance_deg), True)
    points: list[tuple[float, float, float]] = []
    blocks: list[np.ndarray] = []
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        face = TopoDS.Face_s(explorer.Current())
        explorer.Next()
        location = TopLoc_Location()
        mesh = BRep_Tool.Triangulation_s(face, location)
        if mesh is None:
            raise GeometryError("tessellate: a face has no triangulation (degenerate face)")
        trsf = location.Transformation()
        offset = len(points)
        points.extend(mesh.Node(i).Transformed(trsf).Coord() for i in range(1, mesh.NbNodes() + 1))
        tri = np.array([mesh.Triangle(i).Get() for i in range(1, mesh.NbTriangles() + 1)], dtype=np.int64).reshape(
            -1, 3
        )
        tri = tri - 1 + offset
        blocks.append(tri[:, [0, 2, 1]] if face.Orientation() == TopAbs_REVERSED else tri)
    vertices = np.array(points, dtype=float).reshape(-1, 3)
    faces = np.vstack(blocks) if blocks else np.zeros((0, 3), dtype=np.int64)
    unique, inverse = np.unique(np.round(vertices, TOL.merge_decimals), axis=0, return_inverse=True)
    faces = inverse.reshape(-1)[faces]
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return unique, faces[keep]
