"""Cable builders: a rigid cylinder, or a MuJoCo 4 one-dimensional elastic flexcomp.

Cables come from the catalogue (:mod:`nailkit.cables`). Geometry is SI (m, kg). The
flexible cable is a ``<flexcomp type="direct" dim="1">`` through given points with
``<elasticity young poisson>`` (bending and twist) and ``<edge equality="true"/>``
(inextensible edges); it needs ``integrator="discrete"``. Pinning the first edge
(``pin id="0 1"``) clamps that end to the flexcomp's parent (the world).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from nailkit.errors import DesignError, UnknownNameError
from nailkit.polyline import polyline_length
from nailkit.cables import CableType
from nailkit.sim.scene import TORSIONAL_FRICTION, friction_coefficients
from nailkit.tolerances import TOL
from nailkit.units import g_to_kg, mm_to_m, mpa_to_pa


ROUTING_EDGE_M = 0.015
"""Edge length of the routing world's flex cable (and the spacing of a sampled layout's cable polyline), m."""
STIFF_EDGE_SOLREF = (0.002, 1.0)
STIFF_EDGE_SOLIMP = (0.99, 0.999, 0.001)
"""Edge-constraint settings that keep a flex cable inextensible (stretch < 1 % at 2 mm edges).

MuJoCo's default edge solref (0.02 s) lets a finely discretised cable stretch several times
under its own weight.
"""
CABLE_MODELS = ("rigid", "flex")
"""Cable models of the simulations: a rigid capsule, or a MuJoCo 4 flexcomp cable."""
MAX_CABLE_LENGTH_MM = 1500.0
"""Longest simulated cable, mm (the routing scenarios use up to 1500 mm)."""
MAX_FLEX_VERTICES = 1000
"""Most vertices of a flex cable (memory and step time grow with the count)."""


@dataclass(frozen=True)
class FlexSettings:
    """Settings of a flexcomp cable beyond its catalogue material."""

    damping_s: float = 0.0
    """Elasticity damping (Rayleigh, stiffness-proportional), s."""
    edge_solref: tuple[float, float] = STIFF_EDGE_SOLREF
    """solref of the inextensibility (edge equality) constraint."""
    edge_solimp: tuple[float, float, float] = STIFF_EDGE_SOLIMP
    """solimp of the inextensibility constraint."""


@dataclass(frozen=True)
class ContactSettings:
    """Contact parameters of a cable's geoms / flex elements."""

    condim: int = 3
    """1: frictionless, 3: sliding friction, 4/6: with torsional/rolling friction."""
    friction: float = 0.5
    """Sliding friction coefficient."""
    torsional_friction_m: float = TORSIONAL_FRICTION
    """Torsional friction coefficient (condim 4 and 6: the torque about the normal is at most this times the
    normal force), m: the radius of the contact patch."""
    solref: tuple[float, float] = (0.002, 1.0)
    """MuJoCo solref (time constant s, damping ratio): smaller is stiffer; negative: MuJoCo's direct form
    (-stiffness 1/s^2, -damping 1/s)."""
    solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    """MuJoCo solimp (dmin, dmax, width m, midpoint, power)."""
    priority: int = 0
    """MuJoCo geom priority: a contact with a lower-priority partner (the cable's flex is 0) takes this geom's
    condim, friction, solref and solimp instead of mixing them with the partner's."""

    def geom_kwargs(self) -> dict:
        """These settings as keyword arguments of ``MjsBody.add_geom`` (condim, friction, solref, solimp, priority)."""
        return dict(
            condim=self.condim,
            friction=friction_coefficients(self.friction, self.torsional_friction_m),
            solref=list(self.solref),
            solimp=list(self.solimp),
            priority=self.priority,
        )


def cable_mass_kg(cable: CableType, length_m: float) -> float:
    """Mass of ``length_m`` of cable, kg."""
    return g_to_kg(cable.linear_density_g_per_m) * length_m


def add_rigid_cable(
    spec: mujoco.MjSpec,
    cable: CableType,
    length_m: float,
    pos_m=(0.0, 0.0, 0.0),
    axis: str = "y",
    contact: ContactSettings = ContactSettings(),
    name: str = "cable",
    shape: str = "cylinder",
    free: bool = True,
) -> mujoco.MjsBody:
    """A rigid cylinder of the cable's diameter and mass rho_l * L, its axis along x or y.

    ``shape="capsule"`` gives a capsule whose straight part is L long (MuJoCo collides capsules
    with analytic colliders; cylinders against boxes go through general convex collision).
    ``free=False`` leaves the body without joints, for the caller to add its own.
    """
    if axis not in ("x", "y"):
        raise DesignError("axis", axis, 'must be "x" or "y"')
    if shape not in ("cylinder", "capsule"):
        raise DesignError("shape", shape, 'must be "cylinder" or "capsule"')
    quat = [np.cos(np.pi / 4), 0, np.sin(np.pi / 4), 0] if axis == "x" else [np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0]
    body = spec.worldbody.add_body(name=name, pos=list(pos_m))
    if free:
        body.add_freejoint(name=f"{name}_free")
    body.add_geom(
        name=f"{name}_geom",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE if shape == "capsule" else mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[mm_to_m(cable.radius_mm), length_m / 2, 0],
        quat=quat,
        mass=cable_mass_kg(cable, length_m),
        rgba=list(cable.rgba),
        **contact.geom_kwargs(),
    )
    return body


def flex_vertex_count(length: float, segment: float) -> int:
    """Vertices of a straight cable ``length`` long with edges at most ``segment`` (same unit)."""
    return max(3, math.ceil(length / segment - TOL.count) + 1)  # 0.1 / 0.002 is 50.000000000000001


def check_cable_size(length_mm: float, segment_mm: float | None = None) -> None:
    """Raise :class:`DesignError` if a cable is longer than :data:`MAX_CABLE_LENGTH_MM` or, as a flex
    with edges of ``segment_mm``, would have more than :data:`MAX_FLEX_VERTICES` vertices."""
    if not length_mm <= MAX_CABLE_LENGTH_MM:
        raise DesignError("cable_length_mm", length_mm, f"must lie in (0, {MAX_CABLE_LENGTH_MM:g}] mm")
    if segment_mm is not None and flex_vertex_count(length_mm, segment_mm) > MAX_FLEX_VERTICES:
        raise DesignError("flex_segment_mm", segment_mm,
                          f"gives more than {MAX_FLEX_VERTICES} flex vertices for {length_mm:g} mm of cable: "
                          f"must be >= {length_mm / (MAX_FLEX_VERTICES - 1):.3g} mm")


def straight_cable_points_m(length_m: float, segment_m: float, x_m: float = 0.0, z_m: float = 0.0) -> np.ndarray:
    """Points (N, 3) of a straight cable along y, centred on y = 0, edges at most ``segment_m`` long, m."""
    n = flex_vertex_count(length_m, segment_m)
    y = np.linspace(-length_m / 2, length_m / 2, n)
    return np.stack([np.full(n, x_m), y, np.full(n, z_m)], axis=1)


def flex_cable_xml(
    cable: CableType,
    points_m: np.ndarray,
    pin_first_end: bool,
    contact: ContactSettings = ContactSettings(),
    name: str = "cable",
    flex: FlexSettings = FlexSettings(),
) -> str:
    """MJCF of a flexcomp cable through ``points_m`` (N, 3); the building block of :func:`add_flex_cable`."""
    points = np.asarray(points_m, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < 3:
        raise DesignError("points_m", points.shape, "needs at least 3 points of (x, y, z)")
    n = len(points)
    mass = cable_mass_kg(cable, polyline_length(points))
    point_text = " ".join(f"{v:.7g}" for v in points.ravel())
    element_text = " ".join(f"{i} {i + 1}" for i in range(n - 1))
    pin = '<pin id="0 1"/>' if pin_first_end else ""
    edge = "".join(
        f' {key}="{" ".join(f"{v:g}" for v in value)}"'
        for key, value in (("solref", flex.edge_solref), ("solimp", flex.edge_solimp))
    )
    rgba = " ".join(f"{c:g}" for c in cable.rgba)
    friction = " ".join(f"{v:g}" for v in friction_coefficients(contact.friction, contact.torsional_friction_m))
    return f"""<mujoco><worldbody>
  <flexcomp name="{name}" type="direct" dim="1" radius="{mm_to_m(cable.radius_mm):.7g}" mass="{mass:.7g}"
            point="{point_text}" element="{element_text}" rgba="{rgba}">
    <edge equality="true"{edge}/>
    <elasticity young="{mpa_to_pa(cable.youngs_modulus_mpa):.7g}" poisson="{cable.poisson:g}" damping="{flex.damping_s:g}"/>
    <contact condim="{contact.condim}" friction="{friction}"
             solref="{contact.solref[0]:g} {contact.solref[1]:g}"
             solimp="{" ".join(f"{v:g}" for v in contact.solimp)}" selfcollide="none"/>
    {pin}
  </flexcomp>
</worldbody></mujoco>"""  # noqa: E501 (MJCF text, kept byte for byte)


def add_flex_cable(
    spec: mujoco.MjSpec,
    cable: CableType,
    points_m: np.ndarray,
    pin_first_end: bool = False,
    contact: ContactSettings = ContactSettings(),
    name: str = "cable",
    flex: FlexSettings = FlexSettings(),
) -> str:
    """Attach a flexcomp cable through ``points_m`` (world frame) to ``spec``; returns the flex name.

    The flex is named ``f"{name}_flex"``, its vertex bodies ``f"{name}_flex_<i>"``. The spec
    must use ``integrator="discrete"``. Read vertex positions with :func:`flex_vertices`.
    """
    child = mujoco.MjSpec.from_string(
        flex_cable_xml(cable, points_m, pin_first_end, contact, "flex", flex)
    )
    spec.attach(child, frame=spec.worldbody.add_frame(), prefix=f"{name}_")
    return f"{name}_flex"


def flex_vertices(model: mujoco.MjModel, data: mujoco.MjData, flex_name: str = "cable_flex") -> np.ndarray:
    """Current vertex positions (N, 3) of a flex, m."""
    flex_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, flex_name)
    if flex_id < 0:
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_FLEX, i) for i in range(model.nflex)]
        raise UnknownNameError("flex", flex_name, [n for n in names if n])
    start = model.flex_vertadr[flex_id]
    return np.array(data.flexvert_xpos[start : start + model.flex_vertnum[flex_id]])
