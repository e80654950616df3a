"""``nailkit perceive``: render a seeded routing scene and estimate slots and cable from one RGB-D frame."""

from __future__ import annotations

import json
from pathlib import Path

from nailkit.errors import InputFileError


def add_arguments(parser) -> None:
    parser.add_argument("--seed", type=int, required=True, help="scenario seed (same seed, same world)")
    parser.add_argument("--cable", default="usb-6mm", help="cable catalogue name (default: usb-6mm)")
    parser.add_argument("--slots", type=int, default=3, help="number of slots K, 1-4 (default: 3)")
    parser.add_argument("--noise", default="none", help="depth noise model: none or l515 (default: none)")
    parser.add_argument("--nodes", type=int, default=20, help="number of cable nodes Q (default: 20)")
    parser.add_argument("--json", action="store_true", help="print one JSON object: scenario, camera, truth, estimate, score, timing_ms")
    parser.add_argument("--overlay", metavar="FILE.png", help="write the detections drawn over the RGB image")


def _check_overlay_path(text: str | None) -> Path | None:
    if text is None:
        return None
    path = Path(text)
    if path.suffix.lower() != ".png":
        raise InputFileError(f"--overlay {text}: the overlay is a PNG file, name it *.png")
    if not path.parent.resolve().is_dir():
        raise InputFileError(f"--overlay {text}: folder {path.parent} does not exist")
    return path


def run(args) -> int:
    from nailkit.perception.cable import CableSettings
    from nailkit.perception.pipeline import PerceptionSettings
    from nailkit.routing.observe import perceive_scene, report_dict, report_lines
    from nailkit.sim.scenario import Scenario

    overlay = _check_overlay_path(args.overlay)
    scenario = Scenario(seed=args.seed, cable=args.cable, n_slots=args.slots, noise=args.noise).validate()
    settings = PerceptionSettings(cable=CableSettings(n_nodes=args.nodes))
    settings.cable.validate()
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
