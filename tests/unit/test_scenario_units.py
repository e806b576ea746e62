"""Quantity parsing: SI conversions and every unit error path."""

from __future__ import annotations

import math

import pytest

from crashlab.errors import ScenarioError
from crashlab.scenario.units import parse_quantity

# Tolerance for conversions that are exact ratios (km/h = 1/3.6 m/s, mm = 1e-3 m): pint
# multiplies by a rounded factor, so results may differ from hand arithmetic in the last bit
# or two; 1e-12 relative is far above that and far below any physical significance.
REL = 1e-12


def pq(text, unit):
    return parse_quantity(text, unit, file="t.yaml", field="a.b")


@pytest.mark.parametrize(
    ("text", "unit", "expected"),
    [
        ("33 km/h", "m/s", 33 / 3.6),
        ("0 km/h", "m/s", 0.0),
        ("100 mm", "m", 0.1),
        ("-100 mm", "m", -0.1),
        ("30000 N/m", "N/m", 30000.0),
        ("3000 N*s/m", "N*s/m", 3000.0),
        ("1.5 N*m/deg", "N*m/rad", 1.5 * 180 / math.pi),
        ("1.5 N*m/rad", "N*m/rad", 1.5),
        ("0.02 N*m*s/deg", "N*m*s/rad", 0.02 * 180 / math.pi),
        ("25 deg", "rad", 25 * math.pi / 180),
        ("10 kHz", "Hz", 10000.0),
        ("1.0e-4 kg*m^2", "kg*m^2", 1.0e-4),
        ("1.0e6 N/m", "N/m", 1.0e6),
        ("10 ms", "s", 0.01),
        ("9.81 m/s^2", "m/s^2", 9.81),
        ("1236 kg", "kg", 1236.0),
    ],
)
def test_si_conversion(text: str, unit: str, expected: float) -> None:
    assert pq(text, unit) == pytest.approx(expected, rel=REL, abs=1e-300)


@pytest.mark.parametrize("token", ["g", "g0", "g_n", "g_0"])
def test_g_is_standard_gravity_for_accelerations(token: str) -> None:
    # 9.80665 m/s^2 by definition (CGPM 1901); one multiplication, so 1e-12 relative.
    assert pq(f"0.8 {token}", "m/s^2") == pytest.approx(0.8 * 9.80665, rel=REL)


def test_g_is_gram_elsewhere() -> None:
    assert pq("500 g", "kg") == pytest.approx(0.5, rel=REL)


def test_dimensionless_accepts_bare_numbers() -> None:
    assert pq("0.8", "") == 0.8
    assert pq(0.8, "") == 0.8


def test_wrong_dimension_names_field_expected_and_given() -> None:
    with pytest.raises(ScenarioError) as exc:
        pq("1.5 Nm/deg", "N*m/rad")  # pint does not read "Nm" as newton metre
    msg = str(exc.value)
    assert msg.startswith("t.yaml: field 'a.b': ")
    assert "expected a quantity in N*m/rad (e.g. '1.5 N*m/deg')" in msg
    assert "got '1.5 Nm/deg' (" in msg
    assert "\n" not in msg


def test_mass_for_stiffness_rejected() -> None:
    with pytest.raises(
        ScenarioError, match=r"expected a quantity in N/m .*got '30 kg' \(kilogram\)"
    ):
        pq("30 kg", "N/m")


@pytest.mark.parametrize("text", ["33", 33, 33.0])
def test_missing_unit(text: object) -> None:
    with pytest.raises(ScenarioError, match="missing unit"):
        pq(text, "m/s")


def test_per_angle_needs_explicit_angle_unit() -> None:
    with pytest.raises(ScenarioError, match="missing angle unit"):
        pq("1.5 N*m", "N*m/rad")


def test_angle_needs_explicit_angle_unit() -> None:
    with pytest.raises(ScenarioError, match="missing unit"):
        pq("25", "rad")


def test_angle_unit_where_none_expected() -> None:
    with pytest.raises(ScenarioError, match="expected a quantity in Hz"):
        pq("10 rad/s", "Hz")


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("5 furlongz", "unknown unit"),
        ("km/h", "missing number"),
        ("", "empty value"),
        ("5 m/", "cannot read"),
        (True, "expected a quantity"),
    ],
)
def test_unreadable(text: object, fragment: str) -> None:
    with pytest.raises(ScenarioError, match=fragment):
        pq(text, "m/s")


def test_non_finite_rejected() -> None:
    with pytest.raises(ScenarioError, match="finite"):
        pq("inf", "")
