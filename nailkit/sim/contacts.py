"""Contact forces between the jaws and the cable, per jaw, vectorised over ``data.contact``.

A contact's force in its contact frame (normal first) is what ``mujoco.mj_contactForce`` returns:
the constraint forces ``efc_force`` at the contact's ``efc_address`` (decoded from the pyramid
edges with a pyramidal cone); the frame's rows (``contact.frame``) are the normal and tangents
in world coordinates, the normal pointing from side 0 to side 1, the force acting on side 1.
Forces here are those the jaw exerts on the cable, in world coordinates, N. A flex side of a
contact has ``geom = -1`` (its flex in ``contact.flex``), so geoms are looked up only where
``flex < 0``. :func:`cable_contacts_walk` is the per-contact ``mj_contactForce`` reference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from nailkit.units import m_to_mm


@dataclass(frozen=True)
class JawContact:
    """The contacts of one jaw on the cable."""

    count: int
    """Active contacts."""
    normal_sum_n: float
    """Sum of the normal force magnitudes, N."""
    force_n: tuple[float, float, float]
    """Resultant force (normal + friction) on the cable, world frame, N."""
    normal: tuple[float, float, float]
    """Normal-force-weighted mean contact normal on the cable (unit), world frame."""
    penetration_mm: float
    """Deepest penetration (-dist) of its contacts, mm (0 without contacts)."""

    @property
    def inclination_deg(self) -> float:
        """Angle of the mean normal above horizontal (the model's theta), deg."""
        nx, _, nz = self.normal
        return math.degrees(math.atan2(nz, abs(nx))) if self.count else math.nan


def _empty() -> JawContact:
    return JawContact(0, 0.0, (0.0, 0.0, 0.0), (math.nan,) * 3, 0.0)


def _summary(
    count: int, normal_sum: float, force: np.ndarray, weighted_normal: np.ndarray, depth_m: float
) -> JawContact:
    """A jaw's :class:`JawContact` from its sums (N, world frame) and deepest penetration (m)."""
    norm = math.sqrt(float(weighted_normal.dot(weighted_normal)))  # as np.linalg.norm computes it
    normal = tuple((weighted_normal / norm).tolist()) if norm > 0 else (math.nan,) * 3
    return JawContact(int(count), float(normal_sum), tuple(force.tolist()), normal, m_to_mm(max(float(depth_m), 0.0)))


def _cable_geoms(model: mujoco.MjModel, cable_geoms: np.ndarray | None) -> np.ndarray:
    if cable_geoms is not None:
        return np.asarray(cable_geoms, int)
    cable_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "cable")
    return np.flatnonzero(model.geom_bodyid == cable_id) if cable_id >= 0 else np.array([], int)


def _running_sum(values: np.ndarray) -> np.ndarray:
    """Sum along the first axis in contact order (as a loop would add them: bit-identical to it)."""
    return np.cumsum(values, axis=0)[-1]


def contact_frame_forces(model: mujoco.MjModel, data: mujoco.MjData, rows: np.ndarray) -> np.ndarray:
    """Force (normal, tangent 1, tangent 2) of the contacts ``rows`` in their frames, (n, 3), N.

    The first three components of ``mj_contactForce`` for each contact, without a Python loop.
    """
    contact = data.contact
    adr, dim = contact.efc_address[rows], contact.dim[rows]
    efc = data.efc_force
    last = len(efc) - 1
    if model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL:
        edges = 2 * (dim - 1)
        width = int(edges.max(initial=1))
        columns = np.arange(max(width, 4))
        pyramid = np.where(columns < np.maximum(edges, 1)[:, None], efc[np.minimum(adr[:, None] + columns, last)], 0.0)
        forces = np.zeros((len(rows), 3))
        forces[:, 0] = _running_sum(pyramid[:, :width].T)  # mju_decodePyramid adds the edges in order
        friction = contact.friction[rows, :2]
        tangents = (pyramid[:, 0:4:2] - pyramid[:, 1:4:2]) * friction
        forces[:, 1:] = np.where(np.arange(2) < (dim - 1)[:, None], tangents, 0.0)
        return forces
    columns = np.arange(3)
    return np.where(columns < dim[:, None], efc[np.minimum(adr[:, None] + columns, last)], 0.0)


_CABLE = 1 << 20
"""Contact-side code of the cable (see :class:`CableContactReader`): above any jaw index."""
_OTHER = -(1 << 22)
"""Contact-side code of any other geom: a pair with it adds up to below zero."""


class CableContactReader:
    """Per-jaw contacts with the cable in one compiled model (its geom tables built once).

    Call it with the model's ``data`` after ``mj_step`` or ``mj_forward``. The cable is any flex,
    plus the geoms ``cable_geoms`` (default: the geoms of body "cable").
    """

    def __init__(self, model: mujoco.MjModel, jaw_geoms: dict[str, np.ndarray], cable_geoms: np.ndarray | None = None):
        self.model, self.jaw_geoms = model, jaw_geoms
        self.cable_geoms = _cable_geoms(model, cable_geoms)
        self.jaws = tuple(jaw_geoms)
        self.indices = np.arange(len(self.jaws))
        # per geom id, and a last entry that geom = -1 (a flex side: the cable) indexes: the jaw's index, CABLE,
        # or OTHER; a contact's two codes add up to CABLE + k exactly when it is between jaw k and the cable
        self.code = np.full(model.ngeom + 1, _OTHER)
        for index, ids in enumerate(jaw_geoms.values()):
            self.code[np.asarray(ids, int)] = index
        self.code[self.cable_geoms] = _CABLE
        self.code[-1] = _CABLE

    def __call__(self, data: mujoco.MjData) -> dict[str, JawContact]:
        ncon = data.ncon
        if ncon == 0:
            return self._none()
        contact = data.contact
        codes = self.code[contact.geom[:ncon]]
        jaw_of = codes.sum(axis=1) - _CABLE
        rows = np.flatnonzero((jaw_of >= 0) & (jaw_of < len(self.jaws)) & (contact.efc_address[:ncon] >= 0))
        if not len(rows):
            return self._none()
        jaw_of = jaw_of[rows]
        on_side1 = codes[rows, 0] == _CABLE  # force on side 1 (jaw) is +f: on the cable it is -f
        sign = np.where(on_side1, -1.0, 1.0)
        local = contact_frame_forces(self.model, data, rows)
        frame = contact.frame[rows].reshape(-1, 3, 3)
        # columns: normal force, world force (3), force-weighted normal (3)
        sums = np.empty((len(rows), 7))
        sums[:, 0] = local[:, 0]
        sums[:, 1:4] = sign[:, None] * np.einsum("nij,ni->nj", frame, local)
        sums[:, 4:7] = (sign * local[:, 0])[:, None] * frame[:, 0]
        mine = jaw_of[:, None] == self.indices  # (n, jaws)
        # each jaw's sums in contact order: the other jaws' rows add exact zeros
        totals = _running_sum(sums[:, None, :] * mine[:, :, None])
        counts = np.count_nonzero(mine, axis=0)
        depths = np.where(mine, -contact.dist[rows][:, None], -np.inf).max(axis=0)
        return {
            jaw: _summary(counts[k], totals[k, 0], totals[k, 1:4], totals[k, 4:7], depths[k]) if counts[k] else _empty()
            for k, jaw in enumerate(self.jaws)
        }

    def _none(self) -> dict[str, JawContact]:
        return {jaw: _empty() for jaw in self.jaws}


def cable_contacts(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    jaw_geoms: dict[str, np.ndarray],
    cable_geoms: np.ndarray | None = None,
) -> dict[str, JawContact]:
    """Per jaw (keys of ``jaw_geoms``), its contacts with the cable (see :class:`CableContactReader`)."""
    return CableContactReader(model, jaw_geoms, cable_geoms)(data)


def cable_contacts_walk(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    jaw_geoms: dict[str, np.ndarray],
    cable_geoms: np.ndarray | None = None,
) -> dict[str, JawContact]:
    """:func:`cable_contacts` by a Python walk over every contact with ``mj_contactForce`` (the reference)."""
    cable_set = set(int(g) for g in _cable_geoms(model, cable_geoms))
    owner = {int(g): jaw for jaw, ids in jaw_geoms.items() for g in ids}
    sums = {jaw: [0, 0.0, np.zeros(3), np.zeros(3), 0.0] for jaw in jaw_geoms}
    wrench = np.zeros(6)
    for i in range(data.ncon):
        contact = data.contact[i]
        if contact.efc_address < 0:
            continue
        sides = [(int(contact.geom[k]), int(contact.flex[k])) for k in (0, 1)]
        is_cable = [flex >= 0 or geom in cable_set for geom, flex in sides]
        jaw_side = [owner.get(geom) if flex < 0 else None for geom, flex in sides]
        if is_cable[0] and jaw_side[1]:
            jaw, sign = jaw_side[1], -1.0
        elif is_cable[1] and jaw_side[0]:
            jaw, sign = jaw_side[0], 1.0
        else:
            continue
        mujoco.mj_contactForce(model, data, i, wrench)
        frame = contact.frame.reshape(3, 3)
        entry = sums[jaw]
        entry[0] += 1
        entry[1] += wrench[0]
        entry[2] += sign * (frame.T @ wrench[:3])
        entry[3] += sign * wrench[0] * frame[0]
        entry[4] = max(entry[4], -contact.dist)
    return {jaw: _summary(*entry) if entry[0] else _empty() for jaw, entry in sums.items()}


def touching(model: mujoco.MjModel, data: mujoco.MjData, geoms_a: np.ndarray, geoms_b: np.ndarray) -> bool:
    """Whether any contact joins a geom of ``geoms_a`` with one of ``geoms_b`` (flex sides never match)."""
    ncon = data.ncon
    if ncon == 0:
        return False
    geom = np.where(data.contact.flex[:ncon] < 0, data.contact.geom[:ncon], -1)
    in_a, in_b = np.isin(geom, geoms_a), np.isin(geom, geoms_b)
    return bool(np.any((in_a[:, 0] & in_b[:, 1]) | (in_a[:, 1] & in_b[:, 0])))


def mean_inclination_deg(contacts: dict[str, JawContact]) -> float:
    """Normal-force-weighted mean of the jaws' contact angles (the model's theta), deg.

    Jaws that push with no normal force are left out; NaN when none does.
    """
    pushing = [c for c in contacts.values() if c.normal_sum_n > 0]
    if not pushing:
        return math.nan
    weights = [c.normal_sum_n for c in pushing]
    return float(np.average([c.inclination_deg for c in pushing], weights=weights))
