"""Scoring a task configuration against ground truth (benchmarks and tests; never used by perception).

Inputs are plain arrays (world frame, m) so this module does not depend on the simulator.
Slots are compared in routing order (estimate j against truth j).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nailkit.errors import PerceptionError
from nailkit.perception.task_config import TaskConfig
from nailkit.polyline import project_on_polyline


@dataclass(frozen=True)
class PerceptionScore:
    """Errors of one frame (SI units; angles in degrees)."""

    slot_centre_errors_m: tuple[float, ...]
    """Per-slot distance between estimated and true centre, m."""
    slot_axis_errors_deg: tuple[float, ...]
    """Per-slot angle between estimated and true (signed) axis, deg."""
    node_mean_distance_m: float
    """Mean distance of the nodes to the true centreline, m."""
    node_max_distance_m: float
    """Largest node distance to the true centreline, m."""
    ordered: bool
    """Nodes advance along the true centreline and N_1 is at the fixed end."""
    length_error: float
    """(estimated - true) / true cable length."""
    fixed_end_error_m: float
    """Distance between estimated and true fixed end, m."""

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def score(config: TaskConfig, slot_centres_m, slot_axes, centreline_m, fixed_end_m, cable_length_m,
          order_tolerance_m: float = 0.002, fixed_end_tolerance_m: float = 0.015) -> PerceptionScore:
    """Compare ``config`` with the truth; slot counts must match (else a :class:`PerceptionError`)."""
    true_centres = np.asarray(slot_centres_m, dtype=float).reshape(-1, 3)
    true_axes = np.asarray(slot_axes, dtype=float).reshape(-1, 3)
    if len(config.slots) != len(true_centres):
        raise PerceptionError("score", f"{len(config.slots)} slots estimated, {len(true_centres)} true")
    centre_errors = np.linalg.norm(config.slot_centres - true_centres, axis=1)
    cosines = np.clip(np.sum(config.slot_axes * true_axes, axis=1)
                      / np.linalg.norm(config.slot_axes, axis=1) / np.linalg.norm(true_axes, axis=1), -1, 1)
    centreline = np.asarray(centreline_m, dtype=float)
    distance, arc = project_on_polyline(config.node_array, centreline)
    ordered = bool(np.all(np.diff(arc) > -order_tolerance_m) and arc[0] < fixed_end_tolerance_m)
    return PerceptionScore(
        slot_centre_errors_m=tuple(float(e) for e in centre_errors),
        slot_axis_errors_deg=tuple(float(e) for e in np.degrees(np.arccos(cosines))),
        node_mean_distance_m=float(distance.mean()),
        node_max_distance_m=float(distance.max()),
        ordered=ordered,
        length_error=float((config.cable_length_m - cable_length_m) / cable_length_m),
        fixed_end_error_m=float(np.linalg.norm(np.asarray(config.fixed_end_m) - np.asarray(fixed_end_m))),
    )


def score_world(config: TaskConfig, truth) -> PerceptionScore:
    """:func:`score` against a truth object with ``slot_centres``, ``slot_axes``, ``centreline_m``,
    ``fixed_end_m`` and ``cable_length_m`` (e.g. :class:`nailkit.routing_world.world.WorldTruth`)."""
    return score(config, truth.slot_centres, truth.slot_axes, truth.centreline_m, truth.fixed_end_m,
                 truth.cable_length_m)
