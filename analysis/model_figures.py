"""Regenerate the model figures for every shipped design and the paper's cables.

The cables are the cable catalogue ``sim/cables.toml``: the paper's USB cables (4, 6 mm), PVC
hoses (14, 20 mm) and nylon ropes (4, 8, 14, 20, 24 mm), with the catalogue's documented linear
density estimates. Each design is swept with the cables inside its ``cable_diameter_range_mm``,
a lifted length of 300 mm and mu in {0.3, 0.5, 0.7} (the defaults of ``nailkit sweep``); the
outputs (CSV, figures 1-5 as PNG and SVG, recommendation.json) go to OUT/<design>/.

    python analysis/model_figures.py [--out out/model_figures]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from nailkit.geometry.design import design_names, load_design
from nailkit.model.study import SweepConfig, design_cables, run_sweep
from nailkit.cables import cable_catalogue


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/model_figures", help="output folder (default %(default)s)")
    args = parser.parse_args()
    catalogue = cable_catalogue().values()
    for name in design_names():
        design = load_design(name)
        cables = design_cables(design, catalogue)
        start = time.perf_counter()
        result = run_sweep(SweepConfig(design=design, cables=cables), Path(args.out) / name)
        rec = result.recommendation
        best = rec.best if rec is not None else None
        print(f"{name}: {len(cables)} cables ({', '.join(c.name for c in cables)}), "
              f"{len(result.paths)} files in {time.perf_counter() - start:.1f} s")
        print(
            f"  design R_i = {design.inner_radius_mm:g} mm: worst robust half-window {result.design_margin_steps:.3g} "
            "steps"
        )
        if best is not None:
            print(f"  {'recommended' if rec.choice else 'best compromise'} R_i = {best.inner_radius_mm:g} mm, "
                  f"R_o = {best.outer_radius_mm:g} mm, t_tip = {best.tip_thickness_mm:g} mm: worst robust half-window "
                  f"{best.worst_half_window_steps:.3g} steps, safety factor {best.safety_factor:.3g}")


if __name__ == "__main__":
    main()
