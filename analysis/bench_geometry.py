"""Benchmark of the geometry side: `nailkit --help` start-up and building + exporting a 2+1 set.

Prints its figures (no assertions):

* `nailkit --help` wall time in a fresh interpreter (subprocess), median of several runs;
* after the imports: time to build both jaw parts and write STL + STEP + 3MF for each
  (the files alone), and the whole `build_nail_set` (parts, files, clearance scan,
  printability checks, manifest); first call and median of the following calls.

Run: python analysis/bench_geometry.py [--runs N] [--design NAME]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time


def help_startup_s(runs: int) -> list[float]:
    """Wall times of `python -m nailkit --help` in fresh interpreters, s."""
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "nailkit", "--help"], check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return times


def _timed(work) -> tuple[float, float]:
    """(wall, CPU) seconds of one call; CPU time is robust to other load on the machine."""
    wall, cpu = time.perf_counter(), time.process_time()
    work()
    return time.perf_counter() - wall, time.process_time() - cpu


def parts_and_files(design) -> None:
    """Build both jaw parts and serialise STL + STEP + 3MF of each."""
    from nailkit.geometry import cad
    from nailkit.geometry.export import Tessellation
    from nailkit.geometry.formats import step_bytes, stl_bytes, threemf_bytes

    tess = Tessellation()
    for jaw, solid in cad.jaw_parts(design).items():
        v, f = cad.tessellate(solid, tess.linear_tolerance_mm, tess.angular_tolerance_deg)
        stl_bytes(v, f)
        step_bytes(solid, f"jaw_{jaw.lower()}")
        threemf_bytes(v, f, f"jaw_{jaw.lower()}")


def full_set(design) -> None:
    """The whole in-memory nail set: parts, every file, d_min scan, printability, manifest."""
    from nailkit.geometry.export import build_nail_set

    build_nail_set(design)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--design", default="robotiq-2f140-default")
    args = parser.parse_args()

    helps = help_startup_s(args.runs)
    print(f"nailkit --help start-up: median {statistics.median(helps) * 1000:.0f} ms "
          f"(min {min(helps) * 1000:.0f}, max {max(helps) * 1000:.0f}, {args.runs} runs)")

    start = time.perf_counter()
    import cadquery  # noqa: F401
    import manifold3d  # noqa: F401
    import trimesh  # noqa: F401

    from nailkit.geometry.design import load_design

    print(f"imports (cadquery, trimesh, manifold3d): {time.perf_counter() - start:.2f} s")
    design = load_design(args.design)
    for label, bench in (
        ("build 2+1 parts + STL/STEP/3MF", parts_and_files),
        ("full nail set (+ d_min, printability, manifest)", full_set),
    ):
        first = _timed(lambda: bench(design))
        rest = [_timed(lambda: bench(design)) for _ in range(max(1, args.runs - 2))]
        wall, cpu = statistics.median(r[0] for r in rest), statistics.median(r[1] for r in rest)
        print(f"{label}: first {first[0]:.2f} s wall ({first[1]:.2f} s CPU), then median {wall:.2f} s wall "
              f"({cpu:.2f} s CPU, {len(rest)} runs)")


if __name__ == "__main__":
    main()
