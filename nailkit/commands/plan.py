"""``nailkit plan``: the routing plan of a perceived task (JSON, URScript, top view), single-grasp or pick-and-place."""

from __future__ import annotations

import json

from nailkit.errors import InputFileError
from nailkit.units import m_to_mm, mm_to_m


def add_arguments(parser) -> None:
    from nailkit.planning.plan import SINGLE_GRASP, STRATEGIES
    from nailkit.flags import out_path
    from nailkit.planning.settings import PlannerSettings

    parser.add_argument(
        "--task", required=True, metavar="TASK.json",
        help="a 'nailkit perceive --json' output (its estimate is used) or an object with the estimate keys",
    )
    parser.add_argument(
        "--strategy",
        choices=STRATEGIES,
        default=SINGLE_GRASP,
        help="single-grasp (the nails, every slot) or pick-and-place "
        "(the flat-pad baseline, one slot; default single-grasp)",
    )
    parser.add_argument("--slot", type=int, metavar="J",
                        help="pick-and-place: the slot to place, 1-based, in routing order (default 1)")
    parser.add_argument(
        "--design", metavar="D.toml", help="nail design TOML or shipped name (default: the shipped default design)"
    )
    parser.add_argument(
        "--cable", metavar="NAME", help="cable catalogue name (default: the perceive output's scenario cable)"
    )
    parser.add_argument(
        "--delta", type=float, metavar="MM",
        help=f"redundancy tolerance delta of the offsets, mm (default {m_to_mm(PlannerSettings().delta_m):g})",
    )
    parser.add_argument("--adjust-round", type=int, default=0, metavar="N",
                        help="single-grasp: adjust rounds already executed before this task was perceived (default 0)")
    parser.add_argument("--json", action="store_true", help="print the plan as one JSON object")
    parser.add_argument(
        "--urscript", type=out_path, metavar="FILE.script", help="write the plan as URScript (untested on hardware)"
    )
    parser.add_argument(
        "--plot", type=out_path, metavar="FILE.png",
        help="write the top view: slots, circles, votes, G_j, paths (pick-and-place: grasp, place, heights)",
    )


def read_task_file(path: str):
    """(TaskConfig, cable name or None) of a task file; unreadable or malformed raises InputFileError."""
    from nailkit.input_files import read_input_text
    from nailkit.planning.inputs import task_from_document

    text = read_input_text(path, "a JSON file", label=f"--task {path}")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputFileError(f"--task {path}: malformed JSON: {exc}") from None
    return task_from_document(data)


SUMMARY_CANDIDATES = 8
"""Most grasp candidates the text summary lists with their votes (the JSON has all)."""


def _votes_text(vote) -> str:
    """The candidates and their votes, the most voted first, at most SUMMARY_CANDIDATES of them."""
    pairs = sorted(zip(vote.candidates, vote.votes), key=lambda p: (-p[1], p[0]))
    shown = ", ".join(f"N{node} {votes}" for node, votes in pairs[:SUMMARY_CANDIDATES])
    hidden = len(pairs) - SUMMARY_CANDIDATES
    more = f", ... {hidden} more (--json lists them)" if hidden > 0 else ""
    return f"{len(pairs)} candidates (votes: {shown}{more})"


def summary_text(plan) -> str:
    pre, vote, hand = plan.preprocessing, plan.vote, plan.hand
    lines = [
        f"plan {plan.schema}: design {plan.design}, cable {plan.cable}, {len(plan.g_m) - 1} slots",
        f"  grasp N{vote.node_index} of {_votes_text(vote)}",
        f"  strokes: open {hand.open_stroke_mm:.2f} mm, slack {hand.slack_stroke_mm:.2f} mm "
        f"(theta {hand.slack_theta_deg:.1f} deg), tight {hand.tight_stroke_mm:.3f} mm ({hand.tight_force_n:.1f} N)",
        f"  R_g {m_to_mm(pre.r_g_m):.1f} mm, R_c "
        + ", ".join(f"{m_to_mm(r):.1f}" for r in pre.collision_radius_m)
        + " mm",
    ]
    if pre.clear:
        lines.append("  preprocessing: every node is outside every collision circle")
    else:
        lines.append(
            f"  preprocessing: {len(pre.inside)} node(s) inside circles; {len(pre.adjustments)} adjust step(s) "
            f"(round {pre.adjust_round}), then perceive again and re-plan"
        )
    for a in pre.adjustments:
        lines.append(f"    slot {a.slot}: closest N{a.closest_node}, grasp N{a.adjust_node}, move "
                     f"({m_to_mm(a.translation_m[0]):.1f}, {m_to_mm(a.translation_m[1]):.1f}) mm")
    names = " ".join(p.name for p in plan.routing.primitives)
    lines.append(f"  routing: {names}; {len(plan.routing.waypoints)} waypoints, {plan.routing.duration_s:.1f} s")
    return "\n".join(lines)


def pick_and_place_text(plan) -> str:
    hand = plan.hand
    names = " ".join(p.name for p in plan.routing.primitives)
    return "\n".join(
        [
            f"plan {plan.schema} (pick-and-place): design {plan.design} with flat pads, cable {plan.cable}, slot "
            f"{plan.slot} of {plan.n_slots}",
            f"  grasp N{plan.node_index} at {m_to_mm(plan.node_arc_m - plan.anchor_arc_m):.0f} mm of cable past the "
            "anchor "
            f"(taut {m_to_mm(plan.taut_length_m):.0f} mm + {plan.settings.slack_fraction:.0%} slack; anchor "
            f"{m_to_mm(plan.anchor_offset_m):.1f} mm off the chain; "
            f"{'clear of every slot' if plan.grasp_clear else 'INSIDE a slot collision circle'})",
            f"  place {m_to_mm(plan.beyond_m):.1f} mm beyond S{plan.slot} along its axis, cable centre at "
            f"{m_to_mm(plan.place_point_m[2] - plan.table_height_m):.1f} mm; carry TCP at "
            f"{m_to_mm(plan.carry_height_m):.1f} mm",
            f"  strokes: open {hand.open_stroke_mm:.2f} mm, pinch {hand.tight_stroke_mm:.3f} mm "
            f"({hand.tight_force_n:.1f} N)",
            f"  routing: {names}; {len(plan.routing.waypoints)} waypoints, {plan.routing.duration_s:.1f} s",
        ]
    )


def make_plan(args, task, design, cable):
    """The plan of ``--strategy`` (flags of the other strategy are refused, one line)."""
    from dataclasses import replace

    from nailkit.errors import DesignError
    from nailkit.planning.plan import PICK_AND_PLACE

    if args.strategy == PICK_AND_PLACE:
        from nailkit.planning.pick_and_place import plan_pick_and_place
        from nailkit.planning.settings import PickAndPlaceSettings

        if args.adjust_round:
            raise DesignError("--adjust-round", args.adjust_round, "applies to --strategy single-grasp only")
        settings = PickAndPlaceSettings()
        if args.delta is not None:
            settings = replace(settings, delta_m=mm_to_m(args.delta))
        return plan_pick_and_place(task, design, cable, 1 if args.slot is None else args.slot, settings)
    from nailkit.planning.settings import PlannerSettings
    from nailkit.planning.single_grasp import plan_single_grasp

    if args.slot is not None:
        raise DesignError(
            "--slot", args.slot, "applies to --strategy pick-and-place only (single-grasp routes every slot)"
        )
    settings = PlannerSettings() if args.delta is None else replace(PlannerSettings(), delta_m=mm_to_m(args.delta))
    return plan_single_grasp(task, design, cable, settings, adjust_round=args.adjust_round)


def run(args) -> int:
    from nailkit.cables import load_cable
    from nailkit.files import atomic_write, check_folder
    from nailkit.geometry.design import default_design, load_design
    from nailkit.planning.plan import PickAndPlacePlan

    plot = check_folder(args.plot) if args.plot else None
    if plot is not None and plot.suffix.lower() != ".png":
        raise InputFileError(f"--plot {args.plot}: the plot is a PNG file, name it *.png")
    script = check_folder(args.urscript) if args.urscript else None
    task, scenario_cable = read_task_file(args.task)
    cable_name = args.cable or scenario_cable
    if cable_name is None:
        raise InputFileError(f"--task {args.task} names no cable (no scenario.cable): give --cable NAME")
    design = load_design(args.design) if args.design else default_design()
    cable = load_cable(cable_name)
    plan = make_plan(args, task, design, cable)
    if script is not None:
        from nailkit.planning.urscript import plan_urscript

        atomic_write(script, plan_urscript(plan, design))
    if plot is not None:
        from nailkit.planning.plot import write_plan_plot

        write_plan_plot(plot, plan, task)
    if args.json:
        print(plan.to_json())
    else:
        print(pick_and_place_text(plan) if isinstance(plan, PickAndPlacePlan) else summary_text(plan))
        for flag, path in (("urscript", script), ("plot", plot)):
            if path is not None:
                print(f"  {flag}: {path}")
    return 0
