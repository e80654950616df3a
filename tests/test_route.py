"""End-to-end routing trial (UR10-like arm, wrist-camera perception, single-grasp plan, MuJoCo) and its CLI."""

from __future__ import annotations

import json
import math

import pytest

from nailkit.cli import main
from nailkit.routing.record import TrialRecord
from nailkit.routing.trial import TrialConfig, run_trial

SEED = 1
"""The first seed of the benchmark's seeds 1..N (not chosen for being easy)."""


@pytest.fixture(scope="module")
def trial() -> tuple[TrialConfig, TrialRecord]:
    config = TrialConfig(seed=SEED, cable="usb-6mm", n_slots=2, noise="l515")
    return config, run_trial(config)


@pytest.mark.slow
def test_two_slot_trial_runs_to_the_end_and_routes_the_first_slot(trial):
    config, record = trial
    assert record.robot == "ur10" and record.strategy == "single-grasp"
    assert record.event is None, record.event
    assert record.slots_routed >= 1
    assert record.per_slot[0]["inside_fraction"] >= 0.6
    assert record.n_grasps >= 1
    # the tight insert squeezes with a real, bounded force; the cable carries some tension
    assert 0 < record.peak_squeeze_N <= 125.0
    assert record.peak_tension_N > 0 and math.isfinite(record.peak_tension_N)
    assert record.sim_time_s > 5


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="slot 2 of seed 1: the cable lands on the entry wall (the taut chord from slot 1 "
                   "to G_2 is not along slot 2's axis) and the retreat drags it; see the README's route section")
def test_two_slot_trial_routes_the_cable(trial):
    _, record = trial
    assert record.success, record.failure_detail


@pytest.mark.slow
def test_same_seed_same_record_apart_from_wall_time(trial):
    config, record = trial
    again = run_trial(config)
    first, second = record.to_dict(), again.to_dict()
    for values in (first, second):
        values.pop("wall_time_s")
        values.pop("real_time_factor")
    assert first == second


@pytest.mark.slow
def test_record_json_round_trip(trial):
    _, record = trial
    back = TrialRecord.from_json(record.to_json())
    assert back.to_dict() == record.to_dict()
    assert json.loads(record.to_json())["per_slot"][0].keys() >= {"inside_fraction", "lateral_offset_mm"}


@pytest.mark.parametrize("argv, text", [
    (["--seed", "1", "--cable", "no-such-cable"], "unknown cable"),
    (["--seed", "1", "--slots", "9"], "n_slots"),
    (["--seed", "-1"], "seed"),
    (["--seed", "1", "--noise", "foggy"], "noise"),
    (["--seed", "1", "--video", "trial.avi"], "video"),
    (["--seed", "1", "--robot", "floating"], "robot"),
    (["--seed", "1", "--out", "/no/such/folder"], "--out"),
    (["--seed", "1", "--design", "no-such-design"], "design"),
])
def test_cli_bad_input_is_one_line_exit_2(argv, text, capsys):
    assert main(["route", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and text in err
