"""Small signal functions on hand-worked arrays."""

import numpy as np
import pandas as pd
import pytest

from crashlab.signals import peak, resample, resultant, to_frame, uniform_grid


def test_resultant_of_a_3_4_5_triangle():
    assert resultant(np.array([3.0]), np.array([4.0]))[0] == 5.0


def test_to_frame_rotates_into_the_body_frame():
    # a global +x vector seen from a frame turned +90 deg points along the frame's -z
    v = to_frame(np.array([[1.0, 0.0]]), np.array([np.pi / 2]))
    assert v[0] == pytest.approx([0.0, -1.0], abs=1e-15)


def test_uniform_grid_includes_the_end():
    grid = uniform_grid(1.0, 10_000.0)
    assert len(grid) == 10_001 and grid[-1] == pytest.approx(1.0, abs=1e-12)


def test_peak_keeps_the_sign_of_the_largest_magnitude():
    t = np.array([0.0, 1.0, 2.0])
    # three samples only: no neighbours on both sides of the ends, the middle one is refined
    assert peak(t, np.array([1.0, -3.0, 2.0]))[0] <= -3.0
    assert peak(t, np.array([1.0, -3.0, 2.0]), absolute=False) == (2.0, 2.0)


def test_resample_is_linear_between_samples():
    frame = pd.DataFrame({"time": [0.0, 0.002, 0.004], "a": [0.0, 2.0, 0.0]})
    out = resample(frame, 1000.0, 0.004)
    # linear interpolation: exact on this piecewise-linear signal (float rounding only)
    assert out["a"].to_numpy() == pytest.approx([0.0, 1.0, 2.0, 1.0, 0.0], abs=1e-12)
    # never above the largest sample: interpolation invents no peaks
    assert out["a"].max() <= frame["a"].max()


def test_peak_between_samples_is_found_by_the_parabola():
    # a parabola sampled off its vertex: the refinement recovers the vertex exactly
    t = np.arange(0.0, 0.02, 0.002)
    y = 100.0 - 1e6 * (t - 0.0093) ** 2
    value, when = peak(t, y, absolute=False)
    assert value == pytest.approx(100.0, rel=1e-12)
    assert when == pytest.approx(0.0093, abs=1e-12)
    # and keeps the sign for a negative peak
    value, when = peak(t, -y)
    assert value == pytest.approx(-100.0, rel=1e-12)


def test_peak_of_a_sampled_half_sine_is_within_the_sampling_error():
    # half-sine of 20 ms sampled at 2 ms with the crest between samples: raw max is
    # cos(pi * 0.5 / 10) = 98.8 % of the crest, the parabola gets within 0.1 %
    t = np.arange(0.0, 0.021, 0.002) + 0.001
    y = np.sin(np.pi * t / 0.02)
    assert y.max() < 0.99
    value, _ = peak(t, y, absolute=False)
    assert value == pytest.approx(1.0, rel=1e-3)
