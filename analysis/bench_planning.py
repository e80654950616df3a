"""Benchmark: the single-grasp and pick-and-place planners on perceived tasks of a seeded scenario set.

For every scenario of the set (default ``perception-default`` of ``sim/scenarios.toml``: 24
scenes over the paper's cables and 1-4 slots, each without and with L515-like noise) it renders
and perceives the scene as ``nailkit perceive`` does, then plans it with the default design and
the scenario's cable ``--repeat`` times (after one warm-up run, so imports and first-call costs
are not counted). Per task it prints the planning time (median of the repeats), the JSON export
time, the chosen node, the number of adjust steps and waypoints, or the planning error; then the
pick-and-place baseline's planning time (one call plans one slot: the slowest slot's median) and
the slots it could not plan (a cable too short to reach a slot with its slack); then the
median / p95 / max planning time of each strategy against the < 5 ms target.

    MUJOCO_GL=egl python analysis/bench_planning.py [--set perception-default] [--repeat 50] [--design NAME]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from nailkit.cables import load_cable  # noqa: E402
from nailkit.errors import NailkitError, PerceptionError  # noqa: E402
from nailkit.geometry.design import load_design  # noqa: E402
from nailkit.planning.pick_and_place import plan_pick_and_place  # noqa: E402
from nailkit.planning.single_grasp import plan_single_grasp  # noqa: E402
from nailkit.routing.observe import perceive_scene  # noqa: E402
from nailkit.routing_world.scenario import scenario_set  # noqa: E402
from nailkit.units import s_to_ms  # noqa: E402

TARGET_MS = 5.0
"""Planning time per task the issue aims at, ms."""


def median_ms(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(s_to_ms(np.median(times)))


def time_pick_and_place(task, design, cable, repeat: int) -> dict:
    """Pick-and-place: the slowest slot's median planning time (ms) and the slots that could not be planned."""
    times, failed = [], []
    for j in range(1, len(task.slots) + 1):
        try:
            plan_pick_and_place(task, design, cable, j)  # warm-up
        except NailkitError:
            failed.append(j)
            continue
        times.append(median_ms(lambda: plan_pick_and_place(task, design, cable, j), repeat))
    return ({"pnp_ms": max(times)} if times else {}) | {"pnp_failed": failed}


def run_task(scenario, design, repeat: int) -> dict:
    """Perceive one scene, then time planning it."""
    row = {"seed": scenario.seed, "cable": scenario.cable, "slots": scenario.n_slots, "noise": scenario.noise}
    try:
        perception = perceive_scene(scenario).perception
    except PerceptionError as exc:
        row["error"] = f"perception: {exc}"
        return row
    task, cable = perception.config, load_cable(scenario.cable)
    row.update(time_pick_and_place(task, design, cable, repeat))
    try:
        plan = plan_single_grasp(task, design, cable)  # warm-up
    except NailkitError as exc:
        row["error"] = str(exc)
        return row
    row["plan_ms"] = median_ms(lambda: plan_single_grasp(task, design, cable), repeat)
    row["json_ms"] = median_ms(plan.to_json, max(1, repeat // 5))
    row.update(node=plan.vote.node_index, adjust=len(plan.adjust_steps), waypoints=len(plan.routing.waypoints),
               duration_s=plan.routing.duration_s)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", default="perception-default", help="scenario set of sim/scenarios.toml")
    parser.add_argument("--repeat", type=int, default=50, help="planning runs per task (timing median)")
    parser.add_argument("--design", default="robotiq-2f140-default", help="nail design")
    args = parser.parse_args()
    design = load_design(args.design)
    rows = []
    print(
        f"{'seed':>5} {'cable':<16} {'K':>2} {'noise':<5} {'plan ms':>8} {'json ms':>8} {'node':>4} {'adjust':>6} "
        f"{'wps':>4} {'route s':>7} {'p&p ms':>7} p&p unplanned"
    )
    for scenario in scenario_set(args.set):
        row = run_task(scenario, design, args.repeat)
        rows.append(row)
        head = f"{row['seed']:>5} {row['cable']:<16} {row['slots']:>2} {row['noise']:<5}"
        pnp = f"{row.get('pnp_ms', float('nan')):7.3f} {row.get('pnp_failed') or '-'}"
        if "error" in row:
            print(f"{head} ERROR {row['error']} | p&p {pnp}")
        else:
            print(f"{head} {row['plan_ms']:8.3f} {row['json_ms']:8.3f} {row['node']:>4} {row['adjust']:>6} "
                  f"{row['waypoints']:>4} {row['duration_s']:7.1f} {pnp}")
    planned = np.array([r["plan_ms"] for r in rows if "plan_ms" in r])
    failed = [r for r in rows if "error" in r]
    print(f"\nplanned {len(planned)} of {len(rows)} tasks ({len(failed)} errors); "
          f"with adjust steps: {sum(1 for r in rows if r.get('adjust'))}")
    pnp = np.array([r["pnp_ms"] for r in rows if "pnp_ms" in r])
    print(
        f"pick-and-place: planned {pnp.size} tasks; slots not planned: "
        f"{sum(len(r.get('pnp_failed', ())) for r in rows)}"
    )
    for name, times in (("single-grasp", planned), ("pick-and-place (per slot)", pnp)):
        if times.size:
            print(
                f"{name} planning time: median {np.median(times):.3f} ms, p95 {np.percentile(times, 95):.3f} ms, "
                f"max {times.max():.3f} ms; target < {TARGET_MS:g} ms: {'PASS' if times.max() < TARGET_MS else 'MISS'}"
            )


if __name__ == "__main__":
    main()
