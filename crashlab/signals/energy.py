"""Energy bookkeeping over a run: kinetic, gravitational, springs and connector laws, and the
work of the prescribed motions the parts declared (``CrashModel.drives``: a sled's pulse, a
driven T1); ``energy_growth`` flags a run whose energy grows (a blow-up)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from crashlab.model.assembly import CrashModel
from crashlab.model.kinematics import (
    joint_spring_energy,
    kinetic_energy,
    point_position,
    potential_energy,
    tree_frames,
)
from crashlab.model.parts.road import road_surface
from crashlab.model.recording import TreeCoordinates
from crashlab.solve import RawSolution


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
    surface_frames = frames[patch.surface_tree]
    far = point_position(surface_tree, surface_frames, patch.surface_link, patch.far)
    foot = point_position(surface_tree, surface_frames, patch.surface_link, patch.foot)
    point = point_position(point_tree, frames[patch.point_tree], patch.point_link, patch.point)
    normal, offset = point - far, point - foot
    with np.errstate(invalid="ignore", divide="ignore"):  # a blown-up run has NaN
        slide = (normal[:, 0] * offset[:, 1] - normal[:, 1] * offset[:, 0]) / np.linalg.norm(
            normal, axis=1
        )
    low, high = patch.extent
    return (slide >= low) & (slide <= high)


def mechanical_energy(model: CrashModel, raw: RawSolution) -> pd.DataFrame:
    """Energy [J] over the solver's time grid: kinetic, gravitational, joint springs, and the
    elastic energy of contacts, belts and tyres. Their dampers only ever remove energy, so
    the total can only fall in a run without active input (passive headrest)."""
    steps = _steps(raw)
    time = raw.sensors[model.clock][:steps, 0]
    g = model.gravity
    out = {
        "time": time,
        "kinetic": np.zeros(steps),
        "gravity": np.zeros(steps),
        "joint_springs": np.zeros(steps),
        "connectors": np.zeros(steps),
    }
    all_frames = {}
    for name, tree in model.trees.items():
        c = TreeCoordinates(raw.sensors, name, steps)
        frames = all_frames[name] = tree_frames(tree, c.q, c.q_t)
        out["kinetic"] += kinetic_energy(tree, frames)
        out["gravity"] += potential_energy(tree, frames, g)
        out["joint_springs"] += joint_spring_energy(tree, c.q)
        if name in model.joint_energy:  # a nonlinear neck's
            out["joint_springs"] += model.joint_energy[name](c.q, tree)
    for name, law in model.laws.items():
        length = raw.sensors[f"{name}_length"][:steps, 1:]
        if law.kind == "contact":
            penetration = law.reference - length[:, 0]
            if law.curve is not None:  # a foam pad: the integral of its curve
                stored = law.curve.energy(penetration)
            else:
                stored = _contact_energy(penetration, law.stiffness, law.width, law.smoothing)
                if law.bottoming is not None:  # its stiffening, beyond the smoothing's width
                    stored = stored + law.bottoming.energy(penetration)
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
            # a belt to a far anchor ahead shortens as it stretches; a strap lengthens
            stretch = law.reference - length[:, 0]
            if law.kind == "strap":
                stretch = -stretch
            if law.one_sided:
                stretch = np.clip(stretch, 0.0, None)
            out["connectors"] += 0.5 * law.stiffness * stretch**2
    frame = pd.DataFrame(out)
    frame["total"] = frame[["kinetic", "gravity", "joint_springs", "connectors"]].sum(axis=1)
    frame["work_in"] = drive_work(model, raw, steps)
    return frame


def _steps(raw: RawSolution) -> int:
    return min(len(v) for v in raw.sensors.values() if v.ndim == 2)


def _integral(time: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """The running integral of ``rate`` over ``time`` (trapezoidal rule), 0 at the start."""
    total = np.zeros(len(time))
    if len(time) > 1:
        total[1:] = np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(time))
    return total


def drive_work(model: CrashModel, raw: RawSolution, steps: int) -> np.ndarray:
    """Work [J] done on the system by the prescribed motions the parts declared (zero for
    car crashes).

    Each drive is a constraint on a joint coordinate; its power is the force it applies
    (minus the constraint's reported force) times the coordinate's velocity, summed over the
    drives and integrated by the trapezoidal rule on the solver's grid.
    """
    if not model.drives:
        return np.zeros(steps)
    time = raw.sensors[model.clock][:steps, 0]
    power = np.zeros(steps)
    for drive in model.drives:
        index = model.trees[drive.tree].index[drive.link]
        velocity = raw.sensors[f"{drive.tree}_q_t"][:steps, 1 + index]
        power -= raw.sensors[drive.sensor][:steps, 1] * velocity
    return _integral(time, power)


def joint_dissipation(model: CrashModel, raw: RawSolution) -> np.ndarray:
    """Energy [J] the trees' joint dampers (and a hysteretic neck's tables) took out from the
    start (the contacts' and belts' dampers not counted): their power d q_t^2 (and
    CrashModel.joint_dissipation) integrated on the solver's grid."""
    steps = _steps(raw)
    rate = np.zeros(steps)
    for name, tree in model.trees.items():
        q_t = raw.sensors[f"{name}_q_t"][:steps, 1:]
        for i, link in enumerate(tree.links):
            if link.damping:
                rate += link.damping * q_t[:, i] ** 2
        if name in model.joint_dissipation:  # a hysteretic neck's
            q = raw.sensors[f"{name}_q"][:steps, 1:]
            rate += model.joint_dissipation[name](q, q_t, tree)
    return _integral(raw.sensors[model.clock][:steps, 0], rate)


# Energy may rise above its running minimum by this fraction of the initial kinetic energy
# (at least 1 J) before a run counts as unstable. A stable passive run rises by ~1e-11 J
# (rounding; tests/integration); an explicit method going unstable grows exponentially and
# crosses this within a few steps.
ENERGY_GROWTH_TOLERANCE = 0.005


def energy_growth(model: CrashModel, energy: pd.DataFrame) -> str | None:
    """A message if the total energy (``mechanical_energy``) grows more than passive physics
    and the actuator allow.

    Passive runs only lose energy; the active headrest can add at most the work its trigger
    declares (F_max times its travel). None when the energy balance is plausible.
    """
    # what the drives put in is not growth
    total = energy["total"].to_numpy() - energy["work_in"].to_numpy()
    if total.size < 2:
        return None
    # scaled by the kinetic energy at the start (the gravity term depends on where z = 0 is),
    # or for a sled or a driven T1 by the work of its drive
    scale = max(float(energy["kinetic"].iloc[0]), float(np.max(np.abs(energy["work_in"]))), 1.0)
    allowance = ENERGY_GROWTH_TOLERANCE * scale
    if model.events.trigger is not None:
        allowance += model.events.trigger.work
    rise = total - np.minimum.accumulate(total)
    bad = np.nonzero(rise > allowance)[0]
    if bad.size == 0:
        return None
    t = float(energy["time"].iloc[bad[0]])
    return (
        f"solution blew up: total energy grew by {rise[bad[0]]:.3g} J by t = {t:.4f} s "
        f"(allowed {allowance:.3g} J); try a smaller solver.step or an implicit solver"
    )
