"""The foam contact law: it follows its force-deflection table, bottoms out with the last
slope, is zero at touch, never pulls, and stores exactly the integral of its curve."""

import numpy as np
import pytest

from crashlab.model.contact import FoamCurve

# a pad like the reproduction set's: knee at 8 mm, plateau to 40 mm, bottoming to 50 mm
CURVE = FoamCurve((0.0, 0.008, 0.040, 0.050), (0.0, 370.0, 600.0, 3000.0), damping=0.5)


def test_matches_its_table_at_the_points_and_between_them():
    for d, f in zip(CURVE.deflection, CURVE.force, strict=True):
        # at rest (d' = 0) the force is the table's, to rounding
        assert CURVE.contact_force(d, 0.0) == pytest.approx(f, rel=1e-12, abs=1e-9)
    # linear between the points: the midpoint of each segment
    for (d0, d1), (f0, f1) in zip(
        zip(CURVE.deflection[:-1], CURVE.deflection[1:], strict=True),
        zip(CURVE.force[:-1], CURVE.force[1:], strict=True),
        strict=True,
    ):
        assert CURVE.elastic(0.5 * (d0 + d1)) == pytest.approx(0.5 * (f0 + f1), rel=1e-12)


def test_bottoming_continues_the_last_slope():
    slope = (3000.0 - 600.0) / 0.010  # 240 kN/m
    assert CURVE.elastic(0.060) == pytest.approx(3000.0 + slope * 0.010, rel=1e-12)


def test_zero_at_touch_and_when_apart():
    # unlike Eq. 14's b d', Hunt-Crossley damping is zero at zero penetration at any speed
    for rate in (0.0, 3.0, 100.0, -3.0):
        assert CURVE.contact_force(0.0, rate) == 0.0
        assert CURVE.contact_force(-0.01, rate) == 0.0
    # and it grows continuously from touch: 1 um in at 5 m/s gives well under a newton
    assert 0.0 < CURVE.contact_force(1e-6, 5.0) < 1.0


def test_never_pulls():
    rng = np.random.default_rng(11)
    depths = rng.uniform(-0.01, 0.07, 2000)
    rates = rng.uniform(-20.0, 20.0, 2000)
    forces = np.array([CURVE.contact_force(d, r) for d, r in zip(depths, rates, strict=True)])
    assert forces.min() >= 0.0
    # fast unloading (d' < -1/alpha = -2 m/s) leaves the pad behind: no force at all
    assert CURVE.contact_force(0.03, -2.5) == 0.0
    # damping adds to the elastic force on loading and takes from it on unloading
    assert CURVE.contact_force(0.03, 1.0) == pytest.approx(1.5 * CURVE.elastic(0.03))
    assert CURVE.contact_force(0.03, -1.0) == pytest.approx(0.5 * CURVE.elastic(0.03))


def test_stored_energy_is_the_integral_of_the_curve():
    d = np.linspace(-0.005, 0.065, 7001)
    fine = np.linspace(0.0, 0.065, 65001)
    elastic = np.array([CURVE.elastic(x) for x in fine])
    # cumulative trapezoid on a 1 um grid: exact at the grid points for the piecewise-linear
    # curve (its kinks fall on the grid); between grid points linear interpolation of the
    # quadratic energy is off by at most slope * h^2 / 8 = 240 kN/m * 1e-12 m^2 / 8 = 3e-8 J
    integral = np.concatenate(
        [[0.0], np.cumsum(0.5 * (elastic[1:] + elastic[:-1]) * np.diff(fine))]
    )
    expected = np.interp(np.clip(d, 0.0, None), fine, integral)
    assert np.allclose(CURVE.energy(d), expected, rtol=1e-9, atol=1e-7)


@pytest.mark.parametrize(
    "deflection, force",
    [
        ((0.0,), (0.0,)),  # one point
        ((0.0, 0.01), (0.0, 10.0, 20.0)),  # unequal lengths
        ((0.001, 0.01), (0.0, 10.0)),  # not from (0, 0)
        ((0.0, 0.01), (5.0, 10.0)),  # force jump at touch
        ((0.0, 0.02, 0.01), (0.0, 10.0, 20.0)),  # deflections not increasing
        ((0.0, 0.01, 0.02), (0.0, 20.0, 10.0)),  # softening
    ],
)
def test_bad_curves_are_refused(deflection, force):
    with pytest.raises(ValueError):
        FoamCurve(deflection, force)


@pytest.mark.parametrize(
    "overrides, field",
    [
        (["contacts.head_headrest.foam_force=[0 N, 320 N]"], "contacts.head_headrest.foam_force"),
        (
            ["contacts.head_headrest.foam_deflection=[0 mm, 40 mm, 30 mm]"],
            "contacts.head_headrest.foam_deflection",
        ),
        (
            ["contacts.head_headrest.foam_force=[5 N, 320 N, 2320 N]"],
            "contacts.head_headrest.foam_deflection",
        ),
        (
            ["contacts.head_headrest.foam_force=[0 N, 320 N, 100 N]"],
            "contacts.head_headrest.foam_force",
        ),
        (
            ["contacts.head_headrest.foam_force=[0 N, 3 m, 100 N]"],
            "contacts.head_headrest.foam_force[1]",
        ),
    ],
)
def test_a_bad_foam_curve_in_a_scenario_names_its_field(overrides, field):
    from pathlib import Path

    from crashlab.errors import ScenarioError
    from crashlab.scenario import load_scenario

    base = Path(__file__).resolve().parents[2] / "scenarios" / "base.yaml"
    with pytest.raises(ScenarioError) as error:
        load_scenario(base, ["contacts.head_headrest.law=foam", *overrides])
    assert error.value.field == field
