"""Assembly of a scenario into an Exudyn model: the list of its parts, added in order.

Planar (sagittal) model. Exudyn's x-y plane is the vehicle's x-z plane: Exudyn y is up.
Each vehicle and the occupant is an ``ObjectKinematicTree`` (minimal coordinates, so every
Exudyn solver can integrate it); contacts, belts and the road are force elements between
points on the trees, evaluated together from the trees' coordinates (``crashlab.model.forces``).
Vehicle 1 (struck, with occupant) always faces +x.

The parts (``crashlab.model.parts``, one module each) add their bodies first, then their
forces and sensors (see ``crashlab.model.assembly``): a new part is one module and one line in
:data:`PARTS`. The order is the order of the items in the Exudyn system, which fixes the
order in which their forces are summed (the force elements in the order the parts add them):
the shipped results depend on it to the last bit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np

from crashlab.errors import ModelError
from crashlab.model.assembly import (  # noqa: F401 (the names other modules import from here)
    FAR_DISTANCE,
    SETTLE_HOLD_STIFFNESS,
    Assembly,
    ConnectorLaw,
    CrashModel,
    HeadLoad,
    Link,
    Tree,
)
from crashlab.model.geometry import (
    CabinDimensions,
    CabinGeometry,
    Plane,
    VehicleDimensions,
    cabin_geometry,
    vehicle_geometry,
)
from crashlab.model.params import from_scenario, scenario_field
from crashlab.model.parts import (
    actuator,
    airbag,
    backrest,
    belt,
    cabin_contacts,
    dashboard,
    headrest,
    occupant,
    occupant_sensors,
    road,
    seat_cushion,
    sled,
    striker,
    struck_vehicle,
    suspension,
    thigh_cushion,
    vehicle_contact,
)
from crashlab.model.parts.occupant import CHEST_EXTENT  # noqa: F401
from crashlab.model.parts.road import road_height, road_surface  # noqa: F401


@dataclass(frozen=True)
class Part:
    """One entry of the parts list: a part module (``Params`` and ``add``) under a name,
    with the placeholders of its scenario paths (``{"vehicle": "vehicle_2"}``)."""

    name: str
    module: ModuleType
    names: Mapping[str, str] = field(default_factory=dict)

    def params(self, scenario) -> object:
        return from_scenario(self.module.Params, scenario, self.names)


V1, V2 = {"vehicle": "vehicle_1"}, {"vehicle": "vehicle_2"}
# Bodies first (a tree's links in this order), then forces and sensors.
BODIES = (
    Part("struck_vehicle", struck_vehicle),
    Part("dashboard", dashboard),
    Part("seat_cushion", seat_cushion),
    Part("airbag", airbag),
    Part("suspension_vehicle_1", suspension, V1),
    Part("backrest", backrest),
    Part("headrest", headrest),
    Part("occupant", occupant),
)
STRIKER = (Part("striker", striker), Part("suspension_vehicle_2", suspension, V2))
RESTRAINTS = (
    Part("cabin_contacts", cabin_contacts),
    Part("thigh_cushion", thigh_cushion),
)
INSTRUMENTS = (
    Part("belt", belt),
    Part("road_vehicle_1", road, V1),
)
SENSORS = (Part("actuator", actuator), Part("occupant_sensors", occupant_sensors))
PARTS: dict[str, tuple[Part, ...]] = {
    "rear": BODIES
    + STRIKER
    + RESTRAINTS
    + (Part("vehicle_contact", vehicle_contact),)
    + INSTRUMENTS
    + (Part("road_vehicle_2", road, V2),)
    + SENSORS,
    "sled": BODIES + RESTRAINTS + (Part("sled", sled),) + INSTRUMENTS + SENSORS,
}
PARTS["frontal"] = PARTS["rear"]


@dataclass(frozen=True)
class World:
    """What every part shares: gravity and the collision type that picks the parts."""

    collision_type: str = scenario_field("collision.type")  # frontal | rear | sled
    gravity: float = scenario_field("environment.gravity")  # [m/s^2]


def build_model(scenario) -> CrashModel:
    """Assemble the scenario's parts into an Exudyn system.

    ``scenario[path]`` must give SI values (see ``crashlab.scenario``).
    """
    world = from_scenario(World, scenario)
    if world.collision_type not in PARTS:
        raise ModelError(
            f"collision.type must be 'frontal', 'rear' or 'sled', got {world.collision_type!r}"
            " (t1_driven runs are built by crashlab.model.t1_driven)"
        )
    parts = PARTS[world.collision_type]
    params = [part.params(scenario) for part in parts]  # every value read once, up front
    vehicle = from_scenario(VehicleDimensions, scenario)
    vehicle_cabin = cabin_geometry(from_scenario(CabinDimensions, scenario))  # vehicle-1 frame
    struck_cg = np.array([0.0, vehicle.cg_height])
    asm = Assembly(
        scenario,
        vehicle_geometry(vehicle),
        vehicle_cabin,
        _shift_cabin(vehicle_cabin, struck_cg),  # occupant coordinates in the model frame
        struck_cg,
        world.gravity,
    )
    for part, values in zip(parts, params, strict=True):
        asm.params[part.name] = values
        part.module.add(asm, values)
    return asm.finish()


def _shift_cabin(cabin: CabinGeometry, shift: np.ndarray) -> CabinGeometry:
    """Cabin geometry moved by ``shift`` [m] (vehicle frame -> model frame at design)."""
    moved = {}
    for key, value in cabin.__dict__.items():
        if isinstance(value, Plane):
            moved[key] = Plane(value.point + shift, value.normal)
        elif isinstance(value, np.ndarray) and key not in (
            "backrest_axis",
            "backrest_normal",
            "torso_axis",
        ):
            moved[key] = value + shift
        elif isinstance(value, tuple):
            moved[key] = tuple(v + shift for v in value)
        else:
            moved[key] = value
    return CabinGeometry(**moved)
