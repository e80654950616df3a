"""analysis/insert_room.py: a benchmark's inserts against the clamped beam's prediction and the channel's room."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "analysis"))

import insert_room  # noqa: E402

from nailkit.geometry.design import default_design  # noqa: E402
from nailkit.routing.settings import RoutingSettings  # noqa: E402


def _record() -> dict:
    """The fields the analysis reads of a usb-6mm single-grasp record on the paper layout: slot 1 in after its
    insert, slot 2 not, no insert_3 (the trial stopped)."""
    trace = [{"phase": "insert_1", "inside_fraction": [0.9, 0.0, 0.0]},
             {"phase": "insert_2", "inside_fraction": [0.9, 0.1, 0.0]}]
    return {"cable": "usb-6mm", "seed": 1, "noise": "l515", "slots_truth": [{}, {}, {}], "phase_trace": trace,
            "design": {"name": default_design().name}, "routing_settings": RoutingSettings().to_dict()}


def test_each_slot_gets_the_fit_residual_its_room_and_what_its_insert_did():
    rows = insert_room.insert_rows(_record())
    assert [r["slot"] for r in rows] == [1, 2, 3]
    assert all(r["room_mm"] == 1.0 for r in rows)  # a 6 mm cable in the standard 8 mm clip
    assert all(math.isfinite(r["residual_mm"]) and r["residual_mm"] >= 0 for r in rows)
    assert [r["inserted"] for r in rows] == [True, False, None]
    counts = insert_room.band_counts(rows)
    assert sum(n for _, _, n in counts) == 2 and sum(a for _, a, _ in counts) == 1


def test_the_script_summarises_a_folder(tmp_path):
    (tmp_path / "trials").mkdir()
    (tmp_path / "trials" / "usb-6mm_seed1_single-grasp_x.json").write_text(json.dumps(_record()))
    run = subprocess.run([sys.executable, str(ROOT / "analysis" / "insert_room.py"), str(tmp_path)],
                         capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert run.returncode == 0, run.stderr
    assert f"{tmp_path}: 3 slots" in run.stdout and "usb-6mm" in run.stdout
