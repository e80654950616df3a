"""nailkit.polyline: arc lengths, resampling and projection against hand-computed cases."""

from __future__ import annotations

import numpy as np
import pytest

from nailkit.polyline import arc_lengths, polyline_length, project_on_polyline, resample

L_SHAPE = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [3.0, 4.0, 0.0]])


def test_arc_lengths_accumulate_the_segments():
    assert arc_lengths(L_SHAPE).tolist() == [0.0, 3.0, 7.0]
    assert polyline_length(L_SHAPE) == 7.0


def test_resample_spaces_points_equally_along_the_arc_and_keeps_the_ends():
    points = resample(L_SHAPE, 8)
    assert points.shape == (8, 3)
    np.testing.assert_allclose(points[[0, -1]], L_SHAPE[[0, -1]])
    np.testing.assert_allclose(np.linalg.norm(np.diff(points, axis=0), axis=1)[[0, 1, 4, 5, 6]], 1.0)
    np.testing.assert_allclose(points[3], [3.0, 0.0, 0.0])  # the corner lies at arc length 3
    assert resample(L_SHAPE[:, :2], 3).shape == (3, 2)  # any dimension


def test_projection_gives_distance_and_arc_length_of_the_closest_point():
    points = np.array([[1.0, -2.0, 0.0], [5.0, 2.0, 0.0], [3.0, 9.0, 0.0], [-1.0, 0.0, 1.0]])
    distance, arc = project_on_polyline(points, L_SHAPE)
    np.testing.assert_allclose(distance, [2.0, 2.0, 5.0, np.sqrt(2.0)])
    np.testing.assert_allclose(arc, [1.0, 5.0, 7.0, 0.0])


def test_projection_onto_a_polyline_with_a_repeated_vertex():
    doubled = np.vstack([L_SHAPE[:2], L_SHAPE[1:]])  # a zero-length segment at the corner
    distance, arc = project_on_polyline(np.array([[3.5, 2.0, 0.0]]), doubled)
    assert distance[0] == pytest.approx(0.5) and arc[0] == pytest.approx(5.0)
