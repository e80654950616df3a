"""The cable runs on under a retaining clip's lips: perception joins the pieces seen on both sides of a known slot."""

from __future__ import annotations

import numpy as np
from scipy import sparse

from nailkit.perception.cable import _connect_pieces, _grow_from, slot_of_points
from nailkit.perception.plane import Plane
from nailkit.perception.task_config import SlotEstimate

TABLE = Plane((0.0, 0.0, 1.0), 0.0)
GAP_M = 0.02
"""Bridge gap of the tests (the default ``CableSettings.bridge_gap_m``), m."""


def _clip(centre_x: float, length_m: float = 0.08) -> SlotEstimate:
    """A slot along +x at (centre_x, 0), 0.03 m wide and 0.02 m high."""
    return SlotEstimate((centre_x, 0.0, 0.01), (1.0, 0.0, 0.0), length_m, 0.03, 0.02, 0.012)


def _two_pieces(hidden_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points of a cable along x on y = 0, 3 mm apart, with the stretch around x = 0.1 of length ``hidden_m`` unseen,
    and each point's piece label (0 before it, 1 after)."""
    x = np.arange(0.0, 0.2, 0.003)
    seen = np.abs(x - 0.1) > hidden_m / 2
    points = np.column_stack([x[seen], np.zeros(seen.sum()), np.full(seen.sum(), 0.004)])
    return points, (points[:, 0] > 0.1).astype(int)


def test_points_are_assigned_to_the_slot_whose_grown_footprint_holds_them():
    points = np.array([[0.1, 0.0, 0.0], [0.155, 0.0, 0.0], [0.1, 0.04, 0.0], [0.3, 0.0, 0.0]])
    assert slot_of_points(points, TABLE, [_clip(0.1)], GAP_M).tolist() == [0, 0, -1, -1]
    assert slot_of_points(points, TABLE, [_clip(0.3), _clip(0.1)], 0.0).tolist() == [1, -1, -1, 0]


def test_a_piece_beyond_a_known_clip_is_kept_and_without_the_clip_it_is_dropped():
    points, labels = _two_pieces(hidden_m=0.06)  # wider than the bridge gap: the lips hide 60 mm
    seeds = np.array([0])
    alone = _grow_from(labels, points, seeds, GAP_M, min_size=3)
    assert alone.tolist() == (labels == 0).tolist()
    slot_of = slot_of_points(points, TABLE, [_clip(0.1)], GAP_M)
    assert _grow_from(labels, points, seeds, GAP_M, 3, slot_of).all()
    elsewhere = slot_of_points(points, TABLE, [_clip(0.4)], GAP_M)
    assert _grow_from(labels, points, seeds, GAP_M, 3, elsewhere).tolist() == (labels == 0).tolist()


def test_the_graph_is_bridged_across_the_clip_by_its_shortest_hidden_stretch():
    points, labels = _two_pieces(hidden_m=0.06)
    step = np.flatnonzero(np.diff(labels) == 0)
    graph = sparse.coo_matrix((np.full(len(step), 0.003), (step, step + 1)), shape=(len(points),) * 2)
    assert sparse.csgraph.connected_components(_connect_pieces(points, graph, GAP_M), directed=False)[0] == 2
    joined = _connect_pieces(points, graph, GAP_M, slot_of_points(points, TABLE, [_clip(0.1)], GAP_M))
    assert sparse.csgraph.connected_components(joined, directed=False)[0] == 1
    last, first = np.flatnonzero(labels == 0)[-1], np.flatnonzero(labels == 1)[0]
    bridge = joined.toarray()
    assert max(bridge[last, first], bridge[first, last]) == np.linalg.norm(points[first] - points[last])
