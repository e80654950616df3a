"""exports/ is up to date with designs/: compared by the inputs fingerprint, without rebuilding any CAD."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import shutil

import pytest

from nailkit.catalogue import shipped_dir
from nailkit.geometry import export
from nailkit.geometry.design import design_names, load_design, shipped_design_path

EXPORTS = shipped_dir("designs").parent / "exports"
REGENERATE = "regenerate with: nailkit design --all-shipped"


def test_every_shipped_design_has_an_export_and_nothing_else_does():
    folders = {p.name for p in EXPORTS.iterdir() if p.is_dir()}
    assert folders == set(design_names()), REGENERATE


@pytest.mark.parametrize("name", design_names())
def test_export_matches_the_current_inputs(name):
    manifest = json.loads((EXPORTS / name / "manifest.json").read_text())
    current = export.inputs_digest(load_design(name), shipped_design_path(name))
    assert manifest["inputs_sha256"] == current, f"exports/{name} is stale; {REGENERATE}"


@pytest.mark.parametrize("name", design_names())
def test_exported_files_are_the_ones_the_manifest_lists(name):
    folder = EXPORTS / name
    manifest = json.loads((folder / "manifest.json").read_text())
    assert {p.name for p in folder.iterdir()} == set(manifest["files"]) | {"manifest.json"}, REGENERATE
    for file, entry in manifest["files"].items():
        assert hashlib.sha256((folder / file).read_bytes()).hexdigest() == entry["sha256"], f"{file}: {REGENERATE}"


def test_the_fingerprint_sees_every_input(tmp_path, monkeypatch):
    """Changing the design TOML, the gripper, the material or the generator version changes the digest."""
    name = "robotiq-2f140-default"
    design, path = load_design(name), shipped_design_path(name)
    base = export.inputs_digest(design, path)
    assert export.inputs_digest(design, path) == base
    edited = tmp_path / f"{name}.toml"
    shutil.copy(path, edited)
    edited.write_text(edited.read_text() + "\n# a comment is still an edit of the input file\n")
    assert export.inputs_digest(design, edited) != base
    assert export.inputs_digest(dataclasses.replace(design, clearance_mm=1.1), path) != base
    heavier = dataclasses.replace(design.material, density_g_cm3=1.3)
    assert export.inputs_digest(dataclasses.replace(design, material=heavier), path) != base
    other_pad = dataclasses.replace(design.gripper, pad_height_mm=60.0)
    assert export.inputs_digest(dataclasses.replace(design, gripper=other_pad), path) != base
    monkeypatch.setattr(export, "GENERATOR_VERSION", "test")
    assert export.inputs_digest(design, path) != base


def test_the_fingerprint_sees_the_fastener_catalogue(tmp_path, monkeypatch):
    """Editing the M4 clearance hole in fasteners.toml changes the CAD's holes, so it must change the digest."""
    from nailkit.geometry import design as design_module
    from nailkit.geometry.cad import fastening_holes

    name = "robotiq-2f140-default"
    design, path = load_design(name), shipped_design_path(name)
    assert design.gripper.fastening.screw == "M4"
    base, base_holes = export.inputs_digest(design, path), fastening_holes(design)
    copy = tmp_path / "designs"
    shutil.copytree(shipped_dir("designs"), copy)
    fasteners = copy / "materials" / "fasteners.toml"
    fasteners.write_text(fasteners.read_text().replace("clearance_mm = 4.5", "clearance_mm = 4.8"))
    monkeypatch.setattr(
        design_module, "shipped_dir", lambda folder: copy if folder == "designs" else shipped_dir(folder)
    )
    assert {h.diameter_mm for h in fastening_holes(design)} == {4.8} != {h.diameter_mm for h in base_holes}
    assert export.inputs_digest(design, path) != base
