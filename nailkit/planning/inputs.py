"""The planner's input: a perception task configuration, read and checked.

A task file is either a ``nailkit perceive --json`` document (its ``estimate`` is used; its
``scenario.cable`` names the routed cable type) or an object with the ``estimate`` keys alone.
"""

from __future__ import annotations

import math

import numpy as np

from nailkit.errors import InputFileError, PlanningError
from nailkit.limits import (MAX_TASK_CABLE_DIAMETER_M, MAX_TASK_HEIGHT_M, MAX_TASK_NODES, MAX_TASK_RADIUS_M,
                            MAX_TASK_SLOTS, MIN_TASK_CHAIN_M, check_count)
from nailkit.perception.task_config import TaskConfig
from nailkit.polyline import polyline_length
from nailkit.units import m_to_mm


def task_from_document(data) -> tuple[TaskConfig, str | None]:
    """(task, cable name or None) from a parsed task file; malformed input raises :class:`InputFileError`."""
    if not isinstance(data, dict):
        raise InputFileError("task configuration: expected a JSON object")
    estimate = data.get("estimate", data)
    if not isinstance(estimate, dict):
        raise InputFileError("task configuration: 'estimate' must be an object")
    scenario = data.get("scenario")
    cable = scenario.get("cable") if isinstance(scenario, dict) else None
    return check_task(TaskConfig.from_dict(estimate)), cable


def _finite(name: str, values) -> None:
    for value in values:
        if not math.isfinite(value):
            raise InputFileError(f"task configuration: {name} holds a non-finite value {value!r}")


def check_task(task: TaskConfig) -> TaskConfig:
    """Raise on a task no plan can be made from (non-finite numbers, < 2 nodes, no slot, beyond the caps of
    :mod:`nailkit.limits`); return it."""
    check_count("task nodes", len(task.nodes), MAX_TASK_NODES, "MAX_TASK_NODES", "the node count")
    check_count("task slots", len(task.slots), MAX_TASK_SLOTS, "MAX_TASK_SLOTS", "the slot count")
    if not task.slots:
        raise PlanningError("task configuration has zero slots: nothing to route")
    if len(task.nodes) < 2:
        raise PlanningError(f"task configuration has {len(task.nodes)} cable node(s): the planner needs at least 2")
    if len(task.directions) != len(task.nodes):
        raise InputFileError(f"task configuration: {len(task.directions)} directions for {len(task.nodes)} nodes")
    _finite("nodes", (x for n in task.nodes for x in n))
    _finite("directions", (x for v in task.directions for x in v))
    _finite("fixed_end_m", task.fixed_end_m)
    _finite("cable_length_m / cable_diameter_m / table_offset_m",
            (task.cable_length_m, task.cable_diameter_m, task.table_offset_m))
    for j, slot in enumerate(task.slots, start=1):
        _finite(f"slot {j}", (*slot.centre_m, *slot.axis, slot.length_m, slot.width_m, slot.height_m))
        if not (slot.length_m > 0 and slot.width_m > 0 and slot.height_m > 0):
            raise InputFileError(f"task configuration: slot {j} needs positive length, width and height")
        if math.hypot(slot.axis[0], slot.axis[1]) == 0:
            raise InputFileError(f"task configuration: slot {j} axis {slot.axis} has no horizontal direction")
    if not task.cable_length_m > 0:
        raise InputFileError(f"task configuration: cable_length_m = {task.cable_length_m} must be > 0")
    _bounded(task)
    return task


def _bounded(task: TaskConfig) -> None:
    """Refuse a task beyond the caps of :mod:`nailkit.limits`: a chain at one point, a cable diameter of nothing or
    of a pipe, nodes or slots out of reach or off the table."""
    nodes = task.node_array
    chain = polyline_length(nodes)
    if not chain >= MIN_TASK_CHAIN_M:
        raise PlanningError(f"task configuration: the {len(task.nodes)} nodes span {m_to_mm(chain):.3g} mm of chain, "
                             f"less than MIN_TASK_CHAIN_M = {m_to_mm(MIN_TASK_CHAIN_M):g} mm (nodes at one point)")
    if not 0 < task.cable_diameter_m <= MAX_TASK_CABLE_DIAMETER_M:
        raise PlanningError(f"task configuration: cable_diameter_m = {task.cable_diameter_m:g} must lie in "
                             f"(0, {MAX_TASK_CABLE_DIAMETER_M:g}] (MAX_TASK_CABLE_DIAMETER_M)")
    normal = np.asarray(task.table_normal, dtype=float)
    scale = np.linalg.norm(normal)
    points = {"node": nodes, "slot": np.array([s.centre_m for s in task.slots], dtype=float)}
    for kind, xyz in points.items():
        radius = np.hypot(xyz[:, 0], xyz[:, 1])
        height = np.abs(xyz @ normal - task.table_offset_m) / scale if scale > 0 else np.zeros(len(xyz))
        for values, cap, name, what in ((radius, MAX_TASK_RADIUS_M, "MAX_TASK_RADIUS_M", "from the world origin"),
                                        (height, MAX_TASK_HEIGHT_M, "MAX_TASK_HEIGHT_M", "from the table plane")):
            worst = int(np.argmax(values))
            if values[worst] > cap:
                raise PlanningError(f"task configuration: {kind} {worst + 1} lies {values[worst]:.3g} m {what}, beyond "
                                     f"{name} = {cap:g} m (out of the arm's reach or off the table)")


def check_cable_fits(task: TaskConfig, cable_diameter_m: float) -> None:
    """Raise :class:`PlanningError` when the cable is wider than every slot channel whose width was seen.

    A single narrow reading is not refused: depth noise makes perception underestimate a
    channel's width by a millimetre or two (the L515 scenes of the benchmark set).
    """
    widths = [s.inner_width_m for s in task.slots if s.inner_width_m is not None]
    if widths and all(cable_diameter_m > w for w in widths):
        seen = ", ".join(f"{m_to_mm(w):.1f}" for w in widths)
        raise PlanningError(
            f"cable diameter {m_to_mm(cable_diameter_m):.1f} mm is wider than every slot channel ({seen} mm)"
        )
