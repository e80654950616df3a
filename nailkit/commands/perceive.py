"""``nailkit perceive``: render a seeded routing scene and estimate slots and cable from one RGB-D frame."""

from __future__ import annotations

import json
from pathlib import Path

from nailkit.errors import InputFileError


SCENARIO = {"cable": "cable", "slots": "n_slots", "noise": "noise"}
"""Flag dest -> Scenario field."""


def add_arguments(parser) -> None:
    from nailkit.flags import count, out_path, seed
    from nailkit.limits import MAX_TASK_NODES
    from nailkit.perception.cable import CableSettings
    from nailkit.routing_world.scenario import DEFAULT_LAYOUT, Scenario

    parser.add_argument("--seed", type=seed, required=True, help="scenario seed (same seed, same world)")
    parser.add_argument("--layout", default=DEFAULT_LAYOUT,
                        help=f"a declared layout of sim/scenarios.toml (default: {DEFAULT_LAYOUT}, as nailkit route)")
    parser.add_argument("--cable", help=f"cable catalogue name (default: {Scenario.cable})")
    parser.add_argument("--slots", type=count(), help=f"number of slots K, 1-4 (default: {Scenario.n_slots})")
    parser.add_argument("--noise", help=f"depth noise model: none or l515 (default: {Scenario.noise})")
    parser.add_argument(
        "--nodes",
        type=count(MAX_TASK_NODES, "MAX_TASK_NODES"),
        help=f"number of cable nodes Q (default: {CableSettings.n_nodes})",
    )
    parser.add_argument(
        "--json", action="store_true", help="print one JSON object: scenario, camera, truth, estimate, score, timing_ms"
    )
    parser.add_argument(
        "--overlay", type=out_path, metavar="FILE.png", help="write the detections drawn over the RGB image"
    )


def _check_overlay_path(path: Path | None) -> Path | None:
    if path is None:
        return None
    text = str(path)
    if path.suffix.lower() != ".png":
        raise InputFileError(f"--overlay {text}: the overlay is a PNG file, name it *.png")
    from nailkit.files import check_folder

    return check_folder(path)


def run(args) -> int:
    import dataclasses

    from nailkit.flags import apply
    from nailkit.perception.pipeline import PerceptionSettings
    from nailkit.routing.observe import perceive_scene, report_dict, report_lines
    from nailkit.routing_world.scenario import Scenario, declared_layout

    overlay = _check_overlay_path(args.overlay)
    chosen = apply(Scenario(seed=args.seed), args, SCENARIO)
    scenario = declared_layout(args.layout).scenario(chosen.seed, chosen.cable, chosen.n_slots, chosen.noise)
    settings = PerceptionSettings()
    settings = dataclasses.replace(settings, cable=apply(settings.cable, args, {"nodes": "n_nodes"}))
    observed = perceive_scene(scenario, settings)
    if overlay is not None:
        from nailkit.perception.overlay import write_overlay

        write_overlay(overlay, observed.frame.rgb, observed.frame.camera, observed.perception.config)
    if args.json:
        print(json.dumps(report_dict(observed)))
    else:
        print("\n".join(report_lines(observed)))
        if overlay is not None:
            print(f"  overlay: {overlay}")
    return 0
