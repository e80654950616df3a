"""The routing benchmark of a folder: its pinned settings and its trials, behind ``nailkit bench`` and
``analysis/bench_routing.py`` alike.

:func:`run_routing_benchmark` pins ``OUT/bench.json`` (:func:`pinned_settings`: the
:class:`~nailkit.routing.trial.BenchSettings`, the design, robots, strategies and noise models
of the tasks, plus the provenance of this run) and maps
:func:`~nailkit.routing.trial.bench_trial` over the tasks with
:func:`~nailkit.routing.bench.run_benchmark`, each record digested over the exact
:class:`~nailkit.routing.trial.TrialConfig` it runs. Call it inside
:func:`~nailkit.routing.bench.bench_folder` (one benchmark per folder at a time).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from pathlib import Path

from nailkit.errors import DesignError
from nailkit.provenance import provenance
from nailkit.routing.bench import BenchResult, TrialTask, pin_settings, run_benchmark
from nailkit.routing.record import TrialRecord
from nailkit.routing.trial import BenchSettings, bench_config, bench_trial, run_trial

TRIALS_PER_PAIR = 5
"""Default trials (seeds) per cable and strategy of a benchmark run (``nailkit bench --trials``,
``analysis/bench_routing.py --seeds``)."""


def pinned_settings(settings: BenchSettings, tasks: Sequence[TrialTask]) -> dict:
    """What every trial of the folder shares: ``settings`` (all of it but the design's spelling), the design's
    name and hash, and the tasks' robots, strategies and noise models (sorted)."""
    designs = {(t.design.name, t.design.sha256) for t in tasks}
    if len(designs) != 1:
        raise DesignError("tasks", len(designs), "must all run one design")
    (name, sha256), = designs
    values = {k: v for k, v in dataclasses.asdict(settings).items() if k != "design"}
    return {**values, "design_name": name, "design_sha256": sha256, "robots": sorted({t.robot for t in tasks}),
            "strategies": sorted({t.strategy for t in tasks}), "noise": sorted({t.noise for t in tasks})}


def trial_config(settings: BenchSettings, task: TrialTask) -> dict:
    """The whole configuration one trial runs (``TrialConfig.to_dict()``), digested into its record."""
    return bench_config(settings, task).to_dict()


def video_path(media: Path, task: TrialTask) -> Path:
    """Where a task's example video goes: ``media/<task stem>.mp4``."""
    return media / f"{Path(task.file_name).stem}.mp4"


def video_trial(settings: BenchSettings, media: Path, task: TrialTask) -> TrialRecord:
    """:func:`~nailkit.routing.trial.bench_trial` again, with its video written to :func:`video_path`."""
    return run_trial(dataclasses.replace(bench_config(settings, task), video=str(video_path(media, task))))


def run_routing_benchmark(out: str | Path, tasks: Sequence[TrialTask], settings: BenchSettings,
                          executor: str = "local", workers: int = 1, progress: bool = True) -> BenchResult:
    """Pin ``OUT``'s settings (another benchmark's folder is refused) and run the tasks' routing trials there."""
    if not tasks:
        raise DesignError("tasks", 0, "need at least one trial")
    pin_settings(out, pinned_settings(settings, tasks), provenance())
    return run_benchmark(tasks, functools.partial(bench_trial, settings), out, executor=executor, workers=workers,
                         progress=progress, config_of=functools.partial(trial_config, settings))
