"""``nailkit route``: one end-to-end routing trial in MuJoCo (single-grasp or pick-and-place), scored from simulator
truth."""

from __future__ import annotations

from pathlib import Path

from nailkit.errors import InputFileError
from nailkit.routing_world.robots import ROBOTS


def add_arguments(parser) -> None:
    from nailkit.flags import add_variant_flags, out_path, seed
    from nailkit.planning.plan import STRATEGIES
    from nailkit.routing.trial import TrialConfig

    parser.add_argument("--seed", type=seed, required=True, help="scenario seed (same seed, same trial)")
    parser.add_argument("--cable", default=TrialConfig.cable,
                        help=f"cable catalogue name (default: {TrialConfig.cable})")
    parser.add_argument("--slots", type=int, default=TrialConfig.n_slots,
                        help=f"number of slots K, 1-4 (default: {TrialConfig.n_slots})")
    parser.add_argument(
        "--design", metavar="D.toml", help="nail design TOML or shipped name (default: the shipped default design)"
    )
    parser.add_argument(
        "--robot", default=TrialConfig.robot, choices=ROBOTS,
        help="robot: ur10 (default, the UR10-like arm) or floating (the hand on a mocap weld, without the arm)",
    )
    parser.add_argument("--strategy", default=TrialConfig.strategy, choices=STRATEGIES,
                        help=f"single-grasp (the nails) or pick-and-place (the flat-pad baseline; "
                             f"default {TrialConfig.strategy})")
    parser.add_argument("--noise", default=TrialConfig.noise,
                        help=f"depth noise model: none or l515 (default: {TrialConfig.noise})")
    parser.add_argument("--json", action="store_true", help="print the trial record as one JSON object")
    parser.add_argument(
        "--video", type=out_path, metavar="FILE.mp4|FILE.gif", help="render the trial from the overview camera"
    )
    parser.add_argument(
        "--out", type=out_path, metavar="DIR",
        help="keep plan.json, perception.png, top_view.png and record.json in DIR",
    )
    add_variant_flags(parser, "")


def run(args) -> int:
    from nailkit.files import check_folder
    from nailkit.routing.record import summary_text
    from nailkit.routing.pairs import check_routable
    from nailkit.routing.settings import chosen_settings
    from nailkit.routing.trial import TrialConfig, run_trial, trial_design
    from nailkit.sim.video import video_format

    if args.video is not None:
        video_format(args.video)
        check_folder(args.video)
    if args.out is not None and not Path(args.out).is_dir():
        raise InputFileError(f"--out {args.out}: folder does not exist")
    video = None if args.video is None else str(args.video)
    out = None if args.out is None else str(args.out)
    settings = chosen_settings(args.settings, args.retries)
    config = TrialConfig(seed=args.seed, cable=args.cable, n_slots=args.slots, design=args.design, noise=args.noise,
                         robot=args.robot, strategy=args.strategy, video=video, out_dir=out,
                         settings=settings)
    check_routable(trial_design(args.design)[0], [args.cable], [args.strategy])
    record = run_trial(config)
    if args.json:
        print(record.to_json())
    else:
        print(summary_text(record))
        for flag, path in (("video", video), ("out", out)):
            if path is not None:
                print(f"  {flag}: {path}")
    return 0
