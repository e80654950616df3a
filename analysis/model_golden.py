"""Regenerate ``tests/data/model_golden.json``: the grasp model's golden values.

Computed from the paper's closed forms as written, in 50-digit decimal arithmetic and without
nailkit's code paths, so the test (which recomputes them through ``nailkit.model``) compares two
independent routes:

* slack: O_c from Eqs. 1 and 4 literally (y = -sqrt((R_f - R_c)^2 - (R_f - d/2)^2)), A on the
  ray O_f -> O_c at distance R_f (Eqs. 2-3), theta from Eq. 5 with |y_A| (atan2), N_c from
  Eq. 7 with m = rho_l L, N_p from Eq. 8, d* by bisection of sin(theta(d)) = mu;
* tight: the squeeze force of the cable's construction (``nailkit.model.tight``), times the
  gripped length, capped at the gripper limit: solid cables by bisection of the forward Hertz
  relation delta(P) = 2P/(pi E*) (2 ln(4R/a) - 1); hollow ones from the ring formula
  delta = 0.1488 P R_m^3 / (E_w t^3 / 12), E_w = E D^4 / (D^4 - D_i^4), capped once delta reaches
  the bore; braided ones from P = (2/3) E delta^1.5 / sqrt(R), capped once the packing fraction
  phi_0 D / (D - delta) passes pi / (2 sqrt 3).

Inputs are the paper's cables (linear densities as in ``sim/cables.toml`` when written, copied
here so the golden file does not move with the catalogue) on the two shipped nail radii.

    python analysis/model_golden.py          # rewrites tests/data/model_golden.json
"""

from __future__ import annotations

import json
from decimal import Decimal, getcontext
from pathlib import Path

getcontext().prec = 50
G = Decimal("9.80665")
PI = Decimal("3.14159265358979323846264338327950288419716939937510")
E = Decimal("2.71828182845904523536028747135266249775724709369995")

CABLES = {  # name: (diameter mm, linear density g/m, Young's modulus MPa, Poisson, construction, bore mm or packing)
    "usb-4mm": (4.0, 18.0, 60.0, 0.4, "solid", None),
    "usb-6mm": (6.0, 38.0, 40.0, 0.4, "solid", None),
    "pvc-hose-14mm": (14.0, 95.0, 8.0, 0.45, "hollow", 10.0),
    "pvc-hose-20mm": (20.0, 185.0, 12.0, 0.45, "hollow", 15.0),
    "nylon-rope-8mm": (8.0, 37.0, 1.5, 0.3, "braided", 0.65),
    "nylon-rope-24mm": (24.0, 335.0, 6.0, 0.3, "braided", 0.65),
}
LIFTED_LENGTH_MM = 300.0
MU = 0.5
GRIPPED_LENGTH_MM = 26.0  # the default design's span, 3 * 8 + 2 * 1
FORCE_MAX_N = 125.0  # Robotiq 2F-140


def atan2(y: Decimal, x: Decimal) -> Decimal:
    """atan2 for y >= 0, x >= 0 by the Taylor series of atan on a reduced argument."""
    if x == 0:
        return PI / 2
    if y > x:
        return PI / 2 - atan2(x, y)
    t = y / x
    halvings = 0
    while t > Decimal("0.1"):
        t = t / (1 + (1 + t * t).sqrt())
        halvings += 1
    total, term, k = Decimal(0), t, 0
    while abs(term) > Decimal("1e-45"):
        total += term / (2 * k + 1)
        term *= -t * t
        k += 1
    return total * 2**halvings


def slack(r_f: Decimal, d_c: Decimal, d: Decimal) -> dict:
    r_c = d_c / 2
    y_c = -((r_f - r_c) ** 2 - (r_f - d / 2) ** 2).sqrt()
    x_c = d / 2
    norm = ((x_c - r_f) ** 2 + y_c**2).sqrt()
    x_a, y_a = r_f + (x_c - r_f) * r_f / norm, y_c * r_f / norm
    theta = atan2(-y_a, r_f - x_a)
    return {"x_c": x_c, "y_c": y_c, "x_a": x_a, "y_a": y_a, "theta": theta, "sin": -y_c / (r_f - r_c)}


def crossover(r_f: Decimal, d_c: Decimal, mu: Decimal) -> Decimal:
    lo, hi = d_c, 2 * r_f
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if slack(r_f, d_c, mid)["sin"] < mu else (lo, mid)
    return (lo + hi) / 2


def hertz_compression(p: Decimal, d_c: Decimal, e_mod: Decimal, nu: Decimal) -> Decimal:
    r = d_c / 2
    e_star = e_mod / (1 - nu * nu)
    a = (4 * p * r / (PI * e_star)).sqrt()
    return 2 * p / (PI * e_star) * (2 * (4 * r / a).ln() - 1)


def hertz_line_load(delta: Decimal, d_c: Decimal, e_mod: Decimal, nu: Decimal) -> Decimal:
    lo, hi = Decimal(0), Decimal(1)
    while hertz_compression(hi, d_c, e_mod, nu) < delta:
        hi *= 2
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if hertz_compression(mid, d_c, e_mod, nu) < delta else (lo, mid)
    return (lo + hi) / 2


def squeeze_force(
    d_c: Decimal, d: Decimal, e_mod: Decimal, nu: Decimal, construction: str, extra
) -> tuple[Decimal, bool]:
    delta = d_c - d
    if construction == "hollow":
        bore = Decimal(str(extra))
        if delta >= bore:
            return Decimal(FORCE_MAX_N), True
        wall, mean_radius = (d_c - bore) / 2, (d_c + bore) / 4
        e_wall = e_mod * d_c**4 / (d_c**4 - bore**4)
        load = delta * e_wall * wall**3 / 12 / (Decimal("0.1488") * mean_radius**3)
    elif construction == "braided":
        if Decimal(str(extra)) * d_c / (d_c - delta) > PI / (2 * Decimal(3).sqrt()):
            return Decimal(FORCE_MAX_N), True
        load = Decimal(2) / 3 * e_mod * delta * delta.sqrt() / (d_c / 2).sqrt()
    else:
        load = hertz_line_load(delta, d_c, e_mod, nu)
    force = load * Decimal(GRIPPED_LENGTH_MM)
    return (force, False) if force <= Decimal(FORCE_MAX_N) else (Decimal(FORCE_MAX_N), True)


def cases() -> list[dict]:
    out = []
    mu = Decimal(str(MU))
    for r_i in (13.0, 8.0):
        r_f = Decimal(str(r_i))
        for name, (dia, rho, e_mod, nu, construction, extra) in CABLES.items():
            d_c = Decimal(str(dia))
            if d_c >= 2 * r_f:
                continue
            weight = Decimal(str(rho)) * Decimal(str(LIFTED_LENGTH_MM)) / 1000 / 1000 * G
            d_star = crossover(r_f, d_c, mu)
            for frac in ("0.001", "0.1", "0.5", "0.9", "1"):
                d = Decimal(float(d_c + (2 * r_f - d_c) * Decimal(frac)))  # the float the test passes, exactly
                s = slack(r_f, d_c, d)
                n_c = weight * (r_f - d_c / 2) / (2 * ((r_f - d_c / 2) ** 2 - (r_f - d / 2) ** 2).sqrt())  # Eq. 7
                n_p = weight / (2 * mu)  # Eq. 8
                out.append({
                    "cable": name, "mode": "slack", "inner_radius_mm": r_i, "cable_diameter_mm": dia,
                    "stroke_mm": float(d), "linear_density_g_per_m": rho, "lifted_length_mm": LIFTED_LENGTH_MM,
                    "mu": MU, "theta_deg": float(s["theta"] * 180 / PI),
                    "cable_center_mm": [float(s["x_c"]), float(s["y_c"])],
                    "contact_point_mm": [float(s["x_a"]), float(s["y_a"])],
                    "n_c_N": float(n_c), "n_p_N": float(n_p), "ratio_nail_to_parallel": float(n_c / n_p),
                    "crossover_stroke_mm": float(d_star),
                })
            for frac in ("0.98", "0.9", "0.5"):
                d = Decimal(float(d_c * Decimal(frac)))
                force, capped = squeeze_force(d_c, d, Decimal(str(e_mod)), Decimal(str(nu)), construction, extra)
                out.append({
                    "cable": name, "mode": "tight", "inner_radius_mm": r_i, "cable_diameter_mm": dia,
                    "stroke_mm": float(d), "linear_density_g_per_m": rho, "lifted_length_mm": LIFTED_LENGTH_MM,
                    "mu": MU, "youngs_modulus_mpa": e_mod, "poisson": nu, "gripped_length_mm": GRIPPED_LENGTH_MM,
                    "force_max_n": FORCE_MAX_N, "n_c_N": float(force), "tight_force_capped": capped,
                    "construction": construction,
                    **({"bore_mm": extra} if construction == "hollow" else {}),
                    **({"packing_fraction": extra} if construction == "braided" else {}),
                })
    return out


def main() -> None:
    path = Path(__file__).resolve().parents[1] / "tests" / "data" / "model_golden.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    document = {
        "generated_by": "analysis/model_golden.py (50-digit decimal closed forms, independent of nailkit)",
        "gravity_m_s2": float(G),
        "cases": cases(),
    }
    path.write_text(json.dumps(document, indent=1) + "\n")
    print(f"wrote {len(document['cases'])} cases to {path}")


if __name__ == "__main__":
    main()
