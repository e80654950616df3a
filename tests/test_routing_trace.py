"""Which phase a routing failure happened in, from the truth's score after every phase."""

from __future__ import annotations

import pytest

from nailkit.routing.score import FOLDED, MISALIGNED, OTHER, Failure
from nailkit.routing.trace import PhaseState, blame, slot_story


def states(*rows) -> list[PhaseState]:
    """rows: (phase, inside fractions, folded); routed = fraction >= 0.6."""
    return [PhaseState(phase, float(t), tuple(f), tuple(x >= 0.6 for x in f), folded)
            for t, (phase, f, folded) in enumerate(rows)]


def missed(slot: int) -> Failure:
    return Failure(MISALIGNED, "missed_slot", f"slot {slot} is not routed", {"slot": slot})


ROUTE = states(("grasp", (0, 0), False), ("insert_1", (0.9, 0), False), ("offset_2", (0.2, 0), False),
               ("guide_2", (0.7, 0), False), ("insert_2", (0.1, 0.4), False), ("release_2", (0, 0.5), True),
               ("settle", (0, 0.5), True))


def test_a_slot_lost_again_is_blamed_on_the_phase_after_it_was_last_routed():
    assert blame(ROUTE, missed(1)) == "insert_2"  # routed again after guide_2, lost for good in insert_2


def test_a_slot_never_routed_is_blamed_on_its_insert_or_place():
    assert blame(ROUTE, missed(2)) == "insert_2"
    placed = states(("place_1", (0.3,), False), ("release_1", (0.1,), False), ("settle", (0.1,), False))
    assert blame(placed, missed(1)) == "place_1"


def test_a_fold_is_blamed_on_the_phase_it_lasted_from():
    flicker = states(
        ("guide_1", (0,), True), ("insert_1", (0,), False), ("release_1", (0,), True), ("settle", (0,), True)
    )
    assert blame(flicker, Failure(FOLDED, "turn", "turns")) == "release_1"
    assert blame(ROUTE, Failure(FOLDED, "turn", "turns")) == "release_2"


def test_an_event_names_its_own_primitive_and_a_success_nothing():
    assert blame((), Failure(OTHER, "grasp_lost", "lost", primitive="guide_2")) == "guide_2"
    assert blame(ROUTE, None) is None
    assert blame((), missed(1)) is None  # no trace, no blame


def test_a_trace_that_disagrees_with_the_final_score_blames_nothing():
    still_in = states(("insert_1", (0.9,), False), ("settle", (0.9,), False))
    assert blame(still_in, missed(1)) is None


def test_phase_states_round_trip_and_tell_a_slots_story():
    for state in ROUTE:
        assert PhaseState.from_dict(state.to_dict()) == state
    assert slot_story(ROUTE, 1) == "at best 90 % of slot 1 inside, after insert_1"
    with pytest.raises(KeyError):
        PhaseState.from_dict({"phase": "x"})


def test_a_record_round_trips_its_trace_and_refuses_one_that_does_not_fit_its_slots():
    from bench_trials import laid_record
    from nailkit.errors import InputFileError
    from nailkit.routing.bench import make_tasks
    from nailkit.planning.plan import SINGLE_GRASP
    from nailkit.routing.record import DesignRef, TrialRecord

    task = make_tasks(DesignRef("hand-made", "ab" * 32), ["usb-6mm"], [1], [SINGLE_GRASP], "ur10", "l515")[0]
    record = laid_record(task, offset_m=0.003)  # misses every slot: blamed on the first insert
    assert record.failure_primitive == "insert_1" and len(record.phase_trace) == 4
    values = record.to_dict()
    assert TrialRecord.from_dict(values).phase_trace == record.phase_trace
    values["phase_trace"][0]["routed"] = [False]
    with pytest.raises(InputFileError, match="one value per slot"):
        TrialRecord.from_dict(values)
