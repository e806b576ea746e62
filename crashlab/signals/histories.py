"""Named time histories on the solver's own grid, derived part by part.

Each part of the model declares the signals it produces (``CrashModel.outputs``, from
``Assembly.declare_outputs``); the functions here derive them from the raw sensors, one group
of parts each, in the column order of the results files: vehicles, the headrest's sensor and
actuator, the occupant, the connectors' forces, the stick-figure points.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from crashlab.model.assembly import CrashModel
from crashlab.model.geometry import NECK_JOINTS
from crashlab.model.kinematics import (
    TreeFrames,
    point_position,
    point_velocity,
    tree_frames,
    velocity_at,
)
from crashlab.signals.basics import Coordinates, resultant, to_frame
from crashlab.signals.neck import upper_neck_loads
from crashlab.solve import RawSolution

NECK_LINKS = [f"vertebra_{k}" for k in range(1, NECK_JOINTS)] + ["head"]


@dataclass
class Recording:
    """What the derivations share: the raw data cut to ``steps``, and the columns so far."""

    model: CrashModel
    raw: RawSolution
    steps: int
    time: np.ndarray
    v1: Coordinates
    occ: Coordinates
    pitch_1: np.ndarray  # vehicle 1's pitch [rad]
    frames: TreeFrames  # the occupant's
    v1_frames: TreeFrames
    cols: dict[str, np.ndarray] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)

    def add(self, name: str, values: np.ndarray, unit: str) -> None:
        self.cols[name] = np.asarray(values, dtype=float)
        self.units[name] = unit


def solver_histories(model: CrashModel, raw: RawSolution) -> tuple[pd.DataFrame, dict[str, str]]:
    """All named signals on the solver's own time grid (SI; angles in deg where named)."""
    lengths = [len(v) for v in raw.sensors.values() if v.ndim == 2]
    steps = min(lengths) if lengths else 0
    time = raw.sensors["vehicle_1_q"][:steps, 0]
    v1 = Coordinates(raw, "vehicle_1", steps)
    occ = Coordinates(raw, "occupant", steps)
    i1 = model.trees["vehicle_1"].index
    rec = Recording(
        model,
        raw,
        steps,
        time,
        v1,
        occ,
        pitch_1=v1.q[:, i1["vehicle_1_body"]],
        frames=tree_frames(model.trees["occupant"], occ.q, occ.q_t),
        v1_frames=tree_frames(model.trees["vehicle_1"], v1.q, v1.q_t),
    )
    rec.add("time", time, "s")
    for derive in (vehicles, headrest_sensor_and_actuator, occupant, connector_forces):
        derive(rec)
    stick_figure(rec)
    return pd.DataFrame(rec.cols), rec.units


def vehicles(rec: Recording) -> None:
    """Struck vehicle and striker (parts struck_vehicle, striker): x velocity, acceleration,
    vehicle 1's pitch."""
    trees, steps = rec.model.trees, rec.steps
    i1 = trees["vehicle_1"].index
    rec.add("vehicle_1_velocity_x", rec.v1.q_t[:, i1["vehicle_1_x"]], "m/s")
    if "vehicle_2" in trees:  # no striker in a sled run
        v2 = Coordinates(rec.raw, "vehicle_2", steps)
        i2 = trees["vehicle_2"].index
        rec.add("vehicle_2_velocity_x", v2.q_t[:, i2["vehicle_2_x"]], "m/s")
    rec.add("vehicle_1_acceleration_x", rec.v1.q_tt[:, i1["vehicle_1_x"]], "m/s^2")
    if "vehicle_2" in trees:
        rec.add("vehicle_2_acceleration_x", v2.q_tt[:, i2["vehicle_2_x"]], "m/s^2")
    rec.add("vehicle_1_pitch_deg", np.degrees(rec.pitch_1), "deg")


def headrest_sensor_and_actuator(rec: Recording) -> None:
    """Parts actuator and headrest: the sensor (vehicle frame), the controller's filtered
    signal and commanded force, the headrest's travel on its guide."""
    steps, cols = rec.steps, rec.cols
    sensor = rec.raw.sensors["headrest_sensor"][:steps, 1:3]
    rec.add("sensor_acceleration_x", to_frame(sensor, rec.pitch_1)[:, 0], "m/s^2")
    history = rec.raw.controller_history
    if len(history):
        # controller samples at step starts: put them on the same grid
        filtered = np.interp(rec.time, history[:, 0], history[:, 2])
        rec.add("sensor_acceleration_x_filtered", filtered, "m/s^2")
        force = np.interp(rec.time, history[:, 0], history[:, 3])
        rec.add("headrest_actuator_force", force, "N")
    else:
        rec.add("sensor_acceleration_x_filtered", cols["sensor_acceleration_x"], "m/s^2")
        rec.add("headrest_actuator_force", np.zeros(steps), "N")
    i1 = rec.model.trees["vehicle_1"].index
    stroke = rec.v1.q[:, i1["headrest"]] if "headrest" in i1 else np.zeros(steps)
    rec.add("headrest_stroke", stroke, "m")


def occupant(rec: Recording) -> None:
    """Part occupant (with occupant_sensors): head and T1 accelerations in their own frames,
    head-torso rotation and displacement, head velocity relative to the car, neck loads."""
    model, steps, frames = rec.model, rec.steps, rec.frames
    occ_tree, cabin = model.trees["occupant"], model.cabin
    head_angle = frames.angle[occ_tree.index["head"]]
    torso_angle = frames.angle[occ_tree.index["upper_body"]]
    head_global = rec.raw.sensors["head_acceleration"][:steps, 1:3]
    head_local = to_frame(head_global, head_angle)
    rec.add("head_acceleration_x", head_local[:, 0], "m/s^2")
    rec.add("head_acceleration_z", head_local[:, 1], "m/s^2")
    rec.add("head_acceleration_resultant", resultant(head_local[:, 0], head_local[:, 1]), "m/s^2")
    # positive: extension (head rotates rearward relative to the torso)
    # from the settled posture at t = 0, like the displacement below
    rotation = head_angle - torso_angle
    rotation_deg = np.degrees(rotation - (rotation[0] if steps else 0.0))
    rec.add("head_torso_rotation_deg", rotation_deg, "deg")
    head = point_position(occ_tree, frames, "head", cabin.head_com)
    t1 = point_position(occ_tree, frames, "upper_body", cabin.t1)
    relative = to_frame(head - t1, rec.pitch_1)
    relative0 = relative[0] if steps else np.zeros(2)
    rec.add("head_torso_displacement_x", relative[:, 0] - relative0[0], "m")
    rec.add("head_torso_displacement_z", relative[:, 1] - relative0[1], "m")
    # T1 acceleration in the torso's frame (x forward, z up in the design posture), as the
    # head's is in the head frame: the NIC takes the difference of the two x components
    t1_local = to_frame(rec.raw.sensors["t1_acceleration"][:steps, 1:3], torso_angle)
    rec.add("t1_acceleration_x", t1_local[:, 0], "m/s^2")
    rec.add("t1_acceleration_z", t1_local[:, 1], "m/s^2")
    # head CG velocity relative to the car body point under it, in the vehicle frame
    head_velocity = point_velocity(occ_tree, frames, "head", cabin.head_com)
    v1_tree = model.trees["vehicle_1"]
    body_velocity = velocity_at(v1_tree, rec.v1_frames, "vehicle_1_body", head)
    relative_velocity = to_frame(head_velocity - body_velocity, rec.pitch_1)[:, 0]
    rec.add("head_velocity_x_relative", relative_velocity, "m/s")
    loads = upper_neck_loads(model, rec.raw, steps, rec.occ, frames, rec.v1_frames, head_global)
    rec.add("upper_neck_shear_x", loads[:, 0], "N")
    rec.add("upper_neck_tension_z", loads[:, 1], "N")
    rec.add("upper_neck_moment_y", loads[:, 2], "N*m")


def connector_forces(rec: Recording) -> None:
    """Every contact and belt the parts added (not the road): compressive positive for a
    contact, positive holding the occupant back for a belt."""
    for name, law in rec.model.laws.items():
        if law.kind == "road":
            continue
        force = rec.raw.sensors[name][: rec.steps, 1]
        # connectors report tension; contacts push and belts (far anchor ahead) pull
        rec.add(name if law.kind == "contact" else f"{name}_force", -force, "N")


def stick_figure(rec: Recording) -> None:
    """Parts seat_cushion, backrest, headrest and occupant: their outline points in the
    vehicle-1 frame (x forward, z up, origin at its CG) [m]."""
    model, c = rec.model, rec.model.cabin
    v1_tree, occ_tree = model.trees["vehicle_1"], model.trees["occupant"]
    origin_1 = rec.v1_frames.origin[v1_tree.index["vehicle_1_body"]]

    def record(name: str, tree, frames, link: str, point: np.ndarray) -> None:
        position = point_position(tree, frames, link, point)
        local = to_frame(position - origin_1, rec.pitch_1)
        rec.add(f"{name}_x", local[:, 0], "m")
        rec.add(f"{name}_z", local[:, 1], "m")

    seat = rec.v1_frames
    record("cushion_front", v1_tree, seat, "vehicle_1_body", c.cushion_front)
    record("cushion_rear", v1_tree, seat, "vehicle_1_body", c.cushion_rear)
    record("backrest_pivot", v1_tree, seat, "backrest", c.backrest_pivot)
    record("backrest_top", v1_tree, seat, "backrest", c.backrest_top)
    headrest_link = "headrest" if "headrest" in v1_tree.index else "backrest"
    half = np.array([0.0, 0.09])
    record("headrest_bottom", v1_tree, seat, headrest_link, c.headrest_centre - half)
    record("headrest_top", v1_tree, seat, headrest_link, c.headrest_centre + half)
    record("hpoint", occ_tree, rec.frames, "lower_body", c.hpoint)
    record("lumbar", occ_tree, rec.frames, "upper_body", c.lumbar)
    links = ["upper_body", *NECK_LINKS]
    for k, point in enumerate(c.neck_joints):
        record(f"neck_{k}", occ_tree, rec.frames, links[k], point)
    record("head_cg", occ_tree, rec.frames, "head", c.head_com)
