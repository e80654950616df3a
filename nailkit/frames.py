"""Tool orientation from the gripper yaw (routing conventions).

Tool z points down (approach), tool y lies in the table plane at the yaw angle about world z
(along the grasped cable), tool x = y x z is the jaw closing direction (jaw A towards jaw B).
A cable direction is a line, so a yaw and yaw + pi grasp the same way; the planner keeps the
representative nearest the previous yaw to avoid needless wrist turns.
"""

from __future__ import annotations

import math

import numpy as np


def line_yaw(direction) -> float:
    """Yaw (rad, in (-pi/2, pi/2]) of a direction taken as a line in the table plane."""
    yaw = math.atan2(direction[1], direction[0])
    if yaw <= -math.pi / 2:
        yaw += math.pi
    elif yaw > math.pi / 2:
        yaw -= math.pi
    return yaw


def nearest_line_yaw(yaw: float, reference: float) -> float:
    """yaw + n pi (n integer) nearest to ``reference``."""
    return yaw + math.pi * round((reference - yaw) / math.pi)


def tool_rotation(yaw_rad: float) -> np.ndarray:
    """World-from-tool rotation matrix (3, 3): columns tool x, y, z in world coordinates."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    y = np.array([c, s, 0.0])
    z = np.array([0.0, 0.0, -1.0])
    return np.column_stack([np.cross(y, z), y, z])
