"""Polylines shared by simulation and perception: segment and arc lengths, routing directions.

Points are rows of an (N, D) array in any length unit (the results are in the same unit).
"""

from __future__ import annotations

import numpy as np


def segment_lengths(points) -> np.ndarray:
    """Lengths (N - 1,) of the segments of a polyline (N, D)."""
    return np.linalg.norm(np.diff(np.asarray(points, dtype=float), axis=0), axis=1)


def polyline_length(points) -> float:
    """Arc length of a polyline (N, D)."""
    return float(np.sum(segment_lengths(points)))


def routing_directions(fixed_end_m, centres_m) -> np.ndarray:
    """Horizontal routing direction at each slot, unit (K, 3).

    At slot j it is S_{j+1} - S_{j-1} (with S_0 the fixed end); at the last slot S_K - S_{K-1}.
    """
    points = np.vstack([np.asarray(fixed_end_m, dtype=float)[None, :3], np.asarray(centres_m, dtype=float).reshape(-1, 3)])
    k = len(points) - 1
    ahead = np.minimum(np.arange(1, k + 1) + 1, k)
    directions = points[ahead] - points[np.arange(k)]
    directions[:, 2] = 0.0
    return directions / np.linalg.norm(directions, axis=1, keepdims=True)


def arc_lengths(points) -> np.ndarray:
    """Cumulative arc length (N,) at each vertex of a polyline (N, D), starting at 0."""
    return np.concatenate([[0.0], np.cumsum(segment_lengths(points))])


def resample_uniform(points, step: float) -> np.ndarray:
    """Points (M, D) equally spaced by arc length along a polyline (N, D), both ends kept.

    The spacing is the largest that does not exceed ``step`` (M = ceil(length / step) + 1);
    repeated vertices are harmless. A polyline of zero length gives its first point twice.
    """
    points = np.asarray(points, dtype=float)
    arc = arc_lengths(points)
    count = max(int(np.ceil(arc[-1] / step - 1e-9)), 1) + 1
    targets = np.linspace(0.0, arc[-1], count)
    return np.stack([np.interp(targets, arc, points[:, k]) for k in range(points.shape[1])], axis=1)
