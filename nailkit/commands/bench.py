"""``nailkit bench``: the routing benchmark (cables x seeds x strategies), its tables, figures and HTML report.

Thin over :mod:`nailkit.routing.bench` (tasks, resumable run, local pool or Ray),
:mod:`nailkit.routing.tables` and :mod:`nailkit.routing.report`: the design is exported into
``OUT/design`` for the report's render, and one success and one failure per strategy are run
again with a video into ``OUT/media/<task stem>.mp4`` (kept across re-runs).
"""

from __future__ import annotations

from pathlib import Path

from nailkit.errors import DesignError
from nailkit.limits import MAX_BENCH_TRIALS, MAX_SEED
from nailkit.routing_world.robots import ROBOTS

DESIGN_FOLDER = "design"


def add_arguments(parser) -> None:
    from nailkit.flags import add_variant_flags
    from nailkit.planning.plan import STRATEGIES
    from nailkit.routing.bench import EXECUTORS
    from nailkit.routing.benchmark import TRIALS_PER_PAIR
    from nailkit.routing.trial import BenchSettings, TrialConfig

    strategies = ",".join(STRATEGIES)
    parser.add_argument(
        "--design", metavar="D.toml", help="nail design TOML or shipped name (default: the shipped default design)"
    )
    parser.add_argument("--cables", default="all", help="all, or catalogue names separated by commas (default: all)")
    parser.add_argument("--trials", type=int, default=TRIALS_PER_PAIR,
                        help=f"trials (seeds) per cable and strategy (default: {TRIALS_PER_PAIR})")
    parser.add_argument("--seed-base", type=int, default=1, help="first seed; trial n uses seed S + n (default: 1)")
    parser.add_argument("--slots", type=int, default=BenchSettings.n_slots,
                        help=f"slots K of every scene, 1-4 (default: {BenchSettings.n_slots})")
    parser.add_argument("--strategies", default=strategies, help=f"comma-separated (default: {strategies})")
    parser.add_argument(
        "--robot", default=TrialConfig.robot, choices=ROBOTS,
        help="robot: ur10 (default, the UR10-like arm) or floating (the hand on a mocap weld, without the arm)",
    )
    parser.add_argument("--workers", type=int, default=1, help="parallel trials (default: 1)")
    parser.add_argument(
        "--executor",
        default=EXECUTORS[0],
        choices=EXECUTORS,
        help="local process pool or a Ray cluster (RAY_ADDRESS, else a local instance; extra nailkit[ray])",
    )
    parser.add_argument(
        "--out", metavar="DIR", default="bench",
        help="benchmark folder (default: ./bench); re-runs skip finished trials",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_variant_flags(parser, "every trial runs")


def parse_names(flag: str, text: str, known) -> list[str]:
    """Comma-separated names, each one of ``known``, in order, without repeats."""
    names = [n.strip() for n in text.split(",")]
    if "" in names:
        raise DesignError(flag, text, "has an empty name (two commas in a row, or a comma at an end)")
    unknown = [n for n in names if n not in known]
    if not names or unknown or len(set(names)) != len(names):
        raise DesignError(flag, text, f"must be distinct names separated by commas, of: {', '.join(known)}")
    return names


def bench_cables(text: str) -> list[str]:
    from nailkit.cables import cable_catalogue

    known = sorted(cable_catalogue())
    return known if text == "all" else parse_names("--cables", text, known)


def check_counts(args, n_cables: int, n_strategies: int) -> None:
    for flag, value, low in (
        ("--trials", args.trials, 1),
        ("--seed-base", args.seed_base, 0),
        ("--workers", args.workers, 1),
    ):
        if value < low:
            raise DesignError(flag, value, f"must be >= {low}")
    last = args.seed_base + args.trials - 1
    if last > MAX_SEED:
        raise DesignError("--seed-base", args.seed_base, f"leaves no room for --trials {args.trials}: the last seed "
                          f"{last} is above {MAX_SEED} (MAX_SEED)")
    total = args.trials * n_cables * n_strategies
    if total > MAX_BENCH_TRIALS:
        raise DesignError("trials x cables x strategies", total, f"must be at most {MAX_BENCH_TRIALS} per run "
                          "(MAX_BENCH_TRIALS)")


def export_for_report(design, design_arg: str | None, out: Path) -> Path:
    """The design's STL export in ``OUT/design`` (made once; the report renders it)."""
    from nailkit.geometry.design import design_path
    from nailkit.geometry.export import ExportOptions, export_design, read_manifest

    folder = out / DESIGN_FOLDER
    if read_manifest(folder) is None:
        export_design(
            design, folder, ExportOptions(formats=("stl",)), design_toml=design_path(design_arg or design.name)
        )
    return folder


def example_videos(records, strategies, settings, media: Path, executor: str, workers: int) -> list[Path]:
    """Run one success and one failure per strategy again with a video (``media/<task stem>.mp4``, kept if there),
    on the benchmark's workers; a re-run that ends otherwise than its record is said on stderr."""
    import functools
    import sys

    from nailkit.routing.bench import running, task_of
    from nailkit.routing.benchmark import video_path, video_trial
    from nailkit.routing.report import pick_examples, task_stem

    examples = [r for strategy in strategies for r in pick_examples(records, strategy) if r is not None]
    videos = [video_path(media, task_of(r)) for r in examples]
    missing = {task_of(r): r for r, path in zip(examples, videos) if not path.is_file()}
    if missing:
        media.mkdir(parents=True, exist_ok=True)
        with running(functools.partial(video_trial, settings, media), missing, executor, workers) as finished:
            for task, again in finished:
                first = missing[task]
                if (again.success, again.slots_routed, again.failure_reason) != (
                        first.success, first.slots_routed, first.failure_reason):
                    print(f"warning: the video's re-run of {task_stem(first)} ended otherwise than the benchmark's "
                          f"trial ({again.slots_routed} slots, {again.failure_reason or 'routed'} against "
                          f"{first.slots_routed}, {first.failure_reason or 'routed'})", file=sys.stderr)
    return videos


def run(args) -> int:
    from nailkit.interrupts import Interrupted
    from nailkit.routing.pairs import check_routable
    from nailkit.routing.bench import TRIALS_FOLDER, bench_folder, make_tasks
    from nailkit.routing.benchmark import run_routing_benchmark
    from nailkit.routing.report import MEDIA_FOLDER, write_report
    from nailkit.routing.results import write_results
    from nailkit.routing.tables import TABLE_MD, write_tables
    from nailkit.routing_world.scenario import Scenario
    from nailkit.planning.plan import STRATEGIES
    from nailkit.routing.trial import BenchSettings, TrialConfig, trial_design

    from nailkit.routing.settings import chosen_settings

    routing = chosen_settings(args.settings, args.retries)
    cables = bench_cables(args.cables)
    strategies = parse_names("--strategies", args.strategies, STRATEGIES)
    check_counts(args, len(cables), len(strategies))
    for strategy in strategies:  # each is checked as it is built
        TrialConfig(seed=args.seed_base, n_slots=args.slots, robot=args.robot, strategy=strategy, settings=routing)
    Scenario(seed=args.seed_base, cable=cables[0], n_slots=args.slots, noise=TrialConfig.noise)
    design, ref = trial_design(args.design)
    check_routable(design, cables, strategies)  # a pair the nails cannot hold is a bad input, not a C failure
    settings = BenchSettings(n_slots=args.slots, design=args.design, routing=routing)
    seeds = range(args.seed_base, args.seed_base + args.trials)
    tasks = make_tasks(ref, cables, seeds, strategies, args.robot, TrialConfig.noise)  # the L515 of the paper
    with bench_folder(args.out) as out:  # one benchmark at a time in OUT
        try:
            result = run_routing_benchmark(out, tasks, settings, executor=args.executor, workers=args.workers,
                                           progress=not args.no_progress)
        except Interrupted as exc:  # the trials in flight are lost, the rest kept
            kept = len(list((out / TRIALS_FOLDER).glob("*.json")))
            exc.outcomes.append(f"{kept} finished trials kept in {out / TRIALS_FOLDER}; a re-run resumes")
            raise
        records = list(result.records)
        written = write_tables(out, records)
        written.append(write_results(out, records))  # OUT/results.json: the tables and what produced them
        design_dir = export_for_report(design, args.design, out)
        example_videos(records, strategies, settings, out / MEDIA_FOLDER, args.executor, args.workers)
        report = write_report(out, records, design_dir=design_dir)
    print(f"bench {ref.name}: {len(tasks)} trials ({result.ran} run, {result.skipped} kept), "
          f"{result.successes} successes; {args.slots} slots, robot {args.robot}; variant {routing.variant} "
          f"(layout {routing.layout})")
    print((out / TABLE_MD).read_text().rstrip())
    print(f"wrote {', '.join(str(p) for p in [*written, report])}")
    return 0
