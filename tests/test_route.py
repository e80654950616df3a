"""End-to-end routing trial (UR10-like arm, wrist-camera perception, single-grasp plan, MuJoCo) and its CLI.

The smoke scenes' outcomes are pinned: slots routed, failure reason, the phase it is blamed on, the event. A pin is
the outcome measured at mujoco 4.1.0 (nailkit 0b16ba5), a result and not a requirement: a change to the physics,
perception, planning, executor or scorer (or another MuJoCo) that moves one fails its test on purpose. Then rerun
the scene (the assertion prints the new outcome), find out why it moved, and update the pin in the commit that moved
it, saying why (and naming the MuJoCo version if that is what moved it). Never re-draw a scene to keep a pin.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import math
import pickle
from dataclasses import replace

import numpy as np
import pytest

from nailkit.cli import main
from nailkit.geometry.design import default_design
from nailkit.routing.bench import TrialTask
from nailkit.routing.record import TrialRecord
from nailkit.routing.settings import chosen_settings
from nailkit.routing.trial import BenchSettings, TrialConfig, bench_trial, run_trial, trial_design


def outcome(record: TrialRecord) -> tuple:
    """(success, slots routed, failure reason, blamed phase, failure kind, event kind or None)."""
    return (record.success, record.slots_routed, record.failure_reason, record.failure_primitive,
            (record.failure_detail or {}).get("kind"), None if record.event is None else record.event.kind)


@pytest.fixture(scope="module")
def trial() -> tuple[TrialConfig, TrialRecord]:
    """The first scene of the routing smoke set (usb-6mm, 2 slots), not chosen for being easy."""
    config = TrialConfig.from_scenario_set("routing-smoke", 0)
    assert (config.cable, config.n_slots) == ("usb-6mm", 2)
    return config, run_trial(config)


def test_two_slot_trial_runs_to_the_end_and_ends_as_pinned(trial):
    config, record = trial
    assert record.robot == "ur10" and record.strategy == "single-grasp"
    assert (record.seed, record.cable, len(record.slots_truth)) == (config.seed, "usb-6mm", 2)
    # pinned (module docstring): slot 1 is never entered (the cable ends 0.1 m beside it), nor slot 2
    assert outcome(record) == (False, 0, "misaligned", "insert_1", "missed_slot", None), outcome(record)
    assert record.failure_detail["evidence"]["missed_slots"] == [1, 2]
    assert record.n_grasps == 1
    assert len(record.final_centreline_m) > 10 and np.all(np.isfinite(record.final_centreline_m))
    # the tight insert squeezes with a real, bounded force; the cable carries some tension
    assert 0 < record.peak_squeeze_N <= default_design().gripper.force_max_n
    assert record.peak_jaw_force_N >= record.peak_squeeze_N  # the larger jaw, unaveraged, bounds the grip
    assert record.peak_tension_N > 0 and math.isfinite(record.peak_tension_N)
    assert record.sim_time_s > 5


def test_the_phase_trace_scores_every_phase_and_ends_as_the_record(trial):
    _, record = trial
    phases = [p.phase for p in record.phase_trace]
    routing = ["grasp", "offset_1", "guide_1", "insert_1", "offset_2", "guide_2", "insert_2", "release_2"]
    assert [p for p in phases if p in routing] == routing and phases[-2:] == ["retreat", "settle"]
    times = [p.time_s for p in record.phase_trace]
    assert times == sorted(times) and times[-1] == pytest.approx(record.sim_time_s, abs=0.1)
    last = record.phase_trace[-1]
    assert list(last.inside_fraction) == [p["inside_fraction"] for p in record.per_slot]
    assert list(last.routed) == [p["routed"] for p in record.per_slot]
    # slot 1 is routed at no phase's end: the blame is on the phase meant to put it in (pinned above)
    assert not any(p.routed[0] for p in record.phase_trace) and record.failure_primitive == "insert_1"


def test_record_json_round_trip(trial):
    _, record = trial
    back = TrialRecord.from_json(record.to_json())
    assert back.to_dict() == record.to_dict()
    assert json.loads(record.to_json())["per_slot"][0].keys() >= {"inside_fraction", "lateral_offset_mm"}


def test_record_is_the_benchmark_task_of_its_config(trial):
    config, record = trial
    _, design = trial_design(config.design)
    task = TrialTask(design, config.cable, config.seed, config.strategy, config.robot, config.noise).validate()
    assert task.matches(record)
    assert pickle.loads(pickle.dumps(functools.partial(bench_trial, BenchSettings(n_slots=2)))).args[0].n_slots == 2


@pytest.mark.slow
def test_the_tight_force_setting_caps_the_squeeze_even_where_the_rope_wedges(tmp_path):
    """nylon-rope-24mm seed 1 wedges the slack jaws apart (27 -> 33-40 mm) against the gripper's maximum force
    (58 N squeeze); with the gripper set to the plan's tight squeeze (``grip_force = "tight"``) it is squeezed with
    at most twice that."""
    record = run_trial(TrialConfig(seed=1, cable="nylon-rope-24mm", out_dir=str(tmp_path),
                                   settings=chosen_settings("grip-tight")))
    force = json.loads((tmp_path / "plan.json").read_text())["hand"]["tight_force_n"]
    gripper = default_design().gripper
    assert gripper.force_min_n <= force <= gripper.force_max_n
    assert 0 < record.peak_squeeze_N <= 2 * force, (record.peak_squeeze_N, force)


@pytest.mark.slow
def test_jaws_that_hold_their_strokes_insert_the_hose_that_pushes_weaker_jaws_open():
    """pvc-hose-20mm seed 1 of paper-gentle-roomy: set to its 10 N tight squeeze, the jaws are pushed open on
    guide_1 (22 -> 31 mm), the hose climbs out of the slack window and insert_1 never puts it in; at the gripper's
    maximum (the default) the jaws hold their strokes and all three slots are routed
    (docs/experiments/grip-force.md)."""
    held = run_trial(TrialConfig(seed=1, cable="pvc-hose-20mm", settings=chosen_settings("paper-gentle-roomy")))
    weak = run_trial(TrialConfig(seed=1, cable="pvc-hose-20mm",
                                 settings=chosen_settings("paper-gentle-roomy-grip-tight")))
    assert outcome(weak)[:4] == (False, 0, "misaligned", "insert_1"), outcome(weak)
    assert outcome(held)[:2] == (True, 3), outcome(held)


def test_pick_and_place_trial_pinches_with_the_set_force_one_grasp_per_slot():
    config = replace(TrialConfig.from_scenario_set("routing-smoke", 0), strategy="pick-and-place")
    record = run_trial(config)
    gripper = default_design().gripper
    assert record.strategy == "pick-and-place" and len(record.slots_truth) == 2
    # pinned (module docstring): both slots placed, one grasp each; placing slot 2 pulls the cable out of slot 1
    assert outcome(record) == (False, 0, "misaligned", "place_2", "missed_slot", None), outcome(record)
    assert record.n_grasps == 2
    # the pinch is real and bounded: the jaws' force limit (the plan's squeeze, >= force_min_n) caps it
    assert 0.9 * gripper.force_min_n <= record.peak_squeeze_N <= 1.5 * gripper.force_min_n
    assert record.peak_jaw_force_N >= record.peak_squeeze_N


@pytest.mark.parametrize("index, pinned", [
    # the grasp slips off the cable while guiding it to slot 2 (the executor's reason C)
    (1, (False, 0, "other", "guide_2", "grasp_lost", "grasp_lost")),
    # the wrist camera sees one of the two slots: perception refuses the scene, nothing moves
    (2, (False, 0, "other", "observe", "perception_failed", "perception_failed")),
])
def test_the_other_smoke_scenes_end_as_pinned(index, pinned):
    record = run_trial(TrialConfig.from_scenario_set("routing-smoke", index))
    assert outcome(record) == pinned, outcome(record)


FLOATING = ["route", "--seed", "1", "--slots", "1", "--robot", "floating", "--json"]
"""A 1-slot trial of the floating robot, through the CLI."""


@pytest.fixture(scope="module")
def floating_cli() -> tuple[int, dict]:
    """(exit code, the printed record) of ``nailkit`` :data:`FLOATING`."""
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        code = main(FLOATING)
    return code, json.loads(printed.getvalue())


def test_cli_floating_robot_routes_its_slot_and_says_so(floating_cli):
    code, record = floating_cli
    assert code == 0
    assert record["robot"] == "floating" and len(record["per_slot"]) == 1 and record["sim_time_s"] > 5
    # pinned (module docstring): this 1-slot scene is routed
    assert (record["success"], record["slots_routed"], record["event"], record["n_grasps"]) == (True, 1, None, 1)


def test_same_seed_same_record_apart_from_wall_time(floating_cli):
    """The CLI's trial run again through the API (a 1-slot scene: about half the cost of a smoke scene)."""
    first = dict(floating_cli[1])
    again = run_trial(TrialConfig(seed=1, n_slots=1, robot="floating"))
    second = json.loads(again.to_json())
    for values in (first, second):
        values.pop("wall_time_s")
        values.pop("real_time_factor")
    assert first == second


@pytest.mark.parametrize("argv, text", [
    (["--seed", "1", "--cable", "no-such-cable"], "unknown cable"),
    (["--seed", "1", "--slots", "9"], "n_slots"),
    (["--seed", "-1"], "seed"),
    (["--seed", "1", "--noise", "foggy"], "noise"),
    (["--seed", "1", "--video", "trial.avi"], "video"),
    (["--seed", "1", "--strategy", "pick-and-place", "--slots", "0"], "n_slots"),
    (["--seed", "1", "--out", "/no/such/folder"], "--out"),
    (["--seed", "1", "--design", "no-such-design"], "design"),
])
def test_cli_bad_input_is_one_line_exit_2(argv, text, capsys):
    try:
        code = main(["route", *argv])
    except SystemExit as exit_:  # a flag's value is refused as parsed
        code = exit_.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and text in err
