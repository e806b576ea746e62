"""Vehicle 1, the struck car that carries the occupant: body on x, z and pitch joints.

Table 3 mass, pitch inertia from the radius of gyration. Its wheels are the suspension part;
the dashboard, seat and airbag parts attach their masses to its body.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np

from crashlab.model.assembly import Assembly, Link, Tree
from crashlab.model.params import scenario_field

NAME = "vehicle_1"


@dataclass(frozen=True)
class Params:
    mass: float = scenario_field("vehicle_1.mass")  # [kg]
    pitch_radius: float = scenario_field("vehicle_geometry.pitch_radius_of_gyration")  # [m]
    struck_speed: float = scenario_field("collision.struck_speed")  # initial x velocity [m/s]


def add(asm: Assembly, params: Params) -> None:
    cg = asm.struck_cg
    tree = asm.add_tree(Tree(NAME, base=np.array([cg[0], 0.0]), heading=1.0))
    add_body(tree, cg, params.mass, params.pitch_radius)
    asm.settle_hold.append((NAME, tree.index[f"{NAME}_x"]))
    asm.initial_velocity[NAME] = params.struck_speed
    asm.declare_outputs(
        "struck_vehicle", "vehicle_1_velocity_x", "vehicle_1_acceleration_x", "vehicle_1_pitch_deg"
    )


def add_body(tree: Tree, cg: np.ndarray, mass: float, pitch_radius: float) -> None:
    """A vehicle body at ``cg`` [m] on x, z and pitch joints; masses attach to it."""
    name = tree.name
    tree.add(Link(f"{name}_x", exu.JointType.PrismaticX), None, tree.base)
    tree.add(Link(f"{name}_z", exu.JointType.PrismaticY), f"{name}_x", cg)
    body = Link(
        f"{name}_body",
        exu.JointType.RevoluteZ,
        payload=[(mass, np.zeros(2), mass * pitch_radius**2)],
    )
    tree.add(body, f"{name}_z", cg)
