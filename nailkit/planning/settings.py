"""The planner's settings: tolerances, speeds, heights and stroke margins, each default once.

SI units (m, s, rad) except strokes and gripper speed (mm, mm/s, as the model speaks) and the
slack contact-angle margin (degrees, as a maker reads it).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from nailkit.checks import Validated, require_positive
from nailkit.errors import DesignError
from nailkit.limits import MAX_OBSERVE_LOOKS
from nailkit.model.grasp import DEFAULT_MU

TIGHT_COMMANDS = ("stroke", "force")
"""Ways of commanding the tight mode's jaws (:attr:`PlannerSettings.tight_command`)."""
GRIP_FORCES = ("tight", "max")
"""The gripper's force settings a plan may ask for (:attr:`PlannerSettings.grip_force`)."""
CLIMB_KEEP_OUTS = ("circles", "footprints")
"""How a climb keeps clear of the next slot (:attr:`PlannerSettings.climb_keep_out`)."""
_CHOICES = {"tight_command": TIGHT_COMMANDS, "grip_force": GRIP_FORCES, "climb_keep_out": CLIMB_KEEP_OUTS}


@dataclass(frozen=True)
class PlannerSettings(Validated):
    """Everything the single-grasp planner does not read from the task, the design or the cable."""

    delta_m: float = 0.010
    """Redundancy tolerance delta of the offsets d^h, d^v, m (the paper's delta)."""
    insert_max_shift_m: float = 0.015
    """Largest shift of an insert's end across the slot axis that puts the predicted cable along the channel
    (``cable_shape.insert_pose``), m; 0 with ``insert_max_turn_rad`` 0: the paper's pose S_j + d^h_Sj."""
    insert_max_turn_rad: float = 0.25
    """Largest turn of the held cable's direction from the slot axis at an insert's end, rad."""
    insert_growth_scale: float = 1.0
    """Fraction of the held stretch's predicted excess length (its S from the arc's centre up to G_j, beyond the
    span; ``single_grasp.held_stretch_excess_m``) the insert arc's radius grows by from start to end,
    dimensionless; 0: the paper's circle."""
    climb_tension_limit_n: float = 10.0
    """Largest tension of the held cable on the climb from a seated slot towards the next guide point, N: the climb
    rises no faster than a cantilever from the slot's channel to the nails bends under this load
    (``single_grasp.climb_points``); the executor reports the measured peak above it."""
    climb_keep_out: str = "circles"
    """Where that climb must have risen by, before the next slot: "circles", where the hand's open footprint
    circle (R_g) comes within the slot's circle (R_s); "footprints", where the hand's rectangle at the slack stroke
    it climbs with comes within ``delta_m`` of the slot's rectangle (``single_grasp.footprint_run_m``): a longer,
    gentler climb."""
    insert_speed_m_s: float = 0.02
    """v_insert: constant TCP speed along the insert arc, m/s."""
    travel_speed_m_s: float = 0.10
    """TCP speed of offset, guide and adjust moves, m/s."""
    approach_speed_m_s: float = 0.05
    """TCP speed of the vertical descents and lifts around a grasp or release, m/s."""
    yaw_speed_rad_s: float = 1.0
    """Largest gripper yaw rate, rad/s (a move lasts at least |delta yaw| / this)."""
    gripper_speed_mm_s: float = 30.0
    """Jaw-plane separation rate of a stroke command, mm/s (the Robotiq 2F-140's slowest closing speed:
    a gentle closing pushes the cable less, and the simulated hand closes at this rate)."""
    approach_height_m: float = 0.08
    """Height of the TCP above its grasp height where a grasp starts and a release ends, m."""
    lift_m: float = 0.03
    """Lift of the TCP after closing on the cable (also the carry height of an adjust step), m."""
    jaw_clearance_mm: float = 5.0
    """Gap between each nail tip and the cable when the jaws descend open, mm."""
    insert_tip_clearance_m: float = 0.002
    """Least height of the nail tips above the table at the end of an insert, m."""
    slack_angle_margin_deg: float = 10.0
    """Slack target: contact angle theta = asin(mu) + this, so sin(theta) > mu, degrees."""
    slack_window_margin: float = 0.1
    """Slack stroke kept this fraction of the window (D_c, 2 R_i) away from either end."""
    mu: float = DEFAULT_MU
    """Cable/jaw friction coefficient the slack angle and the tight squeeze are sized for."""
    tight_safety_factor: float = 2.0
    """Tight squeeze target = this x the flat-grip minimum N_p = m g / (2 mu), within the gripper's force range."""
    tight_command: str = "stroke"
    """How the jaws are commanded in the tight mode, one of :data:`TIGHT_COMMANDS`: "stroke", to the model's tight
    stroke (the jaw servo's gain and the contact's softness then decide the squeeze: a few N on a USB cable whose
    model compression is 0.04 mm); "force", below that stroke by the servo's deflection at the force limit, so the
    jaws stop on the cable and squeeze it with the plan's tight force, as a real gripper closes at its set force
    (the pick-and-place pinch's command, ``routing.trial.squeeze_command_mm``)."""
    grip_force: str = "max"
    """The gripper's force setting for the whole plan (the jaw actuators' force limit; the URScript export's
    ``rq_set_force_norm``), one of :data:`GRIP_FORCES`: "max", the gripper's maximum, so that the jaws hold the
    planned slack and tight strokes against the cable and the strokes alone set the squeeze, as the paper's
    force-stroke coupling N_c = F(d) assumes; "tight", the plan's tight squeeze, so that a jaw yields once the cable
    pushes it open harder than that (``planning.hand.grip_force_n``; docs/experiments/grip-force.md)."""
    arc_step_deg: float = 1.0
    """Angular step of the sampled insert arc, degrees."""
    max_adjust_rounds: int = 3
    """Preprocessing rounds (adjust, re-perceive, re-plan) before the planner routes anyway."""
    min_adjust_progress: float = 0.25
    """An adjust round whose steps moved the cable, as perceived after it, by less than this fraction of the way
    they asked (the nearest node out towards the collision circle) is not repeated: the planner routes
    (``planning.preprocess.adjust_progress``; 0 repeats every round, the paper's reading)."""
    adjust_steps_per_look: int = 0
    """Adjust steps run between two looks at the cable: 1 re-perceives after each step, so that the next is planned
    from where the cable lies after the last (each look a round of ``max_adjust_rounds``); 0: all of a round's steps
    (one per slot with a node inside its circle) from one look, the paper's round."""
    grasp_clear_of_circles: bool = False
    """The routing grasp's vote leaves out the candidate nodes inside a collision circle (where the open jaws would
    meet the slot), unless all are; False: every candidate votes, the paper's (its preprocessing has cleared them)."""
    clamp_lift_force_n: float = 0.0
    """Largest force an adjust step's lift may need to raise the cable where it grasps, N: no node nearer the clamp
    than a cantilever of the cable lifted by ``lift_m`` under this load is grasped
    (``preprocess.clamp_keep_out_m``); 0: no keep-out, the paper's."""
    observe_max_shift_m: float = 0.20
    """Largest horizontal shift of an observation pose from the fixed one, m: after a carry it is re-centred on the
    previous perception's chain and that chain as the plan carried it, and a look again is shifted towards where the
    cable left the image (``routing.view``)."""
    observe_looks: int = 2
    """Looks again after an observation that finds the cable running out of the image, each from a pose shifted
    towards where it left (``routing.view``); 0: none."""
    observe_still_looks: int = 2
    """After a carry or a preprocessing round, look again up to this many times, ``observe_still_wait_s`` apart, while
    the perceived cable moved more than ``observe_still_m`` between two looks (a stretch still falling or springing
    back after the release: the plan is made from the cable at rest); 0: plan from the first look."""
    observe_still_wait_s: float = 0.5
    """Time between two looks at a cable that may still move, s."""
    observe_still_m: float = 0.01
    """A perceived node chain that moved less than this (its largest node displacement) is at rest, m."""

    def validate(self) -> "PlannerSettings":
        """Raise :class:`DesignError` naming the first out-of-range field; return self."""
        for field in fields(self):
            value = getattr(self, field.name)
            if field.name in _CHOICES:
                if value not in _CHOICES[field.name]:
                    raise DesignError(field.name, value, f"must be one of {', '.join(_CHOICES[field.name])}")
            elif field.name in ("taut_lay", "grasp_clear_of_circles", "plan_from_stretch_in_view"):
                if not isinstance(value, bool):
                    raise DesignError(field.name, value, "must be true or false")
            elif field.name in ("max_adjust_rounds", "adjust_steps_per_look"):
                if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                    raise DesignError(field.name, value, "must be an integer >= 0")
            elif field.name in ("observe_looks", "observe_still_looks"):
                if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_OBSERVE_LOOKS:
                    raise DesignError(field.name, value, f"must be an integer in [0, {MAX_OBSERVE_LOOKS}] "
                                                         "(MAX_OBSERVE_LOOKS)")
            elif field.name in ("delta_m", "insert_tip_clearance_m", "slack_angle_margin_deg", "insert_max_shift_m",
                                "insert_max_turn_rad", "insert_growth_scale", "min_adjust_progress",
                                "clamp_lift_force_n"):
                if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                    raise DesignError(field.name, value, "must be a finite number >= 0")
            else:
                require_positive(field.name, value)
        if self.slack_window_margin >= 0.5:
            raise DesignError(
                "slack_window_margin", self.slack_window_margin, "must be below 0.5 (both ends of the window)"
            )
        if self.slack_angle_margin_deg >= 90:
            raise DesignError("slack_angle_margin_deg", self.slack_angle_margin_deg, "must be below 90")
        if self.arc_step_deg > 10:
            raise DesignError(
                "arc_step_deg", self.arc_step_deg, "must be at most 10 (the arc is tracked by linear interpolation)"
            )
        return self

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "PlannerSettings":
        return cls(**data)


@dataclass(frozen=True)
class PickAndPlaceSettings(PlannerSettings):
    """The pick-and-place baseline's settings: the planner's speeds, heights, clearances, mu and safety
    factor (inherited, one default each) plus the baseline's own.

    Of the inherited fields it uses delta_m (pad-to-slot clearance along the axis), the speeds,
    approach_height_m, lift_m, jaw_clearance_mm and mu.

    **The squeeze** (``planning.hand.pinch_force_n``): per jaw, from the catalogue cable's linear density
    rho_l (kg/m) and bending stiffness EI (N m^2), the held stretch from the anchor to the pinch, of length
    L (m, along the perceived chain), the pinched centre's drop h (m) above the cable's rest on the table at
    the carry height (from the perceived table and diameter), the jaw length L_jaw along the cable (m), the
    pad friction mu and the safety factor k = ``pinch_safety_factor``:

        F = k [ P / (2 mu) + M / (mu L_jaw / 2) + P ]   (N)

    with P = rho_l g L (1 + a / g) the stretch's weight and its inertia at the carry's acceleration
    a = ``carry_acceleration_m_s2`` (N; two pads share it along their faces), M = rho_l g L^2 / 8
    + 3 EI h / L^2 the bending moment at the pads of a stretch clamped level in them and resting at the
    anchor, under its weight and pushed down by h at its end (N m; the pads turn the cable in their plane
    against the friction torque mu F L_jaw / 4 of each jaw's line contact), and the last P the pull across
    the jaws that a force-limited pair takes off its weaker jaw. F is then held inside the gripper's
    settable force range [force_min_n, force_max_n] (the 2F-140: 10-125 N). The nails' tight squeeze
    (single grasp) is not this rule: k x N_p, the weight alone (``PlannerSettings.tight_safety_factor``).
    """

    pad_table_clearance_m: float = 0.001
    """Height of the flat pads' bottom edge above the table at the pinch, m (below D_c / 2, so the
    pads meet the cable at its equator)."""
    carry_clearance_m: float = 0.03
    """Height of the pads' bottom edge above the highest slot wall top while carrying, m."""
    slack_fraction: float = 0.05
    """Cable allowed beyond the taut length from the anchor to the grasped point, as a fraction of it, in (0, 1)."""
    pinch_safety_factor: float = 5.0
    """k of the squeeze rule (class docstring): the squeeze over the load it is sized for, dimensionless."""
    raised_pad_margin_m: float = 0.015
    """The pads' bottom edge comes down to this far below the grasp node's perceived underside, m: a stretch that a
    clip or its own stiffness holds up is pinched where it is (the flat pads hold it anywhere along their tall
    face), one resting on the table, whose perceived height errs by a few mm, at the table's pinch height."""
    taut_lay: bool = False
    """Move the place point on along the slot axis until the laid stretch keeps only ``slack_fraction`` of slack
    (the grasped node's excess past the target taken up; ``planning.pick_and_place``); False: the place point at b."""
    carry_acceleration_m_s2: float = 2.0
    """Largest acceleration of the pinched cable the squeeze is sized for in the carry (the arm's tool, with the
    wrist turn), m/s^2 (class docstring)."""
    plan_from_stretch_in_view: bool = True
    """When the cable still runs out of the image after the last look (``observe_looks``), plan the slot from the
    stretch in view (the place needs the cable from its anchor to the grasped node, not its free end); False: the
    observation stops the trial (``planning.pick_and_place``)."""

    def validate(self) -> "PickAndPlaceSettings":
        super().validate()
        if self.pinch_safety_factor < 1:
            raise DesignError("pinch_safety_factor", self.pinch_safety_factor, "must be at least 1")
        if self.slack_fraction >= 1:
            raise DesignError("slack_fraction", self.slack_fraction, "must be below 1")
        return self
