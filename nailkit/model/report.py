"""Text report of a force-stroke sweep (printed by ``nailkit sweep`` and the demo)."""

from __future__ import annotations


def sweep_summary_lines(config, result, out) -> list[str]:
    """Files written, the design's own robust margin and the recommended nail of a :func:`run_sweep`."""
    from nailkit.model.recommend_files import report_lines

    design = config.design
    lines = [f"wrote {len(result.paths)} files to {out}"]
    own = result.design_margin_steps
    rec = result.recommendation
    if rec is None:
        lines.append(f"no recommendation: the gripper profile {design.gripper.name} gives no stroke resolution")
        return lines
    verdict = "meets" if own >= rec.settings.stroke_steps else "misses"
    lines.append(f"design {design.name} (R_i = {design.inner_radius_mm:g} mm): worst robust half-window "
                 f"{max(own, 0.0):.2f} position steps ({verdict} the criterion of +-{rec.settings.stroke_steps:g})")
    return lines + report_lines(rec, f"{design.gripper.name}-recommended")[1:]
