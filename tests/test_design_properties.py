"""Property-based: random valid designs give printable single bodies; invalid ones raise and write nothing.

Coarse CAD and meshing settings keep the full jaw-part builds fast (50 random designs, each two
parts and a clearance scan); the geometry rules are the same at any resolution.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from collections.abc import Callable
from pathlib import Path

import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nailkit.errors import DesignError
from nailkit.geometry import cad
from nailkit.geometry.clearance import ClearanceSettings, clearance, to_manifold
from nailkit.geometry.design import NailDesign, gripper_names, load_gripper, load_material, material_catalogue
from nailkit.geometry.export import export_design

GRIPPERS = [load_gripper(name) for name in gripper_names()]
MATERIALS = [load_material(name) for name in sorted(material_catalogue())]
COARSE = cad.CadSettings(arc_step_deg=6.0)
PROPERTY_SETTINGS = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def valid_designs(draw) -> NailDesign:
    gripper = draw(st.sampled_from(GRIPPERS))
    nozzle = draw(st.sampled_from([0.25, 0.4, 0.6]))
    clearance = draw(st.floats(0.2, 2.0))
    width = draw(
        st.floats(4 * nozzle, (gripper.pad_width_mm - 2 * clearance) / 3 - 1e-9)
    )  # 3w + 2c may round past the pad
    mount = draw(st.floats(2 * nozzle + 1.0, 8.0))
    r_i = draw(st.floats(3.0, min(40.0, (gripper.stroke_mm - 2 * mount) / 2 - 0.5)))
    tip = draw(st.floats(2 * nozzle, 4.0))
    r_o = draw(st.floats(r_i + tip + 0.5, r_i + tip + 40.0))
    d_hi = draw(st.floats(1.0, 2 * r_i - 0.1))
    d_lo = draw(st.floats(0.5, d_hi))
    return NailDesign(
        name="random",
        gripper=gripper,
        material=draw(st.sampled_from(MATERIALS)),
        inner_radius_mm=r_i,
        outer_radius_mm=r_o,
        tip_thickness_mm=tip,
        width_mm=width,
        clearance_mm=clearance,
        mount_thickness_mm=mount,
        nozzle_mm=nozzle,
        cable_diameter_range_mm=(d_lo, d_hi),
    )


@pytest.mark.slow
@settings(PROPERTY_SETTINGS, max_examples=50)  # about 0.25 s of CAD per example
@given(valid_designs())
def test_valid_designs_give_watertight_single_bodies(design):
    solids = {}
    for jaw in ("A", "B"):
        vertices, faces = cad.tessellate(cad.jaw_part(design, jaw, COARSE), 0.1, 20.0)
        mesh = trimesh.Trimesh(vertices, faces, process=False)
        assert mesh.is_watertight and mesh.is_winding_consistent
        assert mesh.body_count == 1
        assert mesh.volume > 0
        solids[jaw] = to_manifold(vertices, faces)  # a closed 2-manifold for the clearance booleans
    # The interleaved nails never collide: only the plates stop the closing, at d = 0 (found by bisection to within
    # its tolerance on either side: a touch below 0 overlaps by less than the volume tolerance).
    gap = clearance(design, solids["A"], solids["B"], ClearanceSettings(scan_step_mm=2.0))
    assert abs(gap.d_min_mm) <= gap.settings.tolerance_mm


def _hole_off_the_plate(d: NailDesign, f: float) -> NailDesign:
    """A hole whose centre is on the pad but whose rim is not (z within 1.5 mm of the pad edge)."""
    z = (d.gripper.pad_width_mm / 2 - 1.5 * f) * (1 if f > 0.5 else -1)
    fastening = dataclasses.replace(d.gripper.fastening, holes_mm=((z, d.gripper.pad_height_mm / 2),))
    return dataclasses.replace(d, gripper=dataclasses.replace(d.gripper, fastening=fastening))


def _too_big_for_the_stroke(d: NailDesign, f: float) -> NailDesign:
    r_i = d.max_stroke_mm / 2 + 0.01 + 10 * f
    return dataclasses.replace(d, inner_radius_mm=r_i, outer_radius_mm=r_i + d.tip_thickness_mm + 1.0)


BAD_NUMBERS = [0.0, -1.0, math.nan, math.inf, -math.inf]
POSITIVE_FIELDS = [
    "inner_radius_mm", "outer_radius_mm", "tip_thickness_mm", "width_mm", "clearance_mm", "mount_thickness_mm",
    "nozzle_mm",
]

# (violation, expected DesignError.parameter); f in (0, 1) scales each violation.
VIOLATIONS = [
    (
        lambda d, f: dataclasses.replace(
            d, outer_radius_mm=d.inner_radius_mm + d.tip_thickness_mm - f * d.inner_radius_mm
        ),
        "outer_radius_mm",
    ),
    (lambda d, f: dataclasses.replace(d, tip_thickness_mm=2 * d.nozzle_mm * (0.05 + 0.94 * f)), "tip_thickness_mm"),
    (lambda d, f: dataclasses.replace(d, width_mm=4 * d.nozzle_mm * (0.05 + 0.94 * f)), "width_mm"),
    (lambda d, f: dataclasses.replace(d, clearance_mm=0.01 + 0.18 * f), "clearance_mm"),
    (
        lambda d, f: dataclasses.replace(d, width_mm=(d.gripper.pad_width_mm - 2 * d.clearance_mm) / 3 + 0.01 + 5 * f),
        "width_mm",
    ),
    (
        lambda d, f: dataclasses.replace(d, mount_thickness_mm=(2 * d.nozzle_mm + 1.0) * (0.05 + 0.94 * f)),
        "mount_thickness_mm",
    ),
    (
        lambda d, f: dataclasses.replace(
            d, cable_diameter_range_mm=(d.cable_diameter_range_mm[0], 2 * d.inner_radius_mm + 10 * f)
        ),
        "inner_radius_mm",
    ),
    (_too_big_for_the_stroke, "inner_radius_mm"),
    (
        lambda d, f: dataclasses.replace(
            d, cable_diameter_range_mm=(d.cable_diameter_range_mm[1] + 0.1 + f, d.cable_diameter_range_mm[1])
        ),
        "cable_diameter_range_mm",
    ),
    (
        lambda d, f: dataclasses.replace(d, cable_diameter_range_mm=(-f, d.cable_diameter_range_mm[1])),
        "cable_diameter_range_mm[0]",
    ),
    (lambda d, f: dataclasses.replace(d, facet_angle_deg=10.01 + 80 * f), "facet_angle_deg"),
    (lambda d, f: dataclasses.replace(d, printer_volume_mm=(220.0, -f, 250.0)), "printer_volume_mm.y"),
    (
        lambda d, f: dataclasses.replace(
            d, gripper=dataclasses.replace(d.gripper, force_min_n=d.gripper.force_max_n + 1 + f)
        ),
        "gripper.force_min_n",
    ),
    (_hole_off_the_plate, "gripper.fastening.holes_mm"),
]


@st.composite
def invalid_designs(draw) -> tuple[Callable[[], NailDesign], str]:
    """(a build of an invalid design, the parameter it violates): a design checks itself as it is built."""
    design = draw(valid_designs())
    if draw(st.booleans()):
        violate, parameter = draw(st.sampled_from(VIOLATIONS))
        f = draw(st.floats(0.001, 0.999))
        return (lambda: violate(design, f)), parameter
    parameter = draw(st.sampled_from(POSITIVE_FIELDS))
    bad = draw(st.sampled_from(BAD_NUMBERS))
    return (lambda: dataclasses.replace(design, **{parameter: bad})), parameter


def _assert_raises_and_writes_nothing(build: Callable[[], NailDesign], parameter: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        try:
            export_design(build(), out)
        except DesignError as exc:
            assert exc.parameter == parameter, str(exc)
            assert parameter in str(exc)
        else:
            raise AssertionError(f"no DesignError for {parameter}")
        assert not out.exists()
        assert list(Path(tmp).iterdir()) == []


@PROPERTY_SETTINGS
@given(invalid_designs())
def test_invalid_designs_raise_and_write_nothing(case):
    _assert_raises_and_writes_nothing(*case)


def test_every_violation_raises_its_parameter_on_each_shipped_gripper(design):
    """Each violation once, deterministically, whatever hypothesis happens to draw."""
    for gripper in GRIPPERS:
        base = dataclasses.replace(design, gripper=gripper, width_mm=4.0, clearance_mm=0.5, inner_radius_mm=13.0,
                                   outer_radius_mm=30.0, cable_diameter_range_mm=(4.0, 20.0))
        cases = [(lambda v=violate: v(base, 0.5), p) for violate, p in VIOLATIONS]
        cases += [(lambda p=p, bad=bad: dataclasses.replace(base, **{p: bad}), p)
                  for p in POSITIVE_FIELDS for bad in BAD_NUMBERS]
        for case in cases:
            _assert_raises_and_writes_nothing(*case)
