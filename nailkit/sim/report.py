"""Text reports of the force validation and the pickup (printed by their commands and the demo).

Every function takes a result of :mod:`nailkit.sim.force_validation` or :mod:`nailkit.sim.pickup`
and returns lines; undefined values (None, NaN) print as ``-``.
"""

from __future__ import annotations

import math

from nailkit.sim.force_validation import THETA_TOLERANCE_DEG


def _pct(value: float | None) -> str:
    return "      -" if value is None or math.isnan(value) else f"{100 * value:+6.2f}%"


def _f(value: float | None, digits: int = 4) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}g}"


# --- force validation ------------------------------------------------------------------------

def header_line(result) -> str:
    """One line naming the design, the cable and the settings of a validation."""
    return (
        f"{result.design}: cable {result.cable.name} (D_c {result.cable.diameter_mm:g} mm, "
        f"{result.settings.cable_length_mm:g} mm, {result.cable_mass_g:.3g} g), {result.settings.cable_model}, "
        f"mu {result.settings.friction:g}"
    )


def summary_lines(result) -> list[str]:
    """Per theta band: rows, max |rel_err|, max |theta error|, tolerance and verdict; failed strokes."""
    summary = result.to_dict()["summary"]
    lines = []
    for band, entry in summary.items():
        if band == "failed" or not entry["rows"]:
            continue
        verdict = "" if entry["pass"] is None else ("  pass" if entry["pass"] else "  FAIL")
        tol = (
            ""
            if entry["tolerance"] is None
            else f" (tolerance {100 * entry['tolerance']:g} %, {THETA_TOLERANCE_DEG:g} deg)"
        )
        theta_err = entry["max_abs_theta_err_deg"]
        lines.append(
            f"{band:>13}: {entry['rows']} rows, max |rel_err| {_pct(entry['max_abs_rel_err']).strip()}, "
            f"max |theta err| {theta_err if theta_err is None else round(theta_err, 3)} deg{tol}{verdict}"
        )
    if summary["failed"]:
        lines.append(f"failed simulations at strokes {summary['failed']}")
    return lines


def table_lines(result) -> list[str]:
    """The whole validation report: header, one line per stroke, band summary."""
    lines = [header_line(result), " d [mm]  th_model  th_sim   N_model [N]  N_A [N]    N_B [N]    rel_err  status"]
    for r in result.rows:
        status = (
            r.reason
            if not r.ok
            else {True: "ok", False: "OUT OF TOLERANCE", None: "ok (no tolerance)"}[r.within_tolerance]
        )
        lines.append(
            f"{r.stroke_mm:7.3f}  {r.theta_model_deg:7.2f}  {r.theta_sim_deg:7.2f}  {r.n_model_N:10.5f}  "
            f"{r.n_sim_a_N:9.5f}  {r.n_sim_b_N:9.5f}  {_pct(r.rel_err)}  {status}"
        )
    return lines + summary_lines(result)


# --- pickup ----------------------------------------------------------------------------------

def pickup_lines(r) -> list[str]:
    """One pickup: verdict, normal forces against the model, penetration, slip, timing."""
    verdict = "SUCCESS" if r.success else f"FAILED ({r.reason})"
    grip = f"stroke {_f(r.grasp_stroke_mm)} mm" if r.gripper == "nails" else f"closing force {_f(r.closing_force_n)} N"
    return [
        f"{r.design}, {r.gripper} ({grip}), cable {r.cable} ({r.cable_model}, {_f(r.cable_mass_g)} g): {verdict}",
        f"  normal force per jaw: peak {_f(r.peak_normal_force_n)} N, holding {_f(r.holding_normal_force_n)} N "
        f"(model {'N_c' if r.gripper == 'nails' else 'N_p'} {_f(r.model_force_n)} N for the carried weight "
        f"{_f(r.carried_weight_n)} N)",
        f"  peak penetration {_f(r.peak_penetration_mm)} mm, contact angle {_f(r.theta_sim_deg)} deg, slip "
        f"{_f(r.slip_mm, 3)} mm, "
        f"lifted length {_f(r.lifted_length_mm)} mm",
        f"  simulated {r.sim_time_s:.2f} s in {r.wall_time_s:.2f} s (real-time factor {_f(r.real_time_factor, 3)})",
    ]


def settable_line(search) -> str:
    """How the smallest holding force compares with the gripper's smallest settable force."""
    if not math.isfinite(search.min_force_n):
        return f"nothing held up to the {search.gripper}'s largest force"
    if search.below_settable:
        return (
            f"below the {search.gripper}'s smallest settable force {_f(search.settable_min_n)} N: the gripper would "
            f"squeeze with {_f(search.squeeze_n)} N, {_f(search.squeeze_ratio, 3)} times N_p"
        )
    return f"settable on the {search.gripper} (smallest settable force {_f(search.settable_min_n)} N)"


def flat_search_lines(search, design_name: str, cable_name: str, friction: float) -> list[str]:
    """The flat pads' force search: every force tried, the smallest holding one against N_p, its pickup."""
    holding = [r for r in search.tried if r.success and r.closing_force_n == search.min_force_n]
    lines = [f"flat pads, {design_name}, cable {cable_name}: closing forces tried (N per jaw):"]
    lines += [f"  {r.closing_force_n:9.5f}  {'holds' if r.success else r.reason}" for r in search.tried]
    lines.append(
        f"smallest holding force {_f(search.min_force_n)} N vs N_p = m g / (2 mu) = {_f(search.n_p_n)} N "
        f"(ratio {_f(search.ratio, 3)}, weight {_f(search.weight_n)} N, mu {friction:g})"
    )
    lines.append(settable_line(search))
    lines += pickup_lines(holding[0]) if holding else ["no closing force up to the gripper's limit held the cable"]
    return lines


def nails_vs_flat_lines(nails, flat) -> list[str]:
    """The nails' holding force against the flat pads' smallest holding force (the demo's pickup verdict)."""
    holding = nails.holding_normal_force_n / flat.min_force_n if flat.min_force_n > 0 else float("nan")
    return [
        f"flat pads: smallest holding force {flat.min_force_n:.4g} N per jaw vs N_p = {flat.n_p_n:.4g} N; "
        f"the nails hold with {holding:.2f} x that force",
        f"flat pads: {settable_line(flat)}",
    ]
