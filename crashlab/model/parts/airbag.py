"""Airbag (Table 3 mass) in front of the head, rigid on vehicle 1's body; opt-in per scenario.

The paper's frontal case (Section 4.1) has it. Its face is a contact surface for the head.
"""

from __future__ import annotations

from dataclasses import dataclass

from crashlab.model.assembly import Assembly, Surface
from crashlab.model.params import scenario_field


@dataclass(frozen=True)
class Params:
    enabled: bool = scenario_field("interior.airbag_enabled")
    mass: float = scenario_field("interior.airbag_mass")  # [kg]


def add(asm: Assembly, params: Params) -> None:
    if not params.enabled:
        return
    asm.attach("vehicle_1", "vehicle_1_body", params.mass, asm.vehicle_cabin.airbag_face.point, 0.0)
    asm.add_surface("airbag_face", Surface("vehicle_1", "vehicle_1_body", asm.cabin.airbag_face))
