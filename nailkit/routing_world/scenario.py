"""Routing scenarios: a seed plus choices (cable, number and types of slots, noise) -> one layout.

:meth:`Scenario.layout` samples, with ``numpy.random.default_rng`` seeded by the scenario, the
clamped fixed end, K slots placed along a random route from the fixed end outward (each
farther from the fixed end than the last, spaced apart, axis near the routing direction) and
a smooth, non-self-intersecting initial cable curve on the table that keeps clear of the
slots and the workspace edge; :class:`LayoutRules` holds the spacings and clearances.

Near-slot scenes (``Scenario.near_slot``) take up the paper's collision circle (Sec. III-C):
a circle about each slot centre of radius R_s + R_g, R_s the footprint's half-diagonal and
R_g the gripper's top-view radius (:mod:`nailkit.planning.hand`: 30-46 mm for the shipped
designs and their cables). With ``near_slot=True`` the cable passes closer to a slot centre
than R_s + ``near_circle_margin_mm`` (inside the circle of any such gripper), its surface
never closer than ``near_gap_mm`` to a slot's outline (it never runs through a slot); with
``near_slot=False`` every cable point stays farther than R_s + ``clear_circle_margin_mm``
from every slot centre (outside the circle of any such gripper: the ideal state the paper's
cable preprocessing produces); ``None`` ignores the circles.

Same scenario, same layout. Layout lengths are SI (m, rad); the scenario speaks the user's
units (mm, deg) and catalogue names. Noise models and scenario sets live in
``sim/scenarios.toml``.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from nailkit.catalogue import build_entries, lookup, read_toml, shipped_dir, shipped_once
from nailkit.checks import Validated
from nailkit.errors import DesignError, SimulationError
from nailkit.limits import MAX_SEED
from nailkit.polyline import polyline_length, routing_directions
from nailkit.cables import CableType, cable_catalogue, load_cable
from nailkit.sim.cable import ROUTING_EDGE_M
from nailkit.sim.camera import DepthNoise
from nailkit.slots import DEFAULT_SERIES, SlotType, load_slot, slot_catalogue, slot_radius_m
from nailkit.units import mm_to_m

NO_NOISE = "none"
MAX_SLOTS = 4
MAX_TRIES = 4000
SELF_ARC_FACTOR = 2.5
"""Cable points at least this many self-clearances apart along the cable keep the self-clearance."""


ROUTE_MODELS = ("centres", "anchors")
"""How a layout's slots are placed: see :attr:`LayoutRules.route_model`."""
OPEN_KIND = "open"
"""The slot kind of a catalogue entry that names none (an open U channel)."""


@dataclass(frozen=True)
class LayoutRules(Validated):
    """How slots and the cable are placed relative to each other (mm, deg).

    Two route models. ``"centres"`` (the default, the ``wide-turns`` layout): the route's heading is a
    random walk from the fixed end through the slot centres (slot 1's heading within
    +-``first_turn_deg`` of the clamp's direction, each next one turned by up to +-``route_turn_deg``
    from the last), each axis within +-``axis_spread_deg`` of its routing direction (the line from the
    slot before to the slot after). ``"anchors"`` (the ``paper`` layout and the anchor-angle sweep): each
    slot's *anchor* is the fixed end for slot 1 and the previous slot's exit (its centre + half its
    length along its axis) after; the slot's centre lies at a step from its anchor along a heading
    within +-``first_turn_deg`` of the clamp's direction (slot 1) or +-``route_turn_deg`` of the
    previous slot's axis; its axis lies within +-``axis_spread_deg`` of the line from the anchor to its
    centre, or, with ``anchor_angle_deg`` set, exactly that angle from the line (the side drawn at
    random). The spacing, the step out, the table limits and the clearances hold in both.
    """

    slot_spacing_mm: float = 120.0
    """Least distance between two slot centres."""
    slot_step_out_mm: float = 60.0
    """Each slot centre lies at least this much farther from the fixed end than the one before."""
    axis_spread_deg: float = 30.0
    """Largest angle between a slot's channel axis and its routing direction ("centres": the line from the
    previous slot or the fixed end to the next slot; neighbouring axes differ by up to twice this plus the
    route's turn) or the line from its anchor to its centre ("anchors")."""
    slot_step_scale: float = 1.0
    """Scale of the slot-to-slot steps (1: the fixed end to slot 1 0.14-0.22 m, then 0.13-0.20 m; "anchors":
    measured from the anchor)."""
    route_turn_deg: float = 60.0
    """Largest turn of the route's heading from one slot to the next ("centres": from the previous heading;
    "anchors": from the previous slot's axis)."""
    first_turn_deg: float = 50.0
    """Largest angle between slot 1's heading from the fixed end and the clamp's direction."""
    route_model: str = "centres"
    """"centres" or "anchors" (see the class docstring)."""
    anchor_angle_deg: float | None = None
    """"anchors" only: every slot's axis at exactly this angle from the line from its anchor (the sign drawn
    at random), instead of within +-``axis_spread_deg``; None: within the spread."""
    slot_kind: str = OPEN_KIND
    """Kind of the catalogue slots a scene draws from (a slot type without a ``kind`` is "open"); slot types
    named in the scenario are taken as they are."""
    slot_series: str = DEFAULT_SERIES
    """Catalogue series the scene's slots are drawn from (a slot type without a ``series`` is "standard")."""
    slot_clearance_mm: float = 30.0
    """Least gap between the cable's surface and a slot's footprint outline (not near-slot scenes)."""
    near_gap_mm: float = 3.0
    """Least gap between the cable's surface and a slot's outline in a near-slot scene."""
    near_circle_margin_mm: float = 25.0
    """Near-slot scene: the cable passes closer to a slot centre than its footprint half-diagonal + this."""
    clear_circle_margin_mm: float = 100.0
    """Clear scene (``near_slot=False``): every cable point lies farther than half-diagonal + this from every slot
    centre."""
    cable_bend_radius_mm: float | None = None
    """Smallest bend radius of the laid cable (its curvature's peak; the cable is relaxed as laid, so this is also
    its rest shape's), mm; None: the larger of 60 mm and 4 cable diameters."""
    self_clearance_radii: float = 6.0
    """Least distance between two far-apart stretches of the cable, in cable radii ..."""
    self_clearance_min_mm: float = 30.0
    """... and at least this."""

    def validate(self) -> "LayoutRules":
        for f in fields(self):
            value = getattr(self, f.name)
            textual = f.name in ("route_model", "slot_kind", "slot_series")
            if textual or (f.name in ("anchor_angle_deg", "cable_bend_radius_mm") and value is None):
                continue
            if not (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
                    and value >= 0):
                raise DesignError(f"layout.{f.name}", value, "must be a finite number >= 0")
        if self.route_model not in ROUTE_MODELS:
            raise DesignError("layout.route_model", self.route_model, f"must be one of {', '.join(ROUTE_MODELS)}")
        for name, example in (("slot_kind", OPEN_KIND), ("slot_series", DEFAULT_SERIES)):
            value = getattr(self, name)
            if not (isinstance(value, str) and value):
                raise DesignError(f"layout.{name}", value, f"must be a catalogue name, e.g. \"{example}\"")
        if self.anchor_angle_deg is not None:
            if self.route_model != "anchors":
                raise DesignError("layout.anchor_angle_deg", self.anchor_angle_deg, 'needs route_model = "anchors"')
            if not self.anchor_angle_deg <= 90:
                raise DesignError("layout.anchor_angle_deg", self.anchor_angle_deg, "must lie in 0..90 deg")
        if not self.axis_spread_deg <= 90:
            raise DesignError("layout.axis_spread_deg", self.axis_spread_deg, "must lie in 0..90 deg")
        if self.cable_bend_radius_mm is not None and not self.cable_bend_radius_mm > 0:
            raise DesignError("layout.cable_bend_radius_mm", self.cable_bend_radius_mm, "must be > 0 mm (or unset)")
        if not self.slot_step_scale > 0:
            raise DesignError("layout.slot_step_scale", self.slot_step_scale, "must be > 0")
        for name in ("route_turn_deg", "first_turn_deg"):
            if not getattr(self, name) <= 180:
                raise DesignError(f"layout.{name}", getattr(self, name), "must lie in 0..180 deg")
        if self.near_gap_mm > self.slot_clearance_mm:
            raise DesignError(
                "layout.near_gap_mm", self.near_gap_mm, f"must be <= slot_clearance_mm ({self.slot_clearance_mm:g})"
            )
        if self.near_circle_margin_mm > self.clear_circle_margin_mm:
            raise DesignError("layout.near_circle_margin_mm", self.near_circle_margin_mm,
                              f"must be <= clear_circle_margin_mm ({self.clear_circle_margin_mm:g})")
        return self

    def self_clearance_m(self, radius_m: float) -> float:
        """Least distance between far-apart stretches of a cable of this radius, m."""
        return max(self.self_clearance_radii * radius_m, mm_to_m(self.self_clearance_min_mm))


@dataclass(frozen=True)
class Workspace:
    """The table area where slots and cable are placed (inside the observation camera's view), m."""

    x_range_m: tuple[float, float] = (-0.36, 0.36)
    """World x limits, m."""
    y_range_m: tuple[float, float] = (-0.25, 0.30)
    """World y limits, m."""

    def inside(self, xy: np.ndarray, margin_m: float) -> bool:
        """True if all points (N, 2) lie at least ``margin_m`` inside."""
        xy = np.asarray(xy).reshape(-1, 2)
        return bool(np.all((xy[:, 0] >= self.x_range_m[0] + margin_m) & (xy[:, 0] <= self.x_range_m[1] - margin_m)
                           & (xy[:, 1] >= self.y_range_m[0] + margin_m) & (xy[:, 1] <= self.y_range_m[1] - margin_m)))


@dataclass(frozen=True)
class SlotPlacement:
    """One slot of a layout."""

    slot_type: str
    """Catalogue name."""
    centre_xy_m: tuple[float, float]
    """Footprint centre on the table, m."""
    yaw_rad: float
    """Angle of the channel axis from world x; the axis (cos, sin) points along the route."""

    @property
    def axis(self) -> np.ndarray:
        return np.array([math.cos(self.yaw_rad), math.sin(self.yaw_rad), 0.0])


@dataclass(frozen=True)
class Layout:
    """Where everything starts on the table (world frame, m)."""

    fixed_end_m: tuple[float, float, float]
    """Cable axis point where the cable leaves the clamp."""
    clamp_yaw_rad: float
    """Direction in which the cable leaves the clamp."""
    slots: tuple[SlotPlacement, ...]
    """Slots in routing order (from the fixed end outward)."""
    cable_points_m: tuple[tuple[float, float, float], ...]
    """Initial cable axis polyline (flexcomp vertices), first point = fixed end."""
    cable_length_m: float
    """Cable length, m."""

    @property
    def points(self) -> np.ndarray:
        return np.array(self.cable_points_m, dtype=float)


def clamp_half_size_m(cable: CableType) -> np.ndarray:
    """Half-sizes (along, across, up) of the fixed-end clamp block of a cable, m."""
    d = mm_to_m(cable.diameter_mm)
    return np.array([0.015, d / 2 + 0.010, (d + 0.010) / 2])


@shipped_once
def noise_models(path: str | Path | None = None) -> dict[str, DepthNoise]:
    """The depth-noise models of ``sim/scenarios.toml`` by name ("none" is implicit)."""
    path = Path(path) if path is not None else shipped_dir("sim") / "scenarios.toml"
    return build_entries("noise", path, read_toml(path).get("noise", {}), _noise_from_row)


def _noise_from_row(name: str, row: dict) -> DepthNoise:
    return DepthNoise(
        sigma_base_mm=float(row["sigma_base_mm"]),
        sigma_quadratic_mm=float(row["sigma_quadratic_mm"]),
        blob_rate=float(row["blob_rate"]),
        blob_radius_px=tuple(float(v) for v in row["blob_radius_px"]),
        edge_jump_mm=float(row["edge_jump_mm"]),
        edge_dropout=float(row["edge_dropout"]),
        rgb_sigma=float(row["rgb_sigma"]),
    )


@dataclass(frozen=True)
class Scenario(Validated):
    """A routing scene: a seed plus the choices it is sampled under."""

    seed: int
    """Seeds every random choice of the layout and the sensor noise."""
    cable: str = "usb-6mm"
    """Cable catalogue name."""
    n_slots: int = 3
    """Number of slots K (1-4)."""
    slot_types: tuple[str, ...] = ()
    """Slot catalogue names, one per slot or one for all; empty: random among those the cable fits."""
    noise: str = NO_NOISE
    """Depth-noise model: "none" or a ``[noise.NAME]`` of ``sim/scenarios.toml``."""
    cable_length_mm: float | None = None
    """Cable length, mm; None: 1.2 x the route length + 120 mm, within 400-1000 mm."""
    workspace: Workspace = field(default_factory=Workspace)
    """Table area used for the layout."""
    clamp_rgb: tuple[float, float, float] = (0.85, 0.10, 0.12)
    """Colour of the fixed-end clamp block, RGB in [0, 1] (unlike any cable or slot): the marker perception is told
    about."""
    rules: LayoutRules = field(default_factory=LayoutRules)
    """Spacings and clearances of the layout."""
    near_slot: bool | None = None
    """True: the cable passes inside a slot's collision circle; False: it keeps out of every
    circle; None: circles ignored (see the module docstring and :class:`LayoutRules`)."""

    def validate(self) -> "Scenario":
        if not isinstance(self.seed, (int, np.integer)) or not 0 <= self.seed <= MAX_SEED:
            raise DesignError("seed", self.seed, f"must be an integer in 0..{MAX_SEED} (MAX_SEED)")
        if not 1 <= self.n_slots <= MAX_SLOTS:
            raise DesignError("n_slots", self.n_slots, f"must lie in 1..{MAX_SLOTS}")
        cable = self.cable_type()
        if len(self.slot_types) not in (0, 1, self.n_slots):
            raise DesignError("slot_types", self.slot_types, f"give none, one, or {self.n_slots} names")
        for name in self.slot_types:
            slot = load_slot(name)
            if not slot.fits(cable.diameter_mm):
                raise DesignError("slot_types", name, f"inner width {slot.inner_width_mm:g} mm is too narrow "
                                  f"for the {cable.diameter_mm:g} mm cable {cable.name}")
        if self.noise != NO_NOISE:
            lookup("noise model", noise_models(), self.noise)
        if len(self.clamp_rgb) != 3 or not all(0.0 <= float(v) <= 1.0 for v in self.clamp_rgb):
            raise DesignError("clamp_rgb", self.clamp_rgb, "must be three values in [0, 1]")
        if self.cable_length_mm is not None and not 150 <= self.cable_length_mm <= 1500:
            raise DesignError("cable_length_mm", self.cable_length_mm, "must lie in 150..1500 mm")
        if self.near_slot not in (None, True, False):
            raise DesignError("near_slot", self.near_slot, "must be true, false or absent")
        return self

    def cable_type(self) -> CableType:
        return load_cable(self.cable)

    def noise_model(self) -> DepthNoise | None:
        """The depth-noise model, or None for a clean sensor."""
        return None if self.noise == NO_NOISE else lookup("noise model", noise_models(), self.noise)

    def rng(self, stream: int, *substreams: int) -> np.random.Generator:
        """An independent generator per use (0: layout, 1: sensor noise, with the frame index as substream)."""
        return np.random.default_rng([int(self.seed), stream, *substreams])

    def layout(self) -> Layout:
        """The sampled layout (deterministic in the scenario)."""
        return sample_layout(self, self.rng(0))

    def to_dict(self) -> dict:
        """The choices; the near-slot choice and the layout rules only where they are not the defaults."""
        out = {
            "seed": int(self.seed),
            "cable": self.cable,
            "n_slots": self.n_slots,
            "slot_types": list(self.slot_types),
            "noise": self.noise,
            "cable_length_mm": self.cable_length_mm,
        }
        if self.near_slot is not None:
            out["near_slot"] = self.near_slot
        if self.rules != LayoutRules():
            out["layout"] = asdict(self.rules)
        return out


def scenario_sets(path: str | Path | None = None) -> dict[str, list[Scenario]]:
    """The named scenario sets of ``sim/scenarios.toml``, expanded into scenarios."""
    path = Path(path) if path is not None else shipped_dir("sim") / "scenarios.toml"
    return build_entries("set", path, read_toml(path).get("set", {}), _scenario_set_from_row)


def _scenario_set_from_row(name: str, row: dict) -> list[Scenario]:
    cables, slots, noises = list(row["cables"]), [int(k) for k in row["slots"]], list(row["noise"])
    seed0, scenes = int(row["seed0"]), int(row["scenes"])
    rules = _layout_rules_from_row(name, row.get("layout", {}))
    share = row.get("near_share")
    if share is not None and not (isinstance(share, (int, float)) and 0 <= share <= 1):
        raise DesignError(f"set.{name}.near_share", share, "must be a number in 0..1")
    return [
        Scenario(seed=seed0 + i, cable=cables[i % len(cables)], n_slots=slots[i % len(slots)], noise=noise,
                 rules=rules, near_slot=None if share is None else _is_near(i, share))
        for noise in noises for i in range(scenes)
    ]


def _layout_rules_from_row(name: str, row: dict, kind: str = "set", table: str = "layout") -> LayoutRules:
    from nailkit.overrides import override

    return override(LayoutRules(), row, f"{kind}.{name}.{table}")


def _is_near(index: int, share: float) -> bool:
    """Scene ``index`` of a set is near-slot; spreads exactly floor(n * share) of n scenes evenly."""
    return math.floor((index + 1) * share + 1e-9) > math.floor(index * share + 1e-9)


def scenario_set(name: str) -> list[Scenario]:
    """One named scenario set (unknown names list the known ones)."""
    return lookup("scenario set", scenario_sets(), name)


@dataclass(frozen=True)
class DeclaredLayout:
    """A ``[layout.NAME]`` of ``sim/scenarios.toml``: the rules every scene of a routing variant is sampled under."""

    name: str
    """The layout's name (``paper``, ``wide-turns``, ``anchor-30``, ...)."""
    description: str
    """What it is and why."""
    rules: LayoutRules = field(default_factory=LayoutRules)
    """The sampler's rules."""
    near_share: float | None = None
    """Share of near-slot seeds (see :meth:`near_slot`), or None: collision circles ignored."""
    cables: tuple[str, ...] = ()
    """The declared run's cables (empty: none declared)."""
    seeds: int | None = None
    """The declared run's seeds per cable (1..seeds), or None."""

    def near_slot(self, seed: int) -> bool | None:
        """The near-slot choice of the scene of ``seed``: spread evenly over the seeds (:func:`_is_near`)."""
        return None if self.near_share is None else _is_near(int(seed), self.near_share)

    def scenario(self, seed: int, cable: str, n_slots: int, noise: str) -> Scenario:
        """The scene of ``seed`` under this layout."""
        return Scenario(seed=seed, cable=cable, n_slots=n_slots, noise=noise, rules=self.rules,
                        near_slot=self.near_slot(seed))


DEFAULT_LAYOUT = "paper"
"""The declared layout of ``nailkit route`` and ``nailkit bench`` unless a settings file names another."""
_LAYOUT_KEYS = ("description", "near_share", "cables", "seeds", "rules")


@shipped_once
def declared_layouts(path: str | Path | None = None) -> dict[str, DeclaredLayout]:
    """The ``[layout.NAME]`` entries of ``sim/scenarios.toml``."""
    path = Path(path) if path is not None else shipped_dir("sim") / "scenarios.toml"
    cables = cable_catalogue()  # read once: a layout row names up to every cable
    return build_entries("layout", path, read_toml(path).get("layout", {}),
                         lambda name, row: _layout_from_row(name, row, cables))


def _layout_from_row(name: str, row: dict, catalogue: dict[str, CableType]) -> DeclaredLayout:
    from nailkit.catalogue import check_keys

    check_keys(f"layout.{name}", row, {k: None for k in _LAYOUT_KEYS})
    share, seeds, cables = row.get("near_share"), row.get("seeds"), tuple(row.get("cables", ()))
    if share is not None and not (isinstance(share, (int, float)) and 0 <= share <= 1):
        raise DesignError(f"layout.{name}.near_share", share, "must be a number in 0..1")
    if seeds is not None and not (isinstance(seeds, int) and not isinstance(seeds, bool) and seeds >= 1):
        raise DesignError(f"layout.{name}.seeds", seeds, "must be an integer >= 1")
    for cable in cables:
        lookup("cable", catalogue, cable)
    return DeclaredLayout(name=name, description=str(row["description"]),
                          rules=_layout_rules_from_row(name, row.get("rules", {}), "layout", "rules"),
                          near_share=None if share is None else float(share), cables=cables, seeds=seeds)


def declared_layout(name: str) -> DeclaredLayout:
    """One declared layout (unknown names list the known ones)."""
    return lookup("layout", declared_layouts(), name)


# --- sampling -------------------------------------------------------------------------------

def _rectangle(centre_xy, yaw: float, half_along: float, half_across: float) -> np.ndarray:
    """Corners (4, 2) of a rotated rectangle."""
    c, s = math.cos(yaw), math.sin(yaw)
    local = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]]) * [half_along, half_across]
    return np.asarray(centre_xy) + local @ np.array([[c, s], [-s, c]])


def _distance_to_rectangle(
    points_xy: np.ndarray, centre_xy, yaw: float, half_along: float, half_across: float
) -> np.ndarray:
    """Distance (N,) of points to a rotated solid rectangle (0 inside)."""
    c, s = math.cos(yaw), math.sin(yaw)
    d = np.asarray(points_xy) - np.asarray(centre_xy)
    local = np.abs(np.stack([d[:, 0] * c + d[:, 1] * s, -d[:, 0] * s + d[:, 1] * c], axis=1))
    return np.linalg.norm(np.maximum(local - [half_along, half_across], 0.0), axis=1)


def _slot_types_for(scenario: Scenario, cable: CableType, rng: np.random.Generator) -> list[SlotType]:
    if scenario.slot_types:
        names = list(scenario.slot_types) * (scenario.n_slots if len(scenario.slot_types) == 1 else 1)
        return [load_slot(n) for n in names]
    # fitting clips of the layout's kind that are not absurdly wide for the cable
    kind, series = scenario.rules.slot_kind, scenario.rules.slot_series
    drawn = [s for s in slot_catalogue().values() if s.kind == kind and s.series == series]
    fitting = [s for s in drawn if s.fits(cable.diameter_mm) and s.inner_width_mm <= cable.diameter_mm + 14.0]
    if not fitting:
        fitting = [min((s for s in drawn if s.fits(cable.diameter_mm)), key=lambda s: s.inner_width_mm, default=None)]
        if fitting[0] is None:
            raise DesignError("cable", cable.name, f"no catalogue slot of kind {kind!r} in series {series!r} fits this "
                              "cable")
    return [fitting[i] for i in rng.integers(0, len(fitting), scenario.n_slots)]


def _sample_slots(ws: Workspace, rules: LayoutRules, fixed_xy: np.ndarray, clamp_yaw: float, clamp_half: np.ndarray,
                  types: list[SlotType], rng: np.random.Generator) -> list[SlotPlacement] | None:
    """One attempt at a slot route; None if it breaks a constraint."""
    if rules.route_model == "anchors":
        return _sample_anchored_slots(ws, rules, fixed_xy, clamp_yaw, clamp_half, types, rng)
    centres = []
    heading = clamp_yaw + rng.uniform(-np.radians(rules.first_turn_deg), np.radians(rules.first_turn_deg))
    previous, previous_distance = fixed_xy, 0.0
    k = rules.slot_step_scale
    for j in range(len(types)):
        step = rng.uniform(0.14 * k, 0.22 * k) if j == 0 else rng.uniform(0.13 * k, 0.20 * k)
        if j > 0:
            heading += rng.uniform(-np.radians(rules.route_turn_deg), np.radians(rules.route_turn_deg))
        centre = previous + step * np.array([math.cos(heading), math.sin(heading)])
        distance = float(np.linalg.norm(centre - fixed_xy))
        if (distance < previous_distance + mm_to_m(rules.slot_step_out_mm)
                or any(np.linalg.norm(centre - c) < mm_to_m(rules.slot_spacing_mm) for c in centres)):
            return None
        centres.append(centre)
        previous, previous_distance = centre, distance
    route = routing_directions(np.append(fixed_xy, 0.0), np.column_stack([centres, np.zeros(len(centres))]))
    placements = []
    clamp_centre = fixed_xy - clamp_half[0] * np.array([math.cos(clamp_yaw), math.sin(clamp_yaw)])
    for centre, direction, slot in zip(centres, route, types):
        spread = np.radians(rules.axis_spread_deg)
        yaw = math.atan2(direction[1], direction[0]) + rng.uniform(-spread, spread)
        half = (mm_to_m(slot.length_mm) / 2, mm_to_m(slot.outer_width_mm) / 2)
        if not ws.inside(_rectangle(centre, yaw, *half), 0.02):
            return None
        if _distance_to_rectangle(clamp_centre[None], centre, yaw, *half)[0] < 0.08:
            return None
        placements.append(SlotPlacement(slot.name, (float(centre[0]), float(centre[1])), float(yaw)))
    return placements


def _slot_fits(ws: Workspace, centre: np.ndarray, yaw: float, slot: SlotType, clamp_centre: np.ndarray) -> bool:
    """The slot's footprint lies 20 mm inside the table area and 80 mm from the clamp block's centre."""
    half = (mm_to_m(slot.length_mm) / 2, mm_to_m(slot.outer_width_mm) / 2)
    return (ws.inside(_rectangle(centre, yaw, *half), 0.02)
            and _distance_to_rectangle(clamp_centre[None], centre, yaw, *half)[0] >= 0.08)


def slot_exit_m(placement: SlotPlacement, slot: SlotType | None = None) -> np.ndarray:
    """Where the cable leaves a slot: its centre + half its length along its axis, (x, y) m (``slot``: the
    placement's slot type, when the caller holds it; else it is looked up)."""
    length = mm_to_m((load_slot(placement.slot_type) if slot is None else slot).length_mm)
    return np.asarray(placement.centre_xy_m) + 0.5 * length * placement.axis[:2]


def anchor_angles_deg(fixed_end_m, centres_m, axes, lengths_m) -> np.ndarray:
    """Per slot, the signed angle from the line from its anchor (the fixed end for slot 1, the previous slot's
    exit after) to its centre, to its channel axis, deg (the quantity the ``anchors`` route model bounds).

    From the fixed end (x, y[, z]) m and per slot its centre (x, y[, z]) m, unit channel axis (x, y[, z]) and
    length along it, m (a layout's placements or a record's ``slots_truth`` serve)."""
    anchor, out = np.asarray(fixed_end_m[:2], dtype=float), []
    for centre, axis, length in zip(centres_m, axes, lengths_m):
        centre, axis = np.asarray(centre[:2], dtype=float), np.asarray(axis[:2], dtype=float)
        line = centre - anchor
        turn = math.atan2(axis[1], axis[0]) - math.atan2(line[1], line[0])
        out.append(math.degrees(math.atan2(math.sin(turn), math.cos(turn))))
        anchor = centre + 0.5 * length * axis
    return np.array(out)


def _sample_anchored_slots(ws: Workspace, rules: LayoutRules, fixed_xy: np.ndarray, clamp_yaw: float,
                           clamp_half: np.ndarray, types: list[SlotType],
                           rng: np.random.Generator) -> list[SlotPlacement] | None:
    """One attempt at a slot route of the ``anchors`` model (:class:`LayoutRules`); None if it breaks a constraint."""
    clamp_centre = fixed_xy - clamp_half[0] * np.array([math.cos(clamp_yaw), math.sin(clamp_yaw)])
    anchor, reference, previous_distance, k = fixed_xy, clamp_yaw, 0.0, rules.slot_step_scale
    placements: list[SlotPlacement] = []
    for j, slot in enumerate(types):
        turn = np.radians(rules.first_turn_deg if j == 0 else rules.route_turn_deg)
        heading = reference + rng.uniform(-turn, turn)
        step = rng.uniform(0.14 * k, 0.22 * k) if j == 0 else rng.uniform(0.13 * k, 0.20 * k)
        centre = anchor + step * np.array([math.cos(heading), math.sin(heading)])
        if rules.anchor_angle_deg is None:
            spread = np.radians(rules.axis_spread_deg)
            yaw = heading + rng.uniform(-spread, spread)
        else:
            yaw = heading + (1.0 if rng.random() < 0.5 else -1.0) * np.radians(rules.anchor_angle_deg)
        distance = float(np.linalg.norm(centre - fixed_xy))
        if (distance < previous_distance + mm_to_m(rules.slot_step_out_mm)
                or any(np.linalg.norm(centre - np.asarray(p.centre_xy_m)) < mm_to_m(rules.slot_spacing_mm)
                       for p in placements)
                or not _slot_fits(ws, centre, yaw, slot, clamp_centre)):
            return None
        placement = SlotPlacement(slot.name, (float(centre[0]), float(centre[1])), float(yaw))
        placements.append(placement)
        anchor, reference, previous_distance = slot_exit_m(placement, slot), float(yaw), distance
    return placements


def _sample_curve(start_xy: np.ndarray, yaw0: float, length: float, n_points: int, min_radius: float,
                  rng: np.random.Generator) -> np.ndarray:
    """A smooth random planar curve (n, 2) of the given length starting at ``start_xy`` along ``yaw0``.

    Its curvature is a random sum of four sine modes over the length, scaled to a random
    fraction of 1 / ``min_radius``; the first 30 mm are straight (the cable leaves the clamp).
    """
    s = np.linspace(0.0, length, n_points)
    modes = np.arange(1, 5)
    amplitude = rng.normal(0.0, 1.0, 4) / modes
    phase = rng.uniform(0, 2 * np.pi, 4)
    kappa = (amplitude[None, :] * np.sin(2 * np.pi * modes[None, :] * s[:, None] / length + phase)).sum(axis=1)
    kappa *= rng.uniform(0.3, 1.0) / (min_radius * max(np.max(np.abs(kappa)), 1e-9))
    kappa[s < 0.03] = 0.0
    heading = yaw0 + np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))])
    steps = np.diff(s)[:, None] * np.stack([np.cos(0.5 * (heading[1:] + heading[:-1])),
                                            np.sin(0.5 * (heading[1:] + heading[:-1]))], axis=1)
    return start_xy + np.vstack([[0.0, 0.0], np.cumsum(steps, axis=0)])


def collision_circle_m(placement: SlotPlacement, margin_mm: float, slot: SlotType | None = None) -> float:
    """Radius of a slot's collision circle: footprint half-diagonal (R_s) + ``margin_mm`` (R_g), m (``slot`` as for
    :func:`slot_exit_m`)."""
    slot = load_slot(placement.slot_type) if slot is None else slot
    return slot_radius_m(mm_to_m(slot.length_mm), mm_to_m(slot.outer_width_mm)) + mm_to_m(margin_mm)


def slot_gap_m(points_xy: np.ndarray, placement: SlotPlacement, slot: SlotType | None = None) -> float:
    """Least distance from points (N, 2) to a slot's footprint outline (0 inside), m (``slot`` as for
    :func:`slot_exit_m`)."""
    slot = load_slot(placement.slot_type) if slot is None else slot
    half = (mm_to_m(slot.length_mm) / 2, mm_to_m(slot.outer_width_mm) / 2)
    return float(np.min(_distance_to_rectangle(points_xy, placement.centre_xy_m, placement.yaw_rad, *half)))


def _near_slot_ok(curve: np.ndarray, radius: float, slots: list[SlotPlacement], types: list[SlotType],
                  rules: LayoutRules, near_slot: bool | None) -> bool:
    """The cable's slot clearances and collision-circle promise (see the module docstring); ``types``: the slot
    type of each placement."""
    gap = mm_to_m(rules.near_gap_mm if near_slot else rules.slot_clearance_mm)
    if any(slot_gap_m(curve, placement, slot) < radius + gap for placement, slot in zip(slots, types)):
        return False
    if near_slot is None:
        return True
    margin = rules.near_circle_margin_mm if near_slot else rules.clear_circle_margin_mm
    inside = [np.min(np.linalg.norm(curve - placement.centre_xy_m, axis=1))
              < collision_circle_m(placement, margin, slot) for placement, slot in zip(slots, types)]
    return any(inside) if near_slot else not any(inside)


def _curve_ok(curve: np.ndarray, length: float, radius: float, ws: Workspace, rules: LayoutRules,
              near_slot: bool | None, slots: list[SlotPlacement], types: list[SlotType],
              clamp_centre: np.ndarray, clamp_yaw: float, clamp_half: np.ndarray) -> bool:
    if not ws.inside(curve, radius + 0.015):
        return False
    if not _near_slot_ok(curve, radius, slots, types, rules, near_slot):
        return False
    beyond_clamp = curve[1:]
    if np.min(
        _distance_to_rectangle(beyond_clamp, clamp_centre, clamp_yaw, clamp_half[0], clamp_half[1])
    ) < 0.5 * np.linalg.norm(curve[1] - curve[0]):
        return False
    clearance = rules.self_clearance_m(radius)
    arc = np.linspace(0.0, length, len(curve))
    far_apart = np.abs(arc[:, None] - arc[None, :]) >= SELF_ARC_FACTOR * clearance
    gaps = np.linalg.norm(curve[:, None, :] - curve[None, :, :], axis=2)
    return bool(np.all(gaps[far_apart] >= clearance))


def sample_layout(scenario: Scenario, rng: np.random.Generator) -> Layout:
    """Sample a layout for ``scenario`` (see the module docstring); raises if no valid one is found."""
    ws = scenario.workspace
    cable = scenario.cable_type()
    radius = mm_to_m(cable.radius_mm)
    clamp_half = clamp_half_size_m(cable)
    types = _slot_types_for(scenario, cable, rng)
    min_radius = (max(0.06, 4 * mm_to_m(cable.diameter_mm)) if scenario.rules.cable_bend_radius_mm is None
                  else mm_to_m(scenario.rules.cable_bend_radius_mm))
    for _ in range(MAX_TRIES):
        fixed_xy = np.array([ws.x_range_m[0] + 2 * clamp_half[0] + 0.02,
                             rng.uniform(ws.y_range_m[0] + 0.08, ws.y_range_m[1] - 0.08)])
        clamp_yaw = float(rng.uniform(-np.radians(35), np.radians(35)))
        slots = _sample_slots(ws, scenario.rules, fixed_xy, clamp_yaw, clamp_half, types, rng)
        if slots is None:
            continue
        if scenario.cable_length_mm is not None:
            length = mm_to_m(scenario.cable_length_mm)
        else:
            length = float(
                np.clip(1.2 * polyline_length(np.vstack([fixed_xy, [s.centre_xy_m for s in slots]])) + 0.12, 0.40, 1.00)
            )
        n_points = int(math.ceil(length / ROUTING_EDGE_M)) + 1
        clamp_centre = fixed_xy - clamp_half[0] * np.array([math.cos(clamp_yaw), math.sin(clamp_yaw)])
        for _ in range(40):
            curve = _sample_curve(fixed_xy, clamp_yaw, length, n_points, min_radius, rng)
            if _curve_ok(curve, length, radius, ws, scenario.rules, scenario.near_slot, slots, types,
                         clamp_centre, clamp_yaw, clamp_half):
                points = np.column_stack([curve, np.full(len(curve), radius + 0.0005)])
                return Layout(
                    fixed_end_m=tuple(float(v) for v in points[0]),
                    clamp_yaw_rad=clamp_yaw,
                    slots=tuple(slots),
                    cable_points_m=tuple(tuple(float(v) for v in p) for p in points),
                    cable_length_m=length,
                )
    raise SimulationError(f"scenario seed {scenario.seed}: no valid layout found in {MAX_TRIES} tries "
                          f"(cable {scenario.cable}, {scenario.n_slots} slots, length {scenario.cable_length_mm} mm, "
                          f"near_slot {scenario.near_slot}, route model {scenario.rules.route_model}"
                          + ("" if scenario.rules.anchor_angle_deg is None
                             else f", anchor angle {scenario.rules.anchor_angle_deg:g} deg") + ")")

