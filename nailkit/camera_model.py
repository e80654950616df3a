"""Pinhole camera model shared by the renderer and perception (numpy only, SI units).

Pixel convention (OpenCV): ``u`` to the right, ``v`` down, the centre of pixel ``(row, col)``
is at ``(u, v) = (col, row)``. Camera frame (OpenCV): x right, y down, z along the optical
axis (forward). A camera point ``p_c`` projects to ``u = fx x / z + cx``, ``v = fy y / z + cy``.
Depth images are metric z-depth (distance from the camera plane along the optical axis), m.
The extrinsics map camera to world: ``p_w = R p_c + t`` (``R`` columns are the camera axes in
the world frame, ``t`` the optical centre).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from nailkit.checks import Validated
from nailkit.errors import DesignError
from nailkit.tolerances import TOL


@dataclass(frozen=True)
class Intrinsics(Validated):
    """Pinhole intrinsics of an image of ``width`` x ``height`` pixels."""

    width: int
    """Image width, px."""
    height: int
    """Image height, px."""
    fx: float
    """Horizontal focal length, px."""
    fy: float
    """Vertical focal length, px."""
    cx: float
    """Principal point, column coordinate, px."""
    cy: float
    """Principal point, row coordinate, px."""

    def validate(self) -> "Intrinsics":
        if self.width < 2 or self.height < 2:
            raise DesignError("intrinsics.width x height", (self.width, self.height), "must be at least 2 x 2 px")
        if not (self.fx > 0 and self.fy > 0):
            raise DesignError("intrinsics.fx, fy", (self.fx, self.fy), "must be > 0 px")
        return self

    @classmethod
    def from_fov(cls, width: int, height: int, hfov_deg: float, vfov_deg: float) -> "Intrinsics":
        """Intrinsics with the given full fields of view, principal point at the image centre."""
        fx = (width / 2) / np.tan(np.radians(hfov_deg) / 2)
        fy = (height / 2) / np.tan(np.radians(vfov_deg) / 2)
        return cls(width, height, float(fx), float(fy), (width - 1) / 2, (height - 1) / 2)

    @cached_property
    def rays(self) -> np.ndarray:
        """Camera-frame ray directions with unit z, (H, W, 3): ``((u-cx)/fx, (v-cy)/fy, 1)`` (cached, read-only)."""
        rays = np.empty((self.height, self.width, 3))
        rays[..., 0] = ((np.arange(self.width) - self.cx) / self.fx)[None, :]
        rays[..., 1] = ((np.arange(self.height) - self.cy) / self.fy)[:, None]
        rays[..., 2] = 1.0
        rays.flags.writeable = False
        return rays

    @property
    def matrix(self) -> np.ndarray:
        """The 3x3 camera matrix K."""
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])


def look_at_rotation(eye_m, target_m, up_hint=(0.0, 1.0, 0.0)) -> np.ndarray:
    """World-from-camera rotation (OpenCV axes) of a camera at ``eye_m`` looking at ``target_m``.

    The image "up" (-y of the camera) points as close to ``up_hint`` as possible.
    """
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye_m, target_m, up_hint))
    z = target - eye
    if np.linalg.norm(z) == 0:
        raise DesignError("camera target", tuple(target), "must differ from the camera position")
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < TOL.direction:
        raise DesignError("camera up_hint", tuple(up), "must not be parallel to the viewing direction")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=1)


@dataclass(frozen=True)
class CameraModel:
    """A calibrated camera: intrinsics and its pose in the world frame."""

    intrinsics: Intrinsics
    """Pinhole intrinsics."""
    rotation: tuple[tuple[float, float, float], ...]
    """World-from-camera rotation R (3x3, rows), OpenCV camera axes."""
    position_m: tuple[float, float, float]
    """Optical centre in the world frame, m."""

    @classmethod
    def at_pose(cls, intrinsics: Intrinsics, position_m, rotation) -> "CameraModel":
        """A camera with its optical centre at ``position_m`` (m) and world-from-camera ``rotation`` (3 x 3)."""
        return cls(
            intrinsics,
            tuple(tuple(float(v) for v in row) for row in np.asarray(rotation, dtype=float).reshape(3, 3)),
            tuple(float(v) for v in np.asarray(position_m, dtype=float).reshape(3)),
        )

    @classmethod
    def looking_at(cls, intrinsics: Intrinsics, eye_m, target_m, up_hint=(0.0, 1.0, 0.0)) -> "CameraModel":
        """A camera at ``eye_m`` whose optical axis passes through ``target_m``."""
        return cls.at_pose(intrinsics, eye_m, look_at_rotation(eye_m, target_m, up_hint))

    @property
    def R(self) -> np.ndarray:
        """World-from-camera rotation, 3x3."""
        return np.array(self.rotation, dtype=float)

    @property
    def t(self) -> np.ndarray:
        """Optical centre in the world, m."""
        return np.array(self.position_m, dtype=float)

    @property
    def shape(self) -> tuple[int, int]:
        """Image shape (rows, cols)."""
        return self.intrinsics.height, self.intrinsics.width

    @property
    def pixel_rays(self) -> np.ndarray:
        """Camera-frame ray directions with unit z, (H, W, 3) (see :attr:`Intrinsics.rays`)."""
        return self.intrinsics.rays

    def back_project(self, depth_m: np.ndarray, rows=None, cols=None) -> np.ndarray:
        """Camera-frame points of z-depths: (H, W, 3) for a full image, else (N, 3) at ``rows, cols``."""
        k = self.intrinsics
        if rows is None:
            return self.pixel_rays * np.asarray(depth_m, dtype=float)[..., None]
        z = np.asarray(depth_m, dtype=float)
        return np.stack([(cols - k.cx) / k.fx * z, (rows - k.cy) / k.fy * z, z], axis=-1)

    def world_points(self, depth_m, rows, cols) -> np.ndarray:
        """World points (N, 3) seen at pixels ``rows, cols`` with z-depths ``depth_m`` (N,), m."""
        return self.to_world(self.pixel_rays[rows, cols] * np.asarray(depth_m, dtype=float)[..., None])

    def heights(self, depth_m: np.ndarray, normal, offset_m: float) -> np.ndarray:
        """Signed distance ``normal . p - offset`` of every pixel's world point (H, W), m (no 3D image built)."""
        normal = np.asarray(normal, dtype=float)
        along = np.einsum("ijk,k->ij", self.pixel_rays, self.R.T @ normal)
        return along * np.asarray(depth_m, dtype=float) + (normal @ self.t - offset_m)

    def to_world(self, points_cam: np.ndarray) -> np.ndarray:
        """Camera-frame points (..., 3) to world, m."""
        return np.asarray(points_cam) @ self.R.T + self.t

    def to_camera(self, points_world: np.ndarray) -> np.ndarray:
        """World points (..., 3) to the camera frame, m."""
        return (np.asarray(points_world) - self.t) @ self.R

    def direction_to_world(self, directions_cam: np.ndarray) -> np.ndarray:
        """Camera-frame directions (..., 3) to world."""
        return np.asarray(directions_cam) @ self.R.T

    def project(self, points_world: np.ndarray) -> np.ndarray:
        """Pixel coordinates (..., 2) as (u, v) of world points (in front of the camera)."""
        p = self.to_camera(points_world)
        k = self.intrinsics
        return np.stack([k.fx * p[..., 0] / p[..., 2] + k.cx, k.fy * p[..., 1] / p[..., 2] + k.cy], axis=-1)

    def ray_plane(self, rows, cols, normal, offset_m: float) -> np.ndarray:
        """World points (N, 3) where the rays of pixels ``rows, cols`` meet the world plane ``normal . p = offset``."""
        normal = np.asarray(normal, dtype=float)
        rays = self.direction_to_world(self.pixel_rays[rows, cols])
        return self.t + rays * ((offset_m - normal @ self.t) / (rays @ normal))[..., None]

    def to_dict(self) -> dict:
        """JSON-ready description (intrinsics in px, pose in m)."""
        k = self.intrinsics
        return {"width": k.width, "height": k.height, "fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy,
                "rotation": [list(r) for r in self.rotation], "position_m": list(self.position_m)}
