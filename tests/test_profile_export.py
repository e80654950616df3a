"""The exported files match the design: profile fit on the real STL, formats, manifest, clearance."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math

import numpy as np
import pytest
import trimesh

from provenance_checks import assert_names_versions
from nailkit.errors import DesignError, NailkitError
from nailkit.geometry import cad
from nailkit.geometry.clearance import (
    clearance,
    find_d_min,
    intersection_volume,
    to_manifold,
)
from nailkit.geometry.design import (
    NOMINAL_NOTE,
    design_names,
    load_design,
    shipped_design_path,
)
from nailkit.geometry.export import (
    PROFILE_NAIL,
    ExportOptions,
    build_nail_set,
    export_design,
    write_files,
)
from nailkit.geometry.formats import read_3mf, step_bytes, stl_bytes


@pytest.fixture(scope="module", params=design_names())
def exported(request, tmp_path_factory):
    """(design, out_dir, manifest) of every shipped design, exported once into a temp folder."""
    design = load_design(request.param)
    out = tmp_path_factory.mktemp(request.param)
    manifest = export_design(design, out, design_toml=shipped_design_path(request.param))
    return design, out, manifest


def _fit_circle(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares circle (Kasa) through 2D points: centre, radius."""
    a = np.column_stack([2 * points, np.ones(len(points))])
    b = np.sum(points**2, axis=1)
    (cx, cy, c), *_ = np.linalg.lstsq(a, b, rcond=None)
    return np.array([cx, cy]), math.sqrt(c + cx * cx + cy * cy)


def _side_faces(mesh: trimesh.Trimesh, sign: int) -> np.ndarray:
    """Vertices (x, y) of the side facets (normal in the x-y plane) whose normal has y of ``sign``."""
    n = mesh.face_normals
    pick = (np.abs(n[:, 2]) < 1e-6) & (sign * n[:, 1] > 1e-9)
    return mesh.vertices[np.unique(mesh.faces[pick])][:, :2]


def test_profile_frame_nail_matches_its_parameters(exported):
    design, out, _ = exported
    mesh = trimesh.load_mesh(out / PROFILE_NAIL)  # the real file, read back
    assert mesh.is_watertight and mesh.body_count == 1
    r_i, r_o, t = design.inner_radius_mm, design.outer_radius_mm, design.tip_thickness_mm
    # Inner surface: side facets facing up (toward the cable); outer: facing down.
    c_in, fit_r_i = _fit_circle(_side_faces(mesh, +1))
    c_out, fit_r_o = _fit_circle(_side_faces(mesh, -1))
    assert abs(fit_r_i - r_i) / r_i < 0.005
    assert abs(fit_r_o - r_o) / r_o < 0.005
    assert np.allclose(c_in, (r_i, 0.0), atol=0.01 * r_i)
    assert abs(c_out[0] - c_in[0]) < 0.01 * r_i  # outer centre directly above the inner centre
    # Tip thickness: the tip face (normal +x at the largest x) spans t_tip in y.
    tip = mesh.vertices[np.unique(mesh.faces[mesh.face_normals[:, 0] > 1 - 1e-9])]
    assert np.allclose(tip[:, 0], r_i, atol=1e-6)
    assert abs(np.ptp(tip[:, 1]) - t) < 0.05
    assert abs((c_in[1] - fit_r_i) - (c_out[1] - fit_r_o) - t) < 0.05
    # Profile frame: x >= 0, z in [0, width], below the jaw-plane origin.
    lo, hi = mesh.bounds
    assert lo[0] > -1e-9 and abs(lo[2]) < 1e-9 and abs(hi[2] - design.width_mm) < 1e-6 and hi[1] < 1e-9


def test_no_material_inside_the_inner_circle(exported):
    design, out, manifest = exported
    mesh = trimesh.load_mesh(out / PROFILE_NAIL)
    r_i = design.inner_radius_mm
    step = math.radians(manifest["cad"]["arc_step_deg"])
    sagitta = r_i * (1 - math.cos(step / 2))  # chords of the outline polygon, the only allowed intrusion
    points, _ = trimesh.sample.sample_surface(mesh, 20000, seed=1)
    points = np.vstack([points, mesh.vertices])
    radial = np.hypot(points[:, 0] - r_i, points[:, 1])
    assert radial.min() >= r_i - sagitta - 1e-6
    # Volume check with manifold3d: a cylinder just inside the inner circle holds no material ...
    import manifold3d

    nail = to_manifold(mesh.vertices, mesh.faces)

    def cylinder(radius):
        c = manifold3d.Manifold.cylinder(design.width_mm + 2, radius, -1.0, 720)
        return c.translate((r_i, 0.0, -1.0))

    assert (nail ^ cylinder(r_i - 2 * sagitta)).volume() < 1e-9
    # ... while one slightly larger does, so the check can fail.
    assert (nail ^ cylinder(r_i + 0.05)).volume() > 0.01


def test_jaw_parts_are_printable_single_bodies(exported):
    design, out, manifest = exported
    for name in ("jaw_a", "jaw_b"):
        part = manifest["parts"][name]
        mesh = trimesh.load_mesh(out / f"{name}.stl")
        assert mesh.is_watertight and mesh.body_count == 1
        assert part["watertight"] and part["bodies"] == 1
        assert part["volume_mm3"] == pytest.approx(mesh.volume, rel=1e-6)
        assert part["mass_g"] == pytest.approx(mesh.volume * design.material.density_g_cm3 / 1000, rel=1e-4)
        pr = part["printability"]
        assert pr["passed"], pr["checks"]
        assert pr["min_wall_mm"] == pytest.approx(design.tip_thickness_mm, abs=0.05)  # the tip is the thinnest wall
        assert part["print_orientation"]["down"] == "-x"  # plate back on the bed: no overhang
        lo, hi = np.array(part["bounding_box_mm"])
        assert lo[0] == pytest.approx(-design.mount_thickness_mm) and hi[0] == pytest.approx(design.inner_radius_mm)
        assert hi[1] == pytest.approx(design.gripper.pad_height_mm)
        assert hi[2] - lo[2] == pytest.approx(design.gripper.pad_width_mm)


def test_nail_slabs_and_holes_are_where_the_layout_says(exported):
    design, out, _ = exported
    for name, jaw in (("jaw_a", "A"), ("jaw_b", "B")):
        mesh = trimesh.load_mesh(out / f"{name}.stl")
        below = mesh.vertices[mesh.vertices[:, 1] < -1e-6]  # nails and roots hang below the pad
        zs = np.unique(np.round(below[:, 2], 6))
        from nailkit.geometry.layout import jaw_slots

        expected = sorted(
            {round(v, 6) for s in jaw_slots(design.width_mm, design.clearance_mm, jaw) for v in (s.z0_mm, s.z1_mm)}
        )
        assert list(zs) == expected
    # Each hole leaves a ring of vertices at its drill radius around its centre on the back face.
    mesh = trimesh.load_mesh(out / "jaw_a.stl")
    for hole in cad.fastening_holes(design):
        back = mesh.vertices[np.abs(mesh.vertices[:, 0] + design.mount_thickness_mm) < 1e-6]
        r = np.hypot(back[:, 1] - hole.y_mm, back[:, 2] - hole.z_mm)
        assert np.any(np.abs(r - hole.diameter_mm / 2) < 0.02)


def test_step_and_3mf_hold_the_same_part(exported):
    import cadquery as cq

    design, out, manifest = exported
    for name in ("jaw_a", "jaw_b"):
        volume = manifest["parts"][name]["volume_mm3"]
        step = cq.importers.importStep(str(out / f"{name}.step")).val()
        assert step.isValid()
        assert step.Volume() == pytest.approx(volume, rel=1e-3)
        v, f = read_3mf(out / f"{name}.3mf")
        mesh = trimesh.Trimesh(v, f)
        assert mesh.is_watertight and mesh.volume == pytest.approx(volume, rel=1e-6)
        assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-5)  # the build transform puts it on the bed
        assert mesh.extents[2] == pytest.approx(
            manifest["parts"][name]["printability"]["orientation"]["height_mm"], abs=1e-3
        )


def test_manifest_lists_every_file_with_its_hash(exported):
    design, out, manifest = exported
    on_disk = json.loads((out / "manifest.json").read_text())
    assert on_disk == manifest
    assert set(manifest["files"]) | {"manifest.json"} == {p.name for p in out.iterdir()}
    for name, entry in manifest["files"].items():
        data = (out / name).read_bytes()
        assert hashlib.sha256(data).hexdigest() == entry["sha256"] and len(data) == entry["bytes"]
    assert manifest["assembly"]["file"] == f"assembly_d{design.cable_diameter_range_mm[0]:g}mm.stl"
    assert_names_versions(manifest["provenance"])
    assert manifest["clearance"]["d_min_mm"] < design.cable_diameter_range_mm[0]
    if design.gripper.fastening.nominal:
        assert manifest["fastening"]["note"] == NOMINAL_NOTE
        assert any(NOMINAL_NOTE in n for n in manifest["notes"])
        assert NOMINAL_NOTE in (out / "report.txt").read_text()


def test_assembly_preview_places_jaw_b_at_the_stroke(exported):
    design, out, manifest = exported
    mesh = trimesh.load_mesh(out / manifest["assembly"]["file"])
    d = manifest["assembly"]["stroke_mm"]
    assert mesh.body_count == 2
    t, r_i = design.mount_thickness_mm, design.inner_radius_mm
    assert mesh.bounds[0][0] == pytest.approx(min(-t, d - r_i))  # jaw B's tip reaches d - R_i
    assert mesh.bounds[1][0] == pytest.approx(max(d + t, r_i))
    jaw_b = min(mesh.split(only_watertight=True), key=lambda m: m.volume)  # one nail: the smaller body
    assert jaw_b.volume == pytest.approx(manifest["parts"]["jaw_b"]["volume_mm3"], rel=1e-6)
    assert jaw_b.bounds[1][0] == pytest.approx(d + t)  # jaw B's plate back at x = d + t
    assert jaw_b.bounds[0][1] == pytest.approx(-design.inner_radius_mm - design.tip_thickness_mm)


def test_d_min_is_where_the_plates_meet(exported):
    """The interleaving lets the nails pass; only the mount plates limit the closing (at d = 0)."""
    design, _, manifest = exported
    tol = manifest["clearance"]["tolerance_mm"]
    assert 0.0 <= manifest["clearance"]["d_min_mm"] <= tol


def test_clearance_detects_nails_that_collide(design):
    """Jaw A against a copy of itself: the nails share slabs, so the tips meet at d = 2 R_i."""
    meshes = {j: cad.tessellate(cad.jaw_part(design, j), 0.05, 10.0) for j in "AB"}
    a, b = to_manifold(*meshes["A"]), to_manifold(*meshes["B"])
    assert intersection_volume(a, b, 2.0, design.span_mm) == 0.0  # B's nail passes between A's nails
    assert intersection_volume(a, a, 2.0, design.span_mm) > 1.0
    result = find_d_min(a, a, design.span_mm, design.max_stroke_mm, -2 * design.mount_thickness_mm)
    assert result.d_min_mm == pytest.approx(2 * design.inner_radius_mm, abs=0.02)
    with pytest.raises(DesignError, match=rf"d_min = {2 * design.inner_radius_mm:.1f}") as info:
        clearance(design, a, a)
    assert info.value.parameter == "cable_diameter_range_mm[0]"


@pytest.mark.slow
def test_exports_are_deterministic(design, tmp_path):
    first = build_nail_set(design, ExportOptions(stroke_mm=10.0))
    second = build_nail_set(design, ExportOptions(stroke_mm=10.0))
    assert first.files.keys() == second.files.keys()
    for name in first.files:
        assert first.files[name] == second.files[name], name
    assert "assembly_d10mm.stl" in first.files


def test_bad_options_raise_before_anything_is_written(design, tmp_path):
    out = tmp_path / "out"
    with pytest.raises(DesignError, match="format"):
        export_design(design, out, ExportOptions(formats=("obj",)))
    with pytest.raises(DesignError, match="stroke_mm"):
        export_design(design, out, ExportOptions(stroke_mm=design.max_stroke_mm + 1))
    with pytest.raises(DesignError, match="holes_mm"):
        gripper = dataclasses.replace(
            design.gripper, fastening=dataclasses.replace(design.gripper.fastening, holes_mm=((12.0, 30.0),))
        )
        export_design(dataclasses.replace(design, gripper=gripper), out)
    assert not out.exists()


def test_a_failed_write_leaves_no_partial_file(tmp_path, monkeypatch):
    import os

    out = tmp_path / "out"
    (tmp_path / "out").mkdir()
    (out / "keep.txt").write_bytes(b"old")
    calls = []

    def failing_replace(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return real_replace(src, dst)

    real_replace = os.replace
    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(NailkitError, match="No space left"):
        write_files(out, {"a.stl": b"1", "b.stl": b"2", "keep.txt": b"new"})
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]  # a.stl removed, no temp files left
    assert (out / "keep.txt").read_bytes() == b"old"


def test_a_late_failure_leaves_an_earlier_export_as_it_was(tmp_path, monkeypatch):
    import nailkit.geometry.export as export_module

    out = tmp_path / "out"
    write_files(out, {"a.stl": b"old a", "b.stl": b"old b", "manifest.json": b"old manifest"})
    real_write, written = export_module.atomic_write, []

    def failing_write(path, data):
        written.append(path)
        if len(written) == 3:  # a.stl and b.stl are done, the manifest fails
            raise OSError(28, "No space left on device")
        real_write(path, data)

    monkeypatch.setattr(export_module, "atomic_write", failing_write)
    with pytest.raises(NailkitError, match="No space left"):
        write_files(out, {"a.stl": b"new a", "b.stl": b"new b", "manifest.json": b"new manifest"})
    assert {p.name: p.read_bytes() for p in out.iterdir()} == {
        "a.stl": b"old a", "b.stl": b"old b", "manifest.json": b"old manifest"}


def test_step_writer_restores_occt_unit_setting():
    import cadquery as cq
    from OCP.Interface import Interface_Static
    from OCP.STEPControl import STEPControl_Writer

    STEPControl_Writer()  # defines the STEP settings
    before = Interface_Static.CVal_s("write.step.unit")
    Interface_Static.SetCVal_s("write.step.unit", "M")
    try:
        data = step_bytes(cq.Solid.makeBox(1.0, 2.0, 3.0), "box")
        assert Interface_Static.CVal_s("write.step.unit") == "M"  # the process-wide setting is put back
    finally:
        Interface_Static.SetCVal_s("write.step.unit", before)
    assert b"SI_UNIT(.MILLI.,.METRE.)" in data  # and the file is still in mm


def test_stl_writer_is_binary_mm_with_outward_normals(tmp_path):
    box = trimesh.creation.box((1.0, 2.0, 3.0))
    data = stl_bytes(box.vertices, box.faces, "box")
    assert len(data) == 84 + 50 * len(box.faces)
    path = tmp_path / "box.stl"
    path.write_bytes(data)
    back = trimesh.load_mesh(path)
    assert back.volume == pytest.approx(6.0) and back.is_watertight
    record = np.frombuffer(data[84:], dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    assert np.allclose(record["n"], box.face_normals, atol=1e-6)
    assert np.array_equal(record["v"], box.triangles.astype(np.float32))
    assert data[:80].rstrip() == b"nailkit box binary STL, units mm"


def test_insert_pilot_holes_are_blind_from_the_back(design):
    """Franka Hand profile: M3 heat-set insert pilots, 4.0 mm, blind from the pad side."""
    from nailkit.geometry.design import load_gripper

    franka = dataclasses.replace(
        design, gripper=load_gripper("franka-hand"), width_mm=5.0, clearance_mm=0.5, inner_radius_mm=12.0,
        outer_radius_mm=25.0, cable_diameter_range_mm=(4.0, 20.0),
    ).validate()
    holes = cad.fastening_holes(franka)
    assert [h.kind for h in holes] == ["insert", "insert"] and holes[0].diameter_mm == 4.0
    v, f = cad.tessellate(cad.jaw_part(franka, "A"), 0.01, 5.0)
    mesh = trimesh.Trimesh(v, f)
    assert mesh.is_watertight and mesh.body_count == 1
    t = franka.mount_thickness_mm
    for hole in holes:
        r = np.hypot(mesh.vertices[:, 1] - hole.y_mm, mesh.vertices[:, 2] - hole.z_mm)
        on_rim = np.abs(r - 2.0) < 0.02
        xs = mesh.vertices[on_rim, 0]
        assert xs.min() == pytest.approx(-t) and xs.max() == pytest.approx(-t + hole.depth_mm)
        assert hole.depth_mm < t  # the front face stays closed
        front = mesh.vertices[np.abs(mesh.vertices[:, 0]) < 1e-9]
        assert np.all(np.hypot(front[:, 1] - hole.y_mm, front[:, 2] - hole.z_mm) > 2.0)
