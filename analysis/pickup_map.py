"""Pickup success map: every catalogue cable x nail tip thickness, and x outer radius.

For the shipped default design, varies t_tip (at the design's R_o) and R_o (at the design's
t_tip), picks each catalogue cable off the table with the nails and classifies the outcome:
wedged (lifted and held), pushed away (the tips shoved the cable sideways), not wedged (the
tips did not get under it), slipped (lifted, then lost), or a failed simulation. Writes
``pickup_map.csv`` and ``pickup_map.png`` to ``--out``. Usage::

    python analysis/pickup_map.py --out out/pickup_map                 # flex cables, ~10 min
    python analysis/pickup_map.py --out out/pickup_map --cable-model rigid   # ~2 min
    python analysis/pickup_map.py --out out/pickup_map --compare   # nails vs flat pads per cable
"""

from __future__ import annotations

import argparse
import csv
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from nailkit.errors import DesignError
from nailkit.geometry.design import load_design
from nailkit.cables import cable_catalogue
from nailkit.files import atomic_path
from nailkit.sim.pickup import PickupSettings, flat_force_search, run_pickup

TIP_THICKNESS_MM = (0.8, 1.6, 3.2, 4.8, 6.4)
OUTER_RADIUS_MM = (16.0, 20.0, 30.0, 60.0)
OUTCOMES = ("wedged", "slipped", "not wedged", "pushed away", "sim failed", "does not fit")
COLOURS = ("#2e7d32", "#f9a825", "#ef6c00", "#c62828", "#6a1b9a", "#bdbdbd")
SHORT = ("wedged", "slipped", "no wedge", "pushed", "sim fail", "no fit")


def outcome(result, radius_mm: float) -> str:
    """Classify a pickup result."""
    if result.success:
        return "wedged"
    if "mjWARN" in result.reason or "non-finite" in result.reason:
        return "sim failed"
    if result.lifted:
        return "slipped"
    return "pushed away" if abs(result.cable_shift_mm) > radius_mm else "not wedged"


FIELDS = ("sweep", "cable", "diameter_mm", "tip_thickness_mm", "outer_radius_mm", "outcome", "success", "reason",
          "holding_normal_force_n", "model_force_n", "peak_normal_force_n", "peak_penetration_mm",
          "lifted_length_mm", "cable_shift_mm", "real_time_factor")


def sweep(base, settings: PickupSettings, cables, sweep_name: str, values) -> list[dict]:
    rows = []
    for value in values:
        try:
            design = replace(base, **{sweep_name: value}).validate()
        except DesignError as exc:
            print(f"  skip {sweep_name} = {value:g}: {exc}")
            continue
        for cable in cables:
            row = {"sweep": sweep_name, "cable": cable.name, "diameter_mm": cable.diameter_mm,
                   "tip_thickness_mm": design.tip_thickness_mm, "outer_radius_mm": design.outer_radius_mm}
            if cable.diameter_mm >= 2 * design.inner_radius_mm:
                rows.append({**row, "outcome": "does not fit", "success": False, "reason": "D_c >= 2 R_i"})
                continue
            result = run_pickup(design, cable, settings, "nails")
            label = outcome(result, cable.radius_mm)
            rows.append({**row, "outcome": label, **{k: v for k, v in result.to_dict().items() if k in FIELDS}})
            print(f"  {sweep_name} {value:5.1f}  {cable.name:<16} {label:<12} {result.reason}")
    return rows


def plot(rows: list[dict], cables, path: Path) -> None:
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    names = [c.name for c in cables]
    fig = Figure(figsize=(13, 4.8))
    axes = fig.subplots(1, 2, sharey=False)
    for ax, (sweep_name, label) in zip(
        axes, (("tip_thickness_mm", "tip thickness t_tip [mm]"), ("outer_radius_mm", "outer radius R_o [mm]"))
    ):
        values = sorted({r[sweep_name] for r in rows if r["sweep"] == sweep_name})
        grid = np.full((len(values), len(names)), np.nan)
        for r in rows:
            if r["sweep"] == sweep_name:
                grid[values.index(r[sweep_name]), names.index(r["cable"])] = OUTCOMES.index(r["outcome"])
        ax.imshow(
            grid, cmap=ListedColormap(COLOURS), vmin=-0.5, vmax=len(OUTCOMES) - 0.5, aspect="auto", origin="lower"
        )
        for i, value in enumerate(values):
            for j in range(len(names)):
                if not np.isnan(grid[i, j]):
                    ax.text(j, i, SHORT[int(grid[i, j])], ha="center", va="center", fontsize=7, color="white")
        ax.set_xticks(range(len(names)), names, rotation=45, ha="right", fontsize=8)
        ax.set_yticks(range(len(values)), [f"{v:g}" for v in values])
        ax.set_ylabel(label)
    axes[0].set_title("nail tips under the cable: varying t_tip")
    axes[1].set_title("varying R_o")
    handles = [Rectangle((0, 0), 1, 1, color=c) for c in COLOURS]
    fig.legend(handles, OUTCOMES, loc="lower center", ncol=len(OUTCOMES), fontsize=8)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=120)


COMPARE_FIELDS = (
    "cable", "nails_success", "nails_holding_n", "nails_model_n_c", "nails_peak_n", "nails_penetration_mm",
    "flat_min_force_n", "flat_n_p", "flat_ratio", "flat_peak_n", "flat_penetration_mm", "squeeze_ratio",
)


def compare(design, cables, settings: PickupSettings) -> list[dict]:
    """Nails at the default slack stroke vs flat pads at their smallest holding force, per cable."""
    print(f"\n== nails (theta {settings.grasp_theta_deg:g} deg) vs flat pads (smallest holding force), "
          f"{design.name}, {settings.cable_model} cable, mu {settings.friction:g}")
    print(f"{'cable':<16} {'nails':>6} {'hold N':>8} {'N_c':>8} {'peak N':>7} {'pen mm':>7} | "
          f"{'F_min N':>8} {'N_p':>8} {'F/N_p':>6} {'peak N':>7} {'pen mm':>7} | {'hold/F_min':>10}")
    rows = []
    for cable in cables:
        if cable.diameter_mm >= 2 * design.inner_radius_mm:
            continue
        nails = run_pickup(design, cable, settings, "nails")
        search = flat_force_search(design, cable, settings)
        best = next((r for r in search.tried if r.success and r.closing_force_n == search.min_force_n), None)
        row = {
            "cable": cable.name, "nails_success": nails.success, "nails_holding_n": nails.holding_normal_force_n,
            "nails_model_n_c": nails.model_force_n, "nails_peak_n": nails.peak_normal_force_n,
            "nails_penetration_mm": nails.peak_penetration_mm, "flat_min_force_n": search.min_force_n,
            "flat_n_p": search.n_p_n, "flat_ratio": search.ratio,
            "flat_peak_n": best.peak_normal_force_n if best else float("nan"),
            "flat_penetration_mm": best.peak_penetration_mm if best else float("nan"),
            "squeeze_ratio": nails.holding_normal_force_n / search.min_force_n,
        }
        rows.append(row)
        print(
            f"{cable.name:<16} {'ok' if nails.success else 'FAIL':>6} {row['nails_holding_n']:8.4f} "
            f"{row['nails_model_n_c']:8.4f} "
            f"{row['nails_peak_n']:7.3f} {row['nails_penetration_mm']:7.3f} | {row['flat_min_force_n']:8.4f} "
            f"{row['flat_n_p']:8.4f} {row['flat_ratio']:6.3f} {row['flat_peak_n']:7.3f} "
            f"{row['flat_penetration_mm']:7.3f} | "
            f"{row['squeeze_ratio']:10.3f}"
        )
    return rows


def write_csv(path: Path, rows: list[dict], fields) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=fields, extrasaction="ignore")
            writer.writeheader()
            writer.writerows(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default="out/pickup_map", help="output folder (created)")
    parser.add_argument("--design", default="robotiq-2f140-default", help="base design (file or shipped name)")
    parser.add_argument("--cable-model", choices=("flex", "rigid"), default="flex")
    parser.add_argument("--compare", action="store_true", help="only the nails vs flat pads table (nails_vs_flat.csv)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = load_design(args.design)
    cables = sorted(cable_catalogue().values(), key=lambda c: (c.diameter_mm, c.name))
    settings = PickupSettings(cable_model=args.cable_model)
    started = time.perf_counter()
    if args.compare:
        write_csv(out / "nails_vs_flat.csv", compare(base, cables, settings), COMPARE_FIELDS)
        print(f"{time.perf_counter() - started:.0f} s; wrote {out / 'nails_vs_flat.csv'}")
        return
    rows = sweep(base, settings, cables, "tip_thickness_mm", TIP_THICKNESS_MM)
    rows += sweep(base, settings, cables, "outer_radius_mm", OUTER_RADIUS_MM)
    write_csv(out / "pickup_map.csv", rows, FIELDS)
    plot(rows, cables, out / "pickup_map.png")
    counts = {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES}
    print(f"{len(rows)} pickups in {time.perf_counter() - started:.0f} s: {counts}")
    print(f"wrote {out / 'pickup_map.csv'} and {out / 'pickup_map.png'}")


if __name__ == "__main__":
    main()
