"""Small MjSpec builders that scenes are composed from (SI units: m, kg, s, rad).

A scene starts from :func:`new_spec`; builders add one thing each (a table, a cable, ...)
and return what they created. Larger parts (a gripper, slots) are separate specs joined
with ``MjSpec.attach(prefix=...)``. World frame: z up, the table top is the plane z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class PhysicsSettings:
    """Solver settings of a scene."""

    timestep_s: float = 0.002
    """Integration step, s."""
    integrator: str = "implicitfast"
    """MuJoCo integrator name: "discrete" (needed by elastic flex cables), "implicitfast", "Euler", "RK4"."""
    solver: str = "Newton"
    """Constraint solver: "Newton" or "CG"."""
    iterations: int = 100
    """Solver iterations."""
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.80665)
    """Gravity, m/s^2."""
    cone: str = "elliptic"
    """Friction cone: "elliptic" or "pyramidal"."""
    noslip_iterations: int = 0
    """No-slip solver iterations (0: off)."""


TORSIONAL_FRICTION = 0.005
"""Torsional friction coefficient of every contact (MuJoCo's default), m."""
ROLLING_FRICTION = 0.0001
"""Rolling friction coefficient of every contact (MuJoCo's default), m."""


def friction_coefficients(sliding: float, torsional_m: float = TORSIONAL_FRICTION) -> list[float]:
    """A geom's MuJoCo friction triple (sliding, torsional m, rolling m) for a sliding coefficient."""
    return [float(sliding), float(torsional_m), ROLLING_FRICTION]


def new_spec(settings: PhysicsSettings = PhysicsSettings(), model_name: str = "nailkit") -> mujoco.MjSpec:
    """An empty scene with the given physics settings and a headlight-lit sky."""
    spec = mujoco.MjSpec()
    spec.modelname = model_name
    spec.option.timestep = settings.timestep_s
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{settings.integrator.upper()}")
    spec.option.solver = getattr(mujoco.mjtSolver, f"mjSOL_{settings.solver.upper()}")
    spec.option.cone = getattr(mujoco.mjtCone, f"mjCONE_{settings.cone.upper()}")
    spec.option.iterations = settings.iterations
    spec.option.noslip_iterations = settings.noslip_iterations
    spec.option.gravity = list(settings.gravity)
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    return spec


def add_table(
    spec: mujoco.MjSpec,
    size_m: tuple[float, float] = (1.2, 1.0),
    thickness_m: float = 0.04,
    center_xy_m: tuple[float, float] = (0.0, 0.0),
    friction: float = 0.5,
    rgba: tuple[float, float, float, float] = (0.55, 0.56, 0.58, 1.0),
) -> mujoco.MjsGeom:
    """A table top: a box whose upper face is the plane z = 0."""
    return spec.worldbody.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[size_m[0] / 2, size_m[1] / 2, thickness_m / 2],
        pos=[center_xy_m[0], center_xy_m[1], -thickness_m / 2],
        friction=friction_coefficients(friction),
        rgba=list(rgba),
    )


def add_light(spec: mujoco.MjSpec, pos_m=(0.0, 0.0, 2.0), name: str = "top_light") -> mujoco.MjsLight:
    """A directional light from above (for offscreen rendering)."""
    return spec.worldbody.add_light(
        name=name,
        pos=list(pos_m),
        dir=[0, 0, -1],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.8, 0.8, 0.8],
    )


def rotation_z(angle_rad: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation about z."""
    return np.array([np.cos(angle_rad / 2), 0.0, 0.0, np.sin(angle_rad / 2)])
