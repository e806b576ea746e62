"""``crashlab calibrate`` end to end on a short rear case: recovery of known parameters,
resume, the calibrated YAML, and a validation-metric objective.

The runs are the rear 33 km/h case cut to 0.25 s at a 2 ms step (about 0.45 s each): the head
meets the headrest at about 0.12 s, so every target below (peak head-headrest force, peak
head-torso rotation, Nkm) is inside the window. The targets are what one run with known values
of two parameters produced, so the calibration has an exact answer to find.
"""

from __future__ import annotations

import math
import pickle
from pathlib import Path

import numpy as np
import pytest
import yaml

from crashlab.study.calibrate import calibrate, load_calibration, run_calibration
from crashlab.study.runner import run_one
from crashlab.study.store import STORE_FILE, Store

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "scenarios" / "rear_33kmh.yaml"
# the head-headrest damping pinned at Table 7's 100 N*s/m, which the tolerance and the
# sensitivities below were measured with (the default set's calibrated 131 N*s/m would change
# the truth this test recovers)
FIXED = [
    "collision.duration=0.25 s",
    "solver.step=2 ms",
    "output.kinematics_times=[0.1 s]",
    "contacts.head_headrest.damping=100 N*s/m",
    # and the point contact (Eq. 14) the same: the outline law of the default set (issue 20)
    # has other sensitivities, and with it this budget stalled at 20.05 kN/m (-8.9%)
    "contacts.head_headrest.law=eq14",
    # and linear: the pad's bottoming (issue 21, from 40 mm) is reached by the point contact
    # here (contact peak 954 -> 1174 N at the truth), which changes the sensitivities above;
    # with it this budget stalled at an objective of 0.70
    "contacts.head_headrest.bottoming_stiffness=0 N/m",
    # the neck whose stiffness it recovers: Table 5's spring (the default set's validated
    # neck takes its own values and not occupant.neck_stiffness)
    "occupant.neck_model=table5",
]
# the known answer, away from the centre of the bounds (CMA-ES starts at the centre)
TRUTH = {"contacts.head_headrest.stiffness": 22.0, "occupant.neck_stiffness": 1.7}
UNITS = {"contacts.head_headrest.stiffness": "kN/m", "occupant.neck_stiffness": "N*m/deg"}
TARGETS = ("contact_head_headrest_peak", "head_torso_rotation_peak", "nkm_max")

CALIBRATION = """name: recover
cases:
  rear: {base}
targets_file: targets.yaml
fixed: {fixed}
parameters:
  contacts.head_headrest.stiffness: {{range: [5 kN/m, 40 kN/m], scale: log}}
  occupant.neck_stiffness: {{range: [1 N*m/deg, 4 N*m/deg]}}
objectives:
  fit:
    targets: [{ids}]
optimizer: {{method: cmaes, evaluations: {evaluations}, batch: 4, seed: 3}}
"""


def _truth_overrides() -> tuple[str, ...]:
    return tuple(f"{k}={v!r} {UNITS[k]}" for k, v in TRUTH.items())


@pytest.fixture(scope="module")
def problem(tmp_path_factory: pytest.TempPathFactory):
    """A folder with targets from the truth run and a calibration file writer."""
    folder = tmp_path_factory.mktemp("calibrate")
    truth = run_one(str(BASE), tuple(FIXED), _truth_overrides())
    assert truth["status"] == "ok", truth["error"]
    targets = [
        {
            "id": f"t_{q}",
            "scenario": "rear",
            "quantity": q,
            "value": truth["summary"][q],
            "unit": truth["units"][q],
            "tolerance": {"relative": 0.05},
            "source": "the truth run of this test",
        }
        for q in TARGETS
    ]
    (folder / "targets.yaml").write_text(yaml.safe_dump({"targets": targets}))

    def write(name: str, evaluations: int) -> Path:
        path = folder / f"{name}.yaml"
        path.write_text(
            CALIBRATION.format(
                base=BASE,
                fixed=FIXED,
                ids=", ".join(f"t_{q}" for q in TARGETS),
                evaluations=evaluations,
            )
        )
        return path

    return folder, write, truth


@pytest.fixture(scope="module")
def recovered(problem):
    folder, write, _ = problem
    return run_calibration(write("recover", 40), folder / "out", scheduler="serial")


def test_calibrate_recovers_known_parameters(recovered):
    best = recovered.best
    assert best is not None and len(recovered.evaluations) == 40
    # Tolerance 8%. Finite differences (at 14 kN/m, 2.2 N*m/deg): +10% contact stiffness moves
    # the three targets by +5.4, -1.6, -0.6%, +10% neck stiffness by -0.3, -2.5, +3.9%. With the
    # 5% tolerance an objective of 0.5 is then a stiffness error of about 7.6% or a neck error
    # of about 9% alone: 40 evaluations in batches of 4 get 0.37 and -5.5% / -1.9% at this seed
    # (measured); 8% leaves room for the rounding of another machine's sampler, not for a
    # calibration that stalls, and a tighter bound needs a larger budget (benchmarks/).
    for path, value in TRUTH.items():
        assert best.params[path] == pytest.approx(value, rel=0.08), path
    assert best.objectives["fit"] < 0.5
    # the optimiser did better than its start: the first batch is scattered over the bounds
    first = min(e.objectives["fit"] for e in recovered.evaluations[:4])
    assert best.objectives["fit"] < 0.5 * first


def test_outputs_and_calibrated_yaml_runs(recovered):
    import pandas as pd

    folder = recovered.folder
    sheets = pd.read_excel(folder / "calibration.xlsx", sheet_name=None)
    assert set(sheets) == {"evaluations", "best", "pareto", "settings"}
    assert len(sheets["evaluations"]) == 40
    assert (folder / "convergence.png").is_file()
    assert not (folder / "pareto.png").exists()  # one objective: no front to draw

    path = folder / "calibrated" / "rear.yaml"
    doc = yaml.safe_load(path.read_text())
    assert (path.parent / doc["extends"]).resolve() == BASE.resolve()
    leaf = doc["contacts"]["head_headrest"]["stiffness"]
    assert leaf["source"].startswith("calibrated: crashlab calibrate ")
    assert "objective fit" in leaf["source"]

    from crashlab.pipeline import simulate
    from crashlab.scenario import load_scenario

    scenario = load_scenario(path, FIXED)
    for p, value in recovered.best.params.items():
        assert scenario.parameters[p].source == leaf["source"]
        assert math.isfinite(value)
    # the calibrated file is the best evaluation: same parsed values, so the same run
    result = simulate(scenario)
    for q in TARGETS:
        assert result.summary[q].value == recovered.best.target_values[f"t_{q}"]


def test_resume_recomputes_nothing_and_replays_the_same_points(problem, recovered):
    folder, write, _ = problem
    cal = load_calibration(write("resume", 8))
    out = folder / "resume"

    def stop_after_five(done: int, failed: int, total: int, eta: float | None) -> None:
        if done == 5:
            raise KeyboardInterrupt

    # Ctrl-C: what finished is kept and written, then the interrupt goes on (the CLI: exit 130)
    with pytest.raises(KeyboardInterrupt):
        run_calibration(cal, out, scheduler="serial", on_progress=stop_after_five)
    import pandas as pd

    assert len(pd.read_excel(out / "calibration.xlsx", sheet_name="evaluations")) == 4
    with Store(out / STORE_FILE) as store:
        assert len(list(store.rows())) == 5
    second = calibrate(cal, out, scheduler="serial", resume=True)
    # the four runs of the first batch and the one of the second come from the store
    assert (second.ran, second.reused) == (3, 5) and not second.interrupted
    # a resumed calibration asks the seeded sampler again: the points of an uninterrupted one
    for a, b in zip(second.evaluations, recovered.evaluations[:8], strict=True):
        assert a.params == b.params and a.objectives == b.objectives
    with Store(out / STORE_FILE) as store:
        before = [(r["run_id"], r["finished_at"]) for r in store.rows()]
    third = calibrate(cal, out, scheduler="serial", resume=True)
    assert (third.ran, third.reused) == (0, 8)
    with Store(out / STORE_FILE) as store:
        assert [(r["run_id"], r["finished_at"]) for r in store.rows()] == before


def _measured_test(folder: Path, truth_overrides: tuple[str, ...]) -> Path:
    """A test folder whose head x-acceleration is the truth run's (at 10 kHz)."""
    res = run_one(str(BASE), tuple(FIXED), truth_overrides, None, ("head_acceleration_x",), 1e4)
    t, a = res["histories"]["time"], res["histories"]["head_acceleration_x"]
    test = folder / "lab_test"
    test.mkdir()
    np.savetxt(
        test / "curves.csv", np.column_stack([t, a]), delimiter=",", header="t,ax", comments=""
    )
    (test / "test.yaml").write_text(
        yaml.safe_dump(
            {
                "source": "the truth run of this test",
                "time_zero": {"mode": "first_contact"},
                "channel_defaults": {"file": "curves.csv", "time_column": "t"},
                "channels": {"head_acceleration_x": {"column": "ax", "unit": "m/s^2"}},
            }
        )
    )
    return test


def test_validation_objective_equals_validate_and_gives_a_pareto_front(problem):
    folder, _, _ = problem
    test = _measured_test(folder, _truth_overrides())
    from crashlab.measured import load_test
    from crashlab.pipeline import simulate
    from crashlab.scenario import load_scenario
    from crashlab.study.calibrate import Objective, ValidationMetrics
    from crashlab.validation import Criterion, compare

    # the metric the calibration computes on the worker is crashlab validate's criterion value
    # on the same run (1 - rating for ISO/TS 18571, which is minimised)
    overrides = ("contacts.head_headrest.stiffness=15 kN/m",)
    measured = load_test(test)
    result = simulate(load_scenario(BASE, [*FIXED, *overrides]))
    objectives = tuple(
        Objective(m, "validation", case="rear", data=test, metric=m)
        for m in ("wape", "iso18571_overall")
    )
    metrics = ValidationMetrics(objectives, (measured, measured))
    # it travels to the Dask workers: a pickled copy computes the same values
    metrics = pickle.loads(pickle.dumps(metrics))
    res = run_one(str(BASE), tuple(FIXED), overrides, None, (), None, metrics)
    for o in objectives:
        direct = compare(measured, result, criterion=Criterion(o.metric, 0.0)).criterion_value
        direct = 1 - direct if o.metric == "iso18571_overall" else direct
        assert res["summary"][f"validation:{o.name}"] == direct
    assert res["summary"]["validation:wape"] > 1  # 15 against 22 kN/m: the curves differ

    path = folder / "pareto.yaml"
    path.write_text(
        f"""name: pareto
cases: {{rear: {BASE}}}
targets_file: targets.yaml
fixed: {FIXED}
parameters:
  contacts.head_headrest.stiffness: [5 kN/m, 40 kN/m]
objectives:
  peaks: {{targets: {{t_contact_head_headrest_peak: 2, t_nkm_max: 1}}}}
  lab: {{validation: {{case: rear, data: lab_test, metric: iso18571_overall}}}}
optimizer: {{method: nsga2, evaluations: 4, batch: 2, seed: 1, population: 4}}
"""
    )
    res = run_calibration(path, folder / "pareto_out", scheduler="serial")
    assert len(res.evaluations) == 4 and (res.folder / "pareto.png").is_file()
    values = np.array([list(e.objectives.values()) for e in res.evaluations])
    front = {e.index for e in res.pareto}
    for i in range(len(values)):  # a member is dominated by no point, the others by one
        dominated = np.any(np.all(values <= values[i], 1) & np.any(values < values[i], 1))
        assert dominated == (i not in front)
    assert res.best in res.pareto
    # the validation value is stored with the run: a resume reads it back
    again = calibrate(
        load_calibration(path), folder / "pareto_out", scheduler="serial", resume=True
    )
    assert again.ran == 0
    assert [e.objectives for e in again.evaluations] == [e.objectives for e in res.evaluations]
