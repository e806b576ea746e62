"""Headrest sensor, trigger and actuator (Section 3.4, Eqs. 10-13).

The sensor is near the rear bumper, longitudinal in the vehicle frame; the controller
(``crashlab.model.headrest``) fires on Eq. 13's threshold. With an active headrest the
actuator pushes the pad forward along its guide (reaction on the backrest) up to the stroke,
where an end stop holds it. A passive headrest keeps the sensor and a disabled controller.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn.itemInterface as eii
import numpy as np

from crashlab.model.assembly import Assembly
from crashlab.model.headrest import HeadrestController
from crashlab.model.params import scenario_field


@dataclass(frozen=True)
class Params:
    mode: str = scenario_field("headrest.mode")  # passive | active
    sensor_x: float = scenario_field("headrest.sensor_x")  # from vehicle 1's CG [m]
    sensor_z: float = scenario_field("headrest.sensor_z")  # [m]
    sensor_filter_cutoff: float = scenario_field("headrest.sensor_filter_cutoff")  # [Hz]
    sensor_noise: float = scenario_field("headrest.sensor_noise")  # [m/s^2]
    sensor_noise_seed: float = scenario_field("headrest.sensor_noise_seed")
    threshold: float = scenario_field("headrest.threshold")  # Eq. 13 [m/s^2]
    trigger_min_duration: float = scenario_field("headrest.trigger_min_duration")  # [s]
    force: float = scenario_field("headrest.force")  # F_max [N]
    force_profile: str = scenario_field("headrest.force_profile")  # step | ramp
    ramp_time: float = scenario_field("headrest.ramp_time")  # [s]
    activation_delay: float = scenario_field("headrest.activation_delay")  # [s]
    latch: bool = scenario_field("headrest.latch")
    hold_time: float = scenario_field("headrest.hold_time")  # [s]
    stroke: float = scenario_field("headrest.stroke")  # [m]
    stop_stiffness: float = scenario_field("headrest.stop_stiffness")  # [N/m]


def add(asm: Assembly, params: Params) -> None:
    active = params.mode == "active"
    controller = HeadrestController(
        threshold=params.threshold,
        force=params.force,
        cutoff=params.sensor_filter_cutoff,
        delay=params.activation_delay,
        latch=bool(params.latch),
        hold_time=params.hold_time,
        profile=params.force_profile,
        ramp_time=params.ramp_time,
        enabled=active,
        min_duration=params.trigger_min_duration,
        noise=params.sensor_noise,
        noise_seed=int(params.sensor_noise_seed),
    )
    asm.controller = controller
    sensor_point = asm.struck_cg + np.array([params.sensor_x, params.sensor_z])
    asm.add_acceleration_sensor("headrest_sensor", "vehicle_1", "vehicle_1_body", sensor_point)
    asm.declare_outputs(
        "actuator",
        "sensor_acceleration_x",
        "sensor_acceleration_x_filtered",
        "headrest_actuator_force",
    )
    if active:
        _actuator(asm, controller, params)


def _actuator(asm: Assembly, controller: HeadrestController, params: Params) -> None:
    """Actuator load on the headrest (reaction on the backrest) and the guide's end stops."""
    mbs, centre = asm.mbs, asm.cabin.headrest_centre
    on_headrest = asm.marker("vehicle_1", "headrest", centre)
    on_backrest = asm.marker("vehicle_1", "backrest", centre)

    def push(mbs, t, load):
        return [controller.command(t), 0.0, 0.0]

    def react(mbs, t, load):
        return [-controller.command(t), 0.0, 0.0]

    for marker, user in ((on_headrest, push), (on_backrest, react)):
        mbs.AddLoad(
            eii.LoadForceVector(
                markerNumber=marker,
                loadVector=[0.0, 0.0, 0.0],
                bodyFixed=True,
                loadVectorUserFunction=user,
            )
        )

    stroke, k_stop = params.stroke, params.stop_stiffness
    stop_marker = asm.coordinate_marker("vehicle_1", "headrest")
    ground_node = mbs.AddNode(eii.NodePointGround())
    ground_marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))

    def end_stops(mbs, t, item, u, v, k, d, offset):
        if u > stroke:
            return k_stop * (u - stroke)
        if u < 0.0:
            return k_stop * u
        return 0.0

    mbs.AddObject(
        eii.CoordinateSpringDamper(
            markerNumbers=[ground_marker, stop_marker],
            stiffness=k_stop,
            springForceUserFunction=end_stops,
            visualization=eii.VCoordinateSpringDamper(show=False),
        )
    )
