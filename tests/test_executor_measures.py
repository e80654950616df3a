"""What the executor measures: the squeeze as a window-averaged grip force."""

from __future__ import annotations

import pytest

from nailkit.errors import DesignError
from nailkit.routing.executor import WindowPeak


def test_a_one_sample_impulse_counts_for_its_share_of_the_window():
    peak = WindowPeak(12)
    for value in [5.0] * 20 + [215.0] + [5.0] * 20:  # a 4 ms contact impulse on a 5 N grip, 12 x 4 ms window
        peak.add(value)
    assert peak.peak == pytest.approx(5.0 + 210.0 / 12)


def test_a_held_grip_is_its_own_peak_and_a_short_trial_reads_zero():
    held = WindowPeak(3)
    for value in (0.0, 10.0, 10.0, 10.0, 0.0):
        held.add(value)
    assert held.peak == pytest.approx(10.0)
    short = WindowPeak(3)
    short.add(50.0)
    assert short.peak == 0.0


@pytest.mark.parametrize("samples", [0, -2, 2.5, True])
def test_a_bad_window_names_the_parameter(samples):
    with pytest.raises(DesignError, match="samples"):
        WindowPeak(samples)
