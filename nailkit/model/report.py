"""Text report of a force-stroke sweep (printed by ``nailkit sweep`` and the demo)."""

from __future__ import annotations


def sweep_summary_lines(config, result, out) -> list[str]:
    """Files written, the design's own worst-case margin and the recommended radii of a :func:`run_sweep`."""
    design = config.design
    lines = [f"wrote {len(result.paths)} files to {out}"]
    own = result.design_margin_mm
    lines.append(
        f"design {design.name} (R_i = {design.inner_radius_mm:g} mm): worst-case margin "
        + (f"{own:.3g} mm" if own > float("-inf") else "none (does not cover the cable set)")
    )
    if not result.recommendations:
        lines.append("no radius in the sweep covers the cable set within the stroke range and strength limit")
    for k, pick in enumerate(result.recommendations, 1):
        lines.append(
            f"recommendation {k}: R_i = {pick.inner_radius_mm:g} mm (R_o = {pick.outer_radius_mm:g}, "
            f"t_tip = {pick.tip_thickness_mm:g} mm): worst-case margin {pick.worst_margin_mm:.3g} mm, "
            f"limited by the {pick.limited_by} of the {pick.limiting_cable_mm:g} mm cable; "
            f"safety factor {pick.safety_factor:.3g}"
        )
    return lines
