"""End-to-end routing benchmark: seeds 1..N x K slots x catalogue cables x strategies x robots, L515 noise.

A thin front end over :func:`nailkit.routing.benchmark.run_routing_benchmark`, as ``nailkit bench``
is: the folder's settings are pinned in ``OUT/bench.json`` (another benchmark's folder is refused),
one run at a time holds ``OUT`` (spawned worker processes, ``--workers``; resumable: finished
trials in ``OUT/trials`` of the same configuration, code revision and MuJoCo version are kept), then
prints per trial and per cable the successes
x/N, the failure reasons (A folded, B misaligned, C other), the mean wall time of a trial and the
real-time factor. Default cables: the medium- and high-rigidity ones (the issue's acceptance
set); ``--all`` adds the low-rigidity ropes. Robots: the UR10-like arm by default; ``--robots ur10
floating`` runs every trial on both and prints how often they agree and their wall-time ratio.
``--scenario-set NAME`` runs the scenes of a scenario set instead (e.g. ``routing-aligned``: the
slots along a gently turning route).

    MUJOCO_GL=egl python analysis/bench_routing.py --seeds 3 --cables usb-6mm pvc-hose-14mm --out /tmp/routing
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from nailkit.cables import cable_catalogue  # noqa: E402
from nailkit.errors import NailkitError  # noqa: E402
from nailkit.routing.bench import TrialTask, bench_folder, make_tasks  # noqa: E402
from nailkit.routing.benchmark import TRIALS_PER_PAIR, run_routing_benchmark  # noqa: E402
from nailkit.planning.plan import SINGLE_GRASP, STRATEGIES  # noqa: E402
from nailkit.routing.tables import REASON_LETTERS  # noqa: E402
from nailkit.routing.trial import BenchSettings, TrialConfig, trial_design  # noqa: E402
from nailkit.routing_world.robots import ROBOTS, UR10  # noqa: E402
from nailkit.routing_world.scenario import scenario_set  # noqa: E402



def default_cables(include_low: bool) -> list[str]:
    return [name for name, cable in sorted(cable_catalogue().items()) if include_low or cable.rigidity != "low"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=TRIALS_PER_PAIR, help=f"seeds 1..N (default {TRIALS_PER_PAIR})")
    parser.add_argument("--slots", type=int, default=BenchSettings.n_slots,
                        help=f"slots K (default {BenchSettings.n_slots})")
    parser.add_argument("--cables", nargs="*", help="cable names (default: medium and high rigidity)")
    parser.add_argument("--all", action="store_true", help="add the low-rigidity cables")
    parser.add_argument("--noise", default=TrialConfig.noise, help=f"depth noise model (default {TrialConfig.noise})")
    parser.add_argument("--design", help="design TOML or shipped name (default: the shipped default)")
    parser.add_argument("--strategies", nargs="*", default=[SINGLE_GRASP], choices=STRATEGIES,
                        help="strategies (default: single-grasp)")
    parser.add_argument("--robots", nargs="*", default=[UR10], choices=ROBOTS, help="robots (default: ur10)")
    parser.add_argument(
        "--scenario-set",
        help="run the scenes of this scenario set of sim/scenarios.toml (their seeds, "
        "cables, slots, noise and layout rules) instead of seeds x cables",
    )
    parser.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--out", type=Path, required=True, help="benchmark folder (records in OUT/trials)")
    args = parser.parse_args()
    _, design = trial_design(args.design)
    if args.scenario_set:
        scenes = scenario_set(args.scenario_set)
        slots = {scene.n_slots for scene in scenes}
        if len(slots) != 1:
            parser.error(
                f"--scenario-set {args.scenario_set}: its scenes have {sorted(slots)} slots; one count is needed"
            )
        args.slots = slots.pop()
        tasks = [TrialTask(design, scene.cable, scene.seed, strategy, robot, scene.noise).validate()
                 for robot in args.robots for strategy in args.strategies for scene in scenes]
    else:
        cables = args.cables or default_cables(args.all)
        tasks = [task for robot in args.robots
                 for task in make_tasks(design, cables, range(1, args.seeds + 1), args.strategies, robot, args.noise)]
    started = time.perf_counter()
    try:
        with bench_folder(args.out) as out:
            result = run_routing_benchmark(out, tasks, BenchSettings(args.slots, args.design, args.scenario_set),
                                           workers=args.workers)
    except NailkitError as exc:
        sys.exit(f"bench_routing: error: {exc}")
    by_cable = defaultdict(list)
    for task, record in zip(tasks, result.records):
        by_cable[(task.cable, task.strategy, task.robot)].append(record)
        reason = (
            "ok"
            if record.success
            else f"{REASON_LETTERS[record.failure_reason]} {record.failure_detail.get('text', '')}"
        )
        print(
            f"{task.cable:16s} {task.strategy:14s} {task.robot:8s} seed {task.seed:3d}: "
            f"{record.slots_routed}/{args.slots} slots, "
            f"{record.wall_time_s:6.1f} s wall, RTF {record.real_time_factor:.2f} | {reason}"
        )
    print(
        f"\n{'cable':16s} {'strategy':14s} {'robot':8s} {'success':>8s} {'A':>3s} {'B':>3s} {'C':>3s} {'wall s':>7s} "
        f"{'RTF':>5s}"
    )
    total = Counter()
    for (cable, strategy, robot), records in by_cable.items():
        reasons = Counter(REASON_LETTERS[r.failure_reason] for r in records if not r.success)
        ok = sum(r.success for r in records)
        total.update(reasons)
        total["ok"] += ok
        total["n"] += len(records)
        wall = sum(r.wall_time_s for r in records) / len(records)
        rtf = sum(r.sim_time_s for r in records) / sum(r.wall_time_s for r in records)
        print(
            f"{cable:16s} {strategy:14s} {robot:8s} {ok:>3d}/{len(records):<4d} {reasons['A']:3d} {reasons['B']:3d} "
            f"{reasons['C']:3d} "
            f"{wall:7.1f} {rtf:5.2f}"
        )
    print(
        f"{'all':16s} {'':14s} {'':8s} {total['ok']:>3d}/{total['n']:<4d} {total['A']:3d} {total['B']:3d} "
        f"{total['C']:3d}"
        f"   ({result.ran} run, {result.skipped} kept, {time.perf_counter() - started:.0f} s in all)"
    )
    if len(args.robots) > 1:
        compare_robots(tasks, result.records, args.robots)


def compare_robots(tasks, records, robots) -> None:
    """Per pair of robots: trials with the same outcome (success and slots routed) and the wall-time ratio."""
    outcome = {(t.cable, t.seed, t.strategy, t.robot): r for t, r in zip(tasks, records)}
    first = robots[0]
    for other in robots[1:]:
        pairs = [(r, outcome[key[:3] + (other,)]) for key, r in outcome.items() if key[3] == first]
        same = sum((a.success, a.slots_routed) == (b.success, b.slots_routed) for a, b in pairs)
        ratio = sum(b.wall_time_s for _, b in pairs) / sum(a.wall_time_s for a, _ in pairs)
        successes = (sum(a.success for a, _ in pairs), sum(b.success for _, b in pairs))
        print(f"{other} against {first}: same outcome in {same}/{len(pairs)} trials, successes {successes[1]} against "
              f"{successes[0]}, wall time x{ratio:.2f}")


if __name__ == "__main__":
    main()
