"""The executor's streamed reference: a plan's waypoints averaged over a short sliding window.

``Waypoints.at(t)`` is linear between waypoints, so its velocity jumps wherever a move starts or
stops: a guide ends moving where the insert's first waypoint holds still while the jaws close.
The arm's differential IK, whose joint accelerations are bounded, follows such a jump only by
overshooting and swinging back, pushing the held cable back into the span it was just pulled
through (measured: docs/experiments/averaged-reference.md). A real UR controller ramps every move
(``movel``'s acceleration).

Here the reference at time t is the mean of ``Waypoints.at`` over [t - window, t], computed
exactly (the integral of a piecewise-linear signal): position, yaw and stroke alike. Its velocity
is continuous, ramping over one window at each jump (acceleration |dv| / window), it runs
window / 2 behind the plan on straight stretches, cuts a corner by at most |dv| window / 8, and
reaches the last waypoint one window after the plan ends. Times in s, positions in m, yaw in rad,
stroke in mm.
"""

from __future__ import annotations

import numpy as np

from nailkit.checks import require_positive
from nailkit.planning.primitives import ToolState, Waypoints


class SmoothedReference:
    """The window mean of ``waypoints`` (see the module docstring); ``window_s`` 0 gives the waypoints as they are."""

    def __init__(self, waypoints: Waypoints, window_s: float):
        if window_s != 0:
            require_positive("window_s", window_s)
        self.waypoints, self.window_s = waypoints, float(window_s)
        self._t = np.asarray(waypoints.t_s, dtype=float)
        self._values = np.column_stack([waypoints.positions(), waypoints.yaw_rad, waypoints.stroke_mm])
        steps = np.diff(self._t)[:, None] * (self._values[1:] + self._values[:-1]) / 2
        self._integral = np.vstack([np.zeros((1, self._values.shape[1])), np.cumsum(steps, axis=0)])

    @property
    def end_s(self) -> float:
        """Time at which the reference reaches the last waypoint, s."""
        return float(self._t[-1]) + self.window_s

    def _integral_to(self, t_s: float) -> np.ndarray:
        """Integral of the (end-clamped) waypoint signal from the first waypoint's time to ``t_s``."""
        t, values = self._t, self._values
        if t_s <= t[0]:
            return (t_s - t[0]) * values[0]
        if t_s >= t[-1]:
            return self._integral[-1] + (t_s - t[-1]) * values[-1]
        k = int(np.searchsorted(t, t_s, side="right")) - 1
        value = values[k] + (t_s - t[k]) / (t[k + 1] - t[k]) * (values[k + 1] - values[k])
        return self._integral[k] + (t_s - t[k]) * (values[k] + value) / 2

    def at(self, t_s: float) -> tuple[ToolState, int]:
        """(the reference tool state, the index of the primitive at t - window / 2) at time ``t_s``."""
        if self.window_s == 0:
            return self.waypoints.at(t_s)
        mean = (self._integral_to(t_s) - self._integral_to(t_s - self.window_s)) / self.window_s
        _, index = self.waypoints.at(t_s - self.window_s / 2)
        # a mean lies within its samples' range: clip the rounding of the differenced integrals (a stroke 1e-13 mm
        # above the usable stroke is refused by the hand)
        stroke = float(np.clip(mean[4], self._values[:, 4].min(), self._values[:, 4].max()))
        return ToolState(mean[:3], float(mean[3]), stroke), index
