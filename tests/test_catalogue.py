"""The shipped catalogues are parsed once per process; a user's catalogue file is read every time."""

from __future__ import annotations

from nailkit.cables import cable_catalogue
from nailkit.catalogue import shipped_dir
from nailkit.routing_world.scenario import declared_layouts, noise_models
from nailkit.slots import slot_catalogue


def test_a_shipped_catalogue_is_the_shipped_files_and_each_call_gets_its_own_dict():
    for read, name in ((cable_catalogue, "cables.toml"), (slot_catalogue, "slots.toml"),
                       (noise_models, "scenarios.toml"), (declared_layouts, "scenarios.toml")):
        first = read()
        assert first == read(shipped_dir("sim") / name)  # the same entries as the file read by its path
        first.clear()  # a caller's edits reach no other caller
        assert read() and read() is not read()


def test_a_users_catalogue_file_is_read_again_when_it_changes(tmp_path):
    path = tmp_path / "cables.toml"
    row = "diameter_mm = 5\nlinear_density_g_per_m = 10\nyoungs_modulus_mpa = 5\n"
    path.write_text(f"[a]\n{row}")
    assert list(cable_catalogue(path)) == ["a"]
    path.write_text(f"[b]\n{row}")
    assert list(cable_catalogue(path)) == ["b"]
