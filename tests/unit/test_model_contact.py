"""Eq. 14 contact law: pushes, never pulls; the smoothing s(d) is continuous and bounded."""

import numpy as np
import pytest

from crashlab.model.contact import SMOOTHING_FUNCTIONS, contact_force, smoothing
from crashlab.signals import _contact_energy

K, B, W = 8000.0, 100.0, 0.005  # Table 7 head-headrest; 5 mm transition


@pytest.mark.parametrize("kind", SMOOTHING_FUNCTIONS)
def test_no_force_without_penetration(kind):
    assert contact_force(0.0, 5.0, K, B, W, kind) == 0.0
    assert contact_force(-0.01, 5.0, K, B, W, kind) == 0.0


@pytest.mark.parametrize("kind", SMOOTHING_FUNCTIONS)
def test_never_pulls_when_separating_fast(kind):
    # damping term alone would be b * d' = 100 * (-10) = -1000 N: clipped to zero
    assert contact_force(0.02, -10.0, K, B, W, kind) == 0.0


def test_plain_kelvin_voigt_beyond_the_transition():
    # past the width s = 1: f = k d + b d' exactly (float arithmetic on small integers)
    assert contact_force(0.02, 0.5, K, B, W, "smoothstep") == pytest.approx(
        K * 0.02 + B * 0.5, rel=1e-15
    )


@pytest.mark.parametrize("kind", ["linear", "smoothstep"])
def test_smoothing_is_continuous_and_monotone(kind):
    d = np.linspace(-0.001, 2 * W, 2001)
    s = np.array([smoothing(x, W, kind) for x in d])
    assert s.min() == 0.0 and s.max() == 1.0
    assert np.all(np.diff(s) >= 0.0)
    # continuity: no jump larger than the slope bound (1.5/W for smoothstep) times the spacing
    assert np.max(np.abs(np.diff(s))) <= 1.5 / W * (d[1] - d[0]) + 1e-12


def test_smoothing_removes_the_damping_jump_at_touch():
    # plain law jumps to b*v at first touch; smoothed law starts from zero
    v = 3.0
    assert contact_force(1e-9, v, K, B, W, "none") == pytest.approx(B * v, rel=1e-3)
    assert contact_force(1e-9, v, K, B, W, "smoothstep") < 1e-3


def test_unknown_smoothing_is_refused():
    with pytest.raises(ValueError):
        smoothing(0.001, W, "cubic")


@pytest.mark.parametrize("kind", SMOOTHING_FUNCTIONS)
def test_stored_energy_is_the_integral_of_the_elastic_force(kind):
    # energy bookkeeping used by the energy tests: U(d) = integral of s(x) k x dx
    d = np.linspace(0.0, 3 * W, 3001)
    force = np.array([smoothing(x, W, kind) * K * x for x in d])
    numeric = np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(d))])
    analytic = _contact_energy(d, K, W, kind)
    # trapezoid rule error ~ h^2 * max|f''| * L / 12: well below 1e-6 of the final energy here
    assert np.allclose(analytic, numeric, rtol=0, atol=1e-6 * analytic[-1])
