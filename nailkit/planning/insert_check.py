"""Verify and retry an insert (beyond the paper, off by default): what the wrist camera saw, and the correction.

The paper's single-grasp method is open loop: each insert ends at the planned pose whatever the cable
did. With ``CheckSettings.retries`` > 0 the trial looks after each insert with the wrist camera (it rides
behind the nails and looks back along the route, over the slot just inserted) and, where the cable
visibly lies on the wall tops or beside the channel, lifts it back along the insert's arc and inserts
again with the end pose corrected by what it saw, within the same grasp.

:func:`check_insert` reads the seen cable surface points over the slot's footprint (world points of the
cable's pixels, and the table plane): at each of the fit's stations along the slot it takes the points
within ``band_m`` of the axis; a station is *seen* with at least ``min_points`` of them, and *missed*
when their median lies beyond the channel (the cable beside it) or their top stands more than a radius
above the wall tops (the cable's axis above them: on them, as the scorer counts it). A seated cable
sinks between the walls, mostly out of sight: unseen stations count as seated.
:func:`insert_correction` turns the seen stations' lateral offsets into a change of the insert's end
(shift m, turn rad): one Gauss-Newton step with the predicted cable's Jacobian
(:class:`~nailkit.planning.cable_shape.InsertGeometry`), bounded per try. Numpy only; SI units.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError
from nailkit.limits import MAX_INSERT_RETRIES
from nailkit.slots import footprint_frame

UNSEEN_WALLS_M = 0.008
"""Both walls' thickness taken for a slot whose channel width perception did not see (an open catalogue slot's
two 4 mm walls), m."""


@dataclass(frozen=True)
class CheckSettings(Validated):
    """The insert check and retry (module docstring); ``retries`` 0 is the paper's open loop."""

    retries: int = 0
    """Further tries of an insert after a check that saw it missed (per slot), 0..MAX_INSERT_RETRIES."""
    band_m: float = 0.03
    """Half-width of the band about the slot's axis whose seen cable points a station reads, m."""
    min_points: int = 15
    """Seen cable points a station needs to count as seen."""
    lateral_tolerance_m: float = 0.002
    """A seen station is beside the channel when its median is farther from the axis than the channel's half
    width less the cable's radius plus this, m."""
    height_margin_m: float = 0.0005
    """A seen station is out of the channel when its points' median height (the cable's seen top) puts the cable's
    axis more than this above the wall tops, m (the scorer's channel ends there; a cable on the walls stands a
    diameter above them, one resting on a clip's lips about level with them)."""
    bow_height_m: float = 0.01
    """A missed insert is bowing up (the held stretch longer than its path into the channel: the next try also
    ends farther along the axis) where a station is over the channel but too high, or any stands this much or more
    above a cable lying on the wall tops, m."""
    max_along_step_m: float = 0.015
    """Largest extra distance along the slot's axis per try, for a stretch seen bowing up, m."""
    max_shift_step_m: float = 0.012
    """Largest change of the insert end's shift across the axis per try, m."""
    max_turn_step_rad: float = 0.0
    """Largest change of the insert end's turn per try, rad; 0: the correction shifts only (on usb-6mm seeds 4
    and 5 a turn of up to 0.15 rad per try drove the cable farther off: docs/experiments/insert-retry.md)."""

    def validate(self) -> "CheckSettings":
        if isinstance(self.retries, bool) or not isinstance(self.retries, int) or \
                not 0 <= self.retries <= MAX_INSERT_RETRIES:
            raise DesignError("retries", self.retries, f"must be an integer in 0..{MAX_INSERT_RETRIES}")
        if isinstance(self.min_points, bool) or not isinstance(self.min_points, int) or self.min_points < 1:
            raise DesignError("min_points", self.min_points, "must be an integer >= 1")
        for name in ("band_m", "lateral_tolerance_m", "height_margin_m", "bow_height_m"):
            require_positive(name, getattr(self, name))
        for name in ("max_shift_step_m", "max_turn_step_rad", "max_along_step_m"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise DesignError(name, value, "must be a finite number >= 0 (0: that part of the correction off)")
        return self


@dataclass(frozen=True)
class InsertCheck:
    """What the wrist camera saw of the cable over one slot after an insert."""

    slot: int
    """The slot, 1-based."""
    attempt: int
    """The try checked: 0 the first insert, 1 the first retry, ..."""
    stations_m: tuple[float, ...]
    """Stations along the slot's axis from its centre, m."""
    lateral_m: tuple[float | None, ...]
    """Median offset of the seen cable points from the axis at each station (None: unseen), m; positive to the
    axis' left."""
    height_m: tuple[float | None, ...]
    """Median height of those points above the table (None: unseen), m."""
    missed: tuple[bool, ...]
    """Per station: seen beside the channel or on the wall tops."""
    in_view: bool
    """Whether the slot's entry end (the end the camera, looking back along the route, sees first) was inside the
    camera's image; a slot out of view is not retried."""

    @property
    def seated(self) -> bool:
        """No seen station missed (a cable out of sight between the walls counts as seated)."""
        return not any(self.missed)

    def to_dict(self) -> dict:
        return asdict(self)


def _room_m(slot, cable_diameter_m: float, settings: CheckSettings) -> float:
    """Farthest the cable's axis may lie from the channel's axis and still be over the channel, m."""
    inner = slot.inner_width_m if slot.inner_width_m is not None else slot.width_m - UNSEEN_WALLS_M
    return (inner - cable_diameter_m) / 2 + settings.lateral_tolerance_m


def _above_walls(height_m: float, slot, cable_diameter_m: float, settings: CheckSettings) -> bool:
    """Whether a seen top at ``height_m`` puts the cable's axis above the wall tops (out of the scorer's channel)."""
    return height_m - cable_diameter_m / 2 > slot.height_m + settings.height_margin_m


def check_insert(points_m, heights_m, slot, slot_number: int, attempt: int, cable_diameter_m: float,
                 stations_m, in_view: bool, settings: CheckSettings) -> InsertCheck:
    """The check of one insert (module docstring) from the seen cable points ``points_m`` (N, 3) world, m, their
    heights above the table ``heights_m`` (N,), and the perceived ``slot`` (a
    :class:`~nailkit.perception.task_config.SlotEstimate`)."""
    points = np.asarray(points_m, dtype=float).reshape(-1, 3)
    heights = np.asarray(heights_m, dtype=float).reshape(-1)
    stations = np.asarray(stations_m, dtype=float)
    centre, axis, normal = footprint_frame(slot.centre_m, slot.axis)
    rel = points[:, :2] - centre
    along, across = rel @ axis, rel @ normal
    half_bin = slot.length_m / (2 * max(len(stations) - 1, 1))
    room = _room_m(slot, cable_diameter_m, settings)
    lateral, height, missed = [], [], []
    for station in stations:
        near = (np.abs(along - station) <= half_bin) & (np.abs(across) <= settings.band_m)
        if near.sum() < settings.min_points:
            lateral.append(None), height.append(None), missed.append(False)
            continue
        v, h = float(np.median(across[near])), float(np.median(heights[near]))
        lateral.append(v), height.append(h)
        missed.append(abs(v) > room or _above_walls(h, slot, cable_diameter_m, settings))
    return InsertCheck(slot=slot_number, attempt=attempt, stations_m=tuple(float(s) for s in stations),
                       lateral_m=tuple(lateral), height_m=tuple(height), missed=tuple(missed), in_view=bool(in_view))


def insert_correction(check: InsertCheck, pose, slot, cable_diameter_m: float, span_m: float,
                      settings: CheckSettings) -> tuple[float, float, float]:
    """(shift m, turn rad, farther along m) to add to the insert's end after ``check`` saw it missed (module
    docstring): the least-squares step that brings the seen stations' offsets to zero under the predicted
    cable's Jacobian at ``pose`` (the :class:`~nailkit.planning.cable_shape.InsertPose` that was tried), and for a
    stretch bowing up over the perceived ``slot`` the bow's excess over the held ``span_m``; each bounded per
    try; zeros when nothing missed."""
    rows = [k for k, v in enumerate(check.lateral_m) if v is not None]
    if check.seated or not rows or pose.geometry is None:
        return 0.0, 0.0, 0.0
    stations = np.asarray(check.stations_m)[rows]
    measured = np.array([check.lateral_m[k] for k in rows])
    jacobian = pose.geometry.jacobian((pose.shift_m, pose.turn_rad), stations)
    if len(rows) == 1 or settings.max_turn_step_rad == 0:  # one station, or no turn: the shift alone
        column = jacobian[:, 0]
        step = np.array([-float(column @ measured) / float(column @ column) if column @ column else 0.0, 0.0])
    else:
        step = np.linalg.lstsq(jacobian, -measured, rcond=None)[0]
    bound = np.array([settings.max_shift_step_m, settings.max_turn_step_rad])
    step = np.clip(step, -bound, bound)
    room = _room_m(slot, cable_diameter_m, settings)
    seen = [(abs(v), h) for v, h in zip(check.lateral_m, check.height_m) if v is not None]
    top = max(h for _, h in seen)
    bowing = top >= slot.height_m + cable_diameter_m + settings.bow_height_m or any(
        v <= room and _above_walls(h, slot, cable_diameter_m, settings) for v, h in seen)
    along = 0.0
    if bowing and span_m > 0:  # a half-sine of the seen rise of its underside above the table over the held span
        along = min(math.pi**2 * (top - cable_diameter_m) ** 2 / (4 * span_m), settings.max_along_step_m)
    return float(step[0]), float(step[1]), float(along)
