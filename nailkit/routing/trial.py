"""One end-to-end routing trial (single-grasp or the pick-and-place baseline): observe, perceive, plan, execute, score.

:func:`run_trial` is a pure function of its :class:`TrialConfig` (JSON-able, picklable) that
returns a :class:`~nailkit.routing.record.TrialRecord`, so a benchmark can map it over tasks.
Flow: build the seeded routing scene (arm at home, cable settled); move the arm to the
observation pose; render RGB-D from the wrist camera (the scenario's sensor noise, one frame
index per observation); the camera model from the arm's own kinematics at the measured joint
angles (the floating robot: from its flange's measured pose); perceive (never the simulator's truth); plan. While the
plan has adjust steps: execute
them, re-observe, re-plan (the planner caps the rounds). Then the routing sequence (grasp,
offset / guide / insert per slot, release), a retreat to the home pose, and the cable settles.
The jaws' force limit is the plan's gripper force (its tight squeeze, within the gripper's settable
range), set once per plan as a real gripper is: slack and tight mode differ in stroke only.
Pick-and-place (the same arm and gripper with flat pads instead of the nails): for slot j = 1..K
observe, perceive, plan slot j, pinch (the jaws' force limit set to the plan's squeeze, at least
the gripper's smallest settable force, as above, and commanded below the cable so they squeeze with it),
place, release; one grasp per slot. The next observation follows the cable (:mod:`nailkit.routing.view`): the
fixed observation pose re-centred on the previously perceived chain and that chain as the plan carried it
(perception's and the plan's figures only).
The score reads the truth only: the settled flex vertices and the slots; it is also taken at the end
of every phase (the record's ``phase_trace``, :mod:`nailkit.routing.trace`), which names the phase
an A or B failure happened in. An error of
perception or planning, or an executor event, ends the trial as reason C with its evidence.
Every knob of the layout, the planners, the executor, the scene and the scorer comes from the config's
:class:`~nailkit.routing.settings.RoutingSettings` (the variant), which the record carries whole.
Same config, same record apart from the wall time.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from nailkit.checks import Validated
from nailkit.errors import DesignError, PerceptionError, PlanningError
from nailkit.planning.hand import grip_force_n
from nailkit.planning.plan import PICK_AND_PLACE, SINGLE_GRASP, STRATEGIES, Sequence
from nailkit.provenance import process_provenance
from nailkit.routing.record import DesignRef, TrialMetrics, TrialRecord, make_record
from nailkit.routing.score import TrialEvent, slot_floors_m
from nailkit.routing.settings import RoutingSettings
from nailkit.routing.trace import phase_state
from nailkit.routing.view import carried_chain, expected_points, look_again_towards, looked_towards, observation_pose
from nailkit.routing_world.robots import ROBOTS, UR10
from nailkit.routing_world.scenario import Scenario
from nailkit.units import m_to_mm

SETTLE_AFTER_S = 1.0
"""Time the cable settles after the retreat, before scoring, s."""


@dataclass(frozen=True)
class TrialConfig(Validated):
    """What one trial runs (JSON-able: plain strings and numbers)."""

    seed: int
    """Scenario seed (layout and sensor noise)."""
    cable: str = Scenario.cable
    """Cable catalogue name."""
    n_slots: int = Scenario.n_slots
    """Number of slots K."""
    design: str | None = None
    """Nail design TOML path or shipped name (None: the shipped default design)."""
    noise: str = "l515"
    """Depth-noise model ("none" or a model of ``sim/scenarios.toml``)."""
    robot: str = UR10
    """"ur10" (the UR10-like arm) or "floating" (the hand on a mocap weld, :mod:`nailkit.routing_world.floating`)."""
    strategy: str = SINGLE_GRASP
    """Planner strategy."""
    video: str | None = None
    """Write the overview video here (.mp4 or .gif), or None."""
    out_dir: str | None = None
    """Keep the plan JSON, the perception overlay and the final top view in this folder, or None."""
    scenario_set: str | None = None
    """Take the scene of this seed from a scenario set of ``sim/scenarios.toml`` (its layout rules and
    near-slot choice, instead of the settings' layout; cable, slots and noise must match), or None: the scene of
    this seed under the settings' declared layout."""
    settings: RoutingSettings = field(default_factory=RoutingSettings)
    """The variant: layout, planner, executor, scene and score settings (:mod:`nailkit.routing.settings`)."""

    @classmethod
    def from_scenario_set(cls, name: str, index: int, **choices) -> "TrialConfig":
        """The config of scene ``index`` of scenario set ``name``."""
        from nailkit.routing_world.scenario import scenario_set

        scene = scenario_set(name)[index]
        return cls(seed=int(scene.seed), cable=scene.cable, n_slots=scene.n_slots, noise=scene.noise,
                   scenario_set=name, **choices)

    def validate(self) -> "TrialConfig":
        if self.robot not in ROBOTS:
            raise DesignError("robot", self.robot, f"must be one of {', '.join(ROBOTS)}")
        if self.strategy not in STRATEGIES:
            raise DesignError("strategy", self.strategy, f"must be one of {', '.join(STRATEGIES)}")
        return self

    def to_dict(self) -> dict:
        """Plain JSON-able data; ``settings`` whole (:meth:`RoutingSettings.to_dict`)."""
        out = {k: v for k, v in asdict(self).items() if k != "settings"}
        return {**out, "settings": self.settings.to_dict()}

    @classmethod
    def from_dict(cls, data: dict) -> "TrialConfig":
        """The config of :meth:`to_dict`'s output."""
        values = dict(data)
        settings = RoutingSettings.from_dict(values.pop("settings", {}))
        return cls(**values, settings=settings)


def _scenario(config: TrialConfig):
    from nailkit.routing_world.scenario import scenario_set

    if config.scenario_set is None:
        return config.settings.declared_layout().scenario(config.seed, config.cable, config.n_slots, config.noise)
    wanted = (config.seed, config.cable, config.n_slots, config.noise)
    for scene in scenario_set(config.scenario_set):
        if (scene.seed, scene.cable, scene.n_slots, scene.noise) == wanted:
            return scene
    raise DesignError("scenario_set", config.scenario_set, f"has no scene with seed, cable, slots, noise = {wanted}")


def trial_design(name_or_path: str | None):
    """(NailDesign, DesignRef with the export manifest's ``inputs_sha256``) of a design file or shipped name
    (None: the shipped default design)."""
    from nailkit.geometry.design import default_design, design_path, load_design
    from nailkit.geometry.export import inputs_digest

    design = default_design() if name_or_path is None else load_design(name_or_path)
    return design, DesignRef(design.name, inputs_digest(design, design_path(name_or_path or design.name)))


@dataclass(frozen=True)
class BenchSettings:
    """What every trial of a benchmark shares (for :func:`bench_trial`)."""

    n_slots: int = TrialConfig.n_slots
    """Slots K of every scene."""
    design: str | None = None
    """Design TOML path or shipped name (None: the shipped default); the tasks' design hash must be its."""
    scenario_set: str | None = None
    """Take each task's scene from this scenario set (its layout rules; the task's seed, cable and noise must be a
    scene of it), or None: the scene under the routing settings' declared layout."""
    routing: RoutingSettings = field(default_factory=RoutingSettings)
    """The variant every trial runs (:mod:`nailkit.routing.settings`)."""


def bench_config(settings: BenchSettings, task) -> TrialConfig:
    """The configuration of one trial of a :class:`nailkit.routing.bench.TrialTask` (what :func:`bench_trial` runs)."""
    return TrialConfig(seed=int(task.seed), cable=task.cable, n_slots=settings.n_slots, design=settings.design,
                       noise=task.noise, robot=task.robot, strategy=task.strategy, scenario_set=settings.scenario_set,
                       settings=settings.routing)


def bench_trial(settings: BenchSettings, task) -> TrialRecord:
    """One trial of a :class:`nailkit.routing.bench.TrialTask`; map ``functools.partial(bench_trial, settings)``."""
    return run_trial(bench_config(settings, task))


class _Observer:
    """Renders the wrist camera at the observation pose and perceives; counts the frames for the noise.

    The slots are fixtures: the first observation detects them, later ones re-estimate only the table and the cable.
    """

    def __init__(self, scene, executor, cable, n_slots: int):
        from nailkit.perception.segmentation import ColourContrastSegmenter
        from nailkit.sim.camera import RgbdRenderer, observation_camera
        from nailkit.routing_world.ik import camera_pose_joints, wrist_camera_model
        from nailkit.routing_world.routing_scene import WRIST_CAMERA

        self.scene, self.executor, self.n_slots = scene, executor, n_slots
        self.q_observe = camera_pose_joints(scene.kinematics, observation_camera(), scene.q_home)
        self.segmenter = ColourContrastSegmenter(cable.rgba[:3])
        self.renderer = RgbdRenderer(
            scene.model, wrist_camera_model(scene.kinematics, self.q_observe, scene.intrinsics), WRIST_CAMERA
        )
        self.frames = 0
        self.frame = None
        """The frame rendered last and its camera model."""
        self.last = None

    def pose(self, expected_m=None, settings=None):
        """The observation's camera pose: the fixed one, or that pose re-centred on ``expected_m`` (N, 3), where
        perception and the plan expect the cable (:mod:`nailkit.routing.view`; ``settings``: the
        :class:`~nailkit.planning.settings.PlannerSettings` whose observe_max_shift_m applies)."""
        from nailkit.sim.camera import CameraPose

        fixed = CameraPose()
        return fixed if expected_m is None else observation_pose(fixed, expected_m, settings.observe_max_shift_m)

    def pose_joints(self, pose):
        """Joint angles that put the wrist camera at ``pose``; None if the arm does not reach it (the fixed pose is
        always reached)."""
        from nailkit.errors import ExecutionError
        from nailkit.sim.camera import CameraPose, observation_camera
        from nailkit.routing_world.ik import camera_pose_joints

        if pose == CameraPose():
            return self.q_observe
        try:
            return camera_pose_joints(self.scene.kinematics, observation_camera(pose, self.scene.intrinsics),
                                      self.q_observe)
        except ExecutionError:
            return None

    def observe(self, expected_m=None, settings=None, stretch_in_view=False):
        """Move to the observation pose (:meth:`pose`; the fixed pose where the arm does not reach it), render,
        perceive; returns the Perception. A cable running out of the image is looked at again from a pose shifted
        towards where it left, and a fixed-end marker not seen towards where the previous observation saw it, up to
        ``settings.observe_looks`` times (:func:`~nailkit.routing.view.looked_towards`). ``stretch_in_view``: a
        cable still running out of the image at the last look (or where the arm reaches no look again) gives the
        chain of its stretch in view (``TaskConfig.free_end_seen`` False) instead of the error."""
        from nailkit.sim.camera import CameraPose

        pose = self.pose(expected_m, settings)
        q = self.pose_joints(pose)
        if q is None:
            pose, q = CameraPose(), self.q_observe
        looks = 0 if settings is None else settings.observe_looks
        for look in range(looks + 1):
            self.executor.move_joints(q, "observe")
            try:
                return self._perceive()
            except PerceptionError as exc:
                towards = look_again_towards(exc, None if self.last is None else self.last[2].fixed_end_m)
                q = None
                if towards is not None and look < looks:
                    pose = looked_towards(CameraPose(), pose, towards, settings.observe_max_shift_m)
                    q = self.pose_joints(pose)
                if q is None:  # no look again left, or none the arm reaches
                    if stretch_in_view and exc.leaves_view_at_m is not None:
                        return self._perceive_frame(cut_at_view_edge=True)
                    raise

    def observe_at_rest(self, expected_m, settings, stretch_in_view=False):
        """:meth:`observe`, then again every ``settings.observe_still_wait_s`` while the perceived node chain moved more
        than ``settings.observe_still_m`` since the look before, at most ``settings.observe_still_looks`` times; the
        last Perception."""
        perception = self.observe(expected_m, settings, stretch_in_view)
        for _ in range(settings.observe_still_looks):
            self.executor.wait(settings.observe_still_wait_s, "observe")
            again = self.observe(expected_m, settings, stretch_in_view)
            before, after = perception.config.node_array, again.config.node_array
            perception = again
            if before.shape == after.shape and np.linalg.norm(after - before, axis=1).max() <= settings.observe_still_m:
                break  # (a chain perceived with another node count has moved)
        return perception

    def _perceive(self):
        """Render the wrist camera where the arm stands and perceive the frame."""
        from nailkit.camera_model import CameraModel
        from nailkit.routing_world.ik import CAMERA_SITE

        frame = self.scene.world.degrade(self.renderer.render(self.scene.data), self.frames)
        self.frames += 1
        camera = CameraModel.at_pose(self.scene.intrinsics, *self.executor.tracker.measured_site_pose(CAMERA_SITE))
        self.frame = (frame, camera)
        return self._perceive_frame()

    def _perceive_frame(self, cut_at_view_edge=False):
        """Perceive the frame rendered last; ``cut_at_view_edge``: a cable running out of it cut at the image's edge
        (:func:`~nailkit.perception.pipeline.perceive`)."""
        from nailkit.perception.pipeline import perceive

        frame, camera = self.frame
        known = self.last[2].slots if self.last is not None else None
        perception = perceive(frame.rgb, frame.depth_m, camera, self.segmenter, self.scene.world.clamp_rgb,
                              n_slots=self.n_slots, known_slots=known, cut_at_view_edge=cut_at_view_edge)
        self.last = (frame.rgb, camera, perception.config)
        return perception

    def seen_cable(self, task) -> tuple[np.ndarray, np.ndarray, object]:
        """Look from where the arm stands (no move): the cable's seen surface points (N, 3) world, m, their heights
        above ``task``'s table plane (N,), m, and the camera model, from one rendered, degraded frame (the mask
        opened by :data:`SEEN_OPENING_PX`)."""
        from scipy import ndimage

        from nailkit.camera_model import CameraModel
        from nailkit.routing_world.ik import CAMERA_SITE

        frame = self.scene.world.degrade(self.renderer.render(self.scene.data), self.frames)
        self.frames += 1
        camera = CameraModel.at_pose(self.scene.intrinsics, *self.executor.tracker.measured_site_pose(CAMERA_SITE))
        # an opening drops the thin lines the colour test finds along the fixtures' shaded edges; the cable is wider
        mask = ndimage.binary_opening(self.segmenter.segment(frame.rgb), structure=np.ones((SEEN_OPENING_PX,) * 2))
        rows, cols = np.nonzero(mask & np.isfinite(frame.depth_m) & (frame.depth_m > 0))
        points = camera.world_points(frame.depth_m[rows, cols], rows, cols)
        heights = points @ np.asarray(task.table_normal, dtype=float) - task.table_offset_m
        return points, heights, camera

    def close(self) -> None:
        self.renderer.close()


def _write_plan(out: Path | None, suffix: str, plan, observer: _Observer) -> None:
    """Keep ``plan{suffix}.json`` and the overlay of the perception it was made from, ``perception{suffix}.png``, in
    ``out``."""
    if out is None:
        return
    from nailkit.files import atomic_write
    from nailkit.perception.overlay import write_overlay

    atomic_write(out / f"plan{suffix}.json", plan.to_json(indent=1) + "\n")
    write_overlay(out / f"perception{suffix}.png", *observer.last)


def _route_single_grasp(config: TrialConfig, observer: _Observer, executor, design, cable, out: Path | None) -> None:
    """Plan, adjust while the plan asks for it (re-observing once the released cable lies still; each re-plan sees
    what the last round achieved), then the one routing sequence (with checks and retries of its inserts where the
    settings ask for them, :func:`_route_with_checks`)."""
    from nailkit.planning.single_grasp import plan_single_grasp

    round_, planner = 0, config.settings.planner
    perception = observer.observe(None, planner)
    plan = plan_single_grasp(perception.config, design, cable, planner, adjust_round=round_)
    while plan.preprocessing.adjustments:
        set_gripper_force(executor.scene, plan)
        for steps in plan.adjust_steps:
            executor.run_sequence(steps)
        round_ += 1
        perception = observer.observe_at_rest(None, planner)
        plan = plan_single_grasp(perception.config, design, cable, planner, adjust_round=round_,
                                 previous=plan.preprocessing)
    _write_plan(out, "", plan, observer)
    set_gripper_force(executor.scene, plan)
    if config.settings.check.retries == 0:
        executor.run_sequence(tight_commanded(plan.routing, plan, executor.scene, planner))  # the paper's open loop
    else:
        _route_with_checks(config, observer, executor, perception.config, plan, design, cable, round_)


def _route_with_checks(config: TrialConfig, observer: _Observer, executor, task, plan, design, cable,
                       adjust_round: int) -> None:
    """The routing sequence in parts, one per insert: after each, the wrist camera checks the slot
    (:func:`~nailkit.planning.insert_check.check_insert`); a missed insert is lifted back along its arc and tried
    again with its end corrected by what was seen, up to ``check.retries`` times, and the rest of the plan
    re-made from the corrected inserts. Every check goes into ``executor.insert_checks``."""
    from nailkit.planning.insert_check import insert_correction
    from nailkit.planning.plan import sequence_part
    from nailkit.planning.single_grasp import insert_end_poses, plan_single_grasp

    settings, planner = config.settings.check, config.settings.planner
    corrections = [(0.0, 0.0, 0.0)] * len(task.slots)
    first = 0
    for j in range(1, len(task.slots) + 1):
        insert = next(i for i, p in enumerate(plan.routing.primitives) if p.name == "insert" and p.slot == j)
        part = sequence_part(plan.routing, first, insert)
        executor.run_sequence(tight_commanded(part, plan, executor.scene, planner), approach=first == 0)
        for attempt in range(settings.retries + 1):
            check = _check(observer, task, j, attempt, plan, settings)
            executor.insert_checks.append(check.to_dict())
            if check.seated or not check.in_view or attempt == settings.retries:
                break
            pose = insert_end_poses(task, design, cable, planner, corrections)[j - 1]
            span = float(np.linalg.norm(np.subtract(pose.position_xy_m, pose.geometry.anchor_xy)))
            step = insert_correction(check, pose, task.slots[j - 1], task.cable_diameter_m, span, settings)
            executor.insert_checks[-1]["correction"] = list(step)
            corrections[j - 1] = tuple(a + b for a, b in zip(corrections[j - 1], step))
            retried = plan_single_grasp(task, design, cable, planner, adjust_round=adjust_round,
                                        insert_corrections=tuple(corrections))
            executor.run_sequence(tight_commanded(_retry_sequence(plan, retried, j, planner), plan, executor.scene,
                                                  planner), approach=False)
            plan = retried
        first = insert + 1
    last = sequence_part(plan.routing, first, len(plan.routing.primitives) - 1)
    executor.run_sequence(tight_commanded(last, plan, executor.scene, planner), approach=False)


SEEN_OPENING_PX = 5
"""Side of the square opening of the cable mask of a check, px (the cable is 9-40 px wide from the wrist)."""
HAND_MARGIN_M = 0.01
"""Seen points this close to the hand's box (the nails' span, the open jaws, the nails' height) are the hand's, m."""


def _check(observer: _Observer, task, slot: int, attempt: int, plan, settings):
    """One check of slot ``slot``'s insert from where the arm stands; the hand's own pixels (inside the box of its
    jaws about the measured TCP, from the plan's hand figures) are left out."""
    from nailkit.planning.cable_shape import fit_stations_m
    from nailkit.planning.insert_check import check_insert
    from nailkit.routing_world.ik import TCP_SITE

    points, heights, camera = observer.seen_cable(task)
    tcp, rotation = observer.executor.tracker.measured_site_pose(TCP_SITE)
    local = (points - tcp) @ rotation  # the tool frame: x across the jaws, y along the held cable, z up the tool
    hand, margin = plan.hand, HAND_MARGIN_M
    in_hand = ((np.abs(local[:, 0]) <= hand.open_stroke_mm / 2000 + margin)
               & (np.abs(local[:, 1]) <= hand.w_g_m / 2 + margin) & (np.abs(local[:, 2]) <= hand.h_g_m + margin))
    points, heights = points[~in_hand], heights[~in_hand]
    estimate = task.slots[slot - 1]
    entry = np.asarray(estimate.centre_m, dtype=float) - estimate.length_m / 2 * np.asarray(estimate.axis, dtype=float)
    u, v = camera.project(entry)
    height, width = camera.shape
    in_view = bool(camera.to_camera(entry)[2] > 0 and 0 <= u < width and 0 <= v < height)
    return check_insert(points, heights, estimate, slot, attempt, task.cable_diameter_m,
                        fit_stations_m(estimate.length_m), in_view, settings)


def _retry_sequence(tried, retried, slot: int, planner) -> Sequence:
    """Lift the missed insert of ``slot`` back along its arc (tight), move to the corrected plan's G_j, and insert
    along the corrected arc."""
    from nailkit.planning.primitives import Retract, timed_waypoints

    def find(plan, name):
        return next(p for p in plan.routing.primitives if p.name == name and p.slot == slot)

    missed, guide, insert = find(tried, "insert"), find(retried, "guide"), find(retried, "insert")
    yaw = find(tried, "guide").yaw_rad
    back = tuple(tuple(float(x) for x in p) for p in missed.arc_points()[::-1])
    retract = Retract(slot=slot, stroke_mm=missed.stroke_mm, via_m=back, yaw_rad=yaw, end_m=insert.start_m,
                      end_yaw_rad=guide.yaw_rad)
    primitives = (retract, insert)
    return Sequence(primitives, timed_waypoints(primitives, planner))


def pinch_sequence(sequence: Sequence, pinch_stroke_mm: float, command_stroke_mm: float) -> Sequence:
    """``sequence`` with its pinch strokes (the waypoints at ``pinch_stroke_mm``) commanded at ``command_stroke_mm``.

    The jaws are position servos with a force limit: commanded below the cable, they stop on it and
    squeeze with the limit's force (the gripper's set force), not with whatever their gain gives."""
    w = sequence.waypoints
    strokes = tuple(command_stroke_mm if abs(s - pinch_stroke_mm) < 1e-9 else s for s in w.stroke_mm)
    return replace(sequence, waypoints=replace(w, stroke_mm=strokes))


SQUEEZE_MARGIN_MM = 1.0
"""Commanded pinch stroke this far beyond the servo's deflection at the force limit, mm."""


def squeeze_command_mm(scene, pinch_stroke_mm: float, force_n: float) -> float:
    """The stroke to command for a pinch at ``force_n``: below ``pinch_stroke_mm`` by the servos' deflection at the
    force limit (``force_n / kp`` per jaw, both jaws) and :data:`SQUEEZE_MARGIN_MM`, never below the gripper's
    stroke resolution (a cable thinner than that deflection is squeezed with less than ``force_n``)."""
    deflection_mm = 2 * m_to_mm(force_n / scene.hand.settings.jaw_kp_n_per_m)
    return max(pinch_stroke_mm - deflection_mm - SQUEEZE_MARGIN_MM, scene.hand.design.gripper.stroke_resolution_mm)


def tight_commanded(sequence: Sequence, plan, scene, planner) -> Sequence:
    """``sequence`` with its tight strokes commanded as ``planner.tight_command`` says: as planned ("stroke"), or
    below the cable by the servos' deflection at the force limit ("force", :func:`squeeze_command_mm`)."""
    if planner.tight_command == "stroke":
        return sequence
    tight = plan.hand.tight_stroke_mm
    return pinch_sequence(sequence, tight, squeeze_command_mm(scene, tight, plan.hand.tight_force_n))


def set_gripper_force(scene, plan) -> None:
    """Set the jaws' force limit to the plan's force setting (:func:`~nailkit.planning.hand.grip_force_n`) for the
    whole plan, as a real gripper is set once per plan (the URScript export's ``rq_set_force_norm``)."""
    scene.set_jaw_force_limit(grip_force_n(plan, scene.hand.design.gripper))


def _route_pick_and_place(config: TrialConfig, observer: _Observer, executor, design, cable, out: Path | None) -> None:
    """Per slot j = 1..K: observe (after a carry, until the cable is at rest), perceive, plan slot j, pinch at the
    plan's squeeze, place, release."""
    from nailkit.planning.pick_and_place import chain, plan_pick_and_place

    pnp = config.settings.pick_and_place
    expected = None  # the first observation: the fixed pose
    for j in range(1, config.n_slots + 1):
        in_view = pnp.plan_from_stretch_in_view
        task = (observer.observe(expected, pnp, in_view) if expected is None
                else observer.observe_at_rest(expected, pnp, in_view)).config
        plan = plan_pick_and_place(task, design, cable, j, pnp)
        _write_plan(out, f"_slot{j}", plan, observer)
        set_gripper_force(executor.scene, plan)
        command = squeeze_command_mm(executor.scene, plan.hand.tight_stroke_mm, plan.hand.tight_force_n)
        executor.run_sequence(pinch_sequence(plan.routing, plan.hand.tight_stroke_mm, command))
        grasp, place = plan.routing.primitives[0], plan.routing.primitives[1]
        expected = expected_points(chain(task), carried_chain(chain(task), plan.node_index, grasp.position_m[:2],
                                                              grasp.yaw_rad, place.position_m[:2], place.yaw_rad))


_ROUTES = {SINGLE_GRASP: _route_single_grasp, PICK_AND_PLACE: _route_pick_and_place}
_PADS = {SINGLE_GRASP: "nails", PICK_AND_PLACE: "flat"}


def _execute(config: TrialConfig, scene, executor, design, cable, out: Path | None) -> None:
    """Route with the config's strategy, retreat home, settle (raises TrialStopped, PerceptionError, PlanningError)."""
    observer = _Observer(scene, executor, cable, config.n_slots)
    try:
        _ROUTES[config.strategy](config, observer, executor, design, cable, out)
    finally:
        observer.close()
    executor.move_joints(scene.q_home, "retreat")
    executor.wait(SETTLE_AFTER_S, "settle")


def scene_settings(config: TrialConfig):
    """The settings' scene with the strategy's pads and the trial's robot; the jaws close at the strategy's planned
    gripper speed unless the scene sets a rate."""
    settings = config.settings
    planner = settings.planner if config.strategy == SINGLE_GRASP else settings.pick_and_place
    return closing_at_plan_speed(replace(settings.scene, pads=_PADS[config.strategy], robot=config.robot), planner)


def closing_at_plan_speed(scene, planner):
    """The scene settings ``scene`` with the jaws closing at ``planner``'s ``gripper_speed_mm_s`` (the speed the plan's
    timing assumes) unless ``scene`` sets its own rate."""
    if scene.max_closing_speed_mm_s is None:
        scene = replace(scene, max_closing_speed_mm_s=planner.gripper_speed_mm_s)
    return scene


def run_trial(config: TrialConfig) -> TrialRecord:
    """Run one trial (module docstring) and return its record."""
    from nailkit.cables import load_cable
    from nailkit.routing.executor import Executor, TrialStopped
    from nailkit.sim.cable import flex_vertices
    from nailkit.routing_world.routing_scene import build_routing_scene
    from nailkit.routing_world.world import CABLE_NAME

    started = time.perf_counter()
    process_provenance()  # the record names the code this process runs, as the trial begins
    scenario, cable = _scenario(config), load_cable(config.cable)
    design, design_ref = trial_design(config.design)
    out = None
    if config.out_dir is not None:
        from nailkit.files import check_folder

        out = check_folder(Path(config.out_dir) / "record.json").parent
    scene = build_routing_scene(scenario, design, scene_settings(config))
    recorder = None
    if config.video is not None:
        from nailkit.sim.video import VideoRecorder

        recorder = VideoRecorder(config.video, scene.model, caption=config.robot)
    trace, score_settings = [], config.settings.score
    floors = slot_floors_m(scene.world.truth.slots)
    sim_start = float(scene.data.time)

    def phase_end(label: str, data) -> None:  # scoring only: the truth after each phase
        vertices = flex_vertices(scene.model, data, f"{CABLE_NAME}_flex")
        if not np.isfinite(vertices).all():
            return  # diverging: the health check stops the trial as unstable (reason C)
        trace.append(phase_state(label, data.time - sim_start, vertices, scene.world.truth, floors, score_settings))

    executor = Executor(scene, config.settings.executor, recorder=recorder, phase_end=phase_end)
    event = None
    try:
        _execute(config, scene, executor, design, cable, out)
    except TrialStopped as stop:
        event = stop.event
    except PerceptionError as exc:
        event = TrialEvent("perception_failed", executor.label, str(exc), float(scene.data.time))
    except PlanningError as exc:
        event = TrialEvent("planning_failed", executor.label, str(exc), float(scene.data.time))
    except BaseException:  # an error of the trial itself: no video, and the error is what the caller sees
        if recorder is not None:
            recorder.abort()
        raise
    if recorder is not None:
        recorder.close()
    executor.end_phase()
    world = scene.world
    centreline = flex_vertices(scene.model, scene.data, f"{CABLE_NAME}_flex")
    metrics = TrialMetrics(n_grasps=executor.n_grasps, peak_squeeze_N=executor.peak_squeeze_n,
                           peak_jaw_force_N=executor.peak_jaw_force_n, peak_tension_N=executor.peak_tension_n,
                           sim_time_s=float(scene.data.time) - sim_start, wall_time_s=time.perf_counter() - started,
                           phase_peak_tension_N=dict(executor.tension.peaks_n),
                           tension_overruns=tuple(asdict(o) for o in executor.tension_overruns),
                           insert_checks=tuple(executor.insert_checks))
    record = make_record(seed=config.seed, cable=cable.name, design=design_ref, robot=config.robot,
                         truth=replace(world.truth, centreline_m=centreline), metrics=metrics, noise=config.noise,
                         strategy=config.strategy, event=event, phase_trace=trace, settings=score_settings,
                         routing_settings=config.settings.to_dict())
    if out is not None:
        from nailkit.routing.record import rescore
        from nailkit.routing_world.top_view import write_top_view

        record.write(out / "record.json")
        write_top_view(
            out / "top_view.png",
            record.slots_truth,
            record.final_centreline_m,
            record.fixed_end_m,
            rescore(record).top_view_marks(),
            title=f"seed {config.seed}, {cable.name}, {config.n_slots} slots, {config.robot}",
        )
    return record
