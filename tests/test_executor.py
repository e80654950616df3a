"""The executor on a real routing scene (UR10-like arm, MuJoCo) and the events that stop a trial (reason C).

Grasp-lost detection, the event that ends most baseline trials, fires when the cable leaves the jaws and not while
they hold it. The sequences are made here, not by the planner: a grasp of one cable node (placed from the settled
truth, which only the test reads; the executor sees the sequence alone), a carry along the cable towards its free
end and a release. A short carry keeps the cable in the slack jaws; a long one drags the cable through them until
its free end leaves them.
"""

from __future__ import annotations

import imageio.v3 as iio
import numpy as np
import pytest

from nailkit.cables import load_cable
from nailkit.geometry.design import default_design
from nailkit.frames import line_yaw
from nailkit.planning.hand import hand_parameters
from nailkit.planning.plan import Sequence
from nailkit.planning.primitives import Adjust, Grasp, Release, timed_waypoints
from nailkit.planning.settings import PlannerSettings
from nailkit.routing.executor import Executor, ExecutorSettings, TrialStopped, held_window_s
from nailkit.sim.cable import flex_vertices
from nailkit.routing_world.routing_scene import build_routing_scene
from nailkit.routing_world.scenario import Scenario
from nailkit.sim.video import VideoRecorder
from nailkit.routing_world.world import CABLE_NAME

SCENARIO = Scenario(seed=1, n_slots=1)
"""A usb-6mm cable of 0.4 m on the table (28 flex vertices), one slot (not used)."""


@pytest.fixture
def scene():
    return build_routing_scene(SCENARIO, default_design())


def carry(scene, vertex: int, carry_m: float, beside_m: float = 0.0) -> Sequence:
    """Grasp the cable's ``vertex`` (0: the fixed end) with the slack stroke, carry it ``carry_m`` along the cable
    towards its free end (lifted by the grasp's lift), lower, release. ``beside_m``: grasp that far beside the
    cable instead (the jaws close on the table)."""
    settings, cable = PlannerSettings(), load_cable(SCENARIO.cable)
    truth = scene.world.truth
    hand = hand_parameters(scene.hand.design, cable, truth.cable_length_m / 2, settings)
    line = truth.centreline_m
    direction = line[vertex + 1] - line[vertex - 1]
    direction = np.array([direction[0], direction[1], 0.0]) / np.linalg.norm(direction[:2])
    beside = np.array([-direction[1], direction[0], 0.0])
    x, y, _ = line[vertex] + beside_m * beside
    grasp_z = hand.h_g_m  # nail tips on the table (z = 0)
    primitives = (
        Grasp(slot=1, stroke_mm=hand.slack_stroke_mm, node=vertex + 1, position_m=(float(x), float(y), grasp_z),
              yaw_rad=line_yaw(direction), open_stroke_mm=hand.open_stroke_mm,
              approach_height_m=settings.approach_height_m, lift_m=settings.lift_m),
        Adjust(slot=1, stroke_mm=hand.slack_stroke_mm, translation_m=tuple(float(v) for v in carry_m * direction),
               lower_to_m=grasp_z),
        Release(slot=1, stroke_mm=hand.open_stroke_mm, lift_to_m=grasp_z + settings.approach_height_m),
    )
    return Sequence(primitives, timed_waypoints(primitives, settings))


class PhaseLog:
    """The executor's ``phase_end`` hook: per ended phase, the jaws' contact count on the cable and the distance from
    the TCP to the nearest cable vertex, m (truth, for the test's checks only)."""

    def __init__(self, scene):
        self.scene, self.ended = scene, {}

    def __call__(self, label: str, data) -> None:
        self.ended[label] = (sum(c.count for c in self.scene.contacts(data).values()), self.tcp_to_cable_m(data))

    def tcp_to_cable_m(self, data) -> float:
        vertices = flex_vertices(self.scene.model, data, f"{CABLE_NAME}_flex")
        return float(np.linalg.norm(vertices - data.site_xpos[self.scene.hand.tcp_site], axis=1).min())


def test_a_held_cable_carried_and_released_raises_nothing(scene):
    log = PhaseLog(scene)
    executor = Executor(scene, phase_end=log)
    executor.run_sequence(carry(scene, vertex=14, carry_m=0.05))
    executor.end_phase()
    assert list(log.ended) == ["start", "approach grasp_1", "grasp_1", "adjust_1", "release_1"]
    contacts, distance_m = log.ended["adjust_1"]
    assert contacts > 0 and distance_m < 0.01  # the jaws still hold the cable where the carry ends
    assert executor.n_grasps == 1 and executor.peak_squeeze_n > 0


def test_a_cable_pulled_out_of_the_jaws_stops_the_trial_as_grasp_lost(scene):
    log = PhaseLog(scene)
    executor = Executor(scene, phase_end=log)
    sequence = carry(scene, vertex=20, carry_m=0.3)  # 0.3 m past a vertex 0.1 m from the free end
    t0 = float(scene.data.time)
    with pytest.raises(TrialStopped) as stopped:
        executor.run_sequence(sequence)
    event = stopped.value.event
    assert (event.kind, event.primitive) == ("grasp_lost", "adjust_1"), event
    assert log.ended["grasp_1"][0] > 0  # the jaws had the cable when the carry began
    assert log.tcp_to_cable_m(scene.data) > 0.02  # and it has left them
    start, end = held_window_s(sequence)
    assert t0 + start < event.time_s < t0 + end + executor.settings.reference_window_s + 1.0  # 1 s: the move there
    assert f"for {executor.settings.grasp_lost_s} s" in event.message


def test_jaws_closed_beside_the_cable_stop_during_the_grasp_and_the_video_shows_it(scene, tmp_path):
    video = tmp_path / "grasp.gif"
    recorder = VideoRecorder(video, scene.model, fps=5)
    executor = Executor(scene, recorder=recorder)
    t0 = float(scene.data.time)
    with pytest.raises(TrialStopped) as stopped:
        executor.run_sequence(carry(scene, vertex=14, carry_m=0.05, beside_m=0.08))
    recorder.close()
    event = stopped.value.event
    assert (event.kind, event.primitive) == ("grasp_lost", "grasp_1"), event
    frames = iio.imread(video, index=None)
    assert len(frames) == recorder.frames == pytest.approx(5 * (event.time_s - t0), abs=2)
    assert np.ptp(np.asarray(frames[-1][..., :3], dtype=float)) > 100  # a picture, not a blank



def test_simulated_time_past_the_limit_stops_the_trial_as_time_limit(scene):
    executor = Executor(scene, ExecutorSettings(time_limit_s=1.5))
    with pytest.raises(TrialStopped) as stopped:
        executor.wait(3.0, "settle")  # the scene starts at 0.6 s, its cable settled
    event = stopped.value.event
    assert (event.kind, event.primitive) == ("time_limit", "settle") and 1.5 < event.time_s < 1.52


@pytest.mark.parametrize("target_m, why", [
    ((3.0, 0.0, 0.3), "unreachable"),  # 3 m out: the IK finds no pose
    ((0.0, 0.0, -0.2), "blocked"),  # the tool 0.2 m into the table: the arm falls behind its reference
])
def test_a_target_the_arm_cannot_reach_stops_the_trial_as_ik_unreachable(scene, target_m, why):
    executor = Executor(scene)
    with pytest.raises(TrialStopped) as stopped:
        executor.move_to(target_m, 0.0, "observe")
    event = stopped.value.event
    assert (event.kind, event.primitive) == ("ik_unreachable", "observe") and why in event.message, event


def test_the_jaws_window_holds_what_lies_between_the_plates_above_the_nail_tips(scene):
    """A slack-held cable may slide between the plates touching nothing: the window, not a contact, says it is held."""
    import mujoco

    hand, data = scene.hand, scene.data
    mujoco.mj_forward(scene.model, data)
    design, stroke = hand.design, hand.stroke_mm(data) / 1000
    half_span, tips, top = design.span_mm / 2000, (design.inner_radius_mm + design.tip_thickness_mm) / 1000, \
        design.gripper.pad_height_mm / 1000
    rotation, tcp = data.site_xmat[hand.tcp_site].reshape(3, 3), data.site_xpos[hand.tcp_site]

    def holds(*tool_m):  # a point given in the tool frame (x closing, y along the span, z towards the nail tips)
        return hand.window_holds(data, (tcp + rotation @ np.array(tool_m))[None, :])

    assert holds(0.0, 0.0, 0.0) and holds(0.0, 0.0, -0.9 * top) and holds(0.0, 0.0, 0.9 * tips)
    assert holds(0.45 * stroke, 0.9 * half_span, 0.0)
    assert not holds(0.55 * stroke, 0.0, 0.0) and not holds(0.0, 1.1 * half_span, 0.0)
    assert not holds(0.0, 0.0, 1.1 * tips) and not holds(0.0, 0.0, -1.1 * top)
