"""Detect a simulation gone wrong: NaN state or any MuJoCo warning, reported, never silent."""

from __future__ import annotations

import mujoco
import numpy as np

from nailkit.errors import SimulationError


def problems(model: mujoco.MjModel, data: mujoco.MjData) -> list[str]:
    """Names of the MuJoCo warnings raised so far, plus "non-finite state" on NaN/inf (empty if healthy)."""
    counts = data.warning.number  # one array read (the loop checks every control period)
    found = [f"{mujoco.mjtWarning(int(i)).name} x{counts[i]}" for i in np.flatnonzero(counts)] if counts.any() else []
    if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
        found.append("non-finite state")
    return found


def compile_spec(spec: mujoco.MjSpec, context: str) -> mujoco.MjModel:
    """``spec.compile()``, a compiler error raised as :class:`SimulationError` naming ``context``."""
    try:
        return spec.compile()
    except ValueError as exc:
        message = " ".join(str(exc).split())
        raise SimulationError(f"{context}: MuJoCo could not compile the model: {message}") from None


def ensure_healthy(model: mujoco.MjModel, data: mujoco.MjData, context: str) -> None:
    """Raise :class:`SimulationError` naming ``context`` and the problems (also in its ``problems``), if any."""
    found = problems(model, data)
    if found:
        raise SimulationError(f"{context}: simulation failed at t = {data.time:.4f} s: {', '.join(found)}", found)
