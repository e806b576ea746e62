"""Dashboard: Table 3 mass rigid on vehicle 1's body, and its face (head and chest contacts)."""

from __future__ import annotations

from dataclasses import dataclass

from crashlab.model.assembly import Assembly, Surface
from crashlab.model.params import scenario_field


@dataclass(frozen=True)
class Params:
    mass: float = scenario_field("interior.dashboard_mass")  # [kg]


def add(asm: Assembly, params: Params) -> None:
    asm.attach(
        "vehicle_1", "vehicle_1_body", params.mass, asm.vehicle_cabin.dashboard_face.point, 0.0
    )
    asm.add_surface(
        "dashboard_face", Surface("vehicle_1", "vehicle_1_body", asm.cabin.dashboard_face)
    )
