"""Routing variants as configuration (issue 21): RoutingSettings round trips, loads from TOML, reaches the trial."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from nailkit.cli import main
from nailkit.errors import DesignError, InputFileError
from nailkit.routing.settings import RoutingSettings, load_routing_settings, variant_names
from nailkit.routing.trial import TrialConfig, run_trial
from nailkit.routing_world.scenario import declared_layouts


def test_settings_round_trip_through_json_whole():
    settings = RoutingSettings.from_dict({"variant": "x", "layout": "wide-turns", "planner": {"mu": 0.3},
                                          "executor": {"tracker": {"max_tool_speed_m_s": 0.2}},
                                          "scene": {"contact": {"solref": [0.004, 1.0]}, "jaw_force_limit_n": 40.0},
                                          "score": {"tolerance_mm": 2.0}})
    plain = json.loads(json.dumps(settings.to_dict()))
    assert RoutingSettings.from_dict(plain) == settings
    assert plain["scene"]["contact"]["solref"] == [0.004, 1.0] and plain["planner"]["mu"] == 0.3
    assert set(plain) == {"variant", "layout", "planner", "pick_and_place", "executor", "scene", "score", "check"}
    config = TrialConfig(seed=4, cable="pvc-hose-14mm", settings=settings)
    assert TrialConfig.from_dict(json.loads(json.dumps(config.to_dict()))) == config
    assert config.to_dict()["settings"] == plain


def test_a_partial_file_overrides_only_what_it_names(tmp_path):
    path = tmp_path / "slow-insert.toml"
    path.write_text('layout = "anchor-20"\n[planner]\ninsert_speed_m_s = 0.01\n[score]\ntolerance_mm = 1.5\n')
    settings = load_routing_settings(path)
    default = RoutingSettings()
    assert settings.variant == "slow-insert" and settings.layout == "anchor-20"
    assert settings.planner == replace(default.planner, insert_speed_m_s=0.01)
    assert settings.score == replace(default.score, tolerance_mm=1.5)
    assert (settings.executor, settings.scene, settings.pick_and_place) == (default.executor, default.scene,
                                                                             default.pick_and_place)


def test_shipped_variants_load_and_name_their_declared_layouts():
    names = variant_names()
    assert {"paper", "wide-turns", *(f"anchor-{a}" for a in (0, 10, 20, 30, 45, 60))} <= set(names)
    for name in names:
        settings = load_routing_settings(name)
        assert settings.variant == name and settings.layout in declared_layouts()
    assert RoutingSettings().layout == "paper"


def test_a_folder_named_like_a_variant_does_not_hide_it(tmp_path, monkeypatch):
    (tmp_path / "paper-gentle").mkdir()  # e.g. the --out folder of a benchmark of that variant
    monkeypatch.chdir(tmp_path)
    assert load_routing_settings("paper-gentle").layout == "paper-gentle"


@pytest.mark.parametrize("text, error, message", [
    ("[planner]\ninsert_sped_m_s = 0.01\n", InputFileError,
     "unknown key 'insert_sped_m_s'; did you mean 'insert_speed_m_s'"),
    ("[scroe]\ntolerance_mm = 1\n", InputFileError, "unknown key 'scroe'; did you mean 'score'"),
    ("[executor.tracker]\nmax_tool_sped_m_s = 0.1\n", InputFileError, "did you mean 'max_tool_speed_m_s'"),
    ('[planner]\nmu = "high"\n', DesignError, "planner.mu = 'high': must be a finite number"),
    ("[planner]\nmu = -0.5\n", DesignError, "planner.mu = -0.5"),
    ("[score]\nmin_inside_fraction = 1.5\n", DesignError, "score.min_inside_fraction"),
    ("[scene.contact]\nsolref = [0.002]\n", DesignError, "scene.contact.solref"),
    ('[scene]\npads = "flat"\n', DesignError, "scene.pads"),
    ('layout = "spiral"\n', Exception, "unknown layout 'spiral'"),
    ("[executor]\ntime_limit_s = -1.0\n", DesignError, "executor.time_limit_s"),
])
def test_bad_settings_are_refused_naming_the_key(tmp_path, text, error, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(error, match=message.replace("[", r"\[").replace("(", r"\(")):
        load_routing_settings(path)


@pytest.mark.parametrize("command", ["route", "bench"])
@pytest.mark.parametrize("text, shown", [("[planner]\ninsert_sped_m_s = 0.01\n", "did you mean 'insert_speed_m_s'"),
                                         ("[score]\ntolerance_mm = -1.0\n", "score.tolerance_mm")])
def test_cli_bad_settings_file_is_one_line_exit_2(tmp_path, capsys, command, text, shown):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    argv = ["route", "--seed", "1"] if command == "route" else ["bench", "--out", str(tmp_path / "b")]
    assert main([*argv, "--settings", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and shown in err
    assert not (tmp_path / "b").exists()


def test_cli_unknown_variant_name_lists_the_shipped_ones(capsys):
    assert main(["route", "--seed", "1", "--settings", "no-such-variant"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "paper" in err and "wide-turns" in err


def test_a_toml_override_reaches_the_trial_and_its_record(tmp_path, capsys):
    """The executor's time limit, the layout and the score settings of a file all act in a real (short) trial."""
    path = tmp_path / "short.toml"
    path.write_text('layout = "wide-turns"\n[executor]\ntime_limit_s = 0.5\n[score]\ntolerance_mm = 1.25\n')
    assert main(["route", "--seed", "2", "--slots", "2", "--noise", "none", "--settings", str(path), "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["event"]["kind"] == "time_limit" and "0.5 s" in record["event"]["message"]
    assert record["score_settings"]["tolerance_mm"] == 1.25
    assert record["routing_settings"] == load_routing_settings(path).to_dict()
    # the layout reached the scene: the same seed under the default (paper) layout places other slots
    paper = run_trial(TrialConfig(seed=2, n_slots=2, noise="none",
                                  settings=replace(load_routing_settings(path), layout="paper")))
    wide_slots = [s["centre_m"] for s in record["slots_truth"]]
    assert [list(s.centre_m) for s in paper.slots_truth] != wide_slots
    assert paper.routing_settings["layout"] == "paper" and paper.event.kind == "time_limit"


def test_the_trials_scene_comes_from_the_settings_layout_and_scene():
    """The default trial's scene is the paper layout's; the hand's contact and closing rate come from the settings."""
    import numpy as np

    from nailkit.geometry.design import default_design
    from nailkit.routing.trial import _scenario, scene_settings
    from nailkit.routing_world.routing_scene import build_routing_scene
    from nailkit.routing_world.scenario import declared_layout

    scenario = _scenario(TrialConfig(seed=3, cable="usb-6mm", n_slots=2))
    assert scenario.rules == declared_layout("paper").rules and scenario.near_slot is True  # seed 3 at share 0.3
    settings = RoutingSettings.from_dict({"scene": {"contact": {"friction": 0.9}},
                                          "planner": {"gripper_speed_mm_s": 20.0}})
    config = TrialConfig(seed=3, cable="usb-6mm", n_slots=2, settings=settings)
    scene = build_routing_scene(_scenario(config), default_design(), scene_settings(config))
    jaw_geoms = np.concatenate(list(scene.hand.geoms.values()))
    frictions = scene.model.geom_friction[jaw_geoms, 0]
    assert np.count_nonzero(np.isclose(frictions, 0.9)) >= 6  # the 2 + 1 nails of each jaw
    assert scene.hand.settings.max_closing_speed_mm_s == 20.0 and scene.hand.settings.palm_length_mm == 165.0
    flat = scene_settings(replace(config, strategy="pick-and-place"))
    assert flat.pads == "flat" and flat.max_closing_speed_mm_s == settings.pick_and_place.gripper_speed_mm_s
