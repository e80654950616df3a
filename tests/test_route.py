"""End-to-end routing trial (UR10-like arm, wrist-camera perception, single-grasp plan, MuJoCo) and its CLI."""

from __future__ import annotations

import functools
import json
import math
import pickle
from dataclasses import replace

import numpy as np
import pytest

from nailkit.cli import main
from nailkit.geometry.design import default_design
from nailkit.routing.bench import TrialTask
from nailkit.routing.record import TrialRecord, rescore
from nailkit.routing.trial import BenchSettings, TrialConfig, bench_trial, run_trial, trial_design

@pytest.fixture(scope="module")
def trial() -> tuple[TrialConfig, TrialRecord]:
    """The first scene of the routing smoke set (usb-6mm, 2 slots), not chosen for being easy."""
    config = TrialConfig.from_scenario_set("routing-smoke", 0)
    assert (config.cable, config.n_slots) == ("usb-6mm", 2)
    return config, run_trial(config)


def test_two_slot_trial_runs_to_the_end_and_is_scored_from_truth(trial):
    config, record = trial
    assert record.robot == "ur10" and record.strategy == "single-grasp"
    assert (record.seed, record.cable, len(record.slots_truth)) == (config.seed, "usb-6mm", 2)
    assert record.event is None, record.event
    assert record.n_grasps >= 1
    result = rescore(record)
    assert (result.success, result.failure_reason, result.slots_routed) == (
        record.success, record.failure_reason, record.slots_routed)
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
    if record.failure_reason == "folded" or (record.failure_detail or {}).get("kind") == "missed_slot":
        assert record.failure_primitive in phases


def test_same_seed_same_record_apart_from_wall_time(trial):
    config, record = trial
    again = run_trial(config)
    first, second = record.to_dict(), again.to_dict()
    for values in (first, second):
        values.pop("wall_time_s")
        values.pop("real_time_factor")
    assert first == second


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
def test_single_grasp_squeezes_near_the_plans_gripper_force_even_where_the_rope_wedges(tmp_path):
    """nylon-rope-24mm seed 1 wedges the slack jaws apart (27 -> 33-40 mm): with the jaws' force limit at the
    gripper's maximum it was squeezed with 58 N; the gripper is set to the plan's force, as on the real one."""
    record = run_trial(TrialConfig(seed=1, cable="nylon-rope-24mm", out_dir=str(tmp_path)))
    force = json.loads((tmp_path / "plan.json").read_text())["hand"]["tight_force_n"]
    gripper = default_design().gripper
    assert gripper.force_min_n <= force <= gripper.force_max_n
    assert 0 < record.peak_squeeze_N <= 2 * force, (record.peak_squeeze_N, force)


def test_pick_and_place_trial_pinches_with_the_set_force_one_grasp_per_slot():
    config = replace(TrialConfig.from_scenario_set("routing-smoke", 0), strategy="pick-and-place")
    record = run_trial(config)
    gripper = default_design().gripper
    assert record.strategy == "pick-and-place" and len(record.slots_truth) == 2
    # one grasp per slot tried: every slot unless an event stopped the trial early
    assert 1 <= record.n_grasps <= 2 and (record.event is not None or record.n_grasps == 2)
    # the pinch is real and bounded: the jaws' force limit (the plan's squeeze, >= force_min_n) caps it
    assert 0.9 * gripper.force_min_n <= record.peak_squeeze_N <= 1.5 * gripper.force_min_n
    assert record.peak_jaw_force_N >= record.peak_squeeze_N
    result = rescore(record)
    assert (result.success, result.failure_reason) == (record.success, record.failure_reason)


def test_cli_floating_robot_runs_the_trial_and_says_so(capsys, tmp_path):
    video = tmp_path / "floating.gif"
    code = main(["route", "--seed", "1", "--slots", "2", "--robot", "floating", "--json", "--video", str(video)])
    record = json.loads(capsys.readouterr().out)
    assert code == 0
    assert record["robot"] == "floating" and record["event"] is None, record["event"]
    assert record["n_grasps"] >= 1 and record["sim_time_s"] > 5 and len(record["per_slot"]) == 2
    assert video.stat().st_size > 0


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
