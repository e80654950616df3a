"""URScript export of a plan for a UR arm with a Robotiq 2F gripper (untested on hardware).

Each waypoint becomes a ``movel`` of the TCP pose in the robot base frame,
``base_from_world`` (4 x 4) applied to the plan's world-frame pose (tool z down, tool y at the
yaw, :func:`~nailkit.frames.tool_rotation`), as ``p[x, y, z, rx, ry, rz]`` (m, rotation
vector rad), at the plan's segment speed (distance / duration). A waypoint whose stroke differs
from the previous one is preceded by a gripper command: the Robotiq URCap's
``rq_move_and_wait(pos)`` with pos = round(255 (1 - opening / gripper stroke)), the opening
between the fingertip pads being the stroke d plus both mount plates (a linear map of the
0-255 range; calibrate yours), and ``rq_set_force_norm`` from the plan's force setting
(:func:`~nailkit.planning.hand.grip_force_n`) within the gripper's force range. ``set_tcp``
carries the flange-to-TCP offset. Adjust steps come first, each followed by a ``popup``
asking to re-perceive (a real run re-plans there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from nailkit.frames import tool_rotation
from nailkit.planning.hand import grip_force_n

HEADER = "# nailkit plan {schema}: URScript for a UR arm with a Robotiq 2F gripper (Robotiq URCap).\n" \
         "# UNTESTED ON HARDWARE: check poses, speeds and gripper mapping in simulation first.\n"


@dataclass(frozen=True)
class UrScriptSettings:
    """How plan poses map to the robot."""

    base_from_world: tuple = field(default_factory=lambda: tuple(map(tuple, np.eye(4))))
    """4 x 4 homogeneous transform taking world-frame points to the robot base frame (m)."""
    tcp_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.25)
    """Flange-to-TCP translation in the flange frame, m (the gripper's length to the points O)."""
    acceleration_m_s2: float = 0.5
    """movel acceleration, m/s^2."""


def _rotvec(matrix: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation  # lazy: only the export needs it

    return Rotation.from_matrix(matrix).as_rotvec()


def base_poses(waypoints, base_from_world) -> np.ndarray:
    """(n, 6) TCP poses in the base frame: x, y, z (m), rotation vector (rad)."""
    transform = np.asarray(base_from_world, dtype=float)
    positions = waypoints.positions() @ transform[:3, :3].T + transform[:3, 3]
    rotations = np.array([transform[:3, :3] @ tool_rotation(yaw) for yaw in waypoints.yaw_rad])
    return np.hstack([positions, _rotvec(rotations).reshape(-1, 3)])


def robotiq_position(stroke_mm: float, design) -> int:
    """0 (open) .. 255 (closed) command for a jaw-plane stroke, linear in the pad opening."""
    opening = stroke_mm + 2 * design.mount_thickness_mm
    return int(np.clip(round(255 * (1 - opening / design.gripper.stroke_mm)), 0, 255))


def _force_percent(plan, design) -> int:
    gripper = design.gripper
    span = gripper.force_max_n - gripper.force_min_n
    share = 0.0 if span == 0 else (grip_force_n(plan, gripper) - gripper.force_min_n) / span
    return int(np.clip(round(100 * share), 0, 100))


def _sequence_lines(sequence, design, settings: UrScriptSettings, first_speed: float) -> list[str]:
    w = sequence.waypoints
    poses = base_poses(w, settings.base_from_world)
    lines, stroke = [], None
    for n in range(len(w)):
        if w.stroke_mm[n] != stroke:
            stroke = w.stroke_mm[n]
            lines.append(f"  rq_move_and_wait({robotiq_position(stroke, design)})  # stroke {stroke:.2f} mm")
        if n == 0:
            speed = first_speed
        else:
            dt = w.t_s[n] - w.t_s[n - 1]
            distance = float(np.linalg.norm(poses[n, :3] - poses[n - 1, :3]))
            if distance == 0.0 and (dt == 0 or w.yaw_rad[n] == w.yaw_rad[n - 1]):
                continue  # a pure gripper step
            speed = max(distance / dt, 1e-3)
        pose = ", ".join(f"{x:.6f}" for x in poses[n])
        lines.append(f"  movel(p[{pose}], a={settings.acceleration_m_s2:g}, v={speed:.4f})")
    return lines


def plan_urscript(plan, design, settings: UrScriptSettings | None = None) -> str:
    """The URScript program text of ``plan`` for ``design``'s gripper."""
    settings = settings or UrScriptSettings()
    tcp = ", ".join(f"{x:g}" for x in settings.tcp_offset_m)
    lines = [HEADER.format(schema=plan.schema).rstrip("\n"), "def nailkit_plan():",
             f"  set_tcp(p[{tcp}, 0, 0, 0])",
             f"  rq_set_force_norm({_force_percent(plan, design)})"]
    for n, step in enumerate(plan.adjust_steps, start=1):
        lines.append(f"  # adjust step {n}")
        lines += _sequence_lines(step, design, settings, plan.settings.travel_speed_m_s)
    if plan.adjust_steps:
        lines.append('  popup("adjust steps done: perceive again and re-plan before routing", blocking=True)')
    lines.append("  # routing")
    lines += _sequence_lines(plan.routing, design, settings, plan.settings.travel_speed_m_s)
    lines.append("end")
    lines.append("nailkit_plan()")
    return "\n".join(lines) + "\n"
