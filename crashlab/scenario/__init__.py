"""Scenario files: schema, units, loading, ``extends`` merging and ``--set`` overrides.

>>> sc = load_scenario("scenarios/rear_33kmh.yaml", ["headrest.force=300 N"])
>>> sc["collision.striker_speed"]  # SI: m/s
9.166666666666668
"""

from crashlab.scenario.loader import Override, Parameter, Scenario, load_scenario, parse_override
from crashlab.scenario.units import parse_quantity

__all__ = ["Override", "Parameter", "Scenario", "load_scenario", "parse_override", "parse_quantity"]
