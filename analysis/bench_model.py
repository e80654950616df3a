"""Benchmark: throughput of the vectorised grasp model, and the wall time of the default sweep.

Prints, for 10^6 and 10^7 random (d, R_i, D_c) points (strokes spread over tight, slack and
release), the best-of-N time of

* ``bare``        the bare numpy Eq. 7 expression  W (R - R_c) / (2 sqrt((R - R_c)^2 - (R - d/2)^2)),
* ``grasp_state`` :func:`nailkit.model.grasp.grasp_state` (validation, modes, N_c, N_p),
* ``full state``  grasp_state plus every derived quantity (theta, geometry, ratio, d*, ...),

with points per second and the ratio to ``bare`` (target: grasp_state within 5x), then the wall
time of ``nailkit sweep`` with its defaults (``run_sweep`` on the default design and the whole
cable catalogue, into a temporary folder).

    python analysis/bench_model.py [--repeat 5] [--skip-sweep]
"""

from __future__ import annotations

import argparse
import tempfile
import time

import numpy as np

from nailkit.model.grasp import grasp_state


def best_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def points(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    r_i = rng.uniform(5.0, 40.0, n)
    d_c = rng.uniform(0.05, 0.95, n) * 2 * r_i
    d = rng.uniform(0.5, 1.2, n) * 2 * r_i
    return d, r_i, d_c


def bare(d, r_i, d_c, weight):
    r_c = d_c / 2
    with np.errstate(invalid="ignore"):
        return weight * (r_i - r_c) / (2 * np.sqrt((r_i - r_c) ** 2 - (r_i - d / 2) ** 2))


def full_state(d, r_i, d_c, weight):
    state = grasp_state(d, r_i, d_c, weight_n=weight, mu=0.5)
    for name in ("theta_rad", "cable_center_mm", "contact_point_mm", "ratio", "crossover_stroke_mm", "jaw_force_n"):
        getattr(state, name)
    return state


def bench_throughput(repeat: int) -> None:
    weight = 1.0
    for n in (10**6, 10**7):
        d, r_i, d_c = points(n)
        slack = (d >= d_c) & (d <= 2 * r_i)
        reference = bare(d, r_i, d_c, weight)
        model = grasp_state(d, r_i, d_c, weight_n=weight, mu=0.5).n_c_n
        assert np.allclose(model[slack], reference[slack], rtol=1e-6), "model and bare expression disagree"
        t_bare = best_time(lambda: bare(d, r_i, d_c, weight), repeat)
        t_model = best_time(lambda: grasp_state(d, r_i, d_c, weight_n=weight, mu=0.5), repeat)
        t_full = best_time(lambda: full_state(d, r_i, d_c, weight), repeat)
        print(f"n = {n:.0e} points ({slack.mean():.0%} in the slack window), best of {repeat}:")
        for label, t in (("bare Eq. 7", t_bare), ("grasp_state", t_model), ("full state", t_full)):
            print(f"  {label:<12} {t * 1e3:9.1f} ms  {n / t / 1e6:8.1f} M points/s  {t / t_bare:5.2f}x bare")


def bench_sweep() -> None:
    from nailkit.geometry.design import default_design
    from nailkit.model.study import SweepConfig, run_sweep
    from nailkit.cables import cable_catalogue

    config = SweepConfig(design=default_design(), cables=tuple(cable_catalogue().values()))
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        result = run_sweep(config, out)
        wall = time.perf_counter() - start
    rows = len(config.inner_radii_mm) * len(config.cable_diameters_mm) * len(config.mus) * int(
        config.strokes.max_mm // config.stroke_step_mm)
    print(f"default sweep ({len(config.inner_radii_mm)} R_i x {len(config.cable_diameters_mm)} D_c x "
          f"{int(config.strokes.max_mm // config.stroke_step_mm)} d x {len(config.mus)} mu = {rows} grid rows, "
          f"{len(result.paths)} files): {wall:.2f} s wall")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-sweep", action="store_true")
    args = parser.parse_args()
    bench_throughput(args.repeat)
    if not args.skip_sweep:
        bench_sweep()


if __name__ == "__main__":
    main()
