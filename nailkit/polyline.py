"""Polylines shared by simulation, perception and scoring: lengths, resampling, projection, routing directions.

The only home of polyline helpers: other modules call these instead of their own copies.

Points are rows of an (N, D) array in any length unit (the results are in the same unit).
"""

from __future__ import annotations

import numpy as np

from nailkit.errors import DesignError
from nailkit.tolerances import TOL


def segment_lengths(points) -> np.ndarray:
    """Lengths (N - 1,) of the segments of a polyline (N, D)."""
    return np.linalg.norm(np.diff(np.asarray(points, dtype=float), axis=0), axis=1)


def polyline_length(points) -> float:
    """Arc length of a polyline (N, D)."""
    return float(np.sum(segment_lengths(points)))


def arc_lengths(points) -> np.ndarray:
    """Cumulative arc length (N,) at each vertex of a polyline (N, D), starting at 0."""
    return np.concatenate([[0.0], np.cumsum(segment_lengths(points))])


def resample(points, count: int) -> np.ndarray:
    """``count`` points (count, D) equally spaced by arc length along a polyline (N, D), ends included.

    :func:`resample_uniform` picks the count from a largest spacing instead.
    """
    points = np.asarray(points, dtype=float)
    arc = arc_lengths(points)
    targets = np.linspace(0.0, arc[-1], count)
    return np.stack([np.interp(targets, arc, points[:, k]) for k in range(points.shape[1])], axis=1)


def resample_uniform(points, step: float) -> np.ndarray:
    """Points (M, D) equally spaced by arc length along a polyline (N, D), both ends kept.

    The spacing is the largest that does not exceed ``step`` (M = ceil(length / step) + 1);
    repeated vertices are harmless. A polyline of zero length gives its first point twice.
    """
    count = max(int(np.ceil(arc_lengths(points)[-1] / step - TOL.count)), 1) + 1
    return resample(points, count)


def oriented_centreline(centreline_m, fixed_end_m=None) -> np.ndarray:
    """The centreline (N, 3) as a float array running from the end nearer ``fixed_end_m``."""
    points = np.asarray(centreline_m, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2 or not np.all(np.isfinite(points)):
        raise DesignError("centreline", f"array of shape {points.shape}", "needs at least 2 finite points (N, 3)")
    if fixed_end_m is not None:
        fixed = np.asarray(fixed_end_m, dtype=float)
        if np.linalg.norm(points[-1] - fixed) < np.linalg.norm(points[0] - fixed):
            points = points[::-1].copy()
    return points


def project_on_polyline(points, polyline) -> tuple[np.ndarray, np.ndarray]:
    """Distance (N,) of each point (N, D) to a polyline (M, D), and the arc length (N,) of its closest point."""
    points, polyline = np.asarray(points, dtype=float), np.asarray(polyline, dtype=float)
    a, b = polyline[:-1], polyline[1:]
    seg = b - a
    seg_len2 = np.maximum(np.sum(seg**2, axis=1), TOL.direction**2)  # a zero-length segment projects onto its start
    t = np.clip(np.einsum("nmk,mk->nm", points[:, None, :] - a[None], seg) / seg_len2, 0.0, 1.0)
    closest = a[None] + t[..., None] * seg[None]
    dist = np.linalg.norm(points[:, None, :] - closest, axis=2)
    best = np.argmin(dist, axis=1)
    arc0 = np.concatenate([[0.0], np.cumsum(np.sqrt(seg_len2))])
    rows = np.arange(len(points))
    return dist[rows, best], arc0[best] + t[rows, best] * np.sqrt(seg_len2[best])


def routing_directions(fixed_end_m, centres_m) -> np.ndarray:
    """Horizontal routing direction at each slot, unit (K, 3).

    At slot j it is S_{j+1} - S_{j-1} (with S_0 the fixed end); at the last slot S_K - S_{K-1}.
    """
    points = np.vstack(
        [np.asarray(fixed_end_m, dtype=float)[None, :3], np.asarray(centres_m, dtype=float).reshape(-1, 3)]
    )
    k = len(points) - 1
    ahead = np.minimum(np.arange(1, k + 1) + 1, k)
    directions = points[ahead] - points[np.arange(k)]
    directions[:, 2] = 0.0
    return directions / np.linalg.norm(directions, axis=1, keepdims=True)
