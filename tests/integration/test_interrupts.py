"""Issue 10: Ctrl-C is an interruption (exit 130), never a solver failure; a partial run keeps
what can be written (exit 3); the plot child dies with its parent, quietly."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

import crashlab
import crashlab.solve
from crashlab.cli import app
from crashlab.errors import ExportError

ROOT = Path(__file__).resolve().parents[2]
REAR_33 = ROOT / "scenarios" / "rear_33kmh.yaml"
FAST = ["collision.duration=0.1 s", "output.kinematics_times=[0.0]", "output.plots=false"]
# the dynamic settling takes 0.29-0.39 s at load 3.6 on 2 cores (500 steps, after issue 13's
# force elements; 1.4 s before), so perhaps 0.15 s on an idle machine; its set-up before
# Exudyn's solve (settings, two parameters) takes well under 5 ms: Ctrl-C comes at 30 ms,
# 6x the set-up and a fifth of the quickest settle
SLOW_SETTLE = [*FAST, "settle.method=dynamic"]
CTRL_C_AFTER = 0.03  # s into the settling


@pytest.fixture
def ctrl_c_in_settling(monkeypatch: pytest.MonkeyPatch):
    """Press Ctrl-C (SIGINT to this process) CTRL_C_AFTER into the n-th settling; records what the
    settling itself made of it."""
    seen: list[str] = []
    state = {"calls": 0, "at": 1}
    original = crashlab.solve.settle

    def settle(model, method="static"):
        state["calls"] += 1
        if state["calls"] == state["at"]:
            threading.Timer(CTRL_C_AFTER, os.kill, (os.getpid(), signal.SIGINT)).start()
        try:
            return original(model, method)
        except BaseException as error:
            seen.append(type(error).__name__)
            raise

    monkeypatch.setattr(crashlab.solve, "settle", settle)
    # Ctrl-C as at a terminal: a suite started as a background job of a non-interactive shell
    # inherits SIGINT ignored (POSIX), and crashlab leaves an ignored SIGINT ignored
    # (crashlab.interrupts), so the press would be lost and these tests would test nothing
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield state, seen
    finally:
        signal.signal(signal.SIGINT, previous)


def test_ctrl_c_during_settling_raises_keyboard_interrupt(ctrl_c_in_settling) -> None:
    _, seen = ctrl_c_in_settling
    scenario = crashlab.load_scenario(REAR_33, SLOW_SETTLE)
    with pytest.raises(KeyboardInterrupt):
        crashlab.simulate(scenario)
    # inside, Exudyn caught the KeyboardInterrupt and the settling reported non-convergence:
    # the situation of the issue, turned back into what it was
    assert seen == ["SolverError"]


def test_ctrl_c_during_settling_exits_130(ctrl_c_in_settling, tmp_path: Path) -> None:
    args = ["run", str(REAR_33), "--out", str(tmp_path / "out")]
    result = CliRunner().invoke(app, [*args, *[a for o in SLOW_SETTLE for a in ("--set", o)]])
    assert result.exit_code == 130, result.output
    assert result.stderr.startswith("Error: interrupted")
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_serial_sweep_does_not_store_the_interrupted_run(ctrl_c_in_settling, tmp_path) -> None:
    from crashlab.study import load_study
    from crashlab.study.runner import execute
    from crashlab.study.store import STORE_FILE, Store

    state, _ = ctrl_c_in_settling
    state["at"] = 2  # the second run, the one with the slow settling, is interrupted
    study = tmp_path / "s.yaml"
    fixed = "".join(f"  - {o}\n" for o in FAST)
    study.write_text(
        f"name: s\nbase: {REAR_33}\ndesign:\n  method: list\n  runs:\n"
        "    - {settle.method: static}\n    - {settle.method: dynamic}\n"
        f"fixed:\n{fixed}",
        "utf-8",
    )
    first = execute(load_study(study), tmp_path / "out", scheduler="serial")
    assert first.interrupted and first.ran == 1
    with Store(tmp_path / "out" / STORE_FILE) as store:
        assert [r["status"] for r in store.rows()] == ["ok"]  # not a "failed" second row
    state["at"] = 0  # no more Ctrl-C
    again = execute(load_study(study), tmp_path / "out", scheduler="serial", resume=True)
    assert (again.skipped, again.ran, again.failed) == (1, 1, 0)


def _blown_up_run(out: Path):
    """``crashlab run`` into ``out/partial`` of a run that blows up (explicit RK4 at a 5 ms
    step is far beyond its stability limit), without figures."""
    blow_up = ["collision.duration=0.3 s", "solver.method=rk44", "solver.step=5 ms"]
    blow_up += ["output.plots=false"]
    args = ["run", str(REAR_33), "--out", str(out), "--name", "partial"]
    return CliRunner().invoke(app, [*args, *[a for o in blow_up for a in ("--set", o)]])


def test_partial_run_keeps_what_can_be_written_and_exits_3(tmp_path, monkeypatch) -> None:
    from crashlab.export import isomme

    def broken(result, folder):
        raise ExportError("cannot write channel 3: value out of range")

    monkeypatch.setattr(isomme, "write_result_isomme", broken)
    out = tmp_path / "out"
    result = _blown_up_run(out)
    assert result.exit_code == 3, result.output
    assert "partial results were written" in result.stderr
    assert "not written: isomme" in result.stderr
    folder = out / "partial"
    info = json.loads((folder / "run.json").read_text("utf-8"))
    assert info["complete"] is False
    assert info["export_problems"] == [
        "isomme: ExportError: cannot write channel 3: value out of range"
    ]
    kept = {p.name for p in folder.iterdir()}
    assert {"results.csv", "results.xlsx", "scenario.resolved.yaml", "run.json"} <= kept
    assert "isomme" not in kept


def test_partial_run_records_a_spreadsheet_the_export_process_could_not_write(
    tmp_path, monkeypatch
) -> None:
    # the spreadsheet is written by the forked export process: its failure comes back to the
    # parent and is recorded like an in-process writer's, and the rest is written in order
    from crashlab.export import tables

    def broken(result, path):
        raise ExportError("sheet too wide")

    monkeypatch.setattr(tables, "write_xlsx", broken)  # the fork copies the patched module
    out = tmp_path / "out"
    result = _blown_up_run(out)
    assert result.exit_code == 3, result.output
    assert "not written: results.xlsx" in result.stderr
    info = json.loads((out / "partial" / "run.json").read_text("utf-8"))
    assert info["export_problems"] == ["results.xlsx: ExportError: sheet too wide"]
    assert info["files"][:3] == ["scenario.resolved.yaml", "results.csv", "isomme"]


def test_complete_run_stays_all_or_nothing(tmp_path, monkeypatch) -> None:
    from crashlab.export import isomme

    def broken(result, folder):
        raise ExportError("disk full")

    monkeypatch.setattr(isomme, "write_result_isomme", broken)
    with pytest.raises(ExportError):
        crashlab.run(REAR_33, out=tmp_path, overrides=FAST)
    assert list(tmp_path.iterdir()) == []


ORPHAN = """
import sys, time
from pathlib import Path
from crashlab.export import ExportWorker, plots

def slow(result, folder):
    time.sleep(30)  # the parent is killed meanwhile
    return []

plots.write_plots = slow  # the fork copies it
worker = ExportWorker()
worker.submit(None, Path(sys.argv[2]))  # any picklable result will do for `slow`
print(worker._process.pid, flush=True)
time.sleep(60)
"""


def test_plot_child_dies_with_its_parent_quietly(tmp_path: Path) -> None:
    script = tmp_path / "orphan.py"
    script.write_text(ORPHAN, "utf-8")
    proc = subprocess.Popen(
        [sys.executable, str(script), str(REAR_33), str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None
    child = int(proc.stdout.readline())
    proc.kill()  # kill -9: no cleanup of any kind in the parent
    _, err = proc.communicate(timeout=30)  # returns once the child closed stderr too
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline and _alive(child):
        time.sleep(0.05)
    assert not _alive(child)
    assert "Traceback" not in err and "BrokenPipe" not in err, err


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as f:
            return f.read().split()[2] != "Z"  # a zombie has died
    except FileNotFoundError:
        return False


STARTING = """
import multiprocessing, sys, time

def worker():
    time.sleep(1.5)  # a Dask worker process starting up: it must not see the Ctrl-C
    print("worker done", flush=True)

if __name__ == "__main__":
    from crashlab.study.runner import _workers_ignore_sigint  # (not in the spawned worker)

    try:
        with _workers_ignore_sigint():  # what LocalCluster(...) runs under
            child = multiprocessing.get_context("spawn").Process(target=worker)
            child.start()
            print("starting", flush=True)
            time.sleep(1.0)  # Ctrl-C arrives in here
            print("started", flush=True)
        print("not interrupted", flush=True)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
    child.join()
"""


def test_ctrl_c_while_a_cluster_starts_is_kept_not_lost(tmp_path: Path) -> None:
    script = tmp_path / "starting.py"
    script.write_text(STARTING, "utf-8")
    proc = subprocess.Popen(
        [sys.executable, str(script)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "starting"
    os.killpg(proc.pid, signal.SIGINT)  # a terminal's Ctrl-C: the whole process group
    out, err = proc.communicate(timeout=30)
    # the block finished (the cluster came up), then the Ctrl-C was raised, not lost; the
    # worker process ignored it and finished without a traceback
    assert out.split() == ["started", "interrupted", "worker", "done"], (out, err)
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
