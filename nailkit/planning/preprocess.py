"""Cable preprocessing (paper, "Cable Preprocessing"): collision circles and adjust steps.

In the table plane (distances ignore z). Around each slot centre S_j a circle of radius
R_c = R_s + R_g, R_s the slot's maximum radius (half the diagonal of its length x outer width
footprint), R_g the gripper's footprint radius (:mod:`nailkit.planning.hand`). For each slot
with a node inside its circle: N_i the node closest to S_j, V_a the vector from S_j towards
N_i of length R_c, N_k the node outside every circle nearest to N_i along the chain (a tie
goes toward the free end, which is loose; N_1 is clamped and never chosen), and the translation T = (S_j + V_a) -
N_i. The
adjust step grasps N_k, moves it by T in the table plane and releases; by the paper's
motion-coherence assumption the nodes near N_k, N_i among them, move with it. Node indices are
1-based.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nailkit.errors import PlanningError
from nailkit.slots import slot_radius_m


def planar_distances(points_m, centres_m) -> np.ndarray:
    """Table-plane distances (P, K) from each point to each centre."""
    p = np.asarray(points_m, dtype=float)[:, None, :2]
    c = np.asarray(centres_m, dtype=float)[None, :, :2]
    return np.linalg.norm(p - c, axis=2)


@dataclass(frozen=True)
class Adjustment:
    """One adjust step: grasp N_k, translate by T in the table plane, release."""

    slot: int
    """Slot j whose circle N_i violates, 1-based."""
    closest_node: int
    """N_i, the node closest to S_j, 1-based."""
    adjust_node: int
    """N_k, the node grasped and moved, 1-based."""
    vector_m: tuple[float, float, float]
    """V_a: from S_j towards N_i, length R_c, m."""
    translation_m: tuple[float, float, float]
    """T = (S_j + V_a) - N_i (z = 0), m."""


def adjust_node(inside_any: np.ndarray, closest: int, first: int = 1) -> int | None:
    """0-based index of the node outside every circle nearest along the chain to ``closest``, from node ``first``
    (0-based) on.

    N_1 sits at the clamped fixed end and cannot be moved, so it is never the adjust node; nor is a node before
    ``first`` (:func:`clamp_keep_out_m`: too near the clamp for the grasp's lift).
    """
    outside = np.flatnonzero(~inside_any)
    outside = outside[outside >= max(first, 1)]
    if outside.size == 0:
        return None
    steps = np.abs(outside - closest)
    best = outside[steps == steps.min()]
    return int(best.max())  # toward the free end on a tie


def clamp_keep_out_m(bending_stiffness_nm2: float, lift_m: float, force_n: float) -> float:
    """How far from the clamp a grasp can lift the cable by ``lift_m`` with at most ``force_n``: the cable a
    cantilever clamped at the fixed end, F = 3 EI h / L^3, so L = (3 EI h / F)^(1/3), m; 0 for ``force_n`` 0 (no
    keep-out)."""
    return 0.0 if force_n == 0 else (3 * bending_stiffness_nm2 * lift_m / force_n) ** (1 / 3)


def plan_adjustments(nodes_m, centres_m, axes, collision_radii_m, keep_out_m: float = 0.0) -> tuple[Adjustment, ...]:
    """One :class:`Adjustment` per slot whose circle holds a node; () when the cable is clear. No node nearer the
    clamp along the chain than ``keep_out_m`` is grasped; a slot whose only nodes clear of the circles lie within it
    is not adjusted.

    A node exactly on S_j is moved across the slot axis (V_a perpendicular to O_j).
    """
    nodes = np.asarray(nodes_m, dtype=float)
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(nodes, axis=0), axis=1))])
    first = int(np.searchsorted(along, keep_out_m))
    axes = np.asarray(axes, dtype=float)
    centres = np.asarray(centres_m, dtype=float)
    radii = np.asarray(collision_radii_m, dtype=float)
    distances = planar_distances(nodes, centres)
    inside = distances < radii[None, :]
    inside_any = inside.any(axis=1)
    steps = []
    for j in np.flatnonzero(inside.any(axis=0)):
        i = int(np.argmin(distances[:, j]))
        k = adjust_node(inside_any, i, first)
        if k is None and adjust_node(inside_any, i) is not None:
            continue  # only nodes too near the clamp to lift are clear of the circles: the planner stops asking
        if k is None:
            raise PlanningError(
                f"every node lies inside a collision circle (slot {j + 1}: R_c = {radii[j]:.4f} m): no node to adjust "
                "by"
            )
        offset = nodes[i, :2] - centres[j, :2]
        norm = float(np.linalg.norm(offset))
        if norm == 0.0:
            across = np.array([-axes[j, 1], axes[j, 0]])
            direction = across / np.linalg.norm(across)
        else:
            direction = offset / norm
        vector = np.array([*(radii[j] * direction), 0.0])
        translation = np.array([*(centres[j, :2] + vector[:2] - nodes[i, :2]), 0.0])
        steps.append(Adjustment(
            slot=int(j) + 1, closest_node=i + 1, adjust_node=k + 1,
            vector_m=tuple(vector.tolist()), translation_m=tuple(translation.tolist()),
        ))
    return tuple(steps)


def nodes_inside(nodes_m, centres_m, collision_radii_m) -> tuple[tuple[int, int], ...]:
    """(slot, node) pairs, 1-based, of every node inside a collision circle."""
    inside = planar_distances(nodes_m, centres_m) < np.asarray(collision_radii_m, dtype=float)[None, :]
    return tuple((int(j) + 1, int(i) + 1) for i, j in zip(*np.nonzero(inside)))


def collision_radii_m(task, r_g_m: float) -> tuple[float, ...]:
    """R_c = R_s + R_g of each slot of ``task``, m."""
    return tuple(slot_radius_m(s.length_m, s.width_m) + r_g_m for s in task.slots)


@dataclass(frozen=True)
class Preprocessing:
    """Collision circles and the adjust steps of one planning round."""

    r_s_m: tuple[float, ...]
    """R_s per slot, m."""
    r_g_m: float
    """R_g, the gripper footprint radius, m."""
    collision_radius_m: tuple[float, ...]
    """R_c = R_s + R_g per slot, m."""
    adjustments: tuple[Adjustment, ...]
    """Adjust steps to execute before routing (empty when clear or out of rounds)."""
    inside: tuple[tuple[int, int], ...]
    """(slot, node) pairs, 1-based, of the nodes inside a circle in this task."""
    adjust_round: int
    """Adjust rounds already executed before this task was perceived."""
    stalled: bool = False
    """The previous round's adjust steps moved the cable, as perceived now, by less than the planner's
    ``min_adjust_progress`` of what they asked (:func:`adjust_progress`): no adjust step is planned again."""

    @property
    def clear(self) -> bool:
        """True when every node lies outside every collision circle."""
        return not self.inside


def preprocess(task, r_g_m: float, adjust_round: int, max_rounds: int, previous: Preprocessing | None = None,
               min_progress: float = 0.0, keep_out_m: float = 0.0, steps_per_look: int = 0) -> Preprocessing:
    """Circles and adjust steps of ``task`` (a :class:`~nailkit.perception.task_config.TaskConfig`), grasping no
    node nearer the clamp than ``keep_out_m`` along the chain (:func:`plan_adjustments`); the first
    ``steps_per_look`` of them only (0: one per slot with a node inside its circle, the paper's round).

    From round ``max_rounds`` on no adjust step is emitted; what remains is in ``inside``. Nor is one when the
    ``previous`` round's steps made less than ``min_progress`` of the way they asked (deviation from the paper,
    whose motion-coherence assumption has every round succeed: a cable that springs back to where it lay is not
    dragged again).
    """
    r_s = tuple(slot_radius_m(s.length_m, s.width_m) for s in task.slots)
    radii = collision_radii_m(task, r_g_m)
    nodes, centres = task.node_array, task.slot_centres
    inside = nodes_inside(nodes, centres, radii)
    stalled = bool(inside) and previous is not None and adjust_progress(previous, nodes, centres) < min_progress
    steps = (plan_adjustments(nodes, centres, task.slot_axes, radii, keep_out_m)
             if inside and adjust_round < max_rounds and not stalled else ())
    steps = steps[:steps_per_look] if steps_per_look else steps
    return Preprocessing(r_s_m=r_s, r_g_m=r_g_m, collision_radius_m=radii, adjustments=steps,
                         inside=inside, adjust_round=adjust_round, stalled=stalled)


def adjust_progress(previous: Preprocessing, nodes_m, centres_m) -> float:
    """How far ``previous``'s adjust steps moved the cable, as perceived now (``nodes_m``; the same slots'
    ``centres_m``): per adjusted slot S_j, the gain in distance from S_j of the chain's nearest node over the gain
    asked, |T| (T is radial: it asked the nearest node from R_c - |T| out to R_c); the best slot's. 1 when the
    previous round asked nothing."""
    if not previous.adjustments:
        return 1.0
    distances = planar_distances(nodes_m, centres_m)
    gains = []
    for step in previous.adjustments:
        asked = float(np.linalg.norm(step.translation_m[:2]))
        if asked <= 0.0:
            return 1.0
        before = previous.collision_radius_m[step.slot - 1] - asked
        gains.append((float(distances[:, step.slot - 1].min()) - before) / asked)
    return max(gains)
