"""One run end to end: scenario -> model -> solve -> signals -> export.

The CLI calls these; so can a notebook::

    import crashlab
    result = crashlab.simulate(crashlab.load_scenario("scenarios/rear_33kmh.yaml"))
    result.time_histories.plot(x="time", y="head_acceleration_resultant")
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from crashlab.errors import SolverError
from crashlab.export import PlotWorker, write_results
from crashlab.model.build import build_model
from crashlab.result import RunResult
from crashlab.scenario import Scenario, load_scenario
from crashlab.signals import build_result
from crashlab.solve import solve


def simulate(scenario: Scenario) -> RunResult:
    """Assemble and solve ``scenario``; the result holds what was computed even on failure.

    A solver blow-up gives a result with ``complete=False`` and ``failure`` set; call
    :func:`check_complete` to turn that into a SolverError.
    """
    if scenario["collision.type"] == "t1_driven":  # neck and head on a driven T1, no vehicle
        from crashlab.model.t1_driven import simulate_t1_driven

        return simulate_t1_driven(scenario)
    start = wallclock.perf_counter()
    model = build_model(scenario)
    built = wallclock.perf_counter()
    raw = solve(model)
    solved = wallclock.perf_counter()
    result = build_result(model, raw)
    result.wall_times["build"] = built - start
    result.wall_times["signals"] = wallclock.perf_counter() - solved
    return result


def check_complete(result: RunResult) -> RunResult:
    """Raise SolverError (carrying the partial result) if the run did not finish."""
    if not result.complete:
        raise SolverError(f"{result.scenario.name}: {result.failure}", partial=result)
    return result


def default_output_dir(scenario: Scenario, out: str | Path | None) -> Path:
    """``<out>/<scenario name>`` (``results/<name>`` when no --out is given)."""
    return Path(out if out is not None else "results") / scenario.name


def run(
    path: str | Path,
    out: str | Path | None = None,
    overrides: Iterable[str] | Mapping[str, Any] | None = None,
) -> tuple[RunResult, dict[str, Path]]:
    """Load, simulate and write a scenario: what ``crashlab run`` does.

    Results go to ``<out>/<scenario name>/`` (written atomically). A run that blew up still
    writes what it computed, then raises SolverError.
    """
    t0 = wallclock.perf_counter()
    scenario = load_scenario(path, overrides)
    loaded = wallclock.perf_counter()
    # the plotting process starts now so that its matplotlib import overlaps the solve
    worker = PlotWorker() if scenario["output.plots"] else None
    try:
        result = simulate(scenario)
        result.wall_times["load"] = loaded - t0
        files = write_results(result, default_output_dir(scenario, out), plot_worker=worker)
    finally:
        if worker is not None:
            worker.close()
    check_complete(result)
    return result, files
