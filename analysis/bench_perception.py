"""Benchmark: accuracy and speed of RGB-D perception over a seeded scenario set.

For every scenario of the set (default ``perception-default`` of ``sim/scenarios.toml``: 24
scenes over the paper's cables and 1-4 slots, each without and with L515-like noise) it
builds and settles the world, renders one 640x480 RGB-D frame, runs perception ``--repeat``
times on it and scores it against the simulator truth. ``--set`` picks another set, e.g.
``routing-paper`` (scenes whose cable passes inside a slot's collision circle are summarised
apart from the others: "near" / "clear"). Per noise model (and near / clear) it prints

* slot centre error (median, p95, max, mm) and slot axis error (median, p95, max, deg),
* node mean distance to the true centreline (median, p95, max over scenes, mm),
* ordering from the fixed end (scenes passing), cable length error (|median|, p95, max, %),
* perception time per frame (wall: median, p95, max of the per-frame median over ``--repeat``
  runs; and process CPU time, which a loaded machine inflates less) and per stage,
* render time per frame (RGB + depth; the GL context is created once per world, not timed) and
  the time to apply the sensor noise,

then the acceptance targets (slot centre median <= 3 mm and p95 <= 6 mm, axis <= 3 deg, node
mean distance <= 2 mm, ordered, length error <= 3 %, perception < 100 ms) as PASS / MISS.

``--layout NAME`` takes the scenes of a declared layout instead (``[layout.NAME]`` of ``sim/scenarios.toml``, as
``nailkit bench --settings`` draws them: seeds 1..``--seeds``, a trial's default slots (3) and noise (L515), the
``--cables``); every scene
with a node farther than :data:`NODE_OFF_MM` from the true centreline is listed.

    MUJOCO_GL=egl python analysis/bench_perception.py [--set perception-default] [--repeat 3] [--json FILE]
    MUJOCO_GL=egl python analysis/bench_perception.py --set routing-paper
    MUJOCO_GL=egl python analysis/bench_perception.py --layout paper-gentle-roomy --seeds 10 --repeat 1 \
        --cables usb-4mm,usb-6mm,pvc-hose-14mm,pvc-hose-20mm,nylon-rope-14mm,nylon-rope-20mm,nylon-rope-24mm
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from nailkit.errors import PerceptionError  # noqa: E402
from nailkit.perception.evaluate import score_world  # noqa: E402
from nailkit.routing.observe import cable_segmenter, perceive_frame  # noqa: E402
from nailkit.routing.trial import TrialConfig  # noqa: E402
from nailkit.cables import cable_catalogue  # noqa: E402
from nailkit.routing_world.scenario import declared_layout, scenario_set  # noqa: E402
from nailkit.routing_world.world import build_world  # noqa: E402
from nailkit.units import m_to_mm, s_to_ms  # noqa: E402

NODE_OFF_MM = 8.0
"""A scene with a node this far from the true centreline is listed by name, mm."""
TARGETS = {
    "slot centre median mm": 3.0, "slot centre p95 mm": 6.0, "slot axis max deg": 3.0,
    "node mean distance max mm": 2.0, "length error max %": 3.0, "perception median ms": 100.0,
}


def run_scene(scenario, repeat: int) -> dict:
    """Build, render, perceive (``repeat`` times) and score one scene."""
    start = time.perf_counter()
    world = build_world(scenario)
    build_s = time.perf_counter() - start
    with world.renderer() as renderer:
        renderer.render(world.data)  # warm-up: first frame after the GL context
        start = time.perf_counter()
        clean = renderer.render(world.data)
        render_ms = s_to_ms(time.perf_counter() - start)
    start = time.perf_counter()
    frame = world.degrade(clean)
    noise_ms = s_to_ms(time.perf_counter() - start)
    segmenter = cable_segmenter(scenario)
    row = {"scenario": scenario.to_dict(), "build_s": build_s, "render_ms": render_ms, "noise_ms": noise_ms}
    runs, cpu_ms = [], []
    try:
        for _ in range(repeat):
            cpu = time.process_time()
            runs.append(perceive_frame(world, frame, segmenter=segmenter))
            cpu_ms.append(s_to_ms(time.process_time() - cpu))
    except PerceptionError as exc:
        row["error"] = str(exc)
        return row
    row["timing_ms"] = {k: float(np.median([r.timing_ms[k] for r in runs])) for k in runs[0].timing_ms}
    row["cpu_ms"] = float(np.median(cpu_ms))
    row["score"] = score_world(runs[0].config, world.truth).to_dict()
    return row


def summarise(rows: list[dict]) -> dict:
    ok = [r for r in rows if "score" in r]
    centre = m_to_mm(np.concatenate([r["score"]["slot_centre_errors_m"] for r in ok]))
    axis = np.concatenate([r["score"]["slot_axis_errors_deg"] for r in ok])
    node = m_to_mm([r["score"]["node_mean_distance_m"] for r in ok])
    node_max = m_to_mm([r["score"]["node_max_distance_m"] for r in ok])
    length = 100 * np.abs([r["score"]["length_error"] for r in ok])
    fixed = m_to_mm([r["score"]["fixed_end_error_m"] for r in ok])
    total = np.array([r["timing_ms"]["total"] for r in ok])
    stats = {
        "scenes": len(rows),
        "perceived": len(ok),
        "slots": int(len(centre)),
        "slot centre median mm": float(np.median(centre)),
        "slot centre p95 mm": float(np.percentile(centre, 95)),
        "slot centre max mm": float(centre.max()),
        "slot axis median deg": float(np.median(axis)),
        "slot axis p95 deg": float(np.percentile(axis, 95)),
        "slot axis max deg": float(axis.max()),
        "node mean distance median mm": float(np.median(node)),
        "node mean distance p95 mm": float(np.percentile(node, 95)),
        "node mean distance max mm": float(node.max()),
        "node max distance max mm": float(node_max.max()),
        "ordered scenes": int(sum(r["score"]["ordered"] for r in ok)),
        "length error median %": float(np.median(length)),
        "length error p95 %": float(np.percentile(length, 95)),
        "length error max %": float(length.max()),
        "fixed end error median mm": float(np.median(fixed)),
        "fixed end error max mm": float(fixed.max()),
        "perception median ms": float(np.median(total)),
        "perception p95 ms": float(np.percentile(total, 95)),
        "perception max ms": float(total.max()),
        "perception CPU median ms": float(np.median([r["cpu_ms"] for r in ok])),
        "render median ms": float(np.median([r["render_ms"] for r in rows])),
        "sensor noise median ms": float(np.median([r["noise_ms"] for r in rows])),
        "build+settle median s": float(np.median([r["build_s"] for r in rows])),
    }
    for stage in ok[0]["timing_ms"]:
        if stage != "total":
            stats[f"stage {stage} median ms"] = float(np.median([r["timing_ms"][stage] for r in ok]))
    return stats


def group_name(scenario: dict) -> str:
    """Summary group of a scene: its noise model, and near / clear where the set chooses that."""
    near = scenario.get("near_slot")
    return scenario["noise"] if near is None else f"{scenario['noise']}, {'near' if near else 'clear'}"


def print_summary(group: str, stats: dict, rows: list[dict]) -> None:
    print(f"\n== noise: {group} ==")
    for key, value in stats.items():
        print(f"  {key:<32} {value:.3f}" if isinstance(value, float) else f"  {key:<32} {value}")
    for r in rows:
        if "error" in r:
            print(f"  FAILED seed {r['scenario']['seed']} ({r['scenario']['cable']}): {r['error']}")
        elif m_to_mm(r["score"]["node_max_distance_m"]) > NODE_OFF_MM:
            print(f"  node {m_to_mm(r['score']['node_max_distance_m']):.1f} mm off: seed {r['scenario']['seed']} "
                  f"({r['scenario']['cable']})")
    checks = {
        **{k: stats[k] <= v for k, v in TARGETS.items()},
        "all perceived": stats["perceived"] == stats["scenes"],
        "all ordered": stats["ordered scenes"] == stats["perceived"],
    }
    print("  targets: " + ", ".join(f"{k} {'PASS' if v else 'MISS'}" for k, v in checks.items()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", default="perception-default", help="scenario set of sim/scenarios.toml")
    parser.add_argument("--repeat", type=int, default=3, help="perception runs per frame (timing median)")
    parser.add_argument("--json", help="also write every scene's figures to this JSON file")
    parser.add_argument("--layout", help="a declared layout's scenes instead of --set (module docstring)")
    parser.add_argument("--seeds", type=int, default=10, help="with --layout: seeds 1..N")
    parser.add_argument("--cables", default="all", help="with --layout: all, or catalogue names separated by commas")
    args = parser.parse_args()
    if args.layout is None:
        scenarios = scenario_set(args.set)
    else:
        cables = sorted(cable_catalogue()) if args.cables == "all" else args.cables.split(",")
        layout = declared_layout(args.layout)
        scenarios = [layout.scenario(seed, cable, TrialConfig.n_slots, TrialConfig.noise)
                     for seed in range(1, args.seeds + 1) for cable in cables]
    rows = []
    for k, scenario in enumerate(scenarios, start=1):
        rows.append(run_scene(scenario, args.repeat))
        print(f"\r{k}/{len(scenarios)} scenes", end="", flush=True)
    print()
    summary = {}
    for group in dict.fromkeys(group_name(r["scenario"]) for r in rows):
        subset = [r for r in rows if group_name(r["scenario"]) == group]
        summary[group] = summarise(subset)
        print_summary(group, summary[group], subset)
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"summary": summary, "scenes": rows}, handle, indent=1)


if __name__ == "__main__":
    main()
