"""Full force-validation sweep: simulated N_c and theta against the model for every shipped design.

Prints, per (design, D_c, theta band), the worst |rel_err| (worse jaw) and |theta error| over a
dense stroke grid (a 0.37 deg step in model theta, off the 0.4 deg facet grid) and over the
command's default 30-stroke grid; then the studies behind the chosen settings (facet angle,
contact impedance, cylinder vs capsule), and the runs with friction and with the flexible cable,
with commentary. Usage::

    python analysis/validate_force_all.py            # about 5 minutes on 2 cores
    python analysis/validate_force_all.py --quick    # coarser grids, about 1 minute
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace

import numpy as np

from nailkit.geometry.design import design_names, load_design
from nailkit.cables import load_cable
from nailkit.sim.force_validation import BANDS, ValidationSettings, cable_for_diameter, validate_force
from nailkit.model.contact import stroke_for_angle_mm

DIAMETERS_MM = (4.0, 6.0, 14.0)


def theta_grid_strokes(design, diameter_mm: float, step_deg: float) -> list[float]:
    """Strokes whose model contact angle runs from 5 deg to 89.7 deg in ``step_deg`` steps."""
    return [stroke_for_angle_mm(design.inner_radius_mm, diameter_mm, t) for t in np.arange(5.01, 89.7, step_deg)]


def band_rows(rows):
    """(band, n rows, n failed, max |rel_err|, max |theta err|, worst theta) per acceptance band."""
    out = []
    for name, _, tolerance in BANDS:
        band = [r for r in rows if r.band == name]
        good = [r for r in band if r.ok]
        if not band:
            continue
        worst = max(good, key=lambda r: abs(r.rel_err)) if good else None
        out.append((
            name, tolerance, len(band), len(band) - len(good),
            abs(worst.rel_err) if worst else math.nan,
            max((abs(r.theta_err_deg) for r in good), default=math.nan),
            worst.theta_model_deg if worst else math.nan,
        ))
    return out


def print_band_table(title: str, results) -> None:
    print(f"\n== {title}")
    print(
        f"{'design':<24}{'D_c':>5}  {'band':<13}{'rows':>5}{'fail':>5}  {'max|rel_err|':>12}  {'at theta':>8}  "
        f"{'max|dtheta|':>11}  verdict"
    )
    for (name, d_c), result in results.items():
        for band, tol, n, failed, rel, dtheta, at in band_rows(result.rows):
            if tol is None:
                verdict = "(no tolerance)"
            else:
                verdict = "pass" if failed == 0 and rel <= tol and dtheta <= 0.5 else "FAIL"
            print(
                f"{name:<24}{d_c:>5g}  {band:<13}{n:>5}{failed:>5}  {100 * rel:>11.3f}%  {at:>8.2f}  {dtheta:>10.3f}°  "
                f"{verdict}"
            )


def acceptance(step_deg: float, count: int) -> None:
    for label, grid in (("dense theta grid", "dense"), (f"default grid ({count} strokes, linear in d)", "linear")):
        results, started = {}, time.perf_counter()
        for name in design_names():
            design = load_design(name)
            for d_c in DIAMETERS_MM:
                if d_c >= 2 * design.inner_radius_mm:
                    continue
                cable = cable_for_diameter(d_c)
                if grid == "dense":
                    results[name, d_c] = validate_force(
                        design, cable, strokes_mm=theta_grid_strokes(design, d_c, step_deg)
                    )
                else:
                    results[name, d_c] = validate_force(design, cable, count=count)
        print_band_table(f"rigid frictionless cable, {label}: {time.perf_counter() - started:.0f} s", results)


def study(title: str, design, d_c: float, variants: dict, step_deg: float) -> None:
    print(f"\n== {title} ({design.name}, D_c {d_c:g} mm, theta step {step_deg:g} deg)")
    strokes = theta_grid_strokes(design, d_c, step_deg)
    for label, settings in variants.items():
        result = validate_force(design, cable_for_diameter(d_c), strokes_mm=strokes, settings=settings)
        parts = [f"{band} max|rel_err| {100 * rel:.2f}% (theta {at:.1f}) |dtheta| {dth:.2f}°, {fail} failed"
                 for band, _, _, fail, rel, dth, at in band_rows(result.rows)]
        print(f"  {label:<36} " + "; ".join(parts))


def friction_runs(design, count: int) -> None:
    print(f"\n== rigid cable with friction ({design.name}, D_c 6 mm, {count} strokes)")
    print(
        f"{'mu':>5}  {'d':>7}  {'theta':>6}  {'N_model':>8}  {'N_A':>8}  {'N_B':>8}  {'rel_A':>7}  {'rel_B':>7}  "
        f"{'mean':>7}  {'sum Fz/W':>8}"
    )
    for mu in (0.2, 0.5):
        result = validate_force(design, cable_for_diameter(6.0), count=count, settings=ValidationSettings(friction=mu))
        for r in result.rows:
            if not r.ok:
                print(f"{mu:5.1f}  {r.stroke_mm:7.3f}  failed: {r.reason}")
                continue
            mean = 0.5 * (r.n_sim_a_N + r.n_sim_b_N) / r.n_model_N - 1
            print(f"{mu:5.1f}  {r.stroke_mm:7.3f}  {r.theta_model_deg:6.1f}  {r.n_model_N:8.5f}  {r.n_sim_a_N:8.5f}  "
                  f"{r.n_sim_b_N:8.5f}  {100 * r.rel_err_a:+6.1f}%  {100 * r.rel_err_b:+6.1f}%  {100 * mean:+6.1f}%  "
                  f"{r.vertical_sum_N / r.weight_N:8.5f}")


def flex_runs(design, count: int) -> None:
    print(f"\n== flexible (flexcomp) cable hanging free in the fixture ({design.name}, {count} strokes)")
    cases = (
        ("usb-6mm", 100.0, 0.0),
        ("nylon-rope-4mm", 100.0, 0.0),
        ("nylon-rope-4mm", 300.0, 0.0),
        ("nylon-rope-4mm", 300.0, 0.5),
    )
    for cable_name, length, mu in cases:
        cable = load_cable(cable_name)
        settings = ValidationSettings(
            cable_model="flex", cable_length_mm=length, friction=mu, settle_max_s=4.0, rest_speed_m_s=1e-4
        )
        started = time.perf_counter()
        result = validate_force(design, cable, count=count, settings=settings)
        print(
            f"  {cable_name} (E {cable.youngs_modulus_mpa:g} MPa), L {length:g} mm, mu {mu:g}: "
            f"{time.perf_counter() - started:.0f} s"
        )
        for r in result.rows:
            if r.ok:
                print(
                    f"    d {r.stroke_mm:6.2f}  theta model {r.theta_model_deg:5.1f} sim {r.theta_sim_deg:5.1f}  "
                    f"N_A {100 * r.rel_err_a:+6.1f}%  N_B {100 * r.rel_err_b:+6.1f}%  sum Fz/W "
                    f"{r.vertical_sum_N / r.weight_N:.4f}"
                )
            else:
                print(f"    d {r.stroke_mm:6.2f}  failed: {r.reason}")


COMMENTARY = """
== commentary
* Rigid frictionless cable (the paper's assumptions): the capsule rests on one facet box (or at a
  vertex, on two); the force direction is the facet normal, at most facet/2 from the arc normal,
  so |rel_err| <= cot(theta) * facet/2: 0.96 % at theta = 20 deg and 2 % at 10 deg for 0.4 deg
  facets, and |theta error| <= 0.2 deg. Finer facets shrink both (0.2 deg halves them).
* Near theta = 90 deg the split of the load between the jaws is ill-conditioned: a normal-angle
  difference delta between the jaws moves it by tan(theta) * delta. Jaw A's two nails carry half
  the load each and jaw B's one nail all of it, so with soft contacts their penetrations differ
  and the cable settles off centre by (penetration difference) / (2 cot theta); at impedance
  0.99 that was 0.2-0.9 um and cost up to 15 % per jaw at theta ~ 89.6 deg (the sum of both jaws
  stayed exact). The default impedance 0.9999 with a 1 ms time constant at a 0.5 ms step keeps
  penetrations near 0.01 um and the error below 0.1 % there.
* Cylinder cable: MuJoCo collides cylinder-box pairs by general convex collision (GJK/EPA); at the
  shared edges of adjacent facet boxes it returns contacts with wrong normals, so the cylinder
  chatters and most strokes never settle. The capsule (analytic capsule-box collider) is exact on
  its straight part, which is all that touches the nails.
* The rigid cable slides along x and z only: the model's planar static problem. A frictionless
  cylinder is otherwise free to slide along its axis and spin, and tilts in neutral directions.
* Friction makes the problem statically indeterminate: where the cable comes to rest and how the
  weight divides between normal and friction forces depend on the history (here: dropped from
  0.3 mm above the model position) and on contact softness. The jaws still carry the weight
  exactly (sum Fz / W = 1) and the mean of the two jaws stays near N_c, but friction shifts the
  split between the jaws by several per cent, most at large theta, where the horizontal balance
  is what fixes the split and friction can take part of it.
* Flexible cable: hanging free from the nails, all of it is lifted (m = rho_l L, the "lifted
  length" is the whole cable); but its overhanging ends bend it over the 2+1 nails, so the
  contacts are no longer one line per jaw at the model angle: jaw A's outer nails carry the
  droop, the contact angles differ per nail, and the jaw forces depart from N_c (see the table:
  a stiff 100 mm USB cable stays close except near theta = 90 deg, where the split is again
  ill-conditioned; a soft 300 mm rope is off by tens of per cent). In a pickup, part of the
  cable still rests on the table, so the lifted length is the part between the gripper and the
  touch-down points, which depends on the cable's bending stiffness; compare with the weight the
  jaws actually carry (reported by ``nailkit pickup``) rather than rho_l times a guessed length.
* A frictionless, freely hanging flexible cable is only marginally stable along its axis (a rope
  over a frictionless peg): it stays only while the drape is symmetric.
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="coarser grids (about a minute)")
    args = parser.parse_args()
    step, count = (1.37, 10) if args.quick else (0.37, 30)
    acceptance(step, 30)
    default = load_design("robotiq-2f140-default")
    small = load_design("robotiq-2f85-small")
    study("facet angle", default, 6.0, {
        f"facet {f:g} deg": ValidationSettings(facet_angle_deg=f) for f in (1.0, 0.4, 0.2)
    }, step)
    study("contact softness (2+1 load split near theta = 90 deg)", small, 14.0, {
        "impedance 0.9999, tc 1 ms, step 0.5 ms": ValidationSettings(),
        "impedance 0.99, tc 2 ms, step 1 ms": replace(
            ValidationSettings(), solimp=(0.99, 0.999, 1e-4, 0.5, 2.0), solref=(0.002, 1.0), timestep_s=0.001),
    }, step)
    study("rigid cable shape", default, 6.0, {
        "capsule": ValidationSettings(),
        "cylinder": ValidationSettings(rigid_shape="cylinder", settle_max_s=0.3),
    }, max(step, 2.37))
    friction_runs(default, 6 if args.quick else 8)
    flex_runs(default, 3 if args.quick else 5)
    print(COMMENTARY)


if __name__ == "__main__":
    main()
