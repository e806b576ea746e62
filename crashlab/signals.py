"""From raw solver data to named time histories and the run summary.

Small functions with units in their docstrings. Raw data are sampled once per solver step;
the output grid is uniform at ``output.sample_rate`` and filled by linear interpolation
between solver steps (linear: it never invents peaks that the solution does not have).
"""

from __future__ import annotations

import math

import exudyn as exu
import numpy as np
import pandas as pd

from crashlab import criteria
from crashlab.model.build import CrashModel, road_surface
from crashlab.model.geometry import NECK_JOINTS
from crashlab.model.kinematics import (
    joint_spring_energy,
    kinetic_energy,
    point_position,
    point_velocity,
    potential_energy,
    tree_frames,
    velocity_at,
)
from crashlab.result import RunResult, SummaryValue
from crashlab.solve import RawSolution

NECK_LINKS = [f"vertebra_{k}" for k in range(1, NECK_JOINTS)] + ["head"]


def resultant(*components: np.ndarray) -> np.ndarray:
    """Euclidean norm of the components (same unit); inf where a blown-up run overflows."""
    with np.errstate(over="ignore", invalid="ignore"):
        return np.sqrt(sum(c**2 for c in components))


def to_frame(vector: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Model-frame vectors [T, 2] expressed in a frame rotated by ``angle`` [rad, T]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.stack([c * vector[:, 0] + s * vector[:, 1], -s * vector[:, 0] + c * vector[:, 1]], -1)


def uniform_grid(duration: float, rate: float) -> np.ndarray:
    """Sample times [s] from 0 to ``duration`` [s] at ``rate`` [Hz], end included."""
    count = int(np.floor(duration * rate + 1e-9)) + 1
    return np.arange(count) / rate


def peak(time: np.ndarray, signal: np.ndarray, *, absolute: bool = True) -> tuple[float, float]:
    """(peak value, its time): largest |signal| (sign kept) or largest signal.

    The sampled maximum is refined by the parabola through it and its two neighbours (uniform
    sampling): a peak between solver steps is otherwise underestimated by up to a few per cent
    at a 2 ms step (benchmarks/). The refinement only moves the value toward the parabola's
    vertex within one sample either side; at the ends of the record the sample is returned.
    The rise above the sample is capped at half the larger slope of the samples further out
    (i-2 to i-1, i+1 to i+2; the most a kink, a triangle's tip, can hide between samples): at a
    jump, such as the idealised head_force actuator switching its force off, the three-point
    parabola's vertex would otherwise overshoot the signal by a quarter of the jump.
    """
    if signal.size == 0:
        return float("nan"), float("nan")
    magnitude = np.abs(signal) if absolute else signal
    i = int(np.argmax(magnitude))
    value, when = float(signal[i]), float(time[i])
    if 0 < i < signal.size - 1:
        y0, y1, y2 = (float(v) for v in magnitude[i - 1 : i + 2])
        curvature = y0 - 2.0 * y1 + y2
        dt = float(time[i + 1] - time[i - 1]) / 2.0
        uniform = abs(time[i + 1] - 2 * time[i] + time[i - 1]) <= 1e-9 * dt
        if curvature < 0.0 and uniform:
            shift = 0.5 * (y0 - y2) / curvature  # in samples, within [-0.5, 0.5]
            top = min(y1 - 0.25 * (y0 - y2) * shift, y1 + 0.5 * _outer_slope(magnitude, i))
            value = top if (not absolute or signal[i] >= 0) else -top
            when = when + shift * dt
    return value, when


def _outer_slope(magnitude: np.ndarray, i: int) -> float:
    """Largest |difference| of neighbouring samples one further out than i's neighbours
    (i-2 to i-1 and i+1 to i+2, where they exist); inf when neither exists."""
    slopes = [
        abs(float(magnitude[j + 1] - magnitude[j]))
        for j in (i - 2, i + 1)
        if 0 <= j and j + 1 < magnitude.size
    ]
    return max(slopes) if slopes else math.inf


class _Coordinates:
    """Recorded coordinates of one tree: q, q_t, q_tt [T, n] on the solver's time grid."""

    def __init__(self, raw: RawSolution, tree: str, steps: int):
        self.q = raw.sensors[f"{tree}_q"][:steps, 1:]
        self.q_t = raw.sensors[f"{tree}_q_t"][:steps, 1:]
        self.q_tt = raw.sensors[f"{tree}_q_tt"][:steps, 1:]


def solver_histories(model: CrashModel, raw: RawSolution) -> tuple[pd.DataFrame, dict[str, str]]:
    """All named signals on the solver's own time grid (SI; angles in deg where named)."""
    lengths = [len(v) for v in raw.sensors.values() if v.ndim == 2]
    steps = min(lengths) if lengths else 0
    time = raw.sensors["vehicle_1_q"][:steps, 0]
    trees = model.trees
    v1 = _Coordinates(raw, "vehicle_1", steps)
    occ = _Coordinates(raw, "occupant", steps)
    i1 = trees["vehicle_1"].index
    cols: dict[str, np.ndarray] = {"time": time}
    units: dict[str, str] = {"time": "s"}

    def add(name: str, values: np.ndarray, unit: str) -> None:
        cols[name] = np.asarray(values, dtype=float)
        units[name] = unit

    pitch_1 = v1.q[:, i1["vehicle_1_body"]]
    add("vehicle_1_velocity_x", v1.q_t[:, i1["vehicle_1_x"]], "m/s")
    if "vehicle_2" in trees:  # no striker in a sled run
        v2 = _Coordinates(raw, "vehicle_2", steps)
        i2 = trees["vehicle_2"].index
        add("vehicle_2_velocity_x", v2.q_t[:, i2["vehicle_2_x"]], "m/s")
    add("vehicle_1_acceleration_x", v1.q_tt[:, i1["vehicle_1_x"]], "m/s^2")
    if "vehicle_2" in trees:
        add("vehicle_2_acceleration_x", v2.q_tt[:, i2["vehicle_2_x"]], "m/s^2")
    add("vehicle_1_pitch_deg", np.degrees(pitch_1), "deg")

    sensor = raw.sensors["headrest_sensor"][:steps, 1:3]
    add("sensor_acceleration_x", to_frame(sensor, pitch_1)[:, 0], "m/s^2")
    history = raw.controller_history
    if len(history):
        # controller samples at step starts: put them on the same grid
        add(
            "sensor_acceleration_x_filtered", np.interp(time, history[:, 0], history[:, 2]), "m/s^2"
        )
        add("headrest_actuator_force", np.interp(time, history[:, 0], history[:, 3]), "N")
    else:
        add("sensor_acceleration_x_filtered", cols["sensor_acceleration_x"], "m/s^2")
        add("headrest_actuator_force", np.zeros(steps), "N")
    stroke = v1.q[:, i1["headrest"]] if "headrest" in i1 else np.zeros(steps)
    add("headrest_stroke", stroke, "m")

    occ_tree = trees["occupant"]
    frames = tree_frames(occ_tree, occ.q, occ.q_t)
    head_angle = frames.angle[occ_tree.index["head"]]
    torso_angle = frames.angle[occ_tree.index["upper_body"]]
    head_global = raw.sensors["head_acceleration"][:steps, 1:3]
    head_local = to_frame(head_global, head_angle)
    add("head_acceleration_x", head_local[:, 0], "m/s^2")
    add("head_acceleration_z", head_local[:, 1], "m/s^2")
    add("head_acceleration_resultant", resultant(head_local[:, 0], head_local[:, 1]), "m/s^2")
    # positive: extension (head rotates rearward relative to the torso)
    # from the settled posture at t = 0, like the displacement below
    rotation = head_angle - torso_angle
    add("head_torso_rotation_deg", np.degrees(rotation - (rotation[0] if steps else 0.0)), "deg")
    cabin = model.cabin
    head = point_position(occ_tree, frames, "head", cabin.head_com)
    t1 = point_position(occ_tree, frames, "upper_body", cabin.t1)
    relative = to_frame(head - t1, pitch_1)
    relative0 = relative[0] if steps else np.zeros(2)
    add("head_torso_displacement_x", relative[:, 0] - relative0[0], "m")
    add("head_torso_displacement_z", relative[:, 1] - relative0[1], "m")
    # T1 acceleration in the torso's frame (x forward, z up in the design posture), as the
    # head's is in the head frame: the NIC takes the difference of the two x components
    t1_local = to_frame(raw.sensors["t1_acceleration"][:steps, 1:3], torso_angle)
    add("t1_acceleration_x", t1_local[:, 0], "m/s^2")
    add("t1_acceleration_z", t1_local[:, 1], "m/s^2")

    v1_tree = trees["vehicle_1"]
    v1_frames = tree_frames(v1_tree, v1.q, v1.q_t)
    # head CG velocity relative to the car body point under it, in the vehicle frame
    head_velocity = point_velocity(occ_tree, frames, "head", cabin.head_com)
    body_velocity = velocity_at(v1_tree, v1_frames, "vehicle_1_body", head)
    add("head_velocity_x_relative", to_frame(head_velocity - body_velocity, pitch_1)[:, 0], "m/s")

    loads = upper_neck_loads(model, raw, steps, occ, frames, v1_frames, head_global)
    add("upper_neck_shear_x", loads[:, 0], "N")
    add("upper_neck_tension_z", loads[:, 1], "N")
    add("upper_neck_moment_y", loads[:, 2], "N*m")

    for name in model.connectors:
        if name.startswith("road_"):
            continue
        force = raw.sensors[name][:steps, 1]
        # connectors report tension; contacts push and belts (far anchor ahead) pull
        add(name if name.startswith("contact") else f"{name}_force", -force, "N")

    # stick-figure points in the vehicle-1 frame
    body = v1_tree.index["vehicle_1_body"]
    origin_1 = v1_frames.origin[body]

    def record(name: str, tree, tree_frames_, link: str, point: np.ndarray) -> None:
        position = point_position(tree, tree_frames_, link, point)
        local = to_frame(position - origin_1, pitch_1)
        add(f"{name}_x", local[:, 0], "m")
        add(f"{name}_z", local[:, 1], "m")

    c = cabin
    record("cushion_front", v1_tree, v1_frames, "vehicle_1_body", c.cushion_front)
    record("cushion_rear", v1_tree, v1_frames, "vehicle_1_body", c.cushion_rear)
    record("backrest_pivot", v1_tree, v1_frames, "backrest", c.backrest_pivot)
    record("backrest_top", v1_tree, v1_frames, "backrest", c.backrest_top)
    headrest_link = "headrest" if "headrest" in i1 else "backrest"
    half = np.array([0.0, 0.09])
    record("headrest_bottom", v1_tree, v1_frames, headrest_link, c.headrest_centre - half)
    record("headrest_top", v1_tree, v1_frames, headrest_link, c.headrest_centre + half)
    record("hpoint", occ_tree, frames, "lower_body", c.hpoint)
    record("lumbar", occ_tree, frames, "upper_body", c.lumbar)
    links = ["upper_body", *NECK_LINKS]
    for k, point in enumerate(c.neck_joints):
        record(f"neck_{k}", occ_tree, frames, links[k], point)
    record("head_cg", occ_tree, frames, "head", c.head_com)
    return pd.DataFrame(cols), units


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z component of the planar cross product of [T, 2] vectors."""
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def upper_neck_loads(
    model: CrashModel,
    raw: RawSolution,
    steps: int,
    occ: _Coordinates,
    frames,
    v1_frames,
    head_acceleration: np.ndarray,
) -> np.ndarray:
    """Upper-neck loads [T, 3]: shear Fx [N], tension Fz [N], moment My [N m].

    Newton-Euler on the head: what the neck applies at the occipital condyle (the head
    joint) is the head's inertia minus gravity and the contact forces on the head (headrest,
    seat, dashboard, airbag, chin on chest). Head frame and the polarities of an upper-neck
    load cell (SAE J211/J1733): Fx > 0 the neck pushes the head forward (the torso moves ahead
    of the head, as early in a rear impact), Fz > 0 tension (the neck pulls the head down),
    My > 0 flexion (the neck resists the chin moving toward the chest). Accelerations are
    the solver's, so no filter is applied here.
    """
    p, cabin = model.p, model.cabin
    occ_tree = model.trees["occupant"]
    mass, inertia = p("occupant.head_mass"), p("occupant.head_inertia")
    gravity = np.array([0.0, -p("environment.gravity")])
    # the occupant is one chain rooted at the ground: the head's angle is the sum of the
    # revolute coordinates, and so is its angular acceleration
    revolute = [i for i, link in enumerate(occ_tree.links) if link.joint == exu.JointType.RevoluteZ]
    angular_acceleration = occ.q_tt[:, revolute].sum(axis=1)
    head_angle = frames.angle[occ_tree.index["head"]]
    centre = point_position(occ_tree, frames, "head", cabin.head_com)
    condyle = point_position(occ_tree, frames, "head", cabin.neck_joints[-1])
    force = mass * (head_acceleration - gravity)
    moment = inertia * angular_acceleration + _cross(centre - condyle, force)
    surface_frames = {"vehicle_1": v1_frames, "occupant": frames}
    if "head_actuator_force" in raw.sensors:
        # the paper's idealised actuator pushes the head itself (model x, at its centre)
        actuator = raw.sensors["head_actuator_force"][:steps, 1:3]
        force -= actuator
        moment -= _cross(centre - condyle, actuator)
    for load in model.head_loads:
        push = -raw.sensors[load.name][:steps, 1]  # compressive positive
        point = point_position(occ_tree, frames, "head", load.point)
        far = point_position(
            model.trees[load.surface_tree],
            surface_frames[load.surface_tree],
            load.surface_link,
            load.far,
        )
        line = point - far
        with np.errstate(invalid="ignore", over="ignore"):  # a blown-up run has NaN
            contact = push[:, None] * line / np.linalg.norm(line, axis=1)[:, None]
        force -= contact
        moment -= _cross(point - condyle, contact)
    local = to_frame(force, head_angle)
    return np.stack([local[:, 0], -local[:, 1], moment], axis=-1)


def _contact_energy(
    penetration: np.ndarray, stiffness: float, width: float, kind: str
) -> np.ndarray:
    """Energy [J] stored in the elastic part of Eq. 14: integral of s(x) k x dx over 0..d."""
    d = np.clip(penetration, 0.0, None)
    if kind == "none" or width <= 0.0:
        return 0.5 * stiffness * d**2
    x = np.clip(d / width, 0.0, 1.0)
    w = width
    if kind == "linear":
        inside = stiffness * w**2 * x**3 / 3.0
        full = stiffness * w**2 / 3.0
    else:  # smoothstep: integral of (3x^2 - 2x^3) k w x w dx
        inside = stiffness * w**2 * (0.75 * x**4 - 0.4 * x**5)
        full = stiffness * w**2 * 0.35
    beyond = 0.5 * stiffness * (d**2 - w**2)
    return np.where(d <= w, inside, full + beyond)


def _on_patch(model: CrashModel, patch, frames: dict) -> np.ndarray:
    """Whether a bounded contact's point lies on its patch, per step: its slide along the
    surface from its design foot, as the contact's user function measures it."""
    surface_tree, point_tree = model.trees[patch.surface_tree], model.trees[patch.point_tree]
    far = point_position(surface_tree, frames[patch.surface_tree], patch.surface_link, patch.far)
    foot = point_position(surface_tree, frames[patch.surface_tree], patch.surface_link, patch.foot)
    point = point_position(point_tree, frames[patch.point_tree], patch.point_link, patch.point)
    normal = point - far
    with np.errstate(invalid="ignore", divide="ignore"):  # a blown-up run has NaN
        slide = _cross(normal, point - foot) / np.linalg.norm(normal, axis=1)
    low, high = patch.extent
    return (slide >= low) & (slide <= high)


def mechanical_energy(model: CrashModel, raw: RawSolution) -> pd.DataFrame:
    """Energy [J] over the solver's time grid: kinetic, gravitational, joint springs, and the
    elastic energy of contacts, belts and tyres. Their dampers only ever remove energy, so
    the total can only fall in a run without active input (passive headrest)."""
    steps = min(len(v) for v in raw.sensors.values() if v.ndim == 2)
    time = raw.sensors["vehicle_1_q"][:steps, 0]
    g = model.p("environment.gravity")
    out = {
        "time": time,
        "kinetic": np.zeros(steps),
        "gravity": np.zeros(steps),
        "joint_springs": np.zeros(steps),
        "connectors": np.zeros(steps),
    }
    all_frames = {}
    for name, tree in model.trees.items():
        c = _Coordinates(raw, name, steps)
        frames = all_frames[name] = tree_frames(tree, c.q, c.q_t)
        out["kinetic"] += kinetic_energy(tree, frames)
        out["gravity"] += potential_energy(tree, frames, g)
        out["joint_springs"] += joint_spring_energy(tree, c.q)
    for name, law in model.laws.items():
        length = raw.sensors[f"{name}_length"][:steps, 1:]
        if law.kind == "contact":
            penetration = law.reference - length[:, 0]
            if law.curve is not None:  # a foam pad: the integral of its curve
                stored = law.curve.energy(penetration)
            else:
                stored = _contact_energy(penetration, law.stiffness, law.width, law.smoothing)
            if law.patch is not None:  # off its patch the surface is not there
                stored = np.where(_on_patch(model, law.patch, all_frames), stored, 0.0)
            elif law.bounded:
                stored = np.where(raw.sensors[name][:steps, 1] != 0.0, stored, 0.0)
            out["connectors"] += stored
        elif law.kind == "road":
            # the wheel centre's position; on the bump the road is higher (conservative:
            # the slope's push back is the gradient of the same spring energy)
            surface = road_surface(length[:, 0], law.bump)
            out["connectors"] += _contact_energy(
                law.reference - (length[:, 1] - surface), law.stiffness, 0.0, "none"
            )
        else:
            stretch = law.reference - length[:, 0]
            if law.one_sided:
                stretch = np.clip(stretch, 0.0, None)
            out["connectors"] += 0.5 * law.stiffness * stretch**2
    frame = pd.DataFrame(out)
    frame["total"] = frame[["kinetic", "gravity", "joint_springs", "connectors"]].sum(axis=1)
    frame["work_in"] = sled_drive_work(model, raw, steps)
    return frame


def sled_drive_work(model: CrashModel, raw: RawSolution, steps: int) -> np.ndarray:
    """Work [J] done on the system by the sled's prescribed motion (zero for car crashes).

    The drive is a constraint on vehicle 1's x coordinate; its power is the force it applies
    (minus the constraint's reported force) times the sled's velocity, integrated by the
    trapezoidal rule on the solver's grid.
    """
    if "sled_drive_force" not in raw.sensors:
        return np.zeros(steps)
    time = raw.sensors["vehicle_1_q"][:steps, 0]
    index = model.trees["vehicle_1"].index["vehicle_1_x"]
    velocity = raw.sensors["vehicle_1_q_t"][:steps, 1 + index]
    power = -raw.sensors["sled_drive_force"][:steps, 1] * velocity
    work = np.zeros(steps)
    if steps > 1:
        work[1:] = np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(time))
    return work


# Energy may rise above its running minimum by this fraction of the initial kinetic energy
# (at least 1 J) before a run counts as unstable. A stable passive run rises by ~1e-11 J
# (rounding; tests/integration); an explicit method going unstable grows exponentially and
# crosses this within a few steps.
ENERGY_GROWTH_TOLERANCE = 0.005


def energy_growth(model: CrashModel, raw: RawSolution) -> str | None:
    """A message if the total energy grows more than passive physics and the actuator allow.

    Passive runs only lose energy; the active headrest can add at most F_max times its travel
    (stroke plus the end stop's give). None when the energy balance is plausible.
    """
    energy = mechanical_energy(model, raw)
    # what the sled's drive put in is not growth
    total = energy["total"].to_numpy() - energy["work_in"].to_numpy()
    if total.size < 2:
        return None
    # scaled by the kinetic energy at the start (the gravity term depends on where z = 0 is),
    # or for a sled by the work of its drive
    scale = max(float(energy["kinetic"].iloc[0]), float(np.max(np.abs(energy["work_in"]))), 1.0)
    allowance = ENERGY_GROWTH_TOLERANCE * scale
    if model.controller.enabled:
        allowance += model.p("headrest.force") * 1.5 * model.p("headrest.stroke")
    rise = total - np.minimum.accumulate(total)
    bad = np.nonzero(rise > allowance)[0]
    if bad.size == 0:
        return None
    t = float(energy["time"].iloc[bad[0]])
    return (
        f"solution blew up: total energy grew by {rise[bad[0]]:.3g} J by t = {t:.4f} s "
        f"(allowed {allowance:.3g} J); try a smaller solver.step or an implicit solver"
    )


def resample(histories: pd.DataFrame, rate: float, duration: float) -> pd.DataFrame:
    """Time histories on a uniform grid at ``rate`` [Hz] by linear interpolation."""
    time = histories["time"].to_numpy()
    if time.size == 0:
        return histories.copy()
    grid = uniform_grid(min(duration, float(time[-1])), rate)
    out = {"time": grid}
    for column in histories.columns:
        if column != "time":
            out[column] = np.interp(grid, time, histories[column].to_numpy())
    return pd.DataFrame(out)


def summarise(histories: pd.DataFrame, trigger_time: float | None) -> dict[str, SummaryValue]:
    """The summary sheet: peaks, their times, velocity changes [SI, km/h for Δv]."""
    t = histories["time"].to_numpy()
    s: dict[str, SummaryValue] = {}

    def put(key: str, value: float, unit: str, text: str) -> None:
        s[key] = SummaryValue(float(value), unit, text)

    value, when = peak(t, histories["head_acceleration_resultant"].to_numpy(), absolute=False)
    put("head_acceleration_resultant_peak", value, "m/s^2", "peak head acceleration, resultant")
    put("head_acceleration_resultant_peak_time", when, "s", "time of the resultant peak")
    for axis in ("x", "z"):
        value, when = peak(t, histories[f"head_acceleration_{axis}"].to_numpy())
        put(
            f"head_acceleration_{axis}_peak",
            value,
            "m/s^2",
            f"largest |head acceleration {axis}| (sign kept), head frame",
        )
        put(f"head_acceleration_{axis}_peak_time", when, "s", f"time of the {axis} peak")
    head_x = histories["head_acceleration_x"].to_numpy()
    if head_x.size:
        # frontal: the flexion phase is negative x, the extension (rebound) phase positive
        put("head_acceleration_x_max", head_x.max(), "m/s^2", "most positive head x (head frame)")
        put("head_acceleration_x_min", head_x.min(), "m/s^2", "most negative head x (head frame)")
    for k in ("1", "2"):
        if f"vehicle_{k}_velocity_x" not in histories:
            continue  # a sled run has no striker
        v = histories[f"vehicle_{k}_velocity_x"].to_numpy()
        role = "struck" if k == "1" else "striker"
        dv = float(np.max(np.abs(v - v[0]))) if v.size else float("nan")
        put(
            f"vehicle_{k}_delta_v",
            dv * 3.6,
            "km/h",
            f"vehicle {k} ({role}) largest velocity change from the start",
        )
        put(
            f"vehicle_{k}_final_speed",
            abs(v[-1]) * 3.6 if v.size else float("nan"),
            "km/h",
            f"vehicle {k} ({role}) speed at the end of the run",
        )
        value, when = peak(t, histories[f"vehicle_{k}_acceleration_x"].to_numpy())
        put(
            f"vehicle_{k}_acceleration_peak",
            value,
            "m/s^2",
            f"vehicle {k} largest |x acceleration| (sign kept)",
        )
        put(f"vehicle_{k}_acceleration_peak_time", when, "s", f"time of vehicle {k}'s peak")
    value, when = peak(t, histories["sensor_acceleration_x"].to_numpy())
    put("sensor_acceleration_peak", value, "m/s^2", "headrest sensor, largest |longitudinal|")
    put(
        "trigger_time",
        float("nan") if trigger_time is None else trigger_time,
        "s",
        "active headrest trigger time (NaN: not triggered)",
    )
    value, when = peak(t, histories["head_torso_rotation_deg"].to_numpy())
    put("head_torso_rotation_peak", value, "deg", "largest |head-torso rotation| (+ extension)")
    put("head_torso_rotation_peak_time", when, "s", "time of the head-torso rotation peak")
    value, when = peak(t, histories["head_torso_displacement_x"].to_numpy())
    put(
        "head_torso_displacement_x_peak",
        value,
        "m",
        "largest |head CG - T1 x displacement| from the start, vehicle frame",
    )
    for column in histories.columns:
        if column.startswith("contact_"):  # compressive positive: the peak is the largest push
            value, when = peak(t, histories[column].to_numpy(), absolute=False)
            put(f"{column}_peak", value, "N", f"peak {column.replace('_', ' ')}")
        elif column.startswith("seatbelt_"):
            # positive: holding the occupant back; negative: the linear belt spring pulling
            # the occupant forward (Table 5, Eq. 5), which a real belt cannot
            force = histories[column].to_numpy()
            put(
                f"{column}_max",
                force.max() if force.size else float("nan"),
                "N",
                f"largest {column.replace('_', ' ')} holding the occupant back",
            )
            put(
                f"{column}_min",
                force.min() if force.size else float("nan"),
                "N",
                f"most negative {column.replace('_', ' ')} (the spring pulling forward)",
            )
    stroke = histories["headrest_stroke"].to_numpy()
    put(
        "headrest_stroke_peak",
        stroke.max() if stroke.size else float("nan"),
        "m",
        "largest forward headrest travel",
    )
    return s


# Criteria are computed at this rate [Hz], whatever output.sample_rate is: CFC 1000 needs more
# than 4155 Hz (J211 recommends 10 times the class).
CRITERIA_SAMPLE_RATE = 10_000.0
CRITERIA_INPUTS = (
    "contact_head_headrest",
    "t1_acceleration_x",
    "head_acceleration_x",
    "head_acceleration_z",
    "upper_neck_shear_x",
    "upper_neck_tension_z",
    "upper_neck_moment_y",
    "head_velocity_x_relative",
)


def criteria_summary(histories: pd.DataFrame, scenario) -> dict[str, SummaryValue]:
    """Whiplash and head criteria of one run (crashlab.criteria has formulas and sources).

    ``histories`` on a uniform grid of at least 10 kHz (see :func:`build_result`). Each input
    is filtered at its SAE J211 class (crashlab.metrics.cfc): head accelerations CFC 1000, neck
    forces CFC 1000 and moment CFC 600, T1 CFC 180 for its peak, and both NIC inputs at
    ``criteria.nic_filter_class``. NIC, Nkm, the neck loads and T1 are taken up to the end of
    the first head-restraint contact (the whole record without contact), as Euro NCAP's
    whiplash assessment bounds them; rebound after contact starts; HIC over the whole record.
    The head accelerations are kinematic (no gravity), as everywhere in crashlab.
    """
    # here, not at the top: crashlab.metrics uses this module's peak()
    from crashlab.metrics.cfc import cfc_filter, cfc_for_quantity

    t = histories["time"].to_numpy()
    s: dict[str, SummaryValue] = {}
    if t.size < 3:
        return s
    if not np.all(np.isfinite(histories.to_numpy())):
        # a blown-up run: the same entries, NaN (the filters would smear the NaN anyway)
        calm = criteria_summary(histories.iloc[:, :1].assign(**_zeros(histories)), scenario)
        return {k: SummaryValue(float("nan"), v.unit, v.description) for k, v in calm.items()}
    rate = 1.0 / float(t[1] - t[0])

    def filtered(column: str, cfc: int | None = None) -> np.ndarray:
        chosen = cfc if cfc is not None else cfc_for_quantity(column)
        return cfc_filter(histories[column].to_numpy(), rate, chosen)

    def put(key: str, value: float, unit: str, text: str) -> None:
        s[key] = SummaryValue(float(value), unit, text)

    contact = criteria.contact_interval(
        t,
        histories["contact_head_headrest"].to_numpy(),
        threshold=scenario["criteria.head_restraint_contact_threshold"],
    )
    put("head_restraint_contact_start", contact.start, "s", "first head-restraint contact")
    put(
        "head_restraint_contact_duration",
        contact.duration,
        "s",
        "duration of the first continuous head-restraint contact (NaN: none)",
    )
    nic_class = int(scenario["criteria.nic_filter_class"]) or None
    nic = criteria.nic(
        t,
        filtered("t1_acceleration_x", nic_class),
        filtered("head_acceleration_x", nic_class),
        end_time=contact.end,
    )
    # the window NIC, Nkm, neck loads and T1 are assessed in
    window = t <= contact.end if np.isfinite(contact.end) else np.ones(t.size, dtype=bool)
    put("nic_max", nic.value, "m^2/s^2", "NIC max up to the end of head-restraint contact")
    put("nic_max_time", nic.time, "s", "time of NIC max")
    shear = filtered("upper_neck_shear_x", 1000)
    tension = filtered("upper_neck_tension_z", 1000)
    moment = filtered("upper_neck_moment_y", 600)
    nkm = criteria.nkm(
        t,
        shear,
        moment,
        shear_intercept=scenario["criteria.nkm_shear_intercept"],
        flexion_intercept=scenario["criteria.nkm_flexion_intercept"],
        extension_intercept=scenario["criteria.nkm_extension_intercept"],
        end_time=contact.end,
    )
    put("nkm_max", nkm.value, "-", f"Nkm max (largest load case: {nkm.mode}), to contact end")
    put("nkm_max_time", nkm.time, "s", "time of Nkm max")
    for case in ("nfa", "nea", "nfp", "nep"):
        put(f"nkm_{case}", getattr(nkm, case), "-", f"Nkm, load case {case.upper()}")
    shear, tension, moment = shear[window], tension[window], moment[window]
    until = "up to the end of head-restraint contact"
    put("upper_neck_shear_x_max", shear.max(), "N", f"largest upper-neck shear Fx+, {until}")
    put("upper_neck_shear_x_min", shear.min(), "N", f"most negative shear Fx-, {until}")
    put("upper_neck_tension_z_max", tension.max(), "N", f"largest tension Fz+, {until}")
    put("upper_neck_compression_z_max", -tension.min(), "N", f"largest compression, {until}")
    put("upper_neck_moment_y_flexion_max", moment.max(), "N*m", f"largest flexion My+, {until}")
    put("upper_neck_moment_y_extension_max", -moment.min(), "N*m", f"largest extension, {until}")
    t1 = filtered("t1_acceleration_x")
    value, when = peak(t[window], t1[window], absolute=False)
    put("t1_acceleration_x_max", value, "m/s^2", f"largest forward T1 x-acceleration, {until}")
    put("t1_acceleration_x_max_time", when, "s", "time of the T1 x-acceleration peak")
    rebound = criteria.rebound_velocity(
        t, histories["head_velocity_x_relative"].to_numpy(), start_time=contact.start
    )
    put(
        "head_rebound_velocity",
        rebound.value,
        "m/s",
        "largest forward head velocity relative to the car after head-restraint contact",
    )
    head = resultant(filtered("head_acceleration_x"), filtered("head_acceleration_z"))
    for name, window in (("hic15", 0.015), ("hic36", 0.036)):
        hic = criteria.hic(t, head, max_window=window)
        put(name, hic.value, "-", f"HIC, window <= {1000 * window:.0f} ms (head CFC 1000)")
    return s


def _zeros(histories: pd.DataFrame) -> dict[str, np.ndarray]:
    return {c: np.zeros(len(histories)) for c in histories.columns if c != "time"}


def build_result(model: CrashModel, raw: RawSolution) -> RunResult:
    """RunResult from the solver's raw data, on the scenario's output grid."""
    sc = model.scenario
    native, units = solver_histories(model, raw)
    histories = resample(native, sc["output.sample_rate"], sc["collision.duration"])
    trigger = model.controller.trigger_time
    summary = summarise(native, trigger)  # peaks from the solution itself, not interpolants
    rate = sc["output.sample_rate"]
    if rate >= CRITERIA_SAMPLE_RATE:
        criteria_grid = histories
    else:
        columns = ["time", *CRITERIA_INPUTS]
        criteria_grid = resample(native[columns], CRITERIA_SAMPLE_RATE, sc["collision.duration"])
    summary.update(criteria_summary(criteria_grid, sc))
    stats = dict(raw.stats)
    stats["solver_step"] = sc["solver.step"]
    stats["output_resampling"] = "linear interpolation between solver steps"
    complete, failure = raw.complete, raw.failure
    if complete:
        growth = energy_growth(model, raw)
        if growth is not None:
            complete, failure = False, growth
    return RunResult(
        scenario=sc,
        time_histories=histories,
        units=units,
        summary=summary,
        events={"trigger_time": trigger, "first_contact_time": _first_contact(model, native)},
        solver_stats=stats,
        wall_times=dict(raw.wall_times),
        complete=complete,
        failure=failure,
    )


def _first_contact(model: CrashModel, histories: pd.DataFrame) -> float | None:
    """Time zero of a test [s]: first vehicle contact, or the start of a sled's pulse."""
    if model.sled_pulse is not None:
        return float(model.sled_pulse.start)
    force = histories["contact_vehicle_vehicle"].to_numpy()
    hits = np.nonzero(force > 0.0)[0]
    return float(histories["time"].iloc[hits[0]]) if hits.size else None
