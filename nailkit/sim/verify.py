"""Proving a recommended nail in simulation: pick each cable up at its recommended set point.

Per cable, :func:`~nailkit.sim.pickup.run_pickup` on a long flexible cable
(:data:`VERIFY_CABLE_LENGTH_MM`, at least 600 mm) whose first end is pinned to the world as the routing world's
clamp holds it; the nails wedge under it on the table at mid-length, close to the set point
of :class:`~nailkit.model.recommend.CableFit` (its contact angle for the nominal diameter) and
lift with friction on. Reported: success, the peak normal force per jaw (the squeeze), and the
contact angle reached against the model's.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from nailkit.errors import DesignError
from nailkit.files import json_safe
from nailkit.sim.pickup import PickupSettings, run_pickup

VERIFY_CABLE_LENGTH_MM = 1000.0
"""Cable length of a verification pickup, mm: the routing world's longest cable (its scenarios
use 400-1000 mm), so the grasp lies 500 mm from the clamp. Closer to the clamp a stiff cable
lifted 50 mm tilts in the cradle (about 3 h / (2 L) rad for a lift h at a distance L): at 600 mm
the 20 mm hose and the 24 mm rope tilt about 11 deg and ride up onto one jaw's tips, with any
nail radius (``analysis/recommend_verify.py``)."""
MIN_VERIFY_CABLE_LENGTH_MM = 600.0
"""Shortest cable accepted for a verification pickup, mm."""


def verify_settings(
    base: PickupSettings = PickupSettings(), cable_length_mm: float = VERIFY_CABLE_LENGTH_MM
) -> PickupSettings:
    """``base`` with a flexible cable of ``cable_length_mm`` (at least 600 mm), its first end clamped."""
    if not cable_length_mm >= MIN_VERIFY_CABLE_LENGTH_MM:
        raise DesignError(
            "cable_length_mm", cable_length_mm, f"a verification cable needs at least {MIN_VERIFY_CABLE_LENGTH_MM:g} mm"
        )
    return dataclasses.replace(
        base, cable_model="flex", clamp_first_end=True, cable_length_mm=cable_length_mm
    )


@dataclass(frozen=True)
class VerifyRow:
    """One cable's verification pickup (mm, N, deg, s)."""

    cable: str
    rigidity: str
    """The catalogue's rigidity class."""
    set_point_mm: float
    """Commanded jaw-plane separation."""
    success: bool
    reason: str
    """Why it failed ("" on success)."""
    theta_model_deg: float
    """Model contact angle at the set point (nominal diameter)."""
    theta_sim_deg: float
    """Contact angle at the end of the hold (NaN when not touching)."""
    peak_normal_force_n: float
    """Peak normal force of one jaw on the cable (the squeeze)."""
    holding_normal_force_n: float
    """Mean normal force per jaw at the end of the hold."""
    lifted_length_mm: float
    """Cable length off the table at the end."""
    cable_length_mm: float
    """Whole cable length."""
    wall_time_s: float

    def as_dict(self) -> dict:
        return json_safe(dataclasses.asdict(self))


def verify_design(design, fits, cables, settings: PickupSettings = PickupSettings(),
                  cable_length_mm: float = VERIFY_CABLE_LENGTH_MM, progress=None) -> list[VerifyRow]:
    """Pick every cable up with ``design`` at its :class:`CableFit` set point; one row per cable.

    ``fits`` and ``cables`` pair up by name; ``progress`` (optional) is called with each row.
    """
    by_name = {c.name: c for c in cables}
    base = verify_settings(settings, cable_length_mm)
    rows = []
    for fit in fits:
        if not math.isfinite(fit.theta_deg):
            raise DesignError("cable", fit.cable, "has no robust set point on this nail: nothing to verify")
        cable = by_name[fit.cable]
        result = run_pickup(design, cable, dataclasses.replace(base, grasp_theta_deg=fit.theta_deg))
        row = VerifyRow(
            cable=cable.name, rigidity=cable.rigidity, set_point_mm=result.grasp_stroke_mm, success=result.success,
            reason=result.reason, theta_model_deg=fit.theta_deg, theta_sim_deg=result.theta_sim_deg,
            peak_normal_force_n=result.peak_normal_force_n, holding_normal_force_n=result.holding_normal_force_n,
            lifted_length_mm=result.lifted_length_mm, cable_length_mm=base.cable_length_mm,
            wall_time_s=result.wall_time_s,
        )
        rows.append(row)
        if progress is not None:
            progress(row)
    return rows


def verify_lines(rows: list[VerifyRow]) -> list[str]:
    """A table of the rows, and a verdict on the medium / high rigidity cables."""
    lines = [
        f"verification: {rows[0].cable_length_mm:g} mm cable, first end clamped, lifted at mid-length" if rows else "",
        f"{'cable':<17}{'rigidity':<9}{'set point':>10}{'theta model':>12}{'theta sim':>10}{'peak N':>8}  result",
    ]
    for r in rows:
        sim = f"{r.theta_sim_deg:.1f}d" if math.isfinite(r.theta_sim_deg) else "-"
        lines.append(f"{r.cable:<17}{r.rigidity:<9}{r.set_point_mm:>8.2f}mm{r.theta_model_deg:>10.1f}d"
                     f"{sim:>10}{r.peak_normal_force_n:>8.2f}  "
                     + ("picked up" if r.success else f"FAILED: {r.reason}"))
    firm = [r for r in rows if r.rigidity != "low"]
    failed = [r.cable for r in firm if not r.success]
    lines.append(f"medium/high rigidity: {len(firm) - len(failed)} of {len(firm)} picked up"
                 + (f" (failed: {', '.join(failed)})" if failed else ""))
    soft = [r for r in rows if r.rigidity == "low"]
    if soft:
        failed = [r.cable for r in soft if not r.success]
        lines.append(f"low rigidity: {len(soft) - len(failed)} of {len(soft)} picked up"
                     + (f" (failed: {', '.join(failed)})" if failed else ""))
    return lines
