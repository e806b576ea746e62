"""Running a calibration: the ask / evaluate / tell loop of Optuna over the sweep's runner.

Each evaluation is one run per case (:func:`crashlab.study.runner.run_one`, serial or on
the Dask workers), one row per run in the study store; the optimiser is told each
evaluation's objectives (:mod:`crashlab.study.calibrate.objectives`), or that it failed.
Seeded samplers asked in the same batches replay the same points, so a resumed calibration
reads every stored run back instead of computing it again.
"""

from __future__ import annotations

import functools
import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from crashlab.runtime import paths
from crashlab.study.calibrate.objectives import ValidationMetrics, check_target_outputs, score
from crashlab.study.calibrate.spec import Calibration
from crashlab.study.design import run_id
from crashlab.study.progress import Progress, ProgressCallback
from crashlab.study.runner import (
    SERIAL,
    Carrier,
    inputs_hash,
    open_client,
    run_one,
    study_folder,
)
from crashlab.study.store import FINAL, STORE_FILE, Store, claimed_study_folder

Task = tuple[str, str, tuple[str, ...], int]
"""A run to compute: (case, run id, overrides, index in the store)."""


@dataclass
class Evaluation:
    """One point the optimiser asked for and what it scored."""

    index: int
    params: dict[str, float]  # path -> value in the parameter's unit
    run_ids: dict[str, str]  # case -> run id
    status: str  # ok, or the worst status of its runs (failed/invalid/error), or incomplete
    objectives: dict[str, float]  # name -> value (NaN if not ok)
    target_values: dict[str, float]  # target id -> value [target unit]


@dataclass
class CalibrationResult:
    """A finished (or interrupted) calibration: every evaluation, best, Pareto set, files."""

    calibration: Calibration
    folder: Path
    evaluations: list[Evaluation]
    best: Evaluation | None
    pareto: list[Evaluation]
    ran: int  # runs computed by this call
    reused: int  # runs read back from the store
    interrupted: bool
    wall_time: float  # [s]
    frame: pd.DataFrame = field(default_factory=pd.DataFrame)
    files: dict[str, Path] = field(default_factory=dict)
    moved_aside: Path | None = None  # where --overwrite moved the previous store

    def nothing_ok(self) -> str | None:
        """Why no evaluation ended ok (their count by status), or None if one did (or none
        ran): a calibration that scored nothing is not a success (the CLI's exit 6)."""
        if not self.evaluations or any(e.status == "ok" for e in self.evaluations):
            return None
        counts: dict[str, int] = {}
        for e in self.evaluations:
            counts[e.status] = counts.get(e.status, 0) + 1
        told = ", ".join(f"{n} {status}" for status, n in counts.items())
        return (
            f"{self.folder}: no evaluation of the calibration ended ok "
            f"({len(self.evaluations)} evaluations: {told}); see calibration.xlsx"
        )

    def lines(self) -> list[str]:
        """What the command prints at the end."""
        ok = sum(e.status == "ok" for e in self.evaluations)
        out = [
            f"{len(self.evaluations)} evaluations ({ok} ok), {self.ran} runs computed, "
            f"{self.reused} read from the store, {self.wall_time:.1f} s"
        ]
        if self.best is not None:
            params = ", ".join(
                f"{p.path}={self.best.params[p.path]:.6g} {p.unit}".rstrip()
                for p in self.calibration.parameters
            )
            objs = ", ".join(f"{k}={v:.4g}" for k, v in self.best.objectives.items())
            out.append(f"best (evaluation {self.best.index}): {params}; {objs}")
        if len(self.calibration.objectives) > 1:
            out.append(f"Pareto set: {len(self.pareto)} evaluations")
        out.append(f"results written to {self.folder}")
        return out


def _sampler(cal: Calibration) -> Any:
    import optuna

    if cal.method == "tpe":
        # constant liar: points asked in one batch are spread out instead of piling up
        return optuna.samplers.TPESampler(seed=cal.seed, constant_liar=True)
    if cal.method == "nsga2":
        kwargs = {"population_size": cal.population} if cal.population else {}
        return optuna.samplers.NSGAIISampler(seed=cal.seed, **kwargs)
    if cal.method == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=cal.seed)
    return optuna.samplers.RandomSampler(seed=cal.seed)


def _distributions(cal: Calibration) -> dict[str, Any]:
    from optuna.distributions import FloatDistribution

    return {p.path: FloatDistribution(p.low, p.high, log=p.scale == "log") for p in cal.parameters}


def _test_digest(test: Any) -> str:
    """sha256 (16 hex) of a measured test's curves as read (SI), so changed data are rerun."""
    h = hashlib.sha256()
    for name, ch in sorted(test.channels.items()):
        h.update(name.encode())
        h.update(np.ascontiguousarray(ch.time, dtype=float).tobytes())
        h.update(np.ascontiguousarray(ch.values, dtype=float).tobytes())
    h.update(json.dumps(test.time_zero, sort_keys=True, default=str).encode())
    return h.hexdigest()[:16]


def case_setup(cal: Calibration) -> dict[str, dict[str, Any]]:
    """Per case: absolute base path, fixed overrides, base hash, validation metrics, id tag."""
    from crashlab.measured import load_test
    from crashlab.scenario import load_scenario

    setup: dict[str, dict[str, Any]] = {}
    tests = {o.name: load_test(o.data) for o in cal.objectives if o.kind == "validation"}
    for case, path in cal.cases.items():
        validations = [o for o in cal.objectives if o.kind == "validation" and o.case == case]
        fixed = list(cal.fixed)
        for o in validations:  # a test's own overrides (e.g. its measured impact speed)
            fixed += [x for x in tests[o.name].overrides if x not in fixed]
        base = str(Path(path).resolve())
        load_scenario(base, fixed)  # ScenarioError names the file and the field
        tags = [
            json.dumps(
                [o.name, o.metric, o.aggregate, list(o.channels), _test_digest(tests[o.name])]
            )
            for o in validations
        ]
        setup[case] = {
            "base": base,
            "fixed": tuple(fixed),
            # the content of every file the run reads, as a sweep's run ids hash it
            "hash": inputs_hash(base, tuple(fixed)),
            "postprocess": (
                ValidationMetrics(tuple(validations), tuple(tests[o.name] for o in validations))
                if validations
                else None
            ),
            # the validation settings and data enter the run id: a changed metric is rerun
            "id_fixed": tuple(fixed) + tuple(f"#validation={t}" for t in tags),
        }
    return setup


def _lost(exc: BaseException) -> dict[str, Any]:
    return {
        "status": "error",
        "error": f"{type(exc).__name__}: {exc}",
        "summary": {},
        "units": {},
        "columns": [],
        "histories": None,
        "wall_time": None,
        "model_time": None,
        "worker": None,
    }


def calibrate(
    cal: Calibration,
    out: str | Path,
    *,
    scheduler: Any = None,
    resume: bool = False,
    overwrite: bool = False,
    retry_failed: bool = False,
    on_progress: ProgressCallback | None = None,
    n_workers: int | None = None,
    finish: Callable[[CalibrationResult], object] | None = None,
) -> CalibrationResult:
    """Run the calibration ``cal`` into ``out`` (the store); ``finish`` (the outputs, see
    :func:`crashlab.study.calibrate.run_calibration`) is called on the result while the
    folder is still locked.

    ``scheduler``, ``n_workers``, ``resume``, ``overwrite`` and ``retry_failed`` as for
    :func:`crashlab.study.runner.execute`: the folder must be new, empty or a crashlab study
    folder, it is locked while the calibration runs, and a store with runs is only continued
    with ``resume`` or moved aside with ``overwrite`` (never cleared). Ctrl-C: the result has
    ``interrupted=True``.
    """
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    t0 = time.perf_counter()
    setup = case_setup(cal)  # a bad case or override stops here, before anything is written
    folder = paths.resolve(out)
    # checked, locked (until the outputs are written too), refused or moved aside as a
    # sweep's folder is: a store is never cleared; never a study's folder
    owner = f"crashlab calibrate {cal.name} ({cal.file})"
    with (
        claimed_study_folder(folder, paths.CALIBRATION, owner) as lock,
        study_folder(folder, resume=resume, overwrite=overwrite, lock=lock) as moved,
    ):
        progress = Progress(cal.evaluations * len(cal.cases), on_progress)
        with Store(folder / STORE_FILE) as store:
            loop = _Loop(cal, setup, store, progress, retry_failed)
            interrupted = loop.run(scheduler, n_workers)
        pareto = pareto_set(loop.evaluations)
        result = CalibrationResult(
            calibration=cal,
            folder=folder,
            evaluations=loop.evaluations,
            best=best_evaluation(cal, pareto),
            pareto=pareto,
            ran=progress.ran,
            reused=progress.done - progress.ran,
            interrupted=interrupted,
            wall_time=time.perf_counter() - t0,
        )
        result.moved_aside = moved
        if finish is not None:
            finish(result)
    return result


Batch = list[tuple[Any, dict[str, float], tuple[str, ...], dict[str, str]]]
"""The points asked together: (trial, parameter values, overrides, run id per case)."""


class _Loop:
    """The ask / evaluate / tell loop of :func:`calibrate`, in a folder it has locked."""

    def __init__(
        self,
        cal: Calibration,
        setup: dict[str, dict[str, Any]],
        store: Store,
        progress: Progress,
        retry_failed: bool,
    ):
        import optuna

        self.cal, self.setup, self.store, self.progress = cal, setup, store, progress
        self.names = list(cal.cases)
        self.study = optuna.create_study(
            directions=["minimize"] * len(cal.objectives), sampler=_sampler(cal)
        )
        self.dists = _distributions(cal)
        self.evaluations: list[Evaluation] = []
        self.checked: set[str] = set()  # cases whose first ok run had every target quantity
        store.set_meta(
            "calibration",
            {
                "name": cal.name,
                "file": str(cal.file),
                "cases": {c: s["base"] for c, s in setup.items()},
            },
        )
        # runs in these states are read back, not computed again
        self.reused = ("ok",) if retry_failed else FINAL
        keep = store.finished(self.reused)
        self.stored = {r["run_id"]: r for r in store.rows() if r["run_id"] in keep}
        self.client: Any = None
        self.cluster: Any = None
        self.owned = False
        # per case, the files its runs read, sent to the cluster once for the whole
        # calibration (a Carrier per batch cost a task and a transfer between the workers
        # each batch)
        self.carriers: dict[str, Carrier] = {}

    def run(self, scheduler: Any, n_workers: int | None) -> bool:
        """Evaluate the budget in batches; True if Ctrl-C stopped it (what finished stays)."""
        cal = self.cal
        self.progress.report()
        try:
            while len(self.evaluations) < cal.evaluations:
                batch = self.ask(min(cal.batch, cal.evaluations - len(self.evaluations)))
                rows, todo = self.plan(batch)
                record = functools.partial(self.record, rows)
                if scheduler == SERIAL:
                    for c, rid, overrides, index in todo:
                        s = self.setup[c]
                        res = run_one(
                            s["base"], s["fixed"], overrides, s["hash"], (), None, s["postprocess"]
                        )
                        record(c, rid, overrides, index, res)
                elif todo:
                    if self.client is None:
                        self.client, self.cluster, self.owned = open_client(scheduler, n_workers)
                        self.carriers = {
                            c: Carrier(self.client, s["base"], s["fixed"])
                            for c, s in self.setup.items()
                        }
                    _run_batch(self.client, self.setup, self.carriers, todo, record)
                self.tell(batch, rows)
        except KeyboardInterrupt:
            return True
        finally:
            for carrier in self.carriers.values():
                carrier.release()
            if self.owned and self.client is not None:
                self.client.close()
                if self.cluster is not None:
                    self.cluster.close()
        return False

    def ask(self, k: int) -> Batch:
        """``k`` points of the sampler, with their overrides and each case's run id."""
        cal, setup = self.cal, self.setup
        batch = []
        for trial in [self.study.ask(self.dists) for _ in range(k)]:
            params = {p.path: float(trial.params[p.path]) for p in cal.parameters}
            overrides = tuple(p.override(params[p.path]) for p in cal.parameters)
            ids = {c: run_id(setup[c]["hash"], setup[c]["id_fixed"], overrides) for c in self.names}
            batch.append((trial, params, overrides, ids))
        return batch

    def plan(self, batch: Batch) -> tuple[dict[str, dict[str, Any]], list[Task]]:
        """(the stored rows the batch reuses by run id, the runs still to compute)."""
        rows: dict[str, dict[str, Any]] = {}
        todo: list[Task] = []
        for j, (_, _, overrides, ids) in enumerate(batch):
            for ci, c in enumerate(self.names):
                rid = ids[c]
                if rid in self.stored:
                    rows[rid] = self.stored[rid]
                    check_target_outputs(self.cal, c, self.stored[rid], self.checked)
                    self.progress.add(self.stored[rid]["status"], computed=False)
                elif rid not in {t[1] for t in todo}:
                    index = (len(self.evaluations) + j) * len(self.names) + ci
                    todo.append((c, rid, overrides, index))
                else:  # the same run twice in one batch: counted once it is done
                    self.progress.total -= 1
        return rows, todo

    def record(
        self,
        rows: dict[str, dict[str, Any]],
        c: str,
        rid: str,
        overrides: tuple[str, ...],
        index: int,
        res: dict[str, Any],
    ) -> None:
        """Store a finished run (and keep it in ``rows`` for its evaluation)."""
        check_target_outputs(self.cal, c, res, self.checked)
        row = {"run_id": rid, "index": index, "overrides": overrides, **res}
        self.store.put(row)
        row["overrides"] = tuple(overrides)
        rows[rid] = row
        if res["status"] in self.reused:
            self.stored[rid] = row
        self.progress.add(res["status"], computed=True)

    def tell(self, batch: Batch, rows: dict[str, dict[str, Any]]) -> None:
        """Score each point of the batch, tell the sampler, and store the evaluations."""
        from optuna.trial import TrialState

        for trial, params, _, ids in batch:
            case_rows = {c: rows[ids[c]] for c in self.names}
            status, objs, values = score(self.cal, case_rows)
            if status == "ok":
                self.study.tell(trial, list(objs.values()))
            else:
                self.study.tell(trial, state=TrialState.FAIL)
            self.evaluations.append(
                Evaluation(
                    index=len(self.evaluations),
                    params=params,
                    run_ids=ids,
                    status=status,
                    objectives=objs,
                    target_values=values,
                )
            )
        self.store.set_meta(
            "evaluations",
            [
                {"params": e.params, "run_ids": e.run_ids, "status": e.status}
                for e in self.evaluations
            ],
        )


def _run_batch(
    client: Any,
    setup: dict[str, dict[str, Any]],
    carriers: dict[str, Carrier],
    todo: list[Task],
    record: Callable[..., None],
) -> None:
    """Submit one batch's runs to Dask and record each as it finishes (as execute does);
    ``carriers``: each case's input files on the cluster (released by the caller)."""
    from distributed import as_completed

    futures: dict[Any, Task] = {}
    try:
        for item in todo:
            c, rid, overrides, _ = item
            s, carrier = setup[c], carriers[c]
            fut = client.submit(
                run_one,
                s["base"],
                carrier.fixed,
                overrides,
                s["hash"],
                (),
                None,
                s["postprocess"],
                files=carrier.files(overrides),
                key=f"crashlab-run-{rid}",
                pure=False,
            )
            futures[fut] = item
        for fut in as_completed(futures):
            c, rid, overrides, index = futures[fut]
            try:
                res = fut.result()
            except Exception as exc:  # worker died, task lost: recorded, retried on resume
                res = _lost(exc)
            fut.release()
            record(c, rid, overrides, index, res)
    finally:
        pending = [f for f in futures if not f.done()]
        if pending:
            client.cancel(pending)


def pareto_set(evaluations: list[Evaluation]) -> list[Evaluation]:
    """The ok evaluations no other ok evaluation dominates (all objectives minimised)."""
    ok = [e for e in evaluations if e.status == "ok"]
    if not ok:
        return []
    values = np.array([list(e.objectives.values()) for e in ok])
    front = []
    for i, e in enumerate(ok):
        dominated = np.any(np.all(values <= values[i], axis=1) & np.any(values < values[i], axis=1))
        if not dominated:
            front.append(e)
    return front


def best_evaluation(cal: Calibration, pareto: list[Evaluation]) -> Evaluation | None:
    """The best point: the minimum of a single objective; with several, the Pareto member
    nearest the ideal point after scaling each objective to [0, 1] over the front (a
    compromise that favours no objective; every member is in the Pareto sheet)."""
    if not pareto:
        return None
    values = np.array([list(e.objectives.values()) for e in pareto])
    lo, hi = values.min(axis=0), values.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    distance = np.sqrt((((values - lo) / span) ** 2).sum(axis=1))
    return pareto[int(np.argmin(distance))]
