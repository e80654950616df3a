"""Where to hold a stiff cable so that it lies along a slot's channel: the insert's end pose.

A cable held in tight mode is clamped by the nails: it leaves the gripper along the gripper's
yaw. Its other support is the anchor (the clamp at the fixed end, then the channel of the slot
before), which it leaves along the anchor's direction. Between two clamped supports a bending
beam with end loads only takes the shape of a cubic (small deflection), the cubic Hermite
curve through both points with those end tangents; its bend is largest at the supports, so a
gripper standing just past the slot on the slot's axis (the paper's pose S_j + d^h_Sj) bends
the cable right across the channel whenever the anchor lies off that axis, and the descending
cable comes to rest on a wall top instead of between the walls.

:func:`insert_pose` therefore shifts the gripper across the axis and turns its yaw (within
bounds) so that the predicted curve runs along the channel's centreline over the slot's
length: a least-squares fit of two numbers (lateral shift, turn) to the lateral offsets of
the curve at points along the slot. The gripper keeps the paper's distance past the slot's
end, grown by what the turn swings its footprint towards the slot. All in the table plane
(x, y), m and rad; numpy and scipy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

CURVE_SAMPLES = 400
"""Points of the sampled Hermite curve."""
FIT_POINTS = 7
"""Points along the slot where the curve's lateral offset is fitted."""


def hermite_curve(a, t_a, p, t_p, n: int = CURVE_SAMPLES) -> np.ndarray:
    """Cubic Hermite curve (n, 2) from ``a`` (tangent ``t_a``) to ``p`` (tangent ``t_p``), tangents scaled by |p - a|.

    With both tangents along the chord it is the straight segment; otherwise the small-deflection
    shape of a beam clamped at both ends with those directions.
    """
    a, p = np.asarray(a, dtype=float), np.asarray(p, dtype=float)
    scale = float(np.linalg.norm(p - a))
    t_a = scale * np.asarray(t_a, dtype=float) / np.linalg.norm(t_a)
    t_p = scale * np.asarray(t_p, dtype=float) / np.linalg.norm(t_p)
    s = np.linspace(0.0, 1.0, n)[:, None]
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * a + h10 * t_a + h01 * p + h11 * t_p


def lateral_offsets(curve: np.ndarray, centre, axis, along_m: np.ndarray) -> np.ndarray:
    """Signed distances (m) of ``curve`` from the line ``centre`` + u ``axis`` at the stations u = ``along_m``.

    The curve is taken where it first crosses each station; a station it never reaches counts
    as its distance from the line at the nearest curve point (so the fit still sees it).
    """
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    normal = np.array([-axis[1], axis[0]])
    rel = curve - np.asarray(centre, dtype=float)
    u, v = rel @ axis, rel @ normal
    out = np.empty(len(along_m))
    for k, station in enumerate(along_m):
        crossing = np.flatnonzero(np.diff(np.sign(u - station)) != 0)
        if len(crossing):
            i = crossing[0]
            w = (station - u[i]) / (u[i + 1] - u[i])
            out[k] = v[i] + w * (v[i + 1] - v[i])
        else:
            i = int(np.argmin(np.abs(u - station)))
            out[k] = math.copysign(math.hypot(v[i], u[i] - station), v[i] if v[i] else 1.0)
    return out


@dataclass(frozen=True)
class InsertPose:
    """Where the gripper ends an insert, in the table plane."""

    position_xy_m: tuple[float, float]
    """TCP position, m."""
    direction: tuple[float, float]
    """Unit direction of the held cable (tool y, along the route), in the table plane."""
    shift_m: float
    """Shift across the slot axis from the paper's pose (positive to the axis' left), m."""
    turn_rad: float
    """Turn of the held cable's direction from the slot axis (counter-clockwise positive), rad."""
    along_m: float
    """How much farther along the axis than the paper's distance (and the turn's swing) the TCP ends, m (0 but after
    a check saw the held stretch bow up, :mod:`nailkit.planning.insert_check`)."""
    residual_m: float
    """Largest predicted lateral offset of the cable from the channel's centreline over the slot, m."""
    geometry: "InsertGeometry | None" = None
    """What the pose was fitted to (its Jacobian turns a measured miss into a correction)."""


def _rotate(v: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def fit_stations_m(slot_length_m: float) -> np.ndarray:
    """The :data:`FIT_POINTS` stations along a slot of ``slot_length_m``, from its centre, end to end, m."""
    return np.linspace(-0.5, 0.5, FIT_POINTS) * slot_length_m


@dataclass(frozen=True)
class InsertGeometry:
    """What an insert's end pose is fitted to, in the table plane (m): the anchor the held cable leaves (and its
    direction along the route), the slot (centre, axis along the route, length), the paper's distance of the TCP
    past the slot's centre (|d^h|) and the footprint radius whose swing a turn adds to that distance."""

    anchor_xy: tuple[float, float]
    anchor_direction: tuple[float, float]
    slot_centre_xy: tuple[float, float]
    slot_axis_xy: tuple[float, float]
    slot_length_m: float
    past_end_m: float
    footprint_radius_m: float

    def frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(slot centre (2,), unit axis (2,), unit normal: the axis turned +90 deg (2,))."""
        axis = np.asarray(self.slot_axis_xy, dtype=float)
        axis = axis / np.linalg.norm(axis)
        return np.asarray(self.slot_centre_xy, dtype=float), axis, np.array([-axis[1], axis[0]])

    def stations_m(self) -> np.ndarray:
        """The fit's stations along the slot (:func:`fit_stations_m`), m."""
        return fit_stations_m(self.slot_length_m)

    def pose(self, x) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (2,) and held-cable direction (2,) for x = (shift across the axis m, turn rad) or
        (shift, turn, farther along the axis m)."""
        shift, turn = float(x[0]), float(x[1])
        centre, axis, normal = self.frame()
        along = self.past_end_m + self.footprint_radius_m * abs(math.sin(turn)) + (float(x[2]) if len(x) > 2 else 0.0)
        return centre + along * axis + shift * normal, _rotate(axis, turn)

    def offsets(self, x, stations_m=None) -> np.ndarray:
        """Predicted lateral offsets (m) of the held cable from the channel's centreline at the stations (default
        :meth:`stations_m`) with the insert ending at x."""
        p, direction = self.pose(x)
        centre, axis, _ = self.frame()
        stations = self.stations_m() if stations_m is None else np.asarray(stations_m, dtype=float)
        curve = hermite_curve(self.anchor_xy, self.anchor_direction, p, direction)
        return lateral_offsets(curve, centre, axis, stations)

    def jacobian(self, x, stations_m=None, step=(1e-4, 1e-3)) -> np.ndarray:
        """d offsets / d (shift, turn) at x, (n, 2) (central differences of ``step`` m and rad)."""
        x = np.asarray(x, dtype=float)
        columns = []
        for k, h in enumerate(step):
            e = np.zeros(2)
            e[k] = h
            columns.append((self.offsets(x + e, stations_m) - self.offsets(x - e, stations_m)) / (2 * h))
        return np.stack(columns, axis=1)


def insert_fit(geometry: InsertGeometry, max_shift_m: float, max_turn_rad: float) -> np.ndarray:
    """The fitted (shift m, turn rad) of an insert's end (module docstring), within the bounds; (0, 0), the
    paper's pose, when the fit does not improve on it."""
    best = np.zeros(2)
    worst = float(np.max(np.abs(geometry.offsets(best))))
    if max_shift_m > 0 or max_turn_rad > 0:
        bound = np.array([max_shift_m, max_turn_rad]) + 1e-12
        fit = least_squares(geometry.offsets, best, bounds=(-bound, bound), x_scale=np.array([0.01, 0.1]))
        if float(np.max(np.abs(geometry.offsets(fit.x)))) < worst:
            best = fit.x
    return best


def insert_pose(anchor_xy, anchor_direction, slot_centre_xy, slot_axis_xy, slot_length_m: float, past_end_m: float,
                footprint_radius_m: float, max_shift_m: float, max_turn_rad: float,
                correction=(0.0, 0.0, 0.0)) -> InsertPose:
    """The insert's end pose for a slot (module docstring), plus ``correction`` (shift m, turn rad, farther along
    the axis m: what checks of earlier tries of this insert measured, :mod:`nailkit.planning.insert_check`).

    ``anchor_direction`` points along the route (away from the anchor); ``slot_axis_xy`` along the
    route too. ``past_end_m`` is the paper's distance of the TCP past the slot's centre along the
    axis (|d^h|); a turn adds ``footprint_radius_m`` x |sin turn| so that the turned nails still
    clear the slot's end. Shift and turn are bounded by ``max_shift_m`` and ``max_turn_rad``.
    """
    geometry = InsertGeometry(tuple(map(float, anchor_xy)), tuple(map(float, anchor_direction)),
                              tuple(map(float, slot_centre_xy)), tuple(map(float, slot_axis_xy)),
                              float(slot_length_m), float(past_end_m), float(footprint_radius_m))
    correction = np.asarray(correction, dtype=float)
    x = np.append(insert_fit(geometry, max_shift_m, max_turn_rad), 0.0) + np.pad(correction, (0, 3 - len(correction)))
    p, direction = geometry.pose(x)
    return InsertPose(position_xy_m=(float(p[0]), float(p[1])), direction=(float(direction[0]), float(direction[1])),
                      shift_m=float(x[0]), turn_rad=float(x[1]), along_m=float(x[2]),
                      residual_m=float(np.max(np.abs(geometry.offsets(x)))),
                      geometry=geometry)
