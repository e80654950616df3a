"""Design loading and validation."""

from __future__ import annotations

import dataclasses
import re

import pytest

from nailkit.errors import DesignError, InputFileError, UnknownNameError
from nailkit.geometry.design import design_names, gripper_names, load_design, load_gripper, load_material


def test_shipped_designs_and_grippers_load():
    assert "robotiq-2f140-default" in design_names()
    assert {"robotiq-2f140", "robotiq-2f85", "franka-hand"} <= set(gripper_names())
    for name in design_names():
        d = load_design(name)
        assert 2 * d.inner_radius_mm > d.cable_diameter_range_mm[1]


def test_published_gripper_figures():
    g = load_gripper("robotiq-2f140")
    assert (g.stroke_mm, g.force_min_n, g.force_max_n) == (140, 10, 125)
    g = load_gripper("robotiq-2f85")
    assert (g.stroke_mm, g.force_max_n, g.fastening.screw, len(g.fastening.holes_mm)) == (85, 235, "M5", 1)
    assert load_gripper("franka-hand").force_max_n == 70


def test_unknown_names_list_the_known_ones():
    with pytest.raises(UnknownNameError, match="robotiq-2f140"):
        load_gripper("robotiq-3f")
    with pytest.raises(UnknownNameError, match="PETG"):
        load_material("wood")


@pytest.mark.parametrize(
    "field, value, fragment",
    [
        ("outer_radius_mm", 14.0, "inner_radius_mm + tip_thickness_mm"),
        ("tip_thickness_mm", 0.5, "two nozzle widths"),
        ("inner_radius_mm", 11.0, "largest cable diameter"),
        ("width_mm", 9.0, "pad width"),
        ("clearance_mm", -1.0, "> 0"),
    ],
)
def test_invalid_values_name_the_field(design, field, value, fragment):
    with pytest.raises(DesignError, match=re.escape(fragment)) as info:
        dataclasses.replace(design, **{field: value}).validate()
    assert info.value.parameter == field


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(InputFileError, match="not found"):
        load_design(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[nail\n")
    with pytest.raises(InputFileError, match="malformed"):
        load_design(bad)


def _default_toml() -> str:
    from nailkit.geometry.design import shipped_design_path

    return shipped_design_path("robotiq-2f140-default").read_text()


@pytest.mark.parametrize(
    "old, new, error, fragment",
    [
        (
            "diameter_range_mm = [4.0, 24.0]", "diameter_range_mm = 4", DesignError,
            "cable_diameter_range_mm = 4: needs [smallest, largest]",
        ),
        (
            "diameter_range_mm = [4.0, 24.0]", 'diameter_range_mm = [4.0, "big"]', DesignError,
            "cable_diameter_range_mm[1] = 'big'",
        ),
        (
            "printer_volume_mm = [220.0, 220.0, 250.0]", "printer_volume_mm = 5", DesignError,
            "printer_volume_mm = 5: needs [x, y, z]",
        ),
        (
            "printer_volume_mm = [220.0, 220.0, 250.0]", "printer_volume_mm = [220.0, 220.0]", DesignError,
            "needs [x, y, z]",
        ),
        (
            "inner_radius_mm = 14.5", 'inner_radius_mm = "13"', DesignError,
            "inner_radius_mm = '13': must be a finite number > 0",
        ),
        ("width_mm = 8.0 ", "width_mm = true ", DesignError, "width_mm = True"),
        (
            "[nail]\ninner_radius_mm = 14.5", "nail = 5\n[nailx]\ninner_radius_mm = 14.5", InputFileError,
            "unknown key 'nailx'; did you mean 'nail'?",
        ),
        ('material = "PETG"\n', 'material = "PETG"\nmount = 5\n', InputFileError, "[mount] must be a table, got 5"),
        (
            'gripper = "robotiq-2f140"', 'gripper = "robotiq-3f"', UnknownNameError,
            "unknown gripper 'robotiq-3f'; known: franka-hand",
        ),
        ("width_mm = 8.0 ", "", InputFileError, "missing or malformed field 'width_mm'"),
    ],
)
def test_malformed_design_fields_raise_nailkit_errors(tmp_path, old, new, error, fragment):
    text = _default_toml()
    assert old in text
    if new.startswith(old):  # a new top-level key: drop the table of the same name
        text = text.replace("[mount]\nthickness_mm = 6.0", "")
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new))
    with pytest.raises(error) as info:
        load_design(path)
    assert str(info.value).startswith(fragment) or fragment in str(info.value)
    assert "missing field unknown" not in str(info.value)


def test_design_path_resolves_files_and_shipped_names(tmp_path):
    from nailkit.geometry.design import design_path, shipped_design_path

    assert design_path("robotiq-2f85-small") == shipped_design_path("robotiq-2f85-small")
    assert design_path(tmp_path / "mine.toml") == tmp_path / "mine.toml"  # a .toml path, even if missing
    other = tmp_path / "plain"
    other.write_text("")
    assert design_path(other) == other
    with pytest.raises(UnknownNameError, match="robotiq-2f140-default"):
        design_path("no-such-design")


def test_fastener_catalogue_is_the_one_screw_table():
    from nailkit.geometry.cad import fastening_holes
    from nailkit.geometry.design import load_screw, screw_catalogue

    assert sorted(screw_catalogue()) == ["M3", "M4", "M5"]
    m4 = load_screw("M4")
    assert (m4.clearance_mm, m4.insert_pilot_mm, m4.head_diameter_mm) == (4.5, 5.6, 8.0)
    assert m4.head_height_mm("socket") == 4.0 and m4.head_height_mm("button") == 2.2
    with pytest.raises(UnknownNameError, match="M3, M4, M5"):
        load_screw("M6")
    gripper = load_gripper("robotiq-2f140")
    assert gripper.fastening.hole_diameter_mm() == load_screw(gripper.fastening.screw).clearance_mm
    insert = dataclasses.replace(gripper.fastening, kind="insert")
    assert insert.hole_diameter_mm() == load_screw(gripper.fastening.screw).insert_pilot_mm
    design = load_design("robotiq-2f140-default")
    holes = fastening_holes(design)
    assert all(h.diameter_mm == gripper.fastening.hole_diameter_mm() for h in holes)
    assert all(h.counterbore_diameter_mm == load_screw(h.screw).head_diameter_mm for h in holes)
    bad = dataclasses.replace(gripper.fastening, screw="M6")
    with pytest.raises(DesignError, match=r"fastening.screw = 'M6': must be one of \['M3', 'M4', 'M5'\]"):
        bad.validate()
