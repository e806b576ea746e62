"""Wheel-road contact of one vehicle (Table 7), the optional road bump and braking.

Each axle's wheel centre is held above the road by a one-sided spring-damper (Eq. 14 without
smoothing) at the wheel radius; on the bump the road also pushes back along its slope. A
braked vehicle gets Coulomb friction from ``brake.start_time``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from crashlab.model.assembly import Assembly, ConnectorLaw
from crashlab.model.contact import contact_force
from crashlab.model.params import scenario_field


@dataclass(frozen=True)
class Params:
    vehicle: str  # the tree: vehicle_1 or vehicle_2 (from the parts list)
    stiffness: float = scenario_field("wheels.road_stiffness")  # one wheel [N/m]
    damping: float = scenario_field("wheels.road_damping")  # one wheel [N s/m]
    bump_height: float = scenario_field("environment.road_bump_height")  # [m], 0: flat
    bump_position: float = scenario_field("environment.road_bump_position")  # start x [m]
    bump_length: float = scenario_field("environment.road_bump_length")  # [m]
    brake: bool = scenario_field("{vehicle}.brake.enabled")
    brake_start: float = scenario_field("{vehicle}.brake.start_time")  # [s]
    brake_deceleration: float = scenario_field("{vehicle}.brake.deceleration")  # [m/s^2]


def add(asm: Assembly, params: Params) -> None:
    name = params.vehicle
    k_road, c_road = params.stiffness * 2.0, params.damping * 2.0  # both wheels of the axle
    radius = asm.vehicle.wheel_radius
    bump = (params.bump_height, params.bump_position, params.bump_length)
    brake = bool(params.brake)
    friction = params.brake_deceleration / asm.gravity
    tree = asm.trees[name]
    for axle in ("front", "rear"):
        link = f"{name}_{axle}_wheel"
        force = road_force(radius, k_road, c_road, brake, params.brake_start, friction, bump)
        asm.add_road(
            f"road_{name}_{axle}",
            name,
            link,
            tree.origin[link],
            force,
            ConnectorLaw("road", k_road, radius, bump=bump),
        )


def road_height(x: float, bump: tuple[float, float, float]) -> tuple[float, float]:
    """Road surface height [m] and slope [-] at ``x`` [m]: flat, with one cosine bump.

    ``bump`` = (height, start x, length) [m]; a height of 0 is a flat road.
    """
    height, start, length = bump
    if height == 0.0 or not start <= x <= start + length:
        return 0.0, 0.0
    phase = 2.0 * math.pi * (x - start) / length
    return 0.5 * height * (1.0 - math.cos(phase)), math.pi * height / length * math.sin(phase)


def road_surface(x: np.ndarray, bump: tuple[float, float, float]) -> np.ndarray:
    """Road height [m] at positions ``x`` [m] (vectorised :func:`road_height`)."""
    height, start, length = bump
    phase = 2.0 * np.pi * (np.asarray(x, dtype=float) - start) / length
    inside = (phase >= 0.0) & (phase <= 2.0 * np.pi)
    return np.where(inside, 0.5 * height * (1.0 - np.cos(phase)), 0.0)


def road_force(
    radius: float,
    stiffness: float,
    damping: float,
    brake: bool,
    brake_start: float,
    friction: float,
    bump: tuple[float, float, float] = (0.0, 0.0, 1.0),
):
    """Force (x, y) [N] of one axle's road element (a Cartesian spring-damper from the ground
    origin to the wheel centre: the wheel gets minus this) from the time [s] and the wheel
    centre's position [m] and velocity [m/s]."""
    zero = (0.0, 0.0)

    def force(t: float, x: float, y: float, vx: float, vy: float) -> tuple[float, float]:
        surface, slope = road_height(x, bump)
        penetration = radius - (y - surface)
        rate = -(vy - slope * vx)
        normal = contact_force(penetration, rate, stiffness, damping, 0.0, "none")
        if normal == 0.0:
            return zero
        # on a slope the road pushes back as well as up (the normal leans by the slope)
        longitudinal = slope * normal
        if brake and t >= brake_start:
            # Coulomb friction regularised over 0.1 m/s so the vehicle stops without chatter
            longitudinal += friction * normal * math.tanh(vx / 0.1)
        return (longitudinal, -normal)

    return force
