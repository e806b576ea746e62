"""The documented Python API does what the CLI does, and the spreadsheet reads back."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

import crashlab

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SHORT = ["collision.duration=0.3 s"]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("api")
    result, files = crashlab.run(SCENARIOS / "rear_20kmh_active.yaml", out=out, overrides=SHORT)
    # overrides: the run has a folder of its own, <scenario>+<hash of the overrides>
    (folder,) = out.iterdir()
    assert folder.name.startswith("rear_20kmh_active+")
    return result, files, folder


def test_simulate_returns_time_histories_as_a_dataframe():
    scenario = crashlab.load_scenario(SCENARIOS / "rear_33kmh.yaml", SHORT)
    result = crashlab.simulate(scenario)
    assert result.complete
    th = result.time_histories
    assert isinstance(th, pd.DataFrame)
    # 0.3 s at the 10 kHz output rate, end included
    assert len(th) == 3001
    assert result.units["head_acceleration_resultant"] == "m/s^2"
    assert result.summary["head_acceleration_resultant_peak"].unit == "m/s^2"


def test_run_writes_the_results_folder(written):
    result, files, folder = written
    names = {p.name for p in files.values()}
    assert {"results.xlsx", "results.csv", "scenario.resolved.yaml", "run.json"} <= names
    assert {"head_acceleration.png", "kinematics.png", "sensor_trigger.png"} <= names
    assert all((folder / n).exists() for n in names)
    assert (folder / "isomme" / f"{result.scenario.name}.mme").is_file()


def test_spreadsheet_sheets_units_and_sources(written):
    result, _, folder = written
    sheets = pd.read_excel(folder / "results.xlsx", sheet_name=None)
    assert {"time_history", "summary", "parameters", "run"} <= set(sheets)
    history = sheets["time_history"]
    # units in the header, SI
    assert "time [s]" in history.columns
    assert "head_acceleration_resultant [m/s^2]" in history.columns
    assert "headrest_actuator_force [N]" in history.columns
    # decimated to the 2 kHz spreadsheet rate: 0.3 s -> 601 rows
    assert len(history) == 601
    # values are the result's own (every 5th sample of the 10 kHz grid), to double precision
    full = result.time_histories["head_acceleration_resultant"].to_numpy()[::5]
    assert history["head_acceleration_resultant [m/s^2]"].to_numpy() == pytest.approx(
        full, rel=1e-12, abs=1e-12
    )
    params = sheets["parameters"].set_index("path")
    assert params.loc["vehicle_2.mass", "source"].startswith("Table 3")
    assert params.loc["collision.duration", "source"] == "command line (--set)"
    summary = sheets["summary"].set_index("quantity")
    assert summary.loc["head_acceleration_resultant_peak", "unit"] == "m/s^2"
    # the trigger fired in this active run and is in the summary
    assert summary.loc["trigger_time", "value"] == pytest.approx(result.events["trigger_time"])


def test_resolved_scenario_reproduces_the_run(written):
    result, _, folder = written
    again = crashlab.load_scenario(folder / "scenario.resolved.yaml")
    assert again.hash() == result.scenario.hash()
