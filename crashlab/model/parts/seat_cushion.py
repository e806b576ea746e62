"""Seat cushion (Table 3 lower seat mass) rigid on vehicle 1's body, and its surface."""

from __future__ import annotations

from dataclasses import dataclass

from crashlab.model.assembly import Assembly, Surface
from crashlab.model.params import scenario_field


@dataclass(frozen=True)
class Params:
    mass: float = scenario_field("interior.lower_seat_mass")  # [kg]


def add(asm: Assembly, params: Params) -> None:
    asm.attach("vehicle_1", "vehicle_1_body", params.mass, asm.vehicle_cabin.cushion.point, 0.0)
    asm.add_surface("cushion", Surface("vehicle_1", "vehicle_1_body", asm.cabin.cushion))
    asm.declare_outputs(
        "seat_cushion", "cushion_front_x", "cushion_front_z", "cushion_rear_x", "cushion_rear_z"
    )
