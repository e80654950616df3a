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


def _summary(count: int, normal_sum: float, force: np.ndarray, weighted_normal: np.ndarray, depth_m: float) -> JawContact:
    """A jaw's :class:`JawContact` from its sums (N, world frame) and deepest penetration (m)."""
    if not count:
        return _empty()
    norm = np.linalg.norm(weighted_normal)
    normal = weighted_normal / norm if norm > 0 else np.full(3, math.nan)
    return JawContact(
        int(count), float(normal_sum), tuple(float(v) for v in force), tuple(float(v) for v in normal),
        float(m_to_mm(max(float(depth_m), 0.0))),
    )


def _jaw_table(model: mujoco.MjModel, jaw_geoms: dict[str, np.ndarray], cable_geoms) -> tuple[np.ndarray, np.ndarray]:
    """Per geom id (plus a last entry for "no geom"): the index of its jaw (-1: none), and whether it is cable."""
    owner = np.full(model.ngeom + 1, -1)
    for index, ids in enumerate(jaw_geoms.values()):
        owner[np.asarray(ids, int)] = index
    cable = np.zeros(model.ngeom + 1, dtype=bool)
    cable[np.asarray(cable_geoms, int)] = True
    return owner, cable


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
    forces = np.zeros((len(rows), 3))
    if model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL:
        friction = contact.friction[rows]
        edges = 2 * (dim - 1)
        for j in range(int(edges.max(initial=0))):
            has = j < edges
            forces[has, 0] += efc[adr[has] + j]
        forces[dim == 1, 0] = efc[adr[dim == 1]]
        for i in (0, 1):
            has = i < dim - 1
            forces[has, i + 1] = (efc[adr[has] + 2 * i] - efc[adr[has] + 2 * i + 1]) * friction[has, i]
    else:
        for j in range(3):
            has = j < dim
            forces[has, j] = efc[adr[has] + j]
    return forces


def cable_contacts(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    jaw_geoms: dict[str, np.ndarray],
    cable_geoms: np.ndarray | None = None,
) -> dict[str, JawContact]:
    """Per jaw (keys of ``jaw_geoms``), its contacts with the cable.

    The cable is any flex, plus the geoms ``cable_geoms`` (default: the geoms of body "cable").
    """
    owner, is_cable = _jaw_table(model, jaw_geoms, _cable_geoms(model, cable_geoms))
    contact = data.contact
    ncon = data.ncon
    result = {jaw: _empty() for jaw in jaw_geoms}
    if ncon == 0:
        return result
    flex = contact.flex[:ncon]
    geom = np.where(flex < 0, contact.geom[:ncon], -1)  # -1 indexes the tables' "no geom" entry
    cable_side = (flex >= 0) | is_cable[geom]
    jaw_side = owner[geom]
    on_side1 = cable_side[:, 0] & (jaw_side[:, 1] >= 0)  # force on side 1 (jaw) is +f: on the cable it is -f
    on_side0 = ~on_side1 & cable_side[:, 1] & (jaw_side[:, 0] >= 0)
    active = contact.efc_address[:ncon] >= 0
    rows = np.flatnonzero(active & (on_side0 | on_side1))
    if not len(rows):
        return result
    jaw_of = np.where(on_side1[rows], jaw_side[rows, 1], jaw_side[rows, 0])
    sign = np.where(on_side1[rows], -1.0, 1.0)
    local = contact_frame_forces(model, data, rows)
    frame = contact.frame[rows].reshape(-1, 3, 3)
    world = sign[:, None] * np.einsum("nij,ni->nj", frame, local)
    weighted_normal = (sign * local[:, 0])[:, None] * frame[:, 0]
    depth = -contact.dist[rows]
    for index, jaw in enumerate(jaw_geoms):
        mine = jaw_of == index
        if mine.any():
            result[jaw] = _summary(int(mine.sum()), _running_sum(local[mine, 0]), _running_sum(world[mine]),
                                   _running_sum(weighted_normal[mine]), depth[mine].max())
    return result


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
    return {jaw: _summary(*entry) for jaw, entry in sums.items()}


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
