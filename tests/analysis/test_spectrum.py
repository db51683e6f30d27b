"""FFT dominant frequencies against synthetic signals of known frequency."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flexarm.analysis.spectrum import (
    amplitude_spectrum,
    dominant_frequencies,
    dominant_frequency,
)
from flexarm.exceptions import ParameterError


@settings(max_examples=30, deadline=None)
@given(
    f=st.floats(0.7, 40.0),
    phase=st.floats(0.0, 2 * np.pi),
    amp=st.floats(1e-4, 10.0),
)
def test_pure_tone_frequency_within_a_small_fraction_of_a_bin(f, phase, amp):
    # a pure tone a cos(2 pi f t + phase), 10 s at 200 Hz: bins of 0.1 Hz before padding
    t = np.arange(2000) / 200.0
    y = amp * np.cos(2 * np.pi * f * t + phase)
    assert dominant_frequency(t, y) == pytest.approx(f, abs=0.01)


def test_two_tones_sorted_by_amplitude():
    # 3.3 Hz of amplitude 1 and 31.6 Hz of amplitude 0.2 plus an offset
    t = np.arange(4000) / 400.0
    y = 5.0 + np.sin(2 * np.pi * 3.3 * t) + 0.2 * np.cos(2 * np.pi * 31.6 * t)
    f = dominant_frequencies(t, y, n_peaks=2)
    np.testing.assert_allclose(f, [3.3, 31.6], atol=0.01)
    # the window gain is corrected: the peak height is the tone amplitude (to ~2 %)
    s = amplitude_spectrum(t, y)
    near = np.abs(s.frequency - 31.6) < 0.2
    assert s.amplitude[near].max() == pytest.approx(0.2, rel=0.02)


def test_band_limits_the_search():
    t = np.arange(4000) / 400.0
    y = np.sin(2 * np.pi * 3.3 * t) + 0.2 * np.cos(2 * np.pi * 31.6 * t)
    assert dominant_frequency(t, y, f_min=10.0) == pytest.approx(31.6, abs=0.01)


@pytest.mark.parametrize(
    ("t", "y", "field"),
    [
        (np.arange(5.0), np.zeros(5), "t"),
        (np.arange(20.0), np.zeros(19), "t"),
        (np.r_[np.arange(10.0), 10.5, 11.0], np.zeros(12), "t"),
    ],
)
def test_bad_samples_raise(t, y, field):
    with pytest.raises(ParameterError, match=f"`{field}`"):
        dominant_frequency(t, y)


def test_constant_signal_has_no_peak():
    with pytest.raises(ParameterError, match="`y`"):
        dominant_frequency(np.arange(64.0), np.ones(64))
