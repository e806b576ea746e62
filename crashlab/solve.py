"""Solving an assembled model: settle the occupant under gravity, then the impact.

The solver is chosen by the scenario (``solver.*``), not by the model: the same CrashModel runs
with Exudyn's implicit generalized-alpha or trapezoidal rule, or an explicit Runge-Kutta method
(ODE23 is the paper's Bogacki-Shampine solver).
"""

from __future__ import annotations

import math
import time as wallclock
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np

from crashlab.errors import SolverError
from crashlab.model.assembly import SETTLING
from crashlab.model.build import SETTLE_HOLD_STIFFNESS, CrashModel
from crashlab.model.geometry import rotate

SOLVERS = {
    "generalized_alpha": exu.DynamicSolverType.GeneralizedAlpha,
    "trapezoidal": exu.DynamicSolverType.TrapezoidalIndex2,
    "ode23": exu.DynamicSolverType.ODE23,
    "rk33": exu.DynamicSolverType.RK33,
    "rk44": exu.DynamicSolverType.RK44,
    "dopri5": exu.DynamicSolverType.DOPRI5,
}
IMPLICIT = ("generalized_alpha", "trapezoidal")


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


def _quiet(settings: exu.SimulationSettings) -> None:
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

    Returns the settled coordinates per tree and leaves them as the model's initial state.
    """
    mbs = model.mbs
    if method == "none":
        return {n: np.zeros(len(model.trees[n].links)) for n in model.trees}
    _set_hold(model, SETTLE_HOLD_STIFFNESS)
    settings = exu.SimulationSettings()
    _quiet(settings)
    if method == "static":
        settings.staticSolver.numberOfLoadSteps = 10
        settings.staticSolver.newton.relativeTolerance = 1e-8
        settings.staticSolver.newton.absoluteTolerance = 1e-6
        settings.staticSolver.newton.maxIterations = 50
        settings.staticSolver.adaptiveStep = True
        # contacts touching at zero gap have zero stiffness (smoothstep): a small
        # mass-proportional term keeps the first Newton step's Jacobian regular
        settings.staticSolver.stabilizerODE2term = 1.0
        mbs.variables[SETTLING] = True  # contact patches as unbounded planes while settling
        try:
            ok = mbs.SolveStatic(settings)
        except Exception:  # Exudyn raises its own SolverError after printing
            ok = False
        finally:
            mbs.variables[SETTLING] = False
    else:  # dynamic: let it come to rest with the impact solver's integrator
        settings.timeIntegration.endTime = 1.0
        settings.timeIntegration.numberOfSteps = 500
        settings.timeIntegration.generalizedAlpha.spectralRadius = 0.5
        try:
            ok = mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except Exception:  # Exudyn's own solver errors: reported below as ours
            ok = False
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
    return settled


def _initial_state(model: CrashModel, settled: dict[str, np.ndarray]) -> None:
    mbs = model.mbs
    for name, q in settled.items():
        node = model.tree_nodes[name]
        velocity = np.zeros_like(q)
        first = model.trees[name].links[0].name  # the tree's x coordinate
        velocity[model.trees[name].index[first]] = model.initial_velocity[name]
        # velocity of every coordinate measured relative to the vehicle stays zero
        mbs.SetNodeParameter(node, "initialCoordinates", q.tolist())
        mbs.SetNodeParameter(node, "initialCoordinates_t", velocity.tolist())
    mbs.Assemble()


def impact_settings(scenario) -> tuple[exu.SimulationSettings, exu.DynamicSolverType]:
    """Exudyn settings for the impact phase from ``solver.*`` and ``collision.duration``."""
    method = scenario["solver.method"]
    if method not in SOLVERS:
        raise SolverError(f"unknown solver.method {method!r}; expected one of {list(SOLVERS)}")
    duration = scenario["collision.duration"]
    step = scenario["solver.step"]
    settings = exu.SimulationSettings()
    _quiet(settings)
    ti = settings.timeIntegration
    ti.endTime = duration
    ti.numberOfSteps = max(1, int(round(duration / step)))
    settings.solution.sensors.writePeriod = step * 0.999  # every step
    if method == "generalized_alpha":
        ti.generalizedAlpha.spectralRadius = float(scenario["solver.spectral_radius"])
        ti.generalizedAlpha.computeInitialAccelerations = True
    if method in IMPLICIT:
        ti.newton.useModifiedNewton = True
        # residual tolerances [relative, N]: tighter ones moved the rear 33 km/h head peak by
        # less than 0.1% and cost 50% more Newton iterations (benchmarks/bench_run.py)
        ti.newton.relativeTolerance = 1e-4
        ti.newton.absoluteTolerance = 1e-2
        ti.adaptiveStep = True
    else:
        adaptive = method in ("ode23", "dopri5")
        ti.automaticStepSize = adaptive
        ti.relativeTolerance = float(scenario["solver.relative_tolerance"])
        ti.absoluteTolerance = float(scenario["solver.absolute_tolerance"])
        ti.explicit.computeEndOfStepAccelerations = True
    return settings, SOLVERS[method]


def solve(model: CrashModel) -> RawSolution:
    """Settle, then integrate the impact; a blow-up keeps what was computed so far."""
    sc = model.scenario
    wall: dict[str, float] = {}
    t0 = wallclock.perf_counter()
    settled = settle(model, sc["settle.method"])
    _initial_state(model, settled)
    wall["settle"] = wallclock.perf_counter() - t0

    settings, solver_type = impact_settings(sc)
    mbs = model.mbs
    controller = model.controller
    sensor = model.sensors["headrest_sensor"]
    v1 = model.tree_nodes["vehicle_1"]
    pitch_index = model.trees["vehicle_1"].index["vehicle_1_body"]

    def sample_sensor(mbs, t):
        # Exudyn passes the step's end time, but the state (and so the sensor) is still the
        # step's start: stamp the sample with the time it was taken, then hold it over the step
        t_sample = t - mbs.sys["dynamicSolver"].it.currentStepSize
        a = mbs.GetSensorValues(sensor)
        pitch = mbs.GetNodeOutput(v1, exu.OutputVariableType.Coordinates)[pitch_index]
        longitudinal = float(rotate(a[:2], -pitch)[0])  # into the vehicle frame
        if not math.isfinite(longitudinal):
            return False  # stops the solver; reported as a blow-up below
        controller.update(t_sample, longitudinal)
        return True

    mbs.SetPreStepUserFunction(sample_sensor)
    t1 = wallclock.perf_counter()
    failure = None
    try:
        ok = mbs.SolveDynamic(settings, solverType=solver_type)
    except Exception as error:  # Exudyn raises plain RuntimeError/ValueError on divergence
        if "KeyboardInterrupt" in str(error):
            # Ctrl-C lands in a user function; Exudyn reports it as a solver error
            raise KeyboardInterrupt from None
        ok, failure = False, f"solver stopped: {error}"
    wall["solve"] = wallclock.perf_counter() - t1

    data = {name: np.array(mbs.GetSensorStoredData(s)) for name, s in model.sensors.items()}
    history = np.array(controller.history) if controller.history else np.zeros((0, 4))
    stats = _solver_stats(mbs, sc["solver.method"])
    end_time = settings.timeIntegration.endTime
    reached = float(data["vehicle_1_q"][-1, 0]) if len(data["vehicle_1_q"]) else 0.0
    finite = all(np.all(np.isfinite(v)) for v in data.values() if v.size)
    if not ok and failure is None:
        failure = f"solver stopped at t = {reached:.4f} s"
    if not finite:
        failure = f"solution blew up (non-finite values) before t = {end_time:g} s"
    if failure is None and reached < end_time - 1.5 * sc["solver.step"]:
        failure = f"solver stopped at t = {reached:.4f} s of {end_time:g} s"
    stats["end_time_reached"] = reached
    return RawSolution(data, history, settled, stats, wall, failure is None, failure)


def _solver_stats(mbs: exu.MainSystem, method: str) -> dict[str, float | int | str]:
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
