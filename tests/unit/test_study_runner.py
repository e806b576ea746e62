"""The worker function: every kind of bad run becomes a status and a message, never an error."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pandas as pd
import pytest

import crashlab.pipeline
from crashlab.errors import SolverError
from crashlab.result import SummaryValue
from crashlab.study.runner import run_one

BASE = str(Path(__file__).resolve().parents[2] / "scenarios" / "rear_33kmh.yaml")


def fake_result(complete: bool) -> SimpleNamespace:
    th = pd.DataFrame({"time": [0.0, 0.1], "head_acceleration_x": [0.0, 2.0]})
    return SimpleNamespace(
        summary={"peak": SummaryValue(2.0, "m/s^2", "p")},
        time_histories=th,
        units={"time": "s", "head_acceleration_x": "m/s^2"},
        wall_times={"solve": 0.25, "build": 0.125},
        complete=complete,
        failure=None if complete else "solution blew up at t = 0.1 s",
    )


@pytest.mark.parametrize(
    ("behaviour", "status", "words"),
    [
        (lambda sc: fake_result(True), "ok", None),
        (lambda sc: fake_result(False), "failed", "blew up"),
        (lambda sc: (_ for _ in ()).throw(SolverError("diverged")), "failed", "diverged"),
        (lambda sc: (_ for _ in ()).throw(RuntimeError("bug")), "error", "RuntimeError: bug"),
    ],
)
def test_statuses(monkeypatch: pytest.MonkeyPatch, behaviour, status: str, words) -> None:
    monkeypatch.setattr(crashlab.pipeline, "simulate", behaviour)
    res = run_one(BASE, (), ("headrest.mode=active",), None, ("head_acceleration_x",))
    assert res["status"] == status
    if words:
        assert words in res["error"]
    else:
        assert res["error"] is None
        assert res["summary"] == {"peak": 2.0}
        assert res["model_time"] == 0.375  # sum of the wall times (exact binary fractions)
        assert list(res["histories"]["head_acceleration_x"]) == [0.0, 2.0]


def test_invalid_override_is_recorded() -> None:
    res = run_one(BASE, (), ("headrest.force=-5 N",))
    assert res["status"] == "invalid"
    assert "headrest.force" in res["error"] and "ScenarioError" in res["error"]
    assert res["summary"] == {}


def test_changed_base_is_an_error() -> None:
    res = run_one(BASE, (), ("headrest.mode=active",), "not-the-hash")
    assert res["status"] == "error" and "changed" in res["error"]


@pytest.mark.parametrize(
    "overrides",
    [
        ("headrest.force=700.5 N",),
        ("headrest.mode=active", "collision.striker_speed=20 km/h", "name=x"),
        ("interior.backset=0.1 m", "output.kinematics_times=[0.0, 0.1]"),
    ],
)
def test_fast_overrides_equal_the_loader(overrides: tuple[str, ...]) -> None:
    from crashlab.scenario import load_scenario
    from crashlab.study.runner import apply_overrides

    base = load_scenario(BASE, ["output.plots=false"])
    fast = apply_overrides(base, overrides)
    slow = load_scenario(BASE, ["output.plots=false", *overrides])
    assert fast == slow
    assert fast.hash() == slow.hash()
    assert fast.to_yaml() == slow.to_yaml()


def test_fast_overrides_keep_the_loader_errors() -> None:
    from crashlab.errors import ScenarioError
    from crashlab.scenario import load_scenario
    from crashlab.study.runner import apply_overrides

    base = load_scenario(BASE)
    for bad in ("headrest.forse=1 N", "headrest.force=-1 N", "collision.duration=0.1 s"):
        with pytest.raises(ScenarioError) as fast:
            apply_overrides(base, (bad,))
        with pytest.raises(ScenarioError) as slow:
            load_scenario(BASE, [bad])
        assert str(fast.value) == str(slow.value)


def test_local_cluster_runs_with_dask_bookkeeping_slowed():
    # A sweep's own cluster keeps Dask's periodic work (profiler, event-loop watchdog, gauges,
    # memory checks) slow, in the workers too: by default it took 8% of a core away from the
    # runs (crashlab.study.scheduler.QUIET_CLUSTER). The settings must reach the worker
    # processes, and must not leak into the caller's Dask configuration.
    import dask.config

    from crashlab.study.runner import open_client
    from crashlab.study.scheduler import QUIET_CLUSTER

    def worker_settings() -> tuple[object, ...]:  # pickled by value, run in the worker
        import dask.config

        from crashlab.study.scheduler import QUIET_CLUSTER

        return tuple(dask.config.get(key) for key in QUIET_CLUSTER)

    client, cluster, owned = open_client(None, 1)
    try:
        assert owned and cluster is not None
        (settings,) = client.run(worker_settings).values()
    finally:
        client.close()
        cluster.close()
    assert settings == tuple(QUIET_CLUSTER.values())
    tick = "distributed.admin.tick.interval"
    assert dask.config.get(tick) != QUIET_CLUSTER[tick]


def test_local_cluster_workers_keep_glibc_malloc_defaults(monkeypatch):
    # Dask's nannies give their workers MALLOC_TRIM_THRESHOLD_=65536 (freed memory back to
    # the OS at every 64 kB, a fixed mmap threshold: a run's arrays page-faulted in afresh
    # each time); crashlab's own cluster leaves glibc's defaults, as a plain process has them
    import os

    from crashlab.study.runner import open_client

    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)

    def trim() -> str | None:  # pickled by value, run in the worker
        import os

        return os.environ.get("MALLOC_TRIM_THRESHOLD_")

    client, cluster, _ = open_client(None, 1)
    try:
        (value,) = client.run(trim).values()
    finally:
        client.close()
        cluster.close()
    assert value is None
    assert "MALLOC_TRIM_THRESHOLD_" not in os.environ  # nor set in this process for later ones
