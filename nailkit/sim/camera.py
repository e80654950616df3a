"""A wrist-mounted RealSense L515-like RGB-D camera: MuJoCo camera, offscreen rendering, depth noise.

Intrinsics (:func:`l515_intrinsics`): the L515 depth stream at VGA, 640 x 480 px, with its
nominal 70 deg x 55 deg field of view (datasheet: 70 +/- 2 x 55 +/- 2 deg; the RGB stream is
assumed registered to depth, as ``rs2::align`` does), so ``fx = 320 / tan 35 deg = 457.0 px``,
``fy = 240 / tan 27.5 deg = 461.0 px``, ``cx = 319.5``, ``cy = 239.5`` (image centre).

Observation pose (:class:`CameraPose`, :func:`observation_camera`): the arm holds the camera 0.64 m above the table,
0.12 m behind the workspace centre, looking at the centre (about 10.6 deg off vertical, 0.65 m
range, inside the L515's 0.25-9 m range), image "up" along world +y. The table area seen is
about 0.95 m x 0.70 m, about 1.4 mm per pixel at the centre. Until an arm is attached the
world holds the camera fixed at that pose; on the wrist it keeps the same intrinsics and its
:class:`~nailkit.camera_model.CameraModel` pose comes from the arm's kinematics.

Depth images are metric z-depth in metres (MuJoCo's ``Renderer`` already undoes the reversed-Z
OpenGL mapping using the model's znear/zfar); missing pixels are 0, like RealSense. Rendering
needs ``MUJOCO_GL=egl`` (or another offscreen backend) set before mujoco is imported.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from nailkit.checks import Validated
from nailkit.errors import DesignError, SimulationError, UnknownNameError
from nailkit.camera_model import CameraModel, Intrinsics
from nailkit.units import mm_to_m

L515_WIDTH_PX = 640
L515_HEIGHT_PX = 480
L515_HFOV_DEG = 70.0
L515_VFOV_DEG = 55.0
SENSOR_PIXEL_PITCH_M = 3e-6
"""Nominal pixel pitch used to express the intrinsics in MuJoCo's length units (only ratios matter)."""


def l515_intrinsics(width: int = L515_WIDTH_PX, height: int = L515_HEIGHT_PX) -> Intrinsics:
    """L515 depth-stream intrinsics at ``width`` x ``height`` from its nominal field of view."""
    return Intrinsics.from_fov(width, height, L515_HFOV_DEG, L515_VFOV_DEG)


@dataclass(frozen=True)
class CameraPose:
    """A camera pose as data: where it is and what it looks at (world frame, or a body's frame, m)."""

    eye_m: tuple[float, float, float] = (0.0, -0.12, 0.64)
    """Optical centre, m."""
    target_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """A point on the optical axis, m."""
    up_hint: tuple[float, float, float] = (0.0, 1.0, 0.0)
    """Direction the image's "up" points to as closely as possible (unit-free)."""

    def camera(self, intrinsics: Intrinsics | None = None) -> CameraModel:
        """The camera model at this pose (default intrinsics: the L515's)."""
        return CameraModel.looking_at(intrinsics or l515_intrinsics(), self.eye_m, self.target_m, up_hint=self.up_hint)


def observation_camera(pose: CameraPose = CameraPose(), intrinsics: Intrinsics | None = None) -> CameraModel:
    """The camera at an observation pose above the table (default: the pose documented in the module)."""
    return pose.camera(intrinsics)


def mujoco_camera_quat(camera: CameraModel) -> np.ndarray:
    """Quaternion (w, x, y, z) of the MuJoCo camera frame (x right, y up, looking along -z)."""
    frame = camera.R @ np.diag([1.0, -1.0, -1.0])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, frame.ravel())
    return quat


def add_camera(
    spec: mujoco.MjSpec, camera: CameraModel, name: str = "l515", body: mujoco.MjsBody | None = None,
) -> mujoco.MjsCamera:
    """Add a camera with ``camera``'s pinhole intrinsics; returns it.

    Its pose is ``camera``'s, taken in the frame of ``body`` (a wrist, so the camera rides on
    it), or of the world when ``body`` is None (a fixed camera).
    """
    k = camera.intrinsics
    parent = spec.worldbody if body is None else body
    cam = parent.add_camera(name=name, pos=list(camera.position_m), quat=mujoco_camera_quat(camera).tolist())
    cam.resolution = [k.width, k.height]
    cam.sensor_size = [k.width * SENSOR_PIXEL_PITCH_M, k.height * SENSOR_PIXEL_PITCH_M]
    cam.focal_pixel = [k.fx, k.fy]
    # MuJoCo's principal offset is measured from the image centre, positive to the left / up.
    cam.principal_pixel = [(k.width - 1) / 2 - k.cx, (k.height - 1) / 2 - k.cy]
    return cam


def camera_in_world(model: mujoco.MjModel, data: mujoco.MjData, name: str, intrinsics: Intrinsics) -> CameraModel:
    """The named camera's model at its current world pose (``data``'s kinematics; after ``mj_forward``)."""
    cam = model.camera(name).id
    rotation = data.cam_xmat[cam].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
    return CameraModel.at_pose(intrinsics, data.cam_xpos[cam], rotation)


@dataclass(frozen=True)
class DepthNoise(Validated):
    """An RGB-D degradation model; the shipped L515-like values are ``[noise.l515]`` of ``sim/scenarios.toml``."""

    sigma_base_mm: float
    """Range-independent Gaussian depth noise, mm (1 sigma)."""
    sigma_quadratic_mm: float
    """Range-dependent part: sigma = base + this * (z / 1 m)^2, mm."""
    blob_rate: float
    """Mean number (Poisson) of missing-pixel blobs per frame."""
    blob_radius_px: tuple[float, float]
    """Range of blob radii, px (uniform)."""
    edge_jump_mm: float
    """A pixel whose depth differs from a 4-neighbour's by more than this lies on an edge, mm."""
    edge_dropout: float
    """Probability that an edge pixel has no depth (L515 drops mixed returns at silhouettes)."""
    rgb_sigma: float
    """Gaussian colour noise, 8-bit levels."""

    def validate(self) -> "DepthNoise":
        for attr in ("sigma_base_mm", "sigma_quadratic_mm", "blob_rate", "edge_jump_mm", "rgb_sigma"):
            if not getattr(self, attr) >= 0:
                raise DesignError(f"noise.{attr}", getattr(self, attr), "must be >= 0")
        if not 0 <= self.edge_dropout <= 1:
            raise DesignError("noise.edge_dropout", self.edge_dropout, "must lie in [0, 1]")
        low, high = self.blob_radius_px
        if not 0 < low <= high:
            raise DesignError("noise.blob_radius_px", self.blob_radius_px, "must be 0 < min <= max")
        return self


def depth_edges(depth_m: np.ndarray, jump_m: float) -> np.ndarray:
    """Pixels whose depth jumps by more than ``jump_m`` to a 4-neighbour (bool, H x W)."""
    edges = np.zeros(depth_m.shape, dtype=bool)
    dv = np.abs(np.diff(depth_m, axis=0)) > jump_m
    dh = np.abs(np.diff(depth_m, axis=1)) > jump_m
    edges[1:] |= dv
    edges[:-1] |= dv
    edges[:, 1:] |= dh
    edges[:, :-1] |= dh
    return edges


def apply_noise(rgb: np.ndarray, depth_m: np.ndarray, noise: DepthNoise, rng: np.random.Generator):
    """A noisy copy of an RGB-D frame: Gaussian depth noise growing with range, missing blobs and edges.

    Pixels without depth (<= 0) stay missing (0): noise is added to returns only.
    """
    depth = depth_m.astype(np.float64)
    sigma_m = mm_to_m(noise.sigma_base_mm + noise.sigma_quadratic_mm * depth**2)
    noisy = depth + rng.standard_normal(depth.shape) * sigma_m
    missing = depth <= 0
    if noise.edge_dropout > 0:
        missing |= depth_edges(depth, mm_to_m(noise.edge_jump_mm)) & (rng.random(depth.shape) < noise.edge_dropout)
    for _ in range(rng.poisson(noise.blob_rate)):
        missing |= _blob(depth.shape, rng, noise.blob_radius_px)
    noisy[missing] = 0.0
    noisy_rgb = np.clip(rgb.astype(np.float64) + rng.standard_normal(rgb.shape) * noise.rgb_sigma, 0, 255)
    return noisy_rgb.astype(np.uint8), noisy.astype(np.float32)


def _blob(shape, rng: np.random.Generator, radius_range_px) -> np.ndarray:
    """One elliptic missing-pixel blob at a random place, size and orientation (bool, H x W)."""
    r0, c0 = rng.uniform(0, shape[0]), rng.uniform(0, shape[1])
    radius = rng.uniform(*radius_range_px)
    aspect = rng.uniform(0.5, 1.0)
    angle = rng.uniform(0, np.pi)
    lo_r, hi_r = max(int(r0 - radius) - 1, 0), min(int(r0 + radius) + 2, shape[0])
    lo_c, hi_c = max(int(c0 - radius) - 1, 0), min(int(c0 + radius) + 2, shape[1])
    dr, dc = np.ogrid[lo_r - r0:hi_r - r0, lo_c - c0:hi_c - c0]
    a = dr * np.cos(angle) + dc * np.sin(angle)
    b = -dr * np.sin(angle) + dc * np.cos(angle)
    mask = np.zeros(shape, dtype=bool)
    mask[lo_r:hi_r, lo_c:hi_c] = (a / radius) ** 2 + (b / (radius * aspect)) ** 2 <= 1
    return mask


@dataclass(frozen=True)
class RgbdFrame:
    """One RGB-D observation with the camera model it was taken with."""

    rgb: np.ndarray
    """Colour image, (H, W, 3) uint8."""
    depth_m: np.ndarray
    """Metric z-depth, (H, W) float32, m; 0 where the sensor has no return."""
    camera: CameraModel
    """The camera that took it (intrinsics and world pose)."""


class RgbdRenderer:
    """Offscreen RGB and metric-depth rendering of one named camera; use as a context manager.

    A frame carries ``camera`` for a camera fixed in the world; for one riding on a body, the
    camera's world pose at render time (:func:`camera_in_world`) with ``camera``'s intrinsics.
    """

    def __init__(self, model: mujoco.MjModel, camera: CameraModel, camera_name: str = "l515"):
        k = camera.intrinsics
        cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera_name)
        if cam_id < 0:
            raise UnknownNameError("camera", camera_name, [model.camera(i).name for i in range(model.ncam)])
        self.model, self.camera, self.camera_name = model, camera, camera_name
        self.moving = bool(model.cam_bodyid[cam_id] != 0)
        try:
            self._renderer = mujoco.Renderer(model, k.height, k.width)
        except (mujoco.FatalError, RuntimeError) as exc:
            raise SimulationError(f"offscreen rendering is unavailable ({exc}); set MUJOCO_GL=egl (or osmesa) "
                                  "before mujoco is imported") from None
        self._far_m = model.vis.map.zfar * model.stat.extent

    def render(self, data: mujoco.MjData) -> RgbdFrame:
        """Render the current state: colour and metric z-depth (0 beyond the far plane)."""
        renderer = self._renderer
        renderer.disable_depth_rendering()
        renderer.update_scene(data, self.camera_name)
        rgb = renderer.render()
        renderer.enable_depth_rendering()
        renderer.update_scene(data, self.camera_name)
        depth = renderer.render()
        renderer.disable_depth_rendering()
        depth = np.where(depth >= 0.999 * self._far_m, 0.0, depth).astype(np.float32)
        camera = (
            camera_in_world(self.model, data, self.camera_name, self.camera.intrinsics) if self.moving else self.camera
        )
        return RgbdFrame(rgb=rgb, depth_m=depth, camera=camera)

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> "RgbdRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

