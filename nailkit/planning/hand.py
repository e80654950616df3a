"""What the planner needs of the hand for one design and cable: sizes, footprint radius, strokes.

Sizes (m) from the design, strokes (mm, the model's jaw-plane separation d) from
:mod:`nailkit.model` for this design and cable, never constants:

* **open** (approach and release): the nail tips clear the cable by ``jaw_clearance_mm`` on
  each side, d = 2 R_i + D_c + 2 clearance (model mode ``release``: d > 2 R_i);
* **slack** (grasp, offset, guide): the stroke of the contact angle theta = asin(mu) + margin
  (:func:`~nailkit.model.contact.stroke_for_angle_mm`), so sin(theta) > mu, clipped inside
  the slack window (D_c, 2 R_i) by ``slack_window_margin`` of its width at each end;
* **tight** (insert): below D_c by the compression the cable's squeeze model
  (:mod:`nailkit.model.tight`, one per construction) needs for the squeeze
  ``tight_safety_factor`` x N_p (N_p = m g / (2 mu), m the cable from the fixed end to
  the grasp), held inside the gripper's force range [force_min_n, force_max_n].

R_g, the radius of the gripper's outer profile seen from above (the paper's collision-circle
term), is the radius of the smallest circle about the TCP containing the top-view footprint of
the open jaws: along the closing direction each side reaches d_open / 2 + mount thickness + pad
thickness (jaw plane, mount plate, fingertip pad of the gripper profile), along the cable half
the larger of the nail span and the pad width; R_g = hypot of the two. The nails themselves lie
inside (their tips reach R_i inward from each jaw plane).

The pick-and-place baseline holds the cable with **flat pads** instead (no nails: the
simulated hand's ``pads="flat"``, one flat face per jaw on its jaw plane, reaching h_g below the
TCP as the nail tips do): open d = D_c + 2 clearance (nothing reaches inward), and a pinch
sized for its own carry (:func:`pinch_force_n`, the rule and its units in
:class:`~nailkit.planning.settings.PickAndPlaceSettings`), squeezed to the stroke of that force as
above (:class:`FlatPadParameters`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from nailkit.errors import PlanningError
from nailkit.model.contact import stroke_for_angle_mm
from nailkit.model.force import cable_weight_n, parallel_force_n
from nailkit.model.grasp import SLACK, grasp_state
from nailkit.model.tight import TightModel
from nailkit.units import GRAVITY, m_to_mm, mm_to_m


class _Figures:
    """JSON round trip of a dataclass of floats."""

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict):
        return cls(**{k: float(v) for k, v in data.items()})


@dataclass(frozen=True)
class HandParameters(_Figures):
    """The hand's figures one plan uses."""

    w_g_m: float
    """Nail-set width along the cable (the 2+1 span 3 w + 2 c), m."""
    h_g_m: float
    """Nail height R_i + t_tip: the nail tips lie this far below the TCP, m."""
    r_g_m: float
    """Radius of the gripper's top-view footprint about the TCP with the jaws open, m."""
    jaw_length_m: float
    """Jaw extent along the cable (nails, mount plate, fingertip pad), m."""
    jaw_back_m: float
    """How far each jaw reaches behind its nails' face across the cable (mount plate + fingertip pad), m: the
    footprint's half width across the cable at stroke d is d / 2 + this."""
    open_stroke_mm: float
    """Stroke of the open jaws on approach and release (model mode release), mm."""
    slack_stroke_mm: float
    """Slack-mode stroke, inside (D_c, 2 R_i), mm."""
    slack_theta_deg: float
    """Contact angle of the slack stroke, degrees."""
    tight_stroke_mm: float
    """Tight-mode stroke, below D_c, mm."""
    tight_force_n: float
    """Model squeeze force per side at the tight stroke, N (within the gripper's force range)."""
    cable_diameter_mm: float
    """D_c of the catalogue cable the strokes are sized for, mm."""


def grip_force_n(plan, gripper) -> float:
    """The gripper's force setting for ``plan``, N: its tight squeeze (a pick-and-place plan's pinch), or
    ``gripper``'s (a :class:`~nailkit.geometry.design.GripperProfile`) largest force when a single-grasp plan's
    settings ask for "max" (:attr:`~nailkit.planning.settings.PlannerSettings.grip_force`)."""
    held = isinstance(plan.hand, HandParameters) and plan.settings.grip_force == "max"  # not the flat pads
    return gripper.force_max_n if held else plan.hand.tight_force_n


def open_stroke_mm(design, cable_diameter_mm: float, jaw_clearance_mm: float, pads: str = "nails") -> float:
    """d_open = 2 R_i + D_c + 2 clearance (nails) or D_c + 2 clearance (flat pads); raises above the usable stroke."""
    reach = 2 * design.inner_radius_mm if pads == "nails" else 0.0
    stroke = reach + cable_diameter_mm + 2 * jaw_clearance_mm
    if stroke > design.max_stroke_mm:
        raise PlanningError(
            f"open stroke ({pads}) = {stroke:g} mm (with {jaw_clearance_mm:g} mm jaw clearance) exceeds the usable "
            "stroke "
            f"{design.max_stroke_mm:g} mm of design {design.name}"
        )
    return stroke


def nail_height_m(design) -> float:
    """h_g = R_i + t_tip: how far the nail tips (and the flat pads' bottom edge) lie below the TCP, m."""
    return mm_to_m(design.inner_radius_mm + design.tip_thickness_mm)


def jaw_length_mm(design) -> float:
    """Extent of a jaw (nails, mount plate, fingertip pad) along the cable: the larger of span and pad width, mm."""
    return max(design.span_mm, design.gripper.pad_width_mm)


def jaw_back_mm(design) -> float:
    """How far a jaw reaches behind its nails' face across the cable: mount plate + fingertip pad, mm."""
    return design.mount_thickness_mm + design.gripper.pad_thickness_mm


def footprint_radius_mm(design, stroke_mm: float) -> float:
    """R_g (mm): circle about the TCP containing jaws, mounts and pads at this stroke (module docstring)."""
    return math.hypot(stroke_mm / 2 + jaw_back_mm(design), jaw_length_mm(design) / 2)


def slack_stroke_mm(inner_radius_mm: float, cable_diameter_mm: float, settings) -> tuple[float, float]:
    """(stroke mm, theta deg) of the slack grasp: theta = asin(mu) + margin, clipped inside the window."""
    theta = math.degrees(math.asin(min(settings.mu, 1.0))) + settings.slack_angle_margin_deg
    stroke = float(stroke_for_angle_mm(inner_radius_mm, cable_diameter_mm, min(theta, 90.0)))
    width = 2 * inner_radius_mm - cable_diameter_mm
    low = cable_diameter_mm + settings.slack_window_margin * width
    high = 2 * inner_radius_mm - settings.slack_window_margin * width
    stroke = min(max(stroke, low), high)
    state = grasp_state(stroke, inner_radius_mm, cable_diameter_mm, mu=settings.mu)
    if int(state.mode_code) != SLACK:
        raise PlanningError(
            f"slack stroke {stroke:g} mm is outside the slack window [{cable_diameter_mm:g}, {2 * inner_radius_mm:g}] "
            "mm"
        )
    return stroke, float(state.theta_deg)


def tight_stroke_mm(design, cable, lifted_length_m: float, settings) -> tuple[float, float]:
    """(stroke mm, squeeze N) of the tight grasp (module docstring)."""
    weight = cable_weight_n(linear_density_g_per_m=cable.linear_density_g_per_m,
                            lifted_length_mm=m_to_mm(max(lifted_length_m, 1e-3)))
    return stroke_for_force(design, cable, settings.tight_safety_factor * float(parallel_force_n(weight, settings.mu)))


def pinch_force_n(design, cable, lifted_length_m: float, drop_m: float, settings) -> float:
    """The flat pads' squeeze per jaw holding the lifted stretch through the carry, before the gripper's range, N.

    The rule and its units: :class:`~nailkit.planning.settings.PickAndPlaceSettings` (``lifted_length_m``: the
    cable from the anchor to the pinch, m; ``drop_m``: the pinched centre's height above the cable resting on the
    table while carrying, m)."""
    length, drop = max(float(lifted_length_m), 1e-3), max(float(drop_m), 0.0)
    w = cable.linear_density_g_per_m * 1e-3 * GRAVITY
    pull = w * length * (1.0 + settings.carry_acceleration_m_s2 / GRAVITY)
    moment = w * length**2 / 8 + 3 * cable.bending_stiffness_nm2 * drop / length**2
    torque_arm = mm_to_m(jaw_length_mm(design)) / 2
    return settings.pinch_safety_factor * (pull / (2 * settings.mu) + moment / (settings.mu * torque_arm) + pull)


def stroke_for_force(design, cable, wanted_n: float) -> tuple[float, float]:
    """(stroke mm, squeeze N): the squeeze ``wanted_n`` held inside the gripper's force range [force_min_n,
    force_max_n], and the stroke below D_c at which the cable's squeeze model gives it (never less)."""
    gripper = design.gripper
    force = min(max(wanted_n, gripper.force_min_n), gripper.force_max_n)
    model = TightModel.for_cable(cable, design.span_mm, gripper.force_max_n)
    stroke = cable.diameter_mm - float(model.compression_for_force_mm(force, cable.diameter_mm))
    achieved = float(model.squeeze_force_n(stroke, cable.diameter_mm)[0])
    for _ in range(64):  # the inverse's round-off: never squeeze below the force asked for (e.g. force_min_n)
        if achieved >= force:
            break
        stroke = math.nextafter(stroke, 0.0)
        achieved = float(model.squeeze_force_n(stroke, cable.diameter_mm)[0])
    return stroke, achieved


def hand_parameters(design, cable, lifted_length_m: float, settings) -> HandParameters:
    """The :class:`HandParameters` of ``design`` holding ``cable`` (a catalogue :class:`~nailkit.cables.CableType`)."""
    d_c, r_i = cable.diameter_mm, design.inner_radius_mm
    if not d_c < 2 * r_i:
        raise PlanningError(
            f"cable {cable.name} (D_c = {d_c:g} mm) does not fit the nails' cradle: needs D_c < 2 R_i = {2 * r_i:g} mm"
        )
    opened = open_stroke_mm(design, d_c, settings.jaw_clearance_mm)
    slack, theta = slack_stroke_mm(r_i, d_c, settings)
    tight, force = tight_stroke_mm(design, cable, lifted_length_m, settings)
    return HandParameters(
        w_g_m=mm_to_m(design.span_mm),
        h_g_m=nail_height_m(design),
        r_g_m=mm_to_m(footprint_radius_mm(design, opened)),
        jaw_length_m=mm_to_m(jaw_length_mm(design)),
        jaw_back_m=mm_to_m(jaw_back_mm(design)),
        open_stroke_mm=opened,
        slack_stroke_mm=slack,
        slack_theta_deg=theta,
        tight_stroke_mm=tight,
        tight_force_n=force,
        cable_diameter_mm=d_c,
    )


@dataclass(frozen=True)
class FlatPadParameters(_Figures):
    """The flat-pad hand of the pick-and-place baseline, for one design and cable."""

    jaw_length_m: float
    """Jaw extent along the cable (the larger of nail span and fingertip pad width), m."""
    pad_depth_m: float
    """Depth of the flat pads' bottom edge below the TCP (h_g = R_i + t_tip, as the nail tips), m."""
    r_g_m: float
    """Radius of the gripper's top-view footprint about the TCP with the jaws open, m."""
    open_stroke_mm: float
    """Stroke of the open pads on approach and release, D_c + 2 x jaw clearance, mm."""
    tight_stroke_mm: float
    """Pinch stroke, below D_c, mm."""
    tight_force_n: float
    """Model squeeze force per side at the pinch stroke, N (within the gripper's force range)."""
    cable_diameter_mm: float
    """D_c of the catalogue cable the strokes are sized for, mm."""


def flat_open_footprint(design, cable_diameter_mm: float, settings) -> tuple[float, float]:
    """(open stroke mm, R_g m) of the flat-pad jaws opened past the cable."""
    opened = open_stroke_mm(design, cable_diameter_mm, settings.jaw_clearance_mm, pads="flat")
    return opened, mm_to_m(footprint_radius_mm(design, opened))


def flat_pad_parameters(design, cable, lifted_length_m: float, drop_m: float, settings) -> FlatPadParameters:
    """The :class:`FlatPadParameters` of ``design``'s gripper with flat pads pinching ``cable`` for a carry lifting
    ``lifted_length_m`` of it with the pinch ``drop_m`` above its rest on the table (m; :func:`pinch_force_n`)."""
    opened, r_g = flat_open_footprint(design, cable.diameter_mm, settings)
    tight, force = stroke_for_force(design, cable, pinch_force_n(design, cable, lifted_length_m, drop_m, settings))
    return FlatPadParameters(
        jaw_length_m=mm_to_m(jaw_length_mm(design)),
        pad_depth_m=nail_height_m(design),
        r_g_m=r_g,
        open_stroke_mm=opened, tight_stroke_mm=tight, tight_force_n=force, cable_diameter_mm=cable.diameter_mm,
    )
