"""Trial video from a fixed overview camera.

:func:`add_overview_camera` is a world part (``world_spec(..., parts=[add_overview_camera])``):
a fixed camera in front of the table looking down at it obliquely (about 40 deg below the
horizontal), seeing the whole workspace and the arm above it. :class:`VideoRecorder` is
called from the stepping loop (``recorder.maybe_capture(model, data, label)`` every step or
every control step): it renders a frame whenever ``1 / fps`` of simulated time has passed,
draws the caption (e.g. the robot), ``label`` (the running primitive) and the simulated time on it, and writes:
  ``.mp4``: H.264 through imageio-ffmpeg, streamed to disk (no frames kept in memory);
  ``.gif``: Pillow, looping; frames are kept as palette images until the file is closed
            (about 0.3 MB per 640 x 480 frame).
At most :data:`MAX_VIDEO_FRAMES` frames are captured (later calls are counted, not drawn).
The file is written to a temporary sibling and renamed on :meth:`VideoRecorder.close`, so
an interrupted trial leaves no partial video. Rendering needs ``MUJOCO_GL=egl`` (or osmesa)
set before mujoco is imported; each frame costs a CPU render (tens of ms at 640 x 480).
The top-view still of the final state is :mod:`nailkit.routing_world.top_view`.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import mujoco
import numpy as np

from nailkit.camera_model import CameraModel, Intrinsics
from nailkit.errors import DesignError, SimulationError
from nailkit.files import atomic_path, check_folder
from nailkit.sim.camera import add_camera
from nailkit.tolerances import TOL

OVERVIEW_CAMERA = "overview"
VIDEO_FORMATS = (".mp4", ".gif")
DEFAULT_FPS = 15.0
"""Default video frame rate, frames per simulated second."""
DEFAULT_SIZE_PX = (640, 480)
"""Default video frame (width, height), px."""
MAX_VIDEO_FRAMES = 1800
"""Frame cap of one video: 2 min of simulated time at the default frame rate."""
OVERVIEW_FOV_DEG = (60.0, 47.0)
"""Horizontal and vertical field of view of the overview camera, deg."""


def overview_camera(size_px: tuple[int, int] = DEFAULT_SIZE_PX, eye_m=(0.0, 0.8, 0.65),
                    target_m=(0.0, -0.02, 0.02)) -> CameraModel:
    """The overview camera: across the table from the arm's base (world +y; the base stands at -y), looking at
    the workspace obliquely, so that the arm reaches in from behind the work rather than between it and the camera."""
    intrinsics = Intrinsics.from_fov(int(size_px[0]), int(size_px[1]), *OVERVIEW_FOV_DEG)
    return CameraModel.looking_at(intrinsics, eye_m, target_m, up_hint=(0.0, 0.0, 1.0))


def add_overview_camera(spec: mujoco.MjSpec, camera: CameraModel | None = None) -> mujoco.MjsCamera:
    """Add the fixed overview camera (named :data:`OVERVIEW_CAMERA`) and make the offscreen buffer fit it."""
    camera = camera or overview_camera()
    k = camera.intrinsics
    spec.visual.global_.offwidth = max(spec.visual.global_.offwidth, k.width)
    spec.visual.global_.offheight = max(spec.visual.global_.offheight, k.height)
    return add_camera(spec, camera, OVERVIEW_CAMERA)


def video_format(path: str | Path) -> str:
    """``.mp4`` or ``.gif`` from the file name; raises :class:`DesignError` for other names."""
    suffix = Path(path).suffix.lower()
    if suffix not in VIDEO_FORMATS:
        raise DesignError("video", str(path), f"must end in {' or '.join(VIDEO_FORMATS)}")
    return suffix


def draw_label(rgb: np.ndarray, text: str) -> np.ndarray:
    """A copy of an RGB frame (H, W, 3) with ``text`` in white on a dark band at the top left."""
    from PIL import Image, ImageDraw, ImageFont

    image = Image.fromarray(np.ascontiguousarray(rgb))
    if text:
        draw = ImageDraw.Draw(image)
        font = ImageFont.load_default(size=max(12, image.height // 24))
        left, top, right, bottom = draw.textbbox((8, 6), text, font=font)
        draw.rectangle((left - 4, top - 3, right + 4, bottom + 3), fill=(20, 20, 20))
        draw.text((8, 6), text, fill=(255, 255, 255), font=font)
    return np.asarray(image)


class _Discard(Exception):
    """Unwinds the recorder's resources without writing the file."""


class VideoRecorder:
    """Frames of one camera at a fixed simulated frame rate, written as MP4 or GIF (use ``with``).

    Leaving the ``with`` block normally writes the file; leaving it by an exception discards it.
    """

    def __init__(self, path: str | Path, model: mujoco.MjModel, fps: float = DEFAULT_FPS,
                 camera_name: str = OVERVIEW_CAMERA, max_frames: int = MAX_VIDEO_FRAMES, show_time: bool = True,
                 caption: str = ""):
        self.format = video_format(path)
        if not fps > 0:
            raise DesignError("fps", fps, "must be > 0 frames per second")
        if not (isinstance(max_frames, int) and 1 <= max_frames <= MAX_VIDEO_FRAMES):
            raise DesignError("max_frames", max_frames, f"must be an integer in 1..{MAX_VIDEO_FRAMES}")
        camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera_name)
        if camera_id < 0:
            raise DesignError("camera_name", camera_name, "no camera of that name in the model (add_overview_camera)")
        width, height = (int(v) for v in model.cam_resolution[camera_id])
        if width % 2 or height % 2:
            raise DesignError("video size", (width, height), "must be even (H.264 needs it)")
        self.path, self.fps, self.max_frames, self.show_time = check_folder(path), float(fps), max_frames, show_time
        self.caption = caption
        """Text drawn before every frame's label (e.g. the robot), or empty."""
        self.camera_name, self.size_px, self._model = camera_name, (width, height), model
        self.frames = 0
        """Frames written so far."""
        self.skipped = 0
        """Capture times passed after the frame cap was reached."""
        self._next_time = None
        self._gif: list = []
        self._stack = contextlib.ExitStack()
        try:
            self._renderer = mujoco.Renderer(model, height, width)
        except (mujoco.FatalError, RuntimeError, ValueError) as exc:
            raise SimulationError(
                f"offscreen rendering of {width} x {height} px is unavailable ({exc}); set "
                "MUJOCO_GL=egl before mujoco is imported, and offwidth/offheight >= the size"
            ) from None
        self._stack.callback(self._renderer.close)
        self._writer = None
        try:
            self._tmp = self._stack.enter_context(atomic_path(self.path))
            if self.format == ".mp4":
                import imageio.v2 as imageio

                self._writer = imageio.get_writer(self._tmp, format="FFMPEG", fps=self.fps, codec="libx264",
                                                  pixelformat="yuv420p", quality=7, macro_block_size=2,
                                                  ffmpeg_log_level="error")
        except BaseException:
            self.abort()
            raise

    @property
    def truncated(self) -> bool:
        """True if the frame cap cut the video short."""
        return self.skipped > 0

    def maybe_capture(self, model: mujoco.MjModel, data: mujoco.MjData, label: str = "") -> bool:
        """Capture a frame if ``1 / fps`` of simulated time has passed since the last one; True if it did.

        ``model`` must be the model the recorder was made for (the renderer is bound to it).
        """
        if model is not self._model:
            raise DesignError("model", "another MjModel", "must be the model the recorder was made for")
        if self._next_time is not None and data.time < self._next_time - TOL.time_s:
            return False
        # keep the schedule (frames 1 / fps apart in simulated time), unless time jumped past it
        step = 1.0 / self.fps
        self._next_time = data.time + step if self._next_time is None else self._next_time + step
        if self._next_time <= data.time:
            self._next_time = data.time + step
        if self.frames >= self.max_frames:
            self.skipped += 1
            return False
        self.capture(data, label)
        return True

    def capture(self, data: mujoco.MjData, label: str = "") -> None:
        """Render the current state now and append it (counts against the frame cap)."""
        self._renderer.update_scene(data, self.camera_name)
        text = f"{label}   t = {data.time:.2f} s" if self.show_time else label
        text = f"{self.caption}: {text}" if self.caption else text
        frame = draw_label(self._renderer.render(), text.strip())
        if self._writer is not None:
            self._writer.append_data(frame)
        else:
            from PIL import Image

            self._gif.append(Image.fromarray(frame).quantize(colors=255))
        self.frames += 1

    def close(self) -> None:
        """Finish the file and move it into place (raises if no frame was captured)."""
        try:
            if self.frames == 0:
                raise SimulationError(f"{self.path}: no video frame was captured")
            if self._writer is not None:
                self._writer.close()
                self._writer = None
            else:
                self._gif[0].save(self._tmp, format="GIF", save_all=True, append_images=self._gif[1:],
                                  duration=int(round(1000 / self.fps)), loop=0)
                self._gif = []
        except BaseException:
            self.abort()
            raise
        self._stack.close()

    def abort(self) -> None:
        """Discard the video (the target file is left as it was)."""
        if self._writer is not None:
            with contextlib.suppress(Exception):
                self._writer.close()
            self._writer = None
        self._gif = []
        with contextlib.suppress(_Discard):  # atomic_path removes the temporary file, the renderer closes
            self._stack.__exit__(_Discard, _Discard(), None)

    def __enter__(self) -> "VideoRecorder":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
