"""``nailkit demo``: the main job on the shipped default design, as a list of small sections.

Each section takes the :class:`DemoContext`, writes its files under ``ctx.out_dir`` and
returns its summary lines; :data:`SECTIONS` lists them in order. The summary of every
section is printed as the section ends and saved as ``summary.txt``; while it runs, every step
(a section, each routing trial) prints a line on stderr when it starts and when it ends, with the
time it took (a routing trial takes minutes).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO


@dataclass
class Steps:
    """Progress lines of the running demo on ``stream``: ``[elapsed s] step ...`` and ``[...] step: outcome (s)``."""

    stream: TextIO = field(default_factory=lambda: sys.stderr)
    start_s: float = field(default_factory=time.perf_counter)

    def say(self, text: str) -> None:
        print(f"[{time.perf_counter() - self.start_s:6.1f} s] {text}", file=self.stream, flush=True)

    @contextlib.contextmanager
    def step(self, what: str) -> Iterator[list[str]]:
        """Announce ``what``, run the block, then print what the block appended to the yielded list, and its time."""
        began, outcome = time.perf_counter(), []
        self.say(f"{what} ...")
        yield outcome
        self.say(f"{what}: {'; '.join(outcome) or 'done'} ({time.perf_counter() - began:.1f} s)")


@dataclass(frozen=True)
class DemoContext:
    """What every demo section gets."""

    out_dir: Path
    """Output folder of the demo."""
    design: object
    """The validated default NailDesign."""
    design_toml: Path
    """Its TOML file."""
    steps: Steps = field(default_factory=Steps)
    """Where a section reports its steps as they run."""


def trial_outcome(record) -> str:
    """One line for a routing trial's outcome: success, or failed with the score's reason and its text."""
    routed = f"{record.slots_routed}/{len(record.slots_truth)} slots routed"
    if record.success:
        return f"success, {routed}"
    text = (record.failure_detail or {}).get("text") or "no detail recorded"
    return f"failed ({record.failure_reason}: {text}), {routed}"


def nail_set_section(ctx: DemoContext) -> list[str]:
    """The printable 2+1 nail set with its manifest and printability report, in ``nails/``."""
    from nailkit.geometry.export import export_design, summary_lines

    folder = ctx.out_dir / "nails"
    manifest = export_design(ctx.design, folder, design_toml=ctx.design_toml)
    return ["== printable nail set", *summary_lines(manifest), f"files: {folder}/ (manifest.json, report.txt)"]


def model_section(ctx: DemoContext) -> list[str]:
    """The force-stroke model swept over the design's cables: CSVs, five figures, a recommendation, in ``model/``."""
    from nailkit.cables import cable_catalogue
    from nailkit.model.report import sweep_summary_lines
    from nailkit.model.study import SweepConfig, design_cables, run_sweep

    folder = ctx.out_dir / "model"
    config = SweepConfig(design=ctx.design, cables=design_cables(ctx.design, cable_catalogue().values()))
    result = run_sweep(config, folder)
    return ["== force-stroke model (analytic, paper Eqs. 1-8)", *sweep_summary_lines(config, result, folder)]


def force_validation_section(ctx: DemoContext) -> list[str]:
    """MuJoCo contact forces against the model for the demo's cable (rigid, frictionless), in ``sim/``."""
    from nailkit.cables import load_cable
    from nailkit.sim.force_validation import validate_force
    from nailkit.sim.report import header_line, summary_lines
    from nailkit.sim.validation_plot import plot_validation

    folder = ctx.out_dir / "sim"
    folder.mkdir(parents=True, exist_ok=True)
    result = validate_force(ctx.design, load_cable(DEMO_CABLE), count=10)
    plot_validation(result, folder / "validate_force.png")
    return ["== MuJoCo force validation", header_line(result), *summary_lines(result),
            f"plot: {folder / 'validate_force.png'}"]


def pickup_section(ctx: DemoContext) -> list[str]:
    """Picking the flexible cable off the table with the nails, and the flat pads' least holding force."""
    from nailkit.cables import load_cable
    from nailkit.sim.pickup import PickupSettings, flat_force_search, run_pickup
    from nailkit.sim.report import nails_vs_flat_lines, pickup_lines

    cable, settings = load_cable(DEMO_CABLE), PickupSettings()
    nails = run_pickup(ctx.design, cable, settings, "nails")
    flat = flat_force_search(ctx.design, cable, settings)
    return ["== pickup from the table (flexible cable)", *pickup_lines(nails), *nails_vs_flat_lines(nails, flat)]


def perception_section(ctx: DemoContext) -> list[str]:
    """One seeded routing scene seen by the RGB-D camera, perceived into a task configuration."""
    from nailkit.perception.overlay import write_overlay
    from nailkit.routing.observe import perceive_scene, report_lines
    from nailkit.routing.trial import TrialConfig
    from nailkit.routing_world.scenario import DEFAULT_LAYOUT, declared_layout

    folder = ctx.out_dir / "perception"
    folder.mkdir(parents=True, exist_ok=True)
    # the routing trials' scene: the default declared layout
    scenario = declared_layout(DEFAULT_LAYOUT).scenario(DEMO_SEED, DEMO_CABLE, DEMO_SLOTS, TrialConfig.noise)
    observed = perceive_scene(scenario)
    write_overlay(folder / "overlay.png", observed.frame.rgb, observed.frame.camera, observed.perception.config)
    return ["== routing world and RGB-D perception", *report_lines(observed), f"overlay: {folder / 'overlay.png'}"]


def routing_section(ctx: DemoContext) -> list[str]:
    """One single-grasp and one pick-and-place trial (UR10-like arm) with videos, their tables and report, in
    ``routing/``."""
    from nailkit.routing.bench import TRIALS_FOLDER, make_tasks
    from nailkit.routing.report import MEDIA_FOLDER, write_report
    from nailkit.routing.tables import write_tables
    from nailkit.planning.plan import STRATEGIES
    from nailkit.routing.trial import TrialConfig, run_trial, trial_design
    from nailkit.routing.record import summary_text

    folder = ctx.out_dir / "routing"
    for sub in (TRIALS_FOLDER, MEDIA_FOLDER):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    _, ref = trial_design(None)
    lines, records = ["== routing trials (UR10-like arm, wrist-camera perception, MuJoCo)"], []
    for task in make_tasks(ref, [DEMO_CABLE], [DEMO_SEED], STRATEGIES, TrialConfig.robot, TrialConfig.noise):
        stem = Path(task.file_name).stem
        what = f"routing: {task.strategy} trial ({DEMO_CABLE}, seed {DEMO_SEED}, {DEMO_SLOTS} slots)"
        with ctx.steps.step(what) as done:
            record = run_trial(TrialConfig(seed=DEMO_SEED, cable=DEMO_CABLE, n_slots=DEMO_SLOTS, strategy=task.strategy,
                                           video=str(folder / MEDIA_FOLDER / f"{stem}.mp4")))
            record.write(folder / TRIALS_FOLDER / task.file_name)
            done.append(trial_outcome(record))
        records.append(record)
        lines.append(summary_text(record))
    with ctx.steps.step("routing: tables, figures and report"):
        write_tables(folder, records)
        report = write_report(folder, records, design_dir=ctx.out_dir / "nails")
    return [*lines, f"report: {report}; videos: {folder / MEDIA_FOLDER}/"]


DEMO_CABLE = "usb-6mm"
"""Catalogue cable of the simulation sections."""
DEMO_SEED = 1
"""Seed of the perception scene and of the routing trials."""
DEMO_SLOTS = 3
"""Slots K of the routing trials."""

SECTIONS: tuple[Callable[[DemoContext], list[str]], ...] = (
    nail_set_section,
    model_section,
    force_validation_section,
    pickup_section,
    perception_section,
    routing_section,
)
"""Demo sections, run in order."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from nailkit.flags import out_path

    parser.add_argument("--out", type=out_path, default=Path("out/demo"), help="output folder (default ./out/demo)")


def run(args: argparse.Namespace) -> int:
    from nailkit.geometry.design import default_design, shipped_design_path
    from nailkit.files import atomic_write

    design = default_design()
    ctx = DemoContext(out_dir=args.out, design=design, design_toml=shipped_design_path(design.name))
    lines: list[str] = [f"nailkit demo: default design {design.name} -> {args.out}/"]
    print(lines[0], flush=True)
    for section in SECTIONS:
        with ctx.steps.step(section.__name__.removesuffix("_section").replace("_", " ")):
            found = section(ctx)
        print("\n".join(found), flush=True)
        lines.extend(found)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write(args.out / "summary.txt", ("\n".join(lines) + "\n").encode())
    return 0
