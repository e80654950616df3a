"""Overlay of a task configuration on the colour image (matplotlib's Figure without pyplot, imported lazily)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nailkit.files import atomic_path
from nailkit.camera_model import CameraModel
from nailkit.perception.task_config import TaskConfig

AXIS_ARROW_M = 0.05
"""Drawn length of a slot axis, m."""


def write_overlay(path: str | Path, rgb: np.ndarray, camera: CameraModel, config: TaskConfig) -> Path:
    """Draw the slots (centre, axis arrow, routing index) and the node chain over ``rgb``; write a PNG.

    The file is written to a temporary name in the same folder, then moved into place.
    """
    from matplotlib.figure import Figure  # no pyplot: no global figure state, no backend switch

    path = Path(path)
    height, width = rgb.shape[:2]
    fig = Figure(figsize=(width / 100, height / 100), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.imshow(rgb)
    ax.set_xlim(-0.5, width - 0.5)
    ax.set_ylim(height - 0.5, -0.5)
    ax.axis("off")
    for j, (centre, axis) in enumerate(zip(config.slot_centres, config.slot_axes), start=1):
        (u0, v0), (u1, v1) = camera.project(np.stack([centre, centre + AXIS_ARROW_M * axis]))
        ax.annotate("", xy=(u1, v1), xytext=(u0, v0), arrowprops={"arrowstyle": "-|>", "color": "orange", "lw": 2})
        ax.plot(u0, v0, "o", color="orange", ms=6)
        ax.text(u0 + 6, v0 - 6, f"S{j}", color="orange", fontsize=10, weight="bold")
    nodes = camera.project(config.node_array)
    ax.plot(nodes[:, 0], nodes[:, 1], "-", color="lime", lw=1.5)
    ax.plot(nodes[:, 0], nodes[:, 1], "o", color="lime", ms=3)
    ax.plot(*nodes[0], "s", color="magenta", ms=7)
    ax.text(nodes[0, 0] + 6, nodes[0, 1] + 12, "N1", color="magenta", fontsize=9, weight="bold")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=100)
    return path
