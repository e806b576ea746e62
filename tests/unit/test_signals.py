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
    assert peak(t, np.array([1.0, -3.0, 2.0])) == (-3.0, 1.0)
    assert peak(t, np.array([1.0, -3.0, 2.0]), absolute=False) == (2.0, 2.0)


def test_resample_is_linear_between_samples():
    frame = pd.DataFrame({"time": [0.0, 0.002, 0.004], "a": [0.0, 2.0, 0.0]})
    out = resample(frame, 1000.0, 0.004)
    # linear interpolation: exact on this piecewise-linear signal (float rounding only)
    assert out["a"].to_numpy() == pytest.approx([0.0, 1.0, 2.0, 1.0, 0.0], abs=1e-12)
    # never above the largest sample: interpolation invents no peaks
    assert out["a"].max() <= frame["a"].max()
