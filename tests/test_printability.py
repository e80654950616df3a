"""Printability checks on meshes whose answers are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from nailkit.errors import DesignError, InputFileError
from nailkit.geometry.formats import stl_bytes, threemf_bytes
from nailkit.geometry.printability import (
    ROTATIONS,
    PrintLimits,
    best_orientation,
    check_mesh,
    first_hits,
    load_mesh,
    orientation_of,
    wall_thickness,
)


def _union(*meshes: trimesh.Trimesh) -> trimesh.Trimesh:
    from nailkit.geometry.clearance import to_manifold

    solid = to_manifold(meshes[0].vertices, meshes[0].faces)
    for m in meshes[1:]:
        solid = solid + to_manifold(m.vertices, m.faces)
    out = solid.to_mesh64()
    return trimesh.Trimesh(np.asarray(out.vert_properties)[:, :3], np.asarray(out.tri_verts))


def _box(size, center=(0.0, 0.0, 0.0)) -> trimesh.Trimesh:
    return trimesh.creation.box(size, trimesh.transformations.translation_matrix(center))


def test_rotations_put_the_named_axis_down():
    for down, rotation in ROTATIONS.items():
        r = np.array(rotation)
        axis = np.zeros(3)
        axis["xyz".index(down[1])] = 1.0 if down[0] == "+" else -1.0
        assert np.allclose(r @ axis, (0, 0, -1))
        assert np.allclose(r @ r.T, np.eye(3)) and np.linalg.det(r) == pytest.approx(1.0)


def test_plate_thickness_is_measured_and_judged_against_the_nozzle():
    plate = _box((20.0, 20.0, 0.6))
    thin = check_mesh(plate, PrintLimits(nozzle_mm=0.4))
    assert thin.min_wall_mm == pytest.approx(0.6, abs=1e-6)
    assert not thin.check("min_wall").passed and not thin.passed
    assert check_mesh(plate, PrintLimits(nozzle_mm=0.25)).check("min_wall").passed
    assert check_mesh(_box((20.0, 20.0, 3.0))).min_wall_mm == pytest.approx(3.0, abs=1e-6)


def test_tube_wall_equals_outer_minus_inner_radius():
    tube = trimesh.creation.annulus(r_min=5.0, r_max=6.5, height=30.0, sections=256)
    report = check_mesh(tube)
    assert report.min_wall_mm == pytest.approx(1.5, abs=0.01)
    assert report.passed
    # Every resolved sample sees the radial wall or the 30 mm length (capped at 10 mm).
    thickness, _ = wall_thickness(tube)
    assert np.all((np.abs(thickness - 1.5) < 0.02) | (thickness >= 1.5))


@pytest.mark.slow
def test_grazing_hits_next_to_an_edge_are_not_walls():
    """Half a rod (radius R = 5) on its flat face: rays from the flat face near the rim graze the
    curved face. Only hits whose exit normal is within 60 deg of the ray count, so the thinnest
    wall counted starts at x = R cos 30 deg, where the rod stands R sin 30 deg = 2.5 mm high."""
    import manifold3d

    rod = manifold3d.Manifold.cylinder(40.0, 5.0, -1.0, 512).trim_by_plane((0.0, 1.0, 0.0), 0.0)
    out = rod.to_mesh64()
    half = trimesh.Trimesh(np.asarray(out.vert_properties)[:, :3], np.asarray(out.tri_verts))
    limits = PrintLimits(wall_samples=20000)
    assert check_mesh(half, limits).min_wall_mm == pytest.approx(2.5, abs=0.05)
    # Without the opposing-face rule the rim's grazing hits would read as a far thinner wall.
    assert check_mesh(half, PrintLimits(wall_samples=20000, opposing_angle_deg=89.9)).min_wall_mm < 0.5


def test_first_hits_against_a_known_box():
    box = _box((2.0, 2.0, 2.0))
    origins = np.array([[-5.0, 0.0, 0.0], [-5.0, 0.5, 0.5], [-5.0, 3.0, 0.0], [0.0, 0.0, 0.0]])
    dirs = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    dist, index = first_hits(box.triangles, origins, dirs, max_distance=10.0)
    assert dist[:2] == pytest.approx([4.0, 4.0])
    assert np.isinf(dist[2]) and index[2] == -1  # misses
    assert dist[3] == pytest.approx(1.0)  # from inside to the top face
    short, _ = first_hits(box.triangles, origins[:1], dirs[:1], max_distance=3.0)
    assert np.isinf(short[0])  # beyond the cap


def test_two_bodies_fail_single_body():
    pair = trimesh.util.concatenate([_box((5, 5, 5)), _box((5, 5, 5), (20, 0, 0))])
    report = check_mesh(pair)
    assert report.check("single_body").value == 2 and not report.check("single_body").passed
    assert report.check("watertight").passed


def test_open_mesh_fails_watertight_and_volume():
    box = _box((5, 5, 5))
    open_box = trimesh.Trimesh(box.vertices, box.faces[:-1], process=False)
    report = check_mesh(open_box)
    assert not report.check("watertight").passed and not report.check("volume").passed


def test_open_single_triangle_fails_min_wall():
    tri = trimesh.Trimesh([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]], [[0, 1, 2]], process=False)
    report = check_mesh(tri)
    wall = report.check("min_wall")
    assert not wall.passed and "watertight" in wall.limit  # rays that hit nothing do not make a wall
    assert not report.passed


def test_degenerate_mesh_is_an_input_error(tmp_path):
    flat = trimesh.Trimesh([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], [[0, 1, 2], [0, 2, 1]], process=False)
    with pytest.raises(InputFileError, match="no surface area"):
        check_mesh(flat)
    (tmp_path / "flat.stl").write_bytes(stl_bytes(flat.vertices, flat.faces))
    with pytest.raises(InputFileError, match="flat.stl"):
        load_mesh(tmp_path / "flat.stl")


def test_bounding_box_against_the_printer_volume():
    long_bar = _box((300.0, 10.0, 10.0))
    assert not check_mesh(long_bar).check("fits_printer").passed
    # Either way round on the bed: 200 x 210 fits 220 x 220, a 230 mm edge does not.
    assert check_mesh(_box((200.0, 210.0, 5.0))).check("fits_printer").passed
    assert (
        check_mesh(_box((300.0, 10.0, 10.0)), PrintLimits(printer_volume_mm=(320.0, 20.0, 20.0)))
        .check("fits_printer")
        .passed
    )


def test_orientation_puts_a_t_shape_on_its_flat_top():
    # A cap (30 x 30 x 4) on a stem (6 x 6 x 20): stem down overhangs the cap's underside.
    tee = _union(_box((6, 6, 20), (0, 0, 10)), _box((30, 30, 4), (0, 0, 22)))
    stem_down = orientation_of(tee, "-z")
    assert stem_down.overhang_area_mm2 == pytest.approx(30 * 30 - 6 * 6, rel=1e-6)
    best = best_orientation(tee)
    assert best.down == "+z" and best.overhang_area_mm2 == pytest.approx(0.0)
    assert best.bed_area_mm2 == pytest.approx(900.0)
    assert check_mesh(tee).check("overhang").passed


def test_overhang_that_no_orientation_avoids_fails():
    # A 3D cross: whichever axis is down, the two horizontal arms overhang.
    a, length = 4.0, 20.0
    cross = _union(_box((2 * length, a, a)), _box((a, 2 * length, a)), _box((a, a, 2 * length)))
    report = check_mesh(cross)
    expected = 4 * (length - a / 2) * a
    assert report.orientation.overhang_area_mm2 == pytest.approx(expected, rel=1e-6)
    assert not report.check("overhang").passed


def test_reports_are_seeded_and_serialisable(tmp_path):
    import json

    tube = trimesh.creation.annulus(r_min=5.0, r_max=6.5, height=30.0, sections=64)
    a, b = check_mesh(tube, PrintLimits(seed=3)), check_mesh(tube, PrintLimits(seed=3))
    assert a.to_dict() == b.to_dict()
    assert json.loads(json.dumps(a.to_dict()))["checks"]["min_wall"]["passed"] is True


def test_load_mesh_reads_stl_and_3mf_and_rejects_the_rest(tmp_path):
    box = _box((4.0, 5.0, 6.0))
    (tmp_path / "b.stl").write_bytes(stl_bytes(box.vertices, box.faces))
    (tmp_path / "b.3mf").write_bytes(threemf_bytes(box.vertices, box.faces, "b"))
    for name in ("b.stl", "b.3mf"):
        assert load_mesh(tmp_path / name).volume == pytest.approx(120.0)
    with pytest.raises(InputFileError, match="not found"):
        load_mesh(tmp_path / "none.stl")
    (tmp_path / "junk.stl").write_bytes(b"\x00\x01garbage")
    with pytest.raises(InputFileError):
        load_mesh(tmp_path / "junk.stl")
    (tmp_path / "junk.3mf").write_bytes(b"not a zip")
    with pytest.raises(InputFileError, match="3MF"):
        load_mesh(tmp_path / "junk.3mf")
    (tmp_path / "b.obj").write_text("v 0 0 0\n")
    with pytest.raises(InputFileError, match="stl or .3mf"):
        load_mesh(tmp_path / "b.obj")


def test_bad_limits_name_the_parameter():
    with pytest.raises(DesignError, match="nozzle_mm"):
        check_mesh(_box((1, 1, 1)), PrintLimits(nozzle_mm=0.0))
    with pytest.raises(DesignError, match="printer_volume_mm"):
        check_mesh(_box((1, 1, 1)), PrintLimits(printer_volume_mm=(200.0, -1.0, 200.0)))


WALL_TOLERANCE_MM = 1e-3
"""Sampled wall estimates of the same part agree to this (float32 STL vs the in-memory mesh)."""


@pytest.mark.parametrize("part", ["jaw_a", "jaw_b"])
def test_shipped_exports_printability_reproduces_from_their_stl(part):
    """The check of an exported STL gives the manifest's verdicts and, within 1 um, its numbers."""
    import json

    from nailkit.catalogue import shipped_dir
    from nailkit.geometry.design import design_names

    exports = shipped_dir("designs").parent / "exports"
    for name in design_names():
        recorded = json.loads((exports / name / "manifest.json").read_text())["parts"][part]["printability"]["checks"]
        report = check_mesh(load_mesh(exports / name / f"{part}.stl")).to_dict()["checks"]
        assert {k: c["passed"] for k, c in report.items()} == {k: c["passed"] for k, c in recorded.items()}, name
        assert report["min_wall"]["value"] == pytest.approx(recorded["min_wall"]["value"], abs=WALL_TOLERANCE_MM), name
        assert report["volume"]["value"] == pytest.approx(recorded["volume"]["value"], rel=1e-5), name
        assert report["fits_printer"]["limit"] == recorded["fits_printer"]["limit"], name
