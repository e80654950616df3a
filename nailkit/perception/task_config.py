"""The task configuration perception hands to the planner: slots, fixed end and the cable node chain.

Everything is in metres, in the world frame (z up, table top near z = 0). Slots are ordered
from the fixed end outward (the routing order, paper assumption 3), and each slot axis O_j
points along the routing direction (see :func:`nailkit.polyline.routing_directions`). Nodes N_1..N_Q run from
the fixed end to the free end, equally spaced along the cable; ``directions`` are the unit
grasp directions V_i along N_{i+1} - N_{i-1} (one-sided at the ends).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass

import numpy as np

from nailkit.errors import InputFileError
from nailkit.polyline import routing_directions

Vec3 = tuple[float, float, float]


def _vec(v) -> Vec3:
    return tuple(float(x) for x in np.asarray(v, dtype=float).reshape(3))


def orient_along_route(axes, fixed_end_m, centres_m) -> np.ndarray:
    """Slot axes (K, 3) with each sign flipped to point along :func:`routing_directions`."""
    axes = np.asarray(axes, dtype=float).reshape(-1, 3).copy()
    signs = np.sign(np.sum(axes * routing_directions(fixed_end_m, centres_m), axis=1))
    return axes * np.where(signs == 0, 1.0, signs)[:, None]


def grasp_directions(nodes_m) -> np.ndarray:
    """Unit V_i along N_{i+1} - N_{i-1}, one-sided at both ends, (Q, 3)."""
    nodes = np.asarray(nodes_m, dtype=float)
    v = np.empty_like(nodes)
    v[1:-1] = nodes[2:] - nodes[:-2]
    v[0] = nodes[1] - nodes[0]
    v[-1] = nodes[-1] - nodes[-2]
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@dataclass(frozen=True)
class SlotEstimate:
    """One perceived slot (U-shaped channel clip)."""

    centre_m: Vec3
    """Centre S_j: footprint centre lifted by half the slot height, m."""
    axis: Vec3
    """Unit channel axis O_j, along the routing direction."""
    length_m: float
    """Extent along the axis, m."""
    width_m: float
    """Outer extent across the axis, m."""
    height_m: float
    """Height of the wall tops above the table (h_s), m."""
    inner_width_m: float | None
    """Channel width between the walls, m (a retaining clip's from the catalogue: its lips hide the floor);
    None where the channel floor is not seen."""


@dataclass(frozen=True)
class TaskConfig:
    """The task configuration of one RGB-D frame (world frame, metres)."""

    slots: tuple[SlotEstimate, ...]
    """Slots ordered from the fixed end outward."""
    fixed_end_m: Vec3
    """Where the cable leaves its clamp, on the cable axis, m."""
    nodes: tuple[Vec3, ...]
    """Cable node chain N_1 (fixed end) .. N_Q (free end), on the cable axis, m."""
    directions: tuple[Vec3, ...]
    """Unit grasp directions V_i, one per node."""
    cable_length_m: float
    """Estimated cable length from the fixed end to the free end, m."""
    cable_diameter_m: float
    """Estimated cable diameter, m."""
    table_normal: Vec3 = (0.0, 0.0, 1.0)
    """Unit normal of the table plane estimated from depth, world frame."""
    table_offset_m: float = 0.0
    """Table plane: normal . p = offset, m."""
    free_end_seen: bool = True
    """False: the cable ran out of the image, the chain ends where it left the view (N_Q is not the free end) and
    ``cable_length_m`` is the length seen, a lower bound."""

    @classmethod
    def build(
        cls, slots, fixed_end_m, nodes_m, cable_length_m, cable_diameter_m, table_normal, table_offset_m,
        free_end_seen: bool = True,
    ) -> "TaskConfig":
        """Assemble from arrays (computes the grasp directions)."""
        nodes = np.asarray(nodes_m, dtype=float)
        return cls(
            slots=tuple(slots),
            fixed_end_m=_vec(fixed_end_m),
            nodes=tuple(_vec(n) for n in nodes),
            directions=tuple(_vec(v) for v in grasp_directions(nodes)),
            cable_length_m=float(cable_length_m),
            cable_diameter_m=float(cable_diameter_m),
            table_normal=_vec(table_normal),
            table_offset_m=float(table_offset_m),
            free_end_seen=bool(free_end_seen),
        )

    @property
    def slot_centres(self) -> np.ndarray:
        """S (K, 3), m."""
        return np.array([s.centre_m for s in self.slots], dtype=float).reshape(-1, 3)

    @property
    def slot_axes(self) -> np.ndarray:
        """O (K, 3), unit."""
        return np.array([s.axis for s in self.slots], dtype=float).reshape(-1, 3)

    @property
    def node_array(self) -> np.ndarray:
        """N (Q, 3), m."""
        return np.array(self.nodes, dtype=float)

    @property
    def direction_array(self) -> np.ndarray:
        """V (Q, 3), unit."""
        return np.array(self.directions, dtype=float)

    def to_dict(self) -> dict:
        """Plain JSON-ready dict (lists of floats)."""
        data = asdict(self)
        data["slots"] = [asdict(s) for s in self.slots]
        return json.loads(json.dumps(data))  # tuples -> lists

    @classmethod
    def from_dict(cls, data: dict) -> "TaskConfig":
        """Inverse of :meth:`to_dict`; malformed input raises :class:`InputFileError`."""
        try:
            slots = tuple(
                SlotEstimate(
                    centre_m=_vec(s["centre_m"]), axis=_vec(s["axis"]), length_m=float(s["length_m"]),
                    width_m=float(s["width_m"]), height_m=float(s["height_m"]),
                    inner_width_m=None if s.get("inner_width_m") is None else float(s["inner_width_m"]),
                )
                for s in data["slots"]
            )
            return cls(
                slots=slots,
                fixed_end_m=_vec(data["fixed_end_m"]),
                nodes=tuple(_vec(n) for n in data["nodes"]),
                directions=tuple(_vec(v) for v in data["directions"]),
                cable_length_m=float(data["cable_length_m"]),
                cable_diameter_m=float(data["cable_diameter_m"]),
                table_normal=_vec(data.get("table_normal", (0, 0, 1))),
                table_offset_m=float(data.get("table_offset_m", 0.0)),
                free_end_seen=bool(data.get("free_end_seen", True)),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputFileError(f"task configuration: missing or malformed field {exc}") from None

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> "TaskConfig":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputFileError(f"task configuration: malformed JSON: {exc}") from None
        return cls.from_dict(data)
