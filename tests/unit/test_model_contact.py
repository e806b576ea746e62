"""Eq. 14 contact law: pushes, never pulls; the smoothing s(d) is continuous and bounded."""

import numpy as np
import pytest

from crashlab.model.contact import SMOOTHING_FUNCTIONS, Bottoming, contact_force, smoothing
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


# the head-headrest pad's bottoming as shipped (scenarios/base.yaml): 40 mm, 200 kN/m
BOTTOM_DEPTH, BOTTOM_STIFFNESS = 0.040, 200e3


def test_bottoming_adds_its_stiffness_beyond_its_depth_only():
    pad = Bottoming(BOTTOM_DEPTH, BOTTOM_STIFFNESS)
    # before the depth: Eq. 14 unchanged, bit for bit
    for d, rate in ((0.001, 0.3), (0.02, -0.1), (BOTTOM_DEPTH, 0.5)):
        assert contact_force(d, rate, K, B, W, "smoothstep", pad) == contact_force(
            d, rate, K, B, W, "smoothstep"
        )
    # 5 mm beyond it: k d + k_b (d - d_b) + b d' (sums of a few products: 1e-15 relative)
    assert contact_force(0.045, 0.5, K, B, W, "smoothstep", pad) == pytest.approx(
        K * 0.045 + BOTTOM_STIFFNESS * 0.005 + B * 0.5, rel=1e-15
    )
    # it never pulls: a fast rebound clips the force at zero as without it
    assert contact_force(0.045, -50.0, K, B, W, "smoothstep", pad) == 0.0


def test_bottoming_energy_is_the_integral_of_its_force():
    pad = Bottoming(BOTTOM_DEPTH, BOTTOM_STIFFNESS)
    d = np.linspace(0.0, 0.06, 6001)
    elastic = np.array([contact_force(x, 0.0, K, 0.0, W, "smoothstep", pad) for x in d])
    numeric = np.concatenate([[0.0], np.cumsum(0.5 * (elastic[1:] + elastic[:-1]) * np.diff(d))])
    analytic = _contact_energy(d, K, W, "smoothstep") + pad.energy(d)
    # the kink at d_b adds at most one trapezoid's error, k_b h^2 / 8 = 2.5e-6 J (h = 10 um),
    # 5e-8 of U(60 mm) = 54 J; the smoothstep's as in the test above: 1e-6 of U bounds both
    assert np.allclose(analytic, numeric, rtol=0, atol=1e-6 * analytic[-1])


@pytest.mark.parametrize(("depth", "stiffness"), [(0.0, 1e5), (-0.01, 1e5), (0.04, -1.0)])
def test_impossible_bottoming_is_refused(depth, stiffness):
    with pytest.raises(ValueError, match="bottoming"):
        Bottoming(depth, stiffness)
