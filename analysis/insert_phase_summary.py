"""Per trial of a routing benchmark folder: where each slot's stretch was at the end of its insert and of the next
climb (the record's phase trace), and the peak cable tension.

    python analysis/insert_phase_summary.py OUT [OUT2 ...]

Columns: slots routed at the end; for slot j the inside fraction at the end of ``insert_j`` and (j < K) at the end
of ``offset_(j+1)``, the climb away from it; the peak tension, N. Then per folder: slot 1 in at the end of insert_1
(inside fraction >= the scorer's 60 %), slots in at the end of their insert, and slots still in after the next climb.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROUTED = 0.6
"""Inside fraction counted as in (the scorer's default)."""


def last_state(trace: list[dict], phase: str) -> dict | None:
    states = [s for s in trace if s["phase"] == phase]
    return states[-1] if states else None


def summarise(folder: Path) -> None:
    slot1 = inserted = climbed = climbs = n = 0
    print(folder)
    for path in sorted((folder / "trials").glob("*.json")):
        r = json.loads(path.read_text())
        trace, k = r["phase_trace"], len(r["slots_truth"])
        cells = []
        for j in range(1, k + 1):
            after_insert = last_state(trace, f"insert_{j}")
            after_climb = last_state(trace, f"offset_{j + 1}") if j < k else None
            a = after_insert["inside_fraction"][j - 1] if after_insert else float("nan")
            b = after_climb["inside_fraction"][j - 1] if after_climb else float("nan")
            cells.append(f"{a:4.2f}" + (f">{b:4.2f}" if j < k else "     "))
            inserted += a >= ROUTED
            if j < k and after_climb is not None and a >= ROUTED:
                climbs += 1
                climbed += b >= ROUTED
            if j == 1:
                slot1 += a >= ROUTED
        n += 1
        print(f"  {r['cable']:16s} seed {r['seed']:3d}: {r['slots_routed']}/{k} routed | {'  '.join(cells)} | "
              f"peak tension {r['peak_tension_N']:5.1f} N | {r['failure_reason'] or 'ok'}")
    print(f"  slot 1 in after insert_1: {slot1}/{n}; slots in after their insert: {inserted}/{3 * n}; "
          f"of those with a climb after, still in after it: {climbed}/{climbs}")


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        summarise(Path(arg))
