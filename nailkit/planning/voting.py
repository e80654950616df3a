"""Grasp-point selection by multi-weight voting (paper, "Grasping Point Selection Strategy").

Node indices are 1-based, as in the paper (N_1 at the fixed end). With n nodes and cable
length L_total, L_i = L_total / n * i; the candidates are the nodes with L_i < D_fixed->S1, the
Euclidean distance from the fixed end to the first slot centre. Per candidate:

    D = |N_i - S_1|,  D_norm = (D_max - D) / (D_max - D_min)   (all 1 when D_max = D_min)
    Theta = angle between V_i and O_1 as lines, in [0, 90 deg] (|cos|),  Theta_norm = 1 - Theta / (pi/2)

Fifty weight pairs w_D = 1 - 0.02 (k - 1), w_Theta = 0.02 (k - 1), k = 1..50 (computed as
(k - 1) / 50, the same numbers without the rounding of 0.02); each votes for the argmax of
w_D D_norm + w_Theta Theta_norm (the first candidate on a tie). The most frequent candidate
wins; a frequency tie goes to the highest balanced score 0.5 D_norm + 0.5 Theta_norm, then to
the lowest index.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from nailkit.errors import PlanningError

N_WEIGHT_PAIRS = 50
"""Number of (w_D, w_Theta) pairs of the paper's vote."""


def weight_pairs() -> tuple[np.ndarray, np.ndarray]:
    """(w_D, w_Theta), each (50,): w_Theta = 0.02 (k - 1), w_D = 1 - w_Theta."""
    w_theta = np.arange(N_WEIGHT_PAIRS) / N_WEIGHT_PAIRS
    return 1.0 - w_theta, w_theta


def candidate_indices(n_nodes: int, cable_length_m: float, fixed_to_s1_m: float) -> np.ndarray:
    """0-based indices of the nodes with L_i = L_total / n * i < D_fixed->S1 (i 1-based)."""
    lengths = cable_length_m / n_nodes * np.arange(1, n_nodes + 1)
    return np.flatnonzero(lengths < fixed_to_s1_m)


def distance_scores(distances) -> np.ndarray:
    """D_norm = (D_max - D) / (D_max - D_min); all ones when every distance is equal."""
    d = np.asarray(distances, dtype=float)
    span = d.max() - d.min()
    return np.ones_like(d) if span == 0 else (d.max() - d) / span


def line_angles(directions, axis) -> np.ndarray:
    """Angle (rad, [0, pi/2]) between each direction (C, 3) and the axis (3,), taken as lines."""
    v = np.asarray(directions, dtype=float)
    o = np.asarray(axis, dtype=float)
    cos = np.abs(v @ o) / (np.linalg.norm(v, axis=1) * np.linalg.norm(o))
    return np.arccos(np.clip(cos, 0.0, 1.0))


def angle_scores(angles_rad) -> np.ndarray:
    """Theta_norm = 1 - Theta / (pi/2)."""
    return 1.0 - np.asarray(angles_rad, dtype=float) / (0.5 * np.pi)


def vote(d_norm, theta_norm) -> tuple[int, np.ndarray]:
    """(winner position in the candidate arrays, votes per candidate) of the 50 weight pairs."""
    d_norm, theta_norm = np.asarray(d_norm, dtype=float), np.asarray(theta_norm, dtype=float)
    w_d, w_theta = weight_pairs()
    scores = w_d[:, None] * d_norm[None, :] + w_theta[:, None] * theta_norm[None, :]
    votes = np.bincount(np.argmax(scores, axis=1), minlength=len(d_norm))
    tied = np.flatnonzero(votes == votes.max())
    balanced = 0.5 * d_norm[tied] + 0.5 * theta_norm[tied]
    return int(tied[np.argmax(balanced)]), votes


@dataclass(frozen=True)
class VoteTable:
    """The grasp-point vote of one task (per-candidate tuples in candidate order)."""

    node_index: int
    """The chosen node N_final, 1-based."""
    candidates: tuple[int, ...]
    """Candidate node indices, 1-based."""
    votes: tuple[int, ...]
    """Votes of each candidate out of 50."""
    distance_m: tuple[float, ...]
    """D = |N_i - S_1|, m."""
    angle_rad: tuple[float, ...]
    """Theta: angle between V_i and O_1 as lines, rad."""
    d_norm: tuple[float, ...]
    """Normalised distance factor."""
    theta_norm: tuple[float, ...]
    """Normalised torsion-angle factor."""
    fixed_to_s1_m: float
    """D_fixed->S1, the candidates' bound on L_i, m."""

    @property
    def balanced(self) -> tuple[float, ...]:
        """0.5 D_norm + 0.5 Theta_norm per candidate (the tie-break)."""
        return tuple(0.5 * d + 0.5 * t for d, t in zip(self.d_norm, self.theta_norm))

    def to_dict(self) -> dict:
        data = asdict(self)
        data["votes"] = {str(i): v for i, v in zip(self.candidates, self.votes)}
        return data

    @classmethod
    def from_dict(cls, data: dict) -> "VoteTable":
        candidates = tuple(int(i) for i in data["candidates"])
        return cls(
            node_index=int(data["node_index"]),
            candidates=candidates,
            votes=tuple(int(data["votes"][str(i)]) for i in candidates),
            **{key: tuple(float(x) for x in data[key]) for key in ("distance_m", "angle_rad", "d_norm", "theta_norm")},
            fixed_to_s1_m=float(data["fixed_to_s1_m"]),
        )


def vote_grasp_node(nodes_m, directions, cable_length_m: float, fixed_end_m, s1_m, o1, excluded=()) -> VoteTable:
    """The paper's grasp-node vote; no candidate is a :class:`PlanningError` naming the distances. The nodes in
    ``excluded`` (0-based) are no candidates, unless every candidate is among them."""
    nodes = np.asarray(nodes_m, dtype=float)
    fixed_to_s1 = float(np.linalg.norm(np.asarray(s1_m, dtype=float) - np.asarray(fixed_end_m, dtype=float)))
    index = candidate_indices(len(nodes), cable_length_m, fixed_to_s1)
    if index.size == 0:
        raise PlanningError(
            f"no grasp candidate: the first node's cable length L_1 = L_total / n = {cable_length_m / len(nodes):.4f} "
            "m "
            f"is not below the fixed-end-to-S_1 distance {fixed_to_s1:.4f} m"
        )
    kept = index[~np.isin(index, list(excluded))]
    index = kept if kept.size else index
    distance = np.linalg.norm(nodes[index] - np.asarray(s1_m, dtype=float), axis=1)
    angle = line_angles(np.asarray(directions, dtype=float)[index], o1)
    d_norm, theta_norm = distance_scores(distance), angle_scores(angle)
    winner, votes = vote(d_norm, theta_norm)
    return VoteTable(
        node_index=int(index[winner]) + 1,
        candidates=tuple(int(i) + 1 for i in index),
        votes=tuple(int(v) for v in votes),
        distance_m=tuple(distance.tolist()),
        angle_rad=tuple(angle.tolist()),
        d_norm=tuple(d_norm.tolist()),
        theta_norm=tuple(theta_norm.tolist()),
        fixed_to_s1_m=fixed_to_s1,
    )
