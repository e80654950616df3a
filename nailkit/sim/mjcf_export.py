"""Export the force-validation fixture as MJCF for the MuJoCo viewer (SI units, no cable)."""

from __future__ import annotations

from pathlib import Path

import mujoco

from nailkit.geometry.design import NailDesign
from nailkit.sim.force_validation import ValidationSettings, validation_fixture
from nailkit.files import atomic_write
from nailkit.sim.health import compile_spec
from nailkit.sim.scene import add_light


def fixture_xml(design: NailDesign, stroke_mm: float, settings: ValidationSettings = ValidationSettings()) -> str:
    """MJCF text of the fixture at ``stroke_mm``: jaw A's plane at x = 0, jaw B's at x = d, O at z = 0."""
    spec = validation_fixture(design, stroke_mm, settings)
    add_light(spec, pos_m=(0.0, 0.0, 0.5))
    compile_spec(spec, f"MJCF fixture of {design.name} at stroke {stroke_mm:g} mm")  # before anything is written
    return spec.to_xml()


def export_fixture(
    design: NailDesign, stroke_mm: float, path: str | Path, settings: ValidationSettings = ValidationSettings()
) -> Path:
    """Write the fixture MJCF to ``path`` atomically; checks that it loads back; returns the path."""
    text = fixture_xml(design, stroke_mm, settings)
    mujoco.MjModel.from_xml_string(text)
    atomic_write(path, text)
    return Path(path)
