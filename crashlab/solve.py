"""Solving an assembled model: settle it under gravity, then the impact (or the drive).

The solver is chosen by the scenario (``solver.*``), not by the model: the same CrashModel runs
with Exudyn's implicit generalized-alpha or trapezoidal rule, or an explicit Runge-Kutta method
(ODE23 is the paper's Bogacki-Shampine solver). What the settle and the run need of the model
is what its parts declared: the coordinates held while settling, the start (coordinates and
velocities), the rest's tolerance and the seated check, and the solver events
(``crashlab.stepping``).
"""

from __future__ import annotations

import contextlib
import math
import time as wallclock
from collections.abc import Iterator
from dataclasses import dataclass, field

import exudyn as exu
import exudyn.solver as exu_solver
import numpy as np

from crashlab.errors import SolverError
from crashlab.model.assembly import AT_REST, SETTLING
from crashlab.model.build import SETTLE_HOLD_STIFFNESS, CrashModel
from crashlab.model.record import Rest
from crashlab.model.settings import RunSettings
from crashlab.stepping import IMPLICIT, event_stepper, set_step_functions

SOLVERS = {
    "generalized_alpha": exu.DynamicSolverType.GeneralizedAlpha,
    "trapezoidal": exu.DynamicSolverType.TrapezoidalIndex2,
    "ode23": exu.DynamicSolverType.ODE23,
    "rk33": exu.DynamicSolverType.RK33,
    "rk44": exu.DynamicSolverType.RK44,
    "dopri5": exu.DynamicSolverType.DOPRI5,
}

# A settled occupant sits on its seat. At rest under gravity it only sinks into the cushion
# and the backrest by its weight over their stiffness: measured on every shipped scenario, its
# pelvis 26-27 mm from its design place relative to vehicle 1, no occupant joint turned by
# more than 4.1 deg, no force on it (contact or belt) above 0.45 of its weight. Exudyn's
# converged static solve is not enough: it also converges to states no seated occupant can be
# in (seen: a sled dragged 6 m by its pulse during the settle left the head 16 m ahead of the
# seat, 130 kN of neck tension and 270 kN cushion forces, all in balance). Beyond the limits
# below, the occupant has left its seat, has folded over, or is held by forces its weight
# cannot explain, and the impact would start from a state that is not a seated rest.
# [m] pelvis from its seated design place: twice a seat foam's thickness (cushion and back
# about 0.1 m): beyond it the pelvis has gone through the seat or off it, not sunk into it
SETTLE_MAX_SHIFT = 0.20
SETTLE_MAX_ROTATION = math.radians(30.0)  # [rad] any occupant joint, ~7x the measured
SETTLE_MAX_LOAD = 1.5  # [occupant weights] any single force on the occupant, ~3x the measured
# The static settle's Newton residuals [relative, N] unless a part declares its own rest
# (crashlab.model.record.Rest): contacts touching at zero gap have zero stiffness (smoothstep),
# so a small mass-proportional term keeps the first Newton step's Jacobian regular
SEATED_REST = Rest(relative_tolerance=1e-8, absolute_tolerance=1e-6, stabilizer=1.0)
# That first step, with only the stabilizer's mass term to resist gravity, is g / stabilizer
# (9.8 m at 1). In a car the seat falls with the occupant (the car is free in heave and pitch);
# on a sled the seat is held and the occupant goes through it, and Newton finds the seated rest
# again only by chance (the 50M does; the 5F and 95M, and males outside 1.72-1.78 m, ended
# folded or 0.2-70 m away: issue 21). A static settle of a seated occupant that the check
# refuses is solved again with this term: a first step of g / 1000 = 1 cm, inside the foam.
# Measured on all three sleds: the 5F and 95M then reach the dynamic settle's rest (pelvis
# -16.8 and -35.2 mm both ways), and 300 or 3000 give the same state to 0.1 mm.
SETTLE_RETRY_STABILIZER = 1000.0  # [1/s^2]
# The implicit solvers' Newton residual tolerances in the impact [relative, N] (see solve)
NEWTON_RELATIVE_TOLERANCE = 1e-5
NEWTON_ABSOLUTE_TOLERANCE = 1e-3


@dataclass
class RawSolution:
    """Sensor data straight from Exudyn: arrays with time in column 0, SI units."""

    sensors: dict[str, np.ndarray]
    controller_history: np.ndarray  # columns: time, raw, filtered, commanded force
    settled_coordinates: dict[str, np.ndarray]
    stats: dict[str, float | int | str] = field(default_factory=dict)
    wall_times: dict[str, float] = field(default_factory=dict)
    complete: bool = True
    failure: str | None = None


def quiet_settings(settings: exu.SimulationSettings) -> None:
    """Exudyn settings for a silent solve: no console output, no solution file."""
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.stepInformation = 0
    settings.staticSolver.verboseMode = 0
    settings.show.statistics = False
    settings.show.computationTime = False
    settings.solution.file.write = False
    settings.linearSolver.solverType = exu.LinearSolverType.EigenDense


def _set_hold(model: CrashModel, stiffness: float) -> None:
    """Penalty springs on the vehicles' x coordinates (static solve needs them fixed)."""
    for tree_name, coordinate in model.settle_hold:
        obj = model.tree_objects[tree_name]
        gains = np.array(model.mbs.GetObjectParameter(obj, "jointPControlVector"), dtype=float)
        gains[coordinate] = stiffness
        model.mbs.SetObjectParameter(obj, "jointPControlVector", gains)


def settle(model: CrashModel, method: str = "static") -> dict[str, np.ndarray]:
    """Bring the occupant to rest on the seat under gravity, vehicles held in x.

    Starts from the coordinates the parts declared (``CrashModel.initial_coordinates``, else
    the design state); returns the settled coordinates per tree and leaves them as the
    model's initial state (with ``none``, the start). A static settle of a seated occupant
    that :func:`check_settled` refuses is solved again with a damped first Newton step
    (SETTLE_RETRY_STABILIZER); both solve the same equilibrium.
    """
    start = _start(model)
    if method == "none":
        return start
    rest = model.events.rest or SEATED_REST
    try:
        return _settle_once(model, method, rest)
    except SolverError:
        if method != "static" or model.events.seated is None:
            raise
        # solved again from the same start (Exudyn's initial coordinates), the same equilibrium
        damped = Rest(rest.relative_tolerance, rest.absolute_tolerance, SETTLE_RETRY_STABILIZER)
        return _settle_once(model, method, damped)


def _settle_once(model: CrashModel, method: str, rest: Rest) -> dict[str, np.ndarray]:
    """One settle by ``method`` from the start :func:`settle` set, the static one to ``rest``."""
    mbs = model.mbs
    _set_hold(model, SETTLE_HOLD_STIFFNESS)
    settings = exu.SimulationSettings()
    quiet_settings(settings)
    mbs.variables[AT_REST] = True  # prescribed motions hold their t = 0 state (either method)
    try:
        if method == "static":
            settings.staticSolver.numberOfLoadSteps = 10
            settings.staticSolver.newton.relativeTolerance = rest.relative_tolerance
            settings.staticSolver.newton.absoluteTolerance = rest.absolute_tolerance
            settings.staticSolver.newton.maxIterations = 50
            settings.staticSolver.adaptiveStep = True
            settings.staticSolver.stabilizerODE2term = rest.stabilizer
            mbs.variables[SETTLING] = True  # contact patches as unbounded planes while settling
            if not mbs.systemIsConsistent:  # items added after the build (as SolveStatic does)
                mbs.Assemble()
            try:
                # Exudyn's solver itself, not mbs.SolveStatic, which prints a failure banner
                # to stdout: a first try that the retry mends must leave no trace there
                ok = exu.MainSolverStatic().SolveSystem(mbs, settings)
            except Exception:  # Exudyn's own errors: reported below as ours
                ok = False
            finally:
                mbs.variables[SETTLING] = False
        else:  # dynamic: let it come to rest with the impact solver's integrator
            settings.timeIntegration.endTime = 1.0
            settings.timeIntegration.numberOfSteps = 500
            settings.timeIntegration.generalizedAlpha.spectralRadius = 0.5
            try:
                with no_allocation_warning():
                    ok = mbs.SolveDynamic(
                        settings, solverType=exu.DynamicSolverType.GeneralizedAlpha
                    )
            except Exception:  # Exudyn's own solver errors: reported below as ours
                ok = False
    finally:
        mbs.variables[AT_REST] = False
    _set_hold(model, 0.0)
    if not ok:
        raise SolverError(f"settling the occupant ({method}) did not converge")
    q = np.array(mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Current))
    if not np.all(np.isfinite(q)):
        raise SolverError(f"settling the occupant ({method}) gave non-finite coordinates")
    settled = {}
    start = 0
    for name, tree in model.trees.items():
        n = len(tree.links)
        settled[name] = q[start : start + n].copy()
        start += n
    check_settled(model, settled, method)
    return settled


def _start(model: CrashModel) -> dict[str, np.ndarray]:
    """Every tree's coordinates at the settle's start: the design state (zeros) but for those
    the parts declared, which are set in the system."""
    start = {name: np.zeros(len(tree.links)) for name, tree in model.trees.items()}
    for name, links in model.initial_coordinates.items():
        for link, value in links.items():
            start[name][model.trees[name].index[link]] = value
        node = model.tree_nodes[name]
        model.mbs.SetNodeParameter(node, "initialCoordinates", start[name].tolist())
    if model.initial_coordinates:
        model.mbs.Assemble()
    return start


def occupant_loads(model: CrashModel, occupant: str = "occupant") -> dict[str, float]:
    """Magnitude of every force element between tree ``occupant`` and something else (seat,
    belts, cabin, other trees) in the model's current state [N], as the impact model computes
    it (contact patches bounded)."""
    loads = {}
    crossing = {
        e.name
        for e in model.forces.springs
        if (e.far.tree == occupant) != (e.point.tree == occupant)
    } | {  # the contacts on the body's surface (issue 20) as well
        o.name
        for o in model.forces.outlines
        if (o.body.tree == occupant) != (o.surface.tree == occupant)
    }
    for name, (tension, _, _) in model.forces.state(model.mbs).items():
        if name in crossing:
            loads[name] = abs(float(tension))
    return loads


def check_settled(model: CrashModel, settled: dict[str, np.ndarray], method: str) -> None:
    """Raise SolverError unless the settled state is the occupant a part declared seated
    (``Events.seated``) at rest on its seat (see SETTLE_MAX_SHIFT and the limits beside it for
    why these bounds); nothing to check without one.

    The positions and angles are read from ``settled``; the loads on the occupant from the
    model's current state (``occupant_loads``), which is ``settled`` when :func:`settle` calls
    this: a caller with another state must set it in the model first."""
    seated = model.events.seated
    if seated is None:
        return
    occupant, seat = settled[seated.occupant], settled[seated.seat_tree]
    index, seat_index = model.trees[seated.occupant].index, model.trees[seated.seat_tree].index
    (px, pz), (sx, sz), label = seated.pelvis, seated.seat, seated.seat_label
    what = f"settling the occupant ({method}) ended in a state no seated occupant is in"
    # coordinates are displacements from the design state, vehicle 1's about its CG; its rest
    # pitch (0.3 deg) moves the seat by under 1 cm, inside the margin
    shift = math.hypot(
        occupant[index[px]] - seat[seat_index[sx]], occupant[index[pz]] - seat[seat_index[sz]]
    )
    # the seat is held at its start while settling (penalty spring, or the sled's pulse at
    # t = 0): away from it the occupant was carried along with it, seated or not
    carried = abs(seat[seat_index[sx]])
    if not carried <= SETTLE_MAX_SHIFT:
        raise SolverError(
            f"{what}: {label} moved {carried:.3g} m while the occupant settled (it is held at "
            f"its start; limit {SETTLE_MAX_SHIFT} m)"
        )
    if not shift <= SETTLE_MAX_SHIFT:
        raise SolverError(
            f"{what}: pelvis {shift:.3g} m from its seated place relative to {label} "
            f"(resting on the seat it sinks a few cm into its foam; limit {SETTLE_MAX_SHIFT} m)"
        )
    for name, i in index.items():
        if name in seated.pelvis:
            continue
        if not abs(occupant[i]) <= SETTLE_MAX_ROTATION:
            raise SolverError(
                f"{what}: {name} turned {math.degrees(occupant[i]):.3g} deg from its design "
                f"posture (limit {math.degrees(SETTLE_MAX_ROTATION):.0f} deg)"
            )
    weight = model.gravity * sum(link.mass for link in model.trees[seated.occupant].links)
    for name, load in occupant_loads(model, seated.occupant).items():
        if not load <= SETTLE_MAX_LOAD * weight:
            raise SolverError(
                f"{what}: {name} carries {load:.4g} N, {load / weight:.3g} times the "
                f"occupant's weight (limit {SETTLE_MAX_LOAD} at rest)"
            )


def _initial_state(model: CrashModel, settled: dict[str, np.ndarray]) -> None:
    """Settled coordinates and the parts' initial velocities as the run's start."""
    mbs = model.mbs
    for name, q in settled.items():
        node = model.tree_nodes[name]
        velocity = np.zeros_like(q)
        # velocity of every coordinate measured relative to the vehicle stays zero
        for link, value in model.initial_velocity.get(name, {}).items():
            velocity[model.trees[name].index[link]] = value
        mbs.SetNodeParameter(node, "initialCoordinates", q.tolist())
        mbs.SetNodeParameter(node, "initialCoordinates_t", velocity.tolist())
    mbs.Assemble()


def run_settings_of(run: RunSettings) -> tuple[exu.SimulationSettings, exu.DynamicSolverType]:
    """Exudyn settings for the impact phase from a model's run settings."""
    method = run.method
    if method not in SOLVERS:
        raise SolverError(f"unknown solver.method {method!r}; expected one of {list(SOLVERS)}")
    duration = run.duration
    step = run.step
    settings = exu.SimulationSettings()
    quiet_settings(settings)
    ti = settings.timeIntegration
    ti.endTime = duration
    ti.numberOfSteps = max(1, int(round(duration / step)))
    settings.solution.sensors.writePeriod = step * 0.999  # every step
    if method == "generalized_alpha":
        ti.generalizedAlpha.spectralRadius = float(run.spectral_radius)
        ti.generalizedAlpha.computeInitialAccelerations = True
    if method in IMPLICIT:
        ti.newton.useModifiedNewton = True
        # residual tolerances [relative, N]. At 1e-4 and 1e-2 N a step could end unconverged:
        # the rear 40 km/h passive head peak was 1.0% and its pad force 1.2% below the run at
        # 1e-8 and 1e-6 N, and in a 5F run (active pad at 0.80 m, 0.5 ms) the upper neck's
        # joints flipped sign from step to step (issue 21). At these, every shipped car and
        # sled scenario's head peak, NIC, Nkm and pad force is within 0.05% of that run, for
        # 0-15% more CPU (the frontal case 22% less: fewer rejected steps); measured
        # 2026-12-22 on rear 20/31 active, 33, 40 passive, frontal 35 and the high sled
        ti.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
        ti.newton.absoluteTolerance = NEWTON_ABSOLUTE_TOLERANCE
        ti.adaptiveStep = True
    else:
        adaptive = method in ("ode23", "dopri5")
        ti.automaticStepSize = adaptive
        ti.relativeTolerance = float(run.relative_tolerance)
        ti.absoluteTolerance = float(run.absolute_tolerance)
        ti.explicit.computeEndOfStepAccelerations = True
    return settings, SOLVERS[method]


def solve(model: CrashModel) -> RawSolution:
    """Settle, then integrate the impact; a blow-up keeps what was computed so far."""
    run = model.settings
    wall: dict[str, float] = {}
    t0 = wallclock.perf_counter()
    settled = settle(model, run.settle_method)
    _initial_state(model, settled)
    wall["settle"] = wallclock.perf_counter() - t0

    settings, solver_type = run_settings_of(run)
    stepper, guide = event_stepper(model)
    if stepper.enabled:
        # the fine steps are recorded too (the sensors write every step)
        settings.solution.sensors.writePeriod = stepper.fine * 0.999
    mbs = model.mbs
    set_step_functions(model, stepper, guide)
    ok, failure, wall["solve"] = run_dynamic(mbs, settings, solver_type)

    data = {name: np.array(mbs.GetSensorStoredData(s)) for name, s in model.sensors.items()}
    # the contacts', belts' and road's forces and lengths, from the stored coordinates
    data.update(model.forces.record(data))
    trigger = model.events.trigger
    history = np.zeros((0, 4))
    if trigger is not None and trigger.controller.history:
        history = np.array(trigger.controller.history)
    stats = solver_stats(mbs, run.method)
    if stepper.enabled:
        stats["event_fine_steps"] = stepper.fine_steps
        stats["event_repeated_steps"] = stepper.repeated_steps
        stats["event_fine_step"] = stepper.fine
        stats["event_touch_steps"] = stepper.touch_steps
    failure, stats["end_time_reached"] = end_of_run(
        data, model.clock, ok, failure, settings.timeIntegration.endTime, run.step
    )
    return RawSolution(data, history, settled, stats, wall, failure is None, failure)


def run_dynamic(
    mbs: exu.MainSystem, settings: exu.SimulationSettings, solver_type: exu.DynamicSolverType
) -> tuple[bool, str | None, float]:
    """Exudyn's dynamic solve: (converged, failure text or None, wall time [s]); a Ctrl-C
    that Exudyn reported as a solver error is raised as KeyboardInterrupt again."""
    t1 = wallclock.perf_counter()
    failure = None
    try:
        with no_allocation_warning():
            ok = mbs.SolveDynamic(settings, solverType=solver_type)
    except Exception as error:  # Exudyn raises plain RuntimeError/ValueError on divergence
        if "KeyboardInterrupt" in str(error):
            # Ctrl-C lands in a user function; Exudyn reports it as a solver error
            raise KeyboardInterrupt from None
        ok, failure = False, f"solver stopped: {error}"
    return ok, failure, wallclock.perf_counter() - t1


@contextlib.contextmanager
def no_allocation_warning() -> Iterator[None]:
    """Exudyn's dynamic solvers warn on stdout ("large amount of memory allocations ... solver
    may be slow") when a solve allocates in every step. crashlab's force elements return their
    generalized forces as a new list per call by design (their cost is measured, benchmarks/),
    and the line broke the JSON of `crashlab validate --json` at fine steps: off inside, as it
    was outside afterwards. Every crashlab SolveDynamic runs inside."""
    threshold = exu_solver.solverCheckMemoryAllocationsThreshold
    exu_solver.solverCheckMemoryAllocationsThreshold = math.inf
    try:
        yield
    finally:
        exu_solver.solverCheckMemoryAllocationsThreshold = threshold


def end_of_run(
    data: dict[str, np.ndarray],
    clock: str,
    ok: bool,
    failure: str | None,
    end_time: float,
    step: float,
) -> tuple[str | None, float]:
    """(failure text or None, time reached [s]) of a solve whose stored sensor data are
    ``data``; ``clock``: the sensor whose first column is the time. A run fails when the
    solver said so, when any value is not finite, or when it stopped more than 1.5 steps
    before ``end_time`` [s]."""
    reached = float(data[clock][-1, 0]) if len(data[clock]) else 0.0
    finite = all(np.all(np.isfinite(v)) for v in data.values() if v.size)
    if not ok and failure is None:
        failure = f"solver stopped at t = {reached:.4f} s"
    if not finite:
        failure = f"solution blew up (non-finite values) before t = {end_time:g} s"
    if failure is None and reached < end_time - 1.5 * step:
        failure = f"solver stopped at t = {reached:.4f} s of {end_time:g} s"
    return failure, reached


def solver_stats(mbs: exu.MainSystem, method: str) -> dict[str, float | int | str]:
    solver = mbs.sys.get("dynamicSolver")
    stats: dict[str, float | int | str] = {"method": method}
    if solver is None:
        return stats
    it = solver.it
    for key in (
        "currentStepIndex",
        "newtonStepsCount",
        "newtonJacobiCount",
        "rejectedModifiedNewtonSteps",
        "discontinuousIterationsCount",
    ):
        if hasattr(it, key):
            stats[key] = int(getattr(it, key))
    return stats
