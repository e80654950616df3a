"""A bench rig for one slot and a straight cable stretch: insertion and pull-out forces, measured.

The slot stands at the origin with its channel along world x; a straight flex cable of the
catalogue lies along the axis, centred on the slot, either resting on the lips (or the wall-free
channel of an open slot) or seated on the channel floor. Nothing holds the cable but contacts:

* **insertion** (:func:`insertion_force`): a flat presser (a mocap box 1 mm narrower than the
  channel, as long as the lips, colliding with the cable only: it stands for the nails, whose own
  contacts with the lips are not the cable's) comes down at a constant slow speed from above the
  resting cable to the seated cable's top; the figure is the peak vertical contact force on it.
* **pull-out** (:func:`pullout_force`): from the seated state, an upward force on the middle
  vertex grows at a constant rate until the cable's middle is above the lip line (the wall tops
  for an open slot); the figure is the force at that moment.
* **lever-out** (:func:`lever_out_moment`): the stretch's far end pinned (it runs on to the previous
  slot), an upward force growing on the vertex nearest ``lever_past_exit_m`` past the slot's exit
  (where the nails lift the cable on the climb to the next slot) until the stretch's middle leaves;
  the figure is that force times its lever arm from the exit, N m (the moment the clip holds);
* **lift** (:func:`lift_holds`): an upward force on the middle vertex, grown to a value and held;
  does the stretch stay in (its middle's centre below the lip line)?

SI units. Each run is health-checked (a MuJoCo warning or NaN raises).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from nailkit.cables import CableType
from nailkit.errors import DesignError
from nailkit.sim.cable import ROUTING_EDGE_M, add_flex_cable, flex_vertices
from nailkit.sim.control import step_until
from nailkit.sim.health import compile_spec
from nailkit.sim.scene import PhysicsSettings, add_table, new_spec
from nailkit.sim.slots import add_slot
from nailkit.slots import SlotType
from nailkit.units import mm_to_m

PRESSER_BIT = 2
"""Contact bit of the presser: the rig's cable has it in its conaffinity, nothing else does."""


@dataclass(frozen=True)
class RigSettings:
    """How the rig measures (SI)."""

    cable_length_m: float = 0.24
    """Length of the straight stretch, m (centred on the slot)."""
    pin_first_end: bool = False
    """Pin the stretch's first edge (the test's short pinned cable) instead of leaving both ends free."""
    settle_s: float = 0.5
    """Settling time before a measurement, s."""
    press_speed_m_s: float = 0.01
    """Constant descent speed of the presser, m/s."""
    press_clearance_m: float = 0.0002
    """The presser stops this far above the seated cable's top, m."""
    pull_rate_n_s: float = 2.0
    """Growth rate of the pull-out force, N/s."""
    pull_max_n: float = 40.0
    """The pull-out run gives up at this force, N."""
    lever_past_exit_m: float = 0.03
    """Where the lever-out force acts, m past the slot's exit (about the nails' near edge at an insert's end)."""


@dataclass(frozen=True)
class Insertion:
    """Result of a press-in."""

    peak_force_n: float
    """Peak vertical force on the presser, N."""
    seated: bool
    """The cable's middle ended below the lip line (the wall tops for an open slot)."""
    lip_open_deg: float
    """After the presser is withdrawn and the rig settled, the widest lip's angle off its stop, deg
    (0 for an open slot): near 0 when the lips snapped back above the cable."""
    sim_s: float
    """Simulated time of the run, s."""


def lip_line_m(slot: SlotType) -> float:
    """Height a seated cable's top stays below, m: the lip line of a clip, the wall tops of an open slot."""
    return mm_to_m(slot.lips.height_mm if slot.lips is not None else slot.wall_height_mm)


class ClipRig:
    """One compiled slot + cable (+ presser) model; ``seated`` picks the cable's starting height."""

    def __init__(self, slot: SlotType, cable: CableType, seated: bool, settings: RigSettings = RigSettings()):
        if not slot.fits(cable.diameter_mm):
            raise DesignError("cable", cable.name, f"does not fit slot {slot.name} (see SlotType.fits)")
        self.slot, self.cable, self.settings = slot, cable, settings
        self.radius_m = mm_to_m(cable.radius_mm)
        self.floor_m = mm_to_m(slot.base_thickness_mm)
        spec = new_spec(PhysicsSettings(integrator="discrete", timestep_s=0.002), model_name=f"clip_rig_{slot.name}")
        add_table(spec, size_m=(0.6, 0.3))
        add_slot(spec, slot, (0.0, 0.0), 0.0, prefix="slot_")
        z = self.floor_m + self.radius_m + 0.0005 if seated else self._resting_height_m()
        n = max(3, math.ceil(settings.cable_length_m / ROUTING_EDGE_M - 1e-9) + 1) | 1  # odd: a middle vertex
        x = np.linspace(-settings.cable_length_m / 2, settings.cable_length_m / 2, n)
        points = np.stack([x, np.zeros(n), np.full(n, z)], axis=1)
        flex = add_flex_cable(spec, cable, points, pin_first_end=settings.pin_first_end, name="cable")
        spec.flex(flex).conaffinity = 1 | PRESSER_BIT
        presser = spec.worldbody.add_body(name="presser", mocap=True, pos=[0.0, 0.0, 0.3])
        length = mm_to_m(slot.lips.span_mm if slot.lips is not None else slot.length_mm * 0.6)
        self.presser_half_height_m = 0.005
        presser.add_geom(name="presser", type=mujoco.mjtGeom.mjGEOM_BOX, contype=PRESSER_BIT, conaffinity=0,
                         priority=2, solref=[0.004, 1.0],
                         size=[length / 2, mm_to_m(slot.inner_width_mm) / 2 - 0.0005, self.presser_half_height_m],
                         rgba=[0.3, 0.3, 0.8, 0.6])
        self.model = compile_spec(spec, f"clip rig {slot.name} / {cable.name}")
        self.data = mujoco.MjData(self.model)
        self.presser_geom = self.model.geom("presser").id
        self.flex_name = flex
        self.middle = n // 2
        first_body = self.model.flex_vertbodyid[self.model.flex_vertadr[0]]
        self.middle_body = int(self.model.flex_vertbodyid[self.model.flex_vertadr[0] + self.middle])
        if self.middle_body == first_body or self.middle_body <= 0:
            raise DesignError("cable_length_m", settings.cable_length_m, "leaves no free middle vertex")
        self.context = f"clip rig {slot.name} / {cable.name}"

    def _resting_height_m(self) -> float:
        """Cable centre height just above the lips' hinges (or the wall tops of an open slot), m."""
        lips = self.slot.lips
        top = mm_to_m(lips.hinge_mm + lips.thickness_mm) if lips is not None else mm_to_m(self.slot.wall_height_mm)
        return top + self.radius_m + 0.001

    def vertices(self) -> np.ndarray:
        return flex_vertices(self.model, self.data, self.flex_name)

    def middle_height_m(self) -> float:
        """Height of the cable's centre at the slot's middle, m."""
        return float(self.vertices()[self.middle, 2])

    def seated(self) -> bool:
        """The cable's top at the slot's middle is below the lip line (the wall tops of an open slot)."""
        return self.middle_height_m() + self.radius_m < lip_line_m(self.slot)

    def lip_open_deg(self) -> float:
        """The widest lip's angle off its stop, deg (0 for an open slot)."""
        hinges = [j for j in range(self.model.njnt) if self.model.joint(j).name.endswith("_hinge")]
        if not hinges:
            return 0.0
        return float(max(math.degrees(self.data.qpos[self.model.jnt_qposadr[j]]) for j in hinges))

    def step(self, duration_s: float, before_step=None, after_step=None, until=None) -> None:
        step_until(self.model, self.data, self.context, duration_s=duration_s, before_step=before_step,
                   after_step=after_step, until=until, check_every=1 if until is not None else 10)

    def presser_force_n(self) -> float:
        """Vertical contact force of the cable on the presser, N (upward positive)."""
        total = 0.0
        force = np.zeros(6)
        for i in range(self.data.ncon):
            contact = self.data.contact[i]
            if self.presser_geom not in (contact.geom[0], contact.geom[1]):
                continue
            mujoco.mj_contactForce(self.model, self.data, i, force)
            world = contact.frame.reshape(3, 3).T @ force[:3]  # frame rows: normal, tangents
            sign = 1.0 if contact.geom[1] == self.presser_geom else -1.0  # force on geom[1] along the normal
            total += sign * world[2]
        return abs(total)


def insertion_force(slot: SlotType, cable: CableType, settings: RigSettings = RigSettings()) -> Insertion:
    """Press a resting stretch into ``slot`` at a constant speed; the peak vertical force."""
    rig = ClipRig(slot, cable, seated=False, settings=settings)
    rig.data.mocap_pos[0] = [0.0, 0.0, 0.3]
    rig.step(settings.settle_s)
    start = rig.middle_height_m() + rig.radius_m + 0.003 + rig.presser_half_height_m
    end = rig.floor_m + 2 * rig.radius_m + settings.press_clearance_m + rig.presser_half_height_m
    t0 = rig.data.time
    duration = (start - end) / settings.press_speed_m_s
    peak = [0.0]

    def move():
        s = min(rig.data.time - t0, duration)
        rig.data.mocap_pos[0] = [0.0, 0.0, start - settings.press_speed_m_s * s]

    def record():
        peak[0] = max(peak[0], rig.presser_force_n())

    rig.step(duration + 0.2, before_step=move, after_step=record)
    rig.data.mocap_pos[0] = [0.0, 0.0, 0.3]
    rig.step(settings.settle_s)
    return Insertion(peak_force_n=peak[0], seated=rig.seated(), lip_open_deg=rig.lip_open_deg(),
                     sim_s=float(rig.data.time))


def seated_rig(slot: SlotType, cable: CableType, settings: RigSettings = RigSettings()) -> ClipRig:
    """A rig whose stretch starts on the channel floor under the lips, settled."""
    rig = ClipRig(slot, cable, seated=True, settings=settings)
    rig.step(settings.settle_s)
    if not rig.seated():
        raise DesignError("slot", slot.name, f"the {cable.name} stretch did not settle below the lip line")
    return rig


def pullout_force(slot: SlotType, cable: CableType, settings: RigSettings = RigSettings()) -> float | None:
    """Upward force at the middle of a seated stretch when its middle leaves the slot, N (None: held at the maximum)."""
    rig = seated_rig(slot, cable, settings)
    body = rig.middle_body
    t0 = rig.data.time
    out_height = lip_line_m(slot) + rig.radius_m  # the cable's bottom above the lip line

    def pull():
        rig.data.xfrc_applied[body, 2] = settings.pull_rate_n_s * (rig.data.time - t0)

    rig.step(settings.pull_max_n / settings.pull_rate_n_s, before_step=pull,
             until=lambda: rig.middle_height_m() > out_height)
    left = rig.middle_height_m() > out_height
    return float(rig.data.xfrc_applied[body, 2]) if left else None


def lever_out_moment(slot: SlotType, cable: CableType, settings: RigSettings = RigSettings()) -> float | None:
    """Moment about the slot's exit, N m, of an upward force past the exit (far end pinned) when the stretch's middle
    leaves the slot (None: held at ``settings.pull_max_n``)."""
    rig = seated_rig(slot, cable, replace(settings, pin_first_end=True))
    x = rig.vertices()[:, 0]
    exit_m = mm_to_m(slot.length_mm) / 2
    k = int(np.argmin(np.abs(x - (exit_m + settings.lever_past_exit_m))))
    arm = float(x[k] - exit_m)
    body = int(rig.model.flex_vertbodyid[rig.model.flex_vertadr[0] + k])
    t0 = rig.data.time
    out_height = lip_line_m(slot) + rig.radius_m

    def pull():
        rig.data.xfrc_applied[body, 2] = settings.pull_rate_n_s * (rig.data.time - t0)

    rig.step(settings.pull_max_n / settings.pull_rate_n_s, before_step=pull,
             until=lambda: rig.middle_height_m() > out_height)
    left = rig.middle_height_m() > out_height
    return float(rig.data.xfrc_applied[body, 2]) * arm if left else None


def lift_holds(slot: SlotType, cable: CableType, force_n: float, hold_s: float = 1.0,
               settings: RigSettings = RigSettings()) -> tuple[bool, float]:
    """Lift a seated stretch's middle with ``force_n`` (reached at the pull-out rate, then held ``hold_s``).

    Returns (the stretch stayed in: its middle's centre never rose above the lip line, the highest
    centre of its middle, m). The force grows at ``settings.pull_rate_n_s`` rather than stepping:
    a step of 1 N on a light vertex is a hammer blow, not a lift.
    """
    return lift(seated_rig(slot, cable, settings), force_n, hold_s)


def lift(rig: ClipRig, force_n: float, hold_s: float = 1.0) -> tuple[bool, float]:
    """:func:`lift_holds` on a rig already built and settled (e.g. one whose model a test has changed)."""
    t0 = rig.data.time
    highest = [rig.middle_height_m()]
    rate = rig.settings.pull_rate_n_s

    def push():
        rig.data.xfrc_applied[rig.middle_body, 2] = min(force_n, rate * (rig.data.time - t0))

    def record():
        highest[0] = max(highest[0], rig.middle_height_m())

    rig.step(force_n / rate + hold_s, before_step=push, after_step=record)
    return highest[0] < lip_line_m(rig.slot), highest[0]
