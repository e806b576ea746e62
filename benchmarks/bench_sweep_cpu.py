"""Where a sweep's CPU goes: the runs, the workers' Dask work, the client, the start-up.

    python benchmarks/bench_sweep_cpu.py [--runs 30] [--workers 2] [--no-profile] [--direct]
        [--dask-defaults] [--source DIR]

``studies/headrest_design.yaml`` cut to ``--runs`` points. First a few of its runs are
simulated in this process (``crashlab.simulate``, CPU each: the in-process rate). Then a local
Dask cluster runs the sweep with ``crashlab.study.runner.execute`` (store, progress, as
``crashlab sweep``), and CPU is read from every process: each worker's before the sweep (start,
imports, crashlab's import and the base scenario), during it (per run), and the client's
(it hosts the Dask scheduler and writes the store). ``--direct``: the tasks are
``run_one`` wrapped to time their own CPU inside the worker, without the store, so a run's
CPU in a worker is separated from the worker's Dask overhead. ``--no-profile``: Dask's
statistical profiler of the workers (``distributed.worker.profile``) switched off.
``--dask-defaults``: the cluster with Dask's own settings, not crashlab's
(:data:`crashlab.study.scheduler.QUIET_CLUSTER`). ``--source DIR``: another crashlab package
(``git archive <commit> crashlab``), here and in the workers. The in-process runs are timed
before and after the sweep; their mean is the in-process rate.
CPU is user + system; wall times on a shared machine say more about the load than the code.
"""

from __future__ import annotations

import argparse
import logging
import os
import resource
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from _source import ROOT  # importing it sets the import path (before crashlab)


def process_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def timed_run_one(*args):
    """``run_one`` with the CPU it took in the worker: (cpu, its result's wall and model)."""
    from crashlab.study.runner import run_one

    start = process_cpu()
    res = run_one(*args)
    return process_cpu() - start, res["wall_time"], res["model_time"]


def warm(base: str, fixed: tuple[str, ...]) -> None:
    """What a worker's first run pays once: crashlab's import and the base scenario's load."""
    import crashlab.pipeline  # noqa: F401
    from crashlab.study.carry import base_scenario

    base_scenario(base, fixed)


def in_process(study, n: int) -> float:
    """Median CPU [s] of ``simulate`` on the study's first ``n`` points, in this process."""
    from crashlab.pipeline import simulate
    from crashlab.study.carry import apply_overrides, base_scenario
    from crashlab.study.design import design_points

    base, cpus = str(study.base.resolve()), []
    for p in design_points(study)[:n]:
        scenario = apply_overrides(base_scenario(base, study.fixed), p.overrides)
        start = process_cpu()
        simulate(scenario)
        cpus.append(process_cpu() - start)
    return statistics.median(cpus)


def sweep(client, study, folder: Path, direct: bool) -> tuple[float, list[float]]:
    """Wall time of the sweep and, with ``direct``, each run's CPU inside its worker."""
    start = time.perf_counter()
    if not direct:
        from crashlab.study.runner import execute

        execute(study, folder, scheduler=client)
        return time.perf_counter() - start, []
    from crashlab.study.design import design_points
    from crashlab.study.runner import base_hash

    base, bh = str(study.base.resolve()), base_hash(study)
    futures = [
        client.submit(timed_run_one, base, study.fixed, p.overrides, bh, pure=False)
        for p in design_points(study)
    ]
    inner = client.gather(futures)
    return time.perf_counter() - start, [x[0] for x in inner]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-profile", action="store_true")
    parser.add_argument("--direct", action="store_true")
    parser.add_argument("--dask-defaults", action="store_true",
                        help="Dask's own settings (crashlab's before issue 24)")  # fmt: skip
    parser.add_argument("--source", type=Path, default=None,
                        help="another crashlab package (read by _source)")  # fmt: skip
    args = parser.parse_args()
    from crashlab.study.spec import load_study

    folder = Path(tempfile.mkdtemp(prefix="bench-sweep-cpu-"))
    text = (ROOT / "studies" / "headrest_design.yaml").read_text(encoding="utf-8")
    text = text.replace("samples: 200", f"samples: {args.runs}").replace(
        "base: ../scenarios/", f"base: {ROOT / 'scenarios'}/"
    )
    (folder / "study.yaml").write_text(text, encoding="utf-8")
    study = load_study(folder / "study.yaml")
    first = in_process(study, 6)
    print(f"in-process simulate: {first * 1e3:.0f} ms CPU a run (median of 6, "
          f"load {os.getloadavg()[0]:.2f})")  # fmt: skip
    import dask
    from distributed import Client, LocalCluster

    from crashlab.study.scheduler import local_cluster

    if args.no_profile:
        dask.config.set({"distributed.worker.profile.enabled": False})
    if args.dask_defaults:  # the cluster as crashlab started it before issue 24
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)  # fmt: skip
    else:
        cluster = local_cluster(args.workers, logging.ERROR)  # as crashlab sweep starts it
    client = Client(cluster)
    try:
        started = client.run(process_cpu)
        client.run(warm, base=str(study.base.resolve()), fixed=study.fixed)
        before = client.run(process_cpu)
        client_cpu = process_cpu()
        wall, inner = sweep(client, study, folder / "out", args.direct)
        client_cpu = process_cpu() - client_cpu
        after = client.run(process_cpu)
    finally:
        client.close()
        cluster.close()
        shutil.rmtree(folder, ignore_errors=True)
    # the same runs in-process again: the load of a shared machine changes in minutes, and
    # the in-process rate is the mean of before and after the sweep
    last = in_process(study, 6)
    print(f"in-process simulate after the sweep: {last * 1e3:.0f} ms CPU a run (median of 6, "
          f"load {os.getloadavg()[0]:.2f})")  # fmt: skip
    simulate_cpu = 0.5 * (first + last)
    n = args.runs
    workers = sum(after[k] - before[k] for k in after)
    print(f"{n} runs on {args.workers} workers in {wall:.1f} s wall (load "
          f"{os.getloadavg()[0]:.2f}); CPU per run [ms]:")  # fmt: skip
    print(f"  workers, during the sweep            {workers / n * 1e3:6.0f}")
    if inner:
        print(f"  of which inside run_one (median)     {statistics.median(inner) * 1e3:6.0f}")
    print(f"  client (scheduler, store, progress)  {client_cpu / n * 1e3:6.0f}")
    print(f"  in-process simulate                  {simulate_cpu * 1e3:6.0f}")
    total = (workers + client_cpu) / n
    print(f"  sweep / in-process                   {total / simulate_cpu:6.2f}")
    # on dedicated cores a sweep runs at workers / (its CPU per run) runs a second: against
    # workers x the in-process rate, that is the in-process CPU over the sweep's
    print(f"throughput / (workers x in-process rate): {simulate_cpu / total:.2f} (goal 0.8)")
    once = ", ".join(f"{before[k] - started[k]:.2f}" for k in before)
    print(f"once per worker: start {', '.join(f'{v:.2f}' for v in started.values())} s, "
          f"crashlab's import and the base scenario {once} s")  # fmt: skip


if __name__ == "__main__":
    main()
