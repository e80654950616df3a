"""Which design, cable and strategy combinations a routing trial can run at all, checked before anything simulates."""

from __future__ import annotations

from collections.abc import Iterable

from nailkit.planning.plan import SINGLE_GRASP


def check_routable(design, cable_names: Iterable[str], strategies: Iterable[str]) -> None:
    """Raise :class:`~nailkit.errors.DesignError` for a cable the nails of ``design`` cannot cradle when a strategy
    routes with the nails (single-grasp); the pick-and-place baseline pinches with flat pads. A refused pair is a bad
    input, never a trial failure."""
    from nailkit.cables import load_cable
    from nailkit.model.grasp import check_nails_hold

    if SINGLE_GRASP in tuple(strategies):
        for name in cable_names:
            check_nails_hold(design, load_cable(name))
