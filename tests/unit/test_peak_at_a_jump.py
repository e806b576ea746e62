"""Peak refinement does not overshoot at a jump (the idealised head_force actuator switching
off), and still refines smooth peaks and kinks."""

import numpy as np
import pytest

from crashlab.signals import peak


def test_no_overshoot_when_the_signal_jumps_down():
    # a ramp to 126 that drops to 63 at one sample, as the head acceleration does when the
    # head_force actuator's 500 N switch off: the three-point parabola's vertex would be 133.7
    time = np.arange(20) * 0.25e-3
    signal = np.where(np.arange(20) <= 10, 120.0 + 0.6 * np.arange(20), 63.0)
    value, when = peak(time, signal)
    # the rise is capped at half the slope before the jump (0.6 per sample): 0.3 at most
    assert signal[10] <= value <= signal[10] + 0.3 + 1e-12
    assert when == pytest.approx(time[10], abs=0.5 * 0.25e-3)


def test_triangle_tip_between_samples_is_still_refined():
    # a kink (a sled pulse's triangle): the tip lies 0.3 samples after a sample
    time = np.arange(21) * 1e-3
    signal = 98.0 - 5000.0 * np.abs(time - 0.0103)
    value, _ = peak(time, signal)
    assert signal.max() < value <= 98.0 + 1e-9


def test_smooth_peak_is_still_refined():
    # a cosine peak between samples: the refinement finds it within the parabola's error
    time = np.arange(41) * 1e-3
    signal = 200.0 * np.cos(2 * np.pi * 5.0 * (time - 0.0203))
    value, when = peak(time, signal)
    assert signal.max() < value <= 200.0 + 1e-9
    assert when == pytest.approx(0.0203, abs=2e-5)
