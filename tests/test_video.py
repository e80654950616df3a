"""Trial video: overview camera, labelled frames, MP4 / GIF written atomically and capped; top view."""

from __future__ import annotations

import imageio.v2 as imageio
import imageio.v3 as iio
import mujoco
import numpy as np
import pytest

from nailkit.errors import DesignError
from nailkit.routing.score import score_truth
from nailkit.routing_world.scenario import Scenario
from nailkit.routing_world.top_view import write_top_view
from nailkit.sim.video import (DEFAULT_SIZE_PX, OVERVIEW_CAMERA, VideoRecorder, add_overview_camera, draw_label,
                               overview_camera)
from nailkit.routing_world.world import build_world


@pytest.fixture(scope="module")
def world():
    return build_world(Scenario(seed=2, n_slots=2), parts=[add_overview_camera], settle_s=0.05)


def run(world, recorder, seconds: float) -> int:
    """Step the world for ``seconds``, offering every step to the recorder; returns the frames taken."""
    taken = 0
    for i in range(int(round(seconds / world.model.opt.timestep))):
        mujoco.mj_step(world.model, world.data)
        taken += recorder.maybe_capture(world.model, world.data, "settle" if i < 50 else "guide_1")
    return taken


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_video_of_a_settling_world_reads_back(world, tmp_path, suffix):
    path = tmp_path / f"trial{suffix}"
    with VideoRecorder(path, world.model, fps=20) as recorder:
        taken = run(world, recorder, 0.3)
        assert not path.exists()  # written only when complete
    assert taken == recorder.frames == 6 and not recorder.truncated
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # no temporary file left
    if suffix == ".mp4":
        reader = imageio.get_reader(path)
        frames = [reader.get_data(i) for i in range(reader.count_frames())]
        reader.close()
    else:
        frames = list(iio.imread(path, index=None))
    width, height = DEFAULT_SIZE_PX
    assert len(frames) == taken and frames[0].shape[:2] == (height, width)
    assert np.ptp(np.asarray(frames[-1][..., :3], dtype=float)) > 100  # a real picture, not a blank


def test_label_changes_the_top_left_pixels(world):
    renderer = mujoco.Renderer(world.model, DEFAULT_SIZE_PX[1], DEFAULT_SIZE_PX[0])
    renderer.update_scene(world.data, OVERVIEW_CAMERA)
    frame = renderer.render()
    renderer.close()
    plain, guide, insert = draw_label(frame, ""), draw_label(frame, "guide_1"), draw_label(frame, "insert_2")
    assert np.array_equal(plain, frame)
    changed = np.any(guide != plain, axis=2)
    assert changed.sum() > 200 and not changed[frame.shape[0] // 4:].any()  # only in the label band
    assert np.any(guide != insert)


def test_frame_cap_and_aborted_video(world, tmp_path):
    path = tmp_path / "capped.mp4"
    with VideoRecorder(path, world.model, fps=50, max_frames=3) as recorder:
        run(world, recorder, 0.2)
    assert recorder.frames == 3 and recorder.truncated
    reader = imageio.get_reader(path)
    assert reader.count_frames() == 3
    reader.close()
    before = path.read_bytes()
    with pytest.raises(RuntimeError, match="boom"):
        with VideoRecorder(path, world.model, fps=50) as recorder:
            run(world, recorder, 0.05)
            raise RuntimeError("boom")
    assert path.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["capped.mp4"]


def test_bad_video_requests_name_the_parameter(world, tmp_path):
    with pytest.raises(DesignError, match="video"):
        VideoRecorder(tmp_path / "trial.avi", world.model)
    with pytest.raises(DesignError, match="camera_name"):
        VideoRecorder(tmp_path / "trial.mp4", world.model, camera_name="nope")
    with pytest.raises(DesignError, match="max_frames"):
        VideoRecorder(tmp_path / "trial.mp4", world.model, max_frames=10**9)
    assert list(tmp_path.iterdir()) == []


def test_top_view_of_the_final_state(world, tmp_path):
    truth = world.truth
    path = tmp_path / "final_top.png"
    write_top_view(path, truth.slots, truth.centreline_m, truth.fixed_end_m, score_truth(truth).top_view_marks(),
                   title="seed 2")
    image = iio.imread(path)
    assert image.ndim == 3 and image.shape[0] > 300 and np.ptp(image) > 100
    with pytest.raises(DesignError, match="plot"):
        write_top_view(tmp_path / "final.jpg", truth.slots, truth.centreline_m)


def test_the_overview_camera_sees_the_whole_workspace_past_the_arm():
    from nailkit.routing.trial import trial_design
    from nailkit.sim.arm import ARM_PREFIX
    from nailkit.routing_world.routing_scene import build_routing_scene
    from nailkit.routing_world.scenario import Workspace

    scene = build_routing_scene(Scenario(seed=2, n_slots=2), trial_design(None)[0])
    model, data = scene.model, scene.data
    camera = model.camera(OVERVIEW_CAMERA).id
    eye = data.cam_xpos[camera].copy()
    arm_bodies = {model.body(i).id for i in range(model.nbody) if model.body(i).name.startswith(ARM_PREFIX)}
    assert arm_bodies
    ws = Workspace()
    hit = np.zeros(1, dtype=np.int32)
    for x in np.linspace(*ws.x_range_m, 5):
        for y in np.linspace(*ws.y_range_m, 5):
            target = np.array([x, y, 0.0])
            direction = target - eye
            mujoco.mj_ray(model, data, eye, direction / np.linalg.norm(direction), None, 1, -1, hit)
            assert hit[0] >= 0 and model.geom_bodyid[hit[0]] not in arm_bodies, (
                f"the arm hides the table at ({x:.2f}, {y:.2f})"
            )
    corners = np.array([[x, y, 0.0] for x in ws.x_range_m for y in ws.y_range_m])
    uv = overview_camera().project(corners)
    assert np.all((uv >= 0) & (uv < DEFAULT_SIZE_PX)), "the workspace is not all in the frame"


def test_a_trial_that_errors_raises_its_own_error_and_leaves_no_video(tmp_path, monkeypatch):
    """Before, the recorder's close (no frame captured) replaced the trial's error with 'no video frame'."""
    import nailkit.routing.trial as trial

    def broken(*args, **kwargs):
        raise RuntimeError("the trial's own error")

    monkeypatch.setattr(trial, "_execute", broken)
    video = tmp_path / "trial.mp4"
    with pytest.raises(RuntimeError, match="the trial's own error"):
        trial.run_trial(trial.TrialConfig(seed=1, n_slots=1, video=str(video)))
    assert list(tmp_path.iterdir()) == []
