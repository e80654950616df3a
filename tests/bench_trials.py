"""Cheap trial functions for the benchmark runner's tests: test doubles, not routing trials.

They exercise the runner's mechanics (pickling into workers, resuming, interrupts, crash
records, executors) with real records: each lays a straight cable through three in-line
slots at a lateral offset drawn from the task's seed and scores it with
:func:`~nailkit.routing.record.make_record` (offsets past the channel's 1.5 mm allowance for
usb-6mm in clip-8mm are misaligned). They live in a module of their own so that spawned
workers, Ray workers and the interrupt test's script import them by name.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np

from nailkit.planning.plan import PICK_AND_PLACE
from nailkit.routing.bench import TrialTask
from nailkit.routing.record import TrialMetrics, TrialRecord, make_record
from nailkit.routing.score import ScoreSettings
from nailkit.routing.trace import phase_state
from nailkit.routing_world.world import SlotTruth, WorldTruth
from nailkit.slots import load_slot
from nailkit.units import mm_to_m

DIAMETER_M = 0.006  # usb-6mm
RAISING_SEED = 13
"""The test trial raises for this seed (a crashed trial)."""
KILLING_SEED = 66
"""The test trial kills its own process for this seed (as a native crash would)."""
CALLS_ENV = "NAILKIT_TEST_TRIAL_CALLS"
"""If set: a folder in which every call of a trial function leaves one file (counts calls across processes)."""


def _slots() -> tuple[SlotTruth, ...]:
    slot = load_slot("clip-8mm")
    height = mm_to_m(slot.wall_height_mm)
    return tuple(SlotTruth(slot_type=slot.name, centre_m=(x, 0.0, height / 2), axis=(1.0, 0.0, 0.0),
                           length_m=mm_to_m(slot.length_mm), width_m=mm_to_m(slot.outer_width_mm),
                           inner_width_m=mm_to_m(slot.inner_width_mm), height_m=height) for x in (0.1, 0.2, 0.3))


def _count_call(task: TrialTask) -> None:
    folder = os.environ.get(CALLS_ENV)
    if folder:
        Path(folder, f"{task.file_name}.{os.getpid()}.{time.monotonic_ns()}").touch()


def laid_record(task: TrialTask, offset_m: float = 0.0, folded: bool = False, squeeze_n: float = 10.0) -> TrialRecord:
    """Test double: the record of a straight cable through the slots at ``offset_m`` sideways, scored for real.

    ``folded``: the cable turns back on itself (a hairpin) between slots 2 and 3 and misses slot 3.
    """
    floor = mm_to_m(load_slot("clip-8mm").base_thickness_mm)
    x = np.linspace(0.0, 0.26 if folded else 0.4, 131 if folded else 201)
    points = np.column_stack([x, np.full_like(x, offset_m), np.zeros_like(x)])
    if folded:
        back = np.linspace(0.26, 0.18, 41)
        points = np.vstack([points, np.column_stack([back, np.full_like(back, offset_m + 0.012), np.zeros_like(back)])])
    points[:, 2] = np.where((points[:, 0] > 0.06) & (points[:, 0] < 0.34), floor + DIAMETER_M / 2, DIAMETER_M / 2)
    truth = WorldTruth(slots=_slots(), centreline_m=points, fixed_end_m=tuple(points[0]),
                       cable_length_m=0.4, cable_diameter_m=DIAMETER_M)
    grasps = 3 if task.strategy == PICK_AND_PLACE else 1
    metrics = TrialMetrics(
        n_grasps=grasps,
        peak_squeeze_N=squeeze_n,
        peak_jaw_force_N=squeeze_n + 1.0,
        peak_tension_N=1.0,
        sim_time_s=2.0,
        wall_time_s=0.01,
    )
    floors = [floor] * len(truth.slots)
    putting_in = "place" if task.strategy == PICK_AND_PLACE else "insert"
    trace = [phase_state(phase, t, points, truth, floors, ScoreSettings())  # laid so from the first insert on
             for t, phase in enumerate((f"{putting_in}_1", f"{putting_in}_2", f"{putting_in}_3", "settle"))]
    return make_record(seed=task.seed, cable=task.cable, design=task.design, robot=task.robot, truth=truth,
                       metrics=metrics, noise=task.noise, strategy=task.strategy, phase_trace=trace)


def seeded_trial(task: TrialTask) -> TrialRecord:
    """Test double: :func:`laid_record` at a seeded offset (-3..3 mm); raises for :data:`RAISING_SEED`, dies for
    :data:`KILLING_SEED`."""
    _count_call(task)
    if task.seed == RAISING_SEED:
        raise RuntimeError(f"test trial refuses seed {task.seed}")
    if task.seed == KILLING_SEED:
        os.kill(os.getpid(), signal.SIGKILL)
    offset = np.random.default_rng(task.seed).uniform(-0.003, 0.003)
    return laid_record(task, offset, squeeze_n=10.0 * (3 if task.strategy == PICK_AND_PLACE else 1) + task.seed)


def slow_trial(task: TrialTask) -> TrialRecord:
    """Test double: :func:`seeded_trial` after 0.4 s of sleep (room to interrupt a run)."""
    time.sleep(0.4)
    return seeded_trial(task)
