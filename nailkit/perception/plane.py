"""The table plane, estimated from the depth image alone (RANSAC, then least squares on the inliers)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nailkit.errors import PerceptionError
from nailkit.tolerances import TOL


@dataclass(frozen=True)
class Plane:
    """The plane ``normal . p = offset`` (world frame); ``normal`` points to the camera's side."""

    normal: tuple[float, float, float]
    """Unit normal."""
    offset_m: float
    """Offset, m."""

    @property
    def n(self) -> np.ndarray:
        return np.array(self.normal, dtype=float)

    def height(self, points_m: np.ndarray) -> np.ndarray:
        """Signed height of points (..., 3) above the plane, m."""
        return np.asarray(points_m) @ self.n - self.offset_m

    def basis(self) -> np.ndarray:
        """Two unit in-plane axes (2, 3), the first as close to world x as possible."""
        n = self.n
        e1 = np.array([1.0, 0.0, 0.0]) - n[0] * n
        if np.linalg.norm(e1) < TOL.parallel:
            e1 = np.array([0.0, 1.0, 0.0]) - n[1] * n
        e1 /= np.linalg.norm(e1)
        return np.stack([e1, np.cross(n, e1)])


def _fit_lsq(points: np.ndarray) -> tuple[np.ndarray, float]:
    centre = points.mean(axis=0)
    normal = np.linalg.svd(points - centre, full_matrices=False)[2][-1]
    return normal, float(normal @ centre)


def fit_table_plane(points_m: np.ndarray, viewpoint_m: np.ndarray, threshold_m: float = 0.004,
                    iterations: int = 64, sample: int = 4000, min_inlier_fraction: float = 0.3) -> Plane:
    """The dominant plane of ``points_m`` (N, 3): the table, which fills most of the view.

    RANSAC with a fixed seed (deterministic) over a subsample, then a least-squares refit on
    all inliers within ``threshold_m``. Raises :class:`PerceptionError` when no plane holds
    ``min_inlier_fraction`` of the points.
    """
    points = np.asarray(points_m, dtype=float)
    if len(points) < 100:
        raise PerceptionError("table plane", f"only {len(points)} valid depth points")
    rng = np.random.default_rng(0)
    subset = points[rng.choice(len(points), size=min(sample, len(points)), replace=False)]
    best_count, best = -1, None
    for triple in rng.integers(0, len(subset), size=(iterations, 3)):
        a, b, c = subset[triple]
        normal = np.cross(b - a, c - a)
        norm = np.linalg.norm(normal)
        if norm < TOL.direction:
            continue
        normal /= norm
        count = int(np.count_nonzero(np.abs(subset @ normal - normal @ a) < threshold_m))
        if count > best_count:
            best_count, best = count, (normal, float(normal @ a))
    if best is None:
        raise PerceptionError("table plane", "degenerate depth image")
    normal, offset = best
    for _ in range(2):
        inliers = points[np.abs(points @ normal - offset) < threshold_m]
        if len(inliers) < min_inlier_fraction * len(points):
            raise PerceptionError("table plane", f"no dominant plane: {len(inliers)} of {len(points)} points fit")
        normal, offset = _fit_lsq(inliers)
    if normal @ np.asarray(viewpoint_m) - offset < 0:
        normal, offset = -normal, -offset
    return Plane(tuple(float(v) for v in normal), float(offset))
