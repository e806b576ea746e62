"""Headrest sensor, trigger and actuator (Section 3.4, Eqs. 10-13).

The sensor is near the rear bumper, longitudinal in the vehicle frame; the controller
(``crashlab.model.headrest``) fires on Eq. 13's threshold. A passive headrest keeps the sensor
and a disabled controller. With an active headrest, ``headrest.actuator`` says what the
command drives:

- ``guided`` (a real actuator): it pushes the 3 kg pad forward along its guide (reaction on
  the backrest) up to the stroke, where an end stop holds it;
- ``head_force`` (the paper's idealisation, Section 3.4 and Eqs. 12-13: "the force F_act(t)
  that the actuator applies to the head"): the command acts on the head itself, at its centre
  of mass along the horizontal x axis (Eq. 12's 1D equation), with the reaction on vehicle 1's
  body at the headrest. No mass, no guide, no stroke: the head is pushed wherever it is.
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
    actuator: str = scenario_field("headrest.actuator")  # guided | head_force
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
    if active and params.actuator == "head_force":
        _head_force(asm, controller)
    elif active:
        _actuator(asm, controller, params)


def _head_force(asm: Assembly, controller: HeadrestController) -> None:
    """The commanded force on the head's centre of mass along model x, reaction on vehicle 1
    at the headrest; its value on the head is recorded (``head_actuator_force``) for the
    upper-neck loads."""
    mbs, c = asm.mbs, asm.cabin
    on_head = asm.marker("occupant", "head", c.head_com)
    on_vehicle = asm.marker("vehicle_1", "vehicle_1_body", c.headrest_centre)

    def push(mbs, t, load):
        return [controller.command(t), 0.0, 0.0]

    def react(mbs, t, load):
        return [-controller.command(t), 0.0, 0.0]

    loads = [
        mbs.AddLoad(
            eii.LoadForceVector(
                markerNumber=marker,
                loadVector=[0.0, 0.0, 0.0],
                bodyFixed=False,  # model x: Eq. 12 is the horizontal equation of motion
                loadVectorUserFunction=user,
            )
        )
        for marker, user in ((on_head, push), (on_vehicle, react))
    ]
    asm.add_sensor(
        "head_actuator_force",
        eii.SensorLoad(loadNumber=loads[0], storeInternal=True, writeToFile=False),
    )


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
