"""The reproduction set names every target's scenario; two sets side by side in one table."""

from pathlib import Path

from crashlab.reproduction import Target, comparison_tables, evaluate, load_targets
from crashlab.result import RunResult, SummaryValue
from crashlab.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def _run(peak: float, nic: float) -> RunResult:
    summary = {
        "head_acceleration_resultant_peak": SummaryValue(peak, "m/s^2", ""),
        "nic_max": SummaryValue(nic, "m^2/s^2", ""),
    }
    return RunResult(scenario=None, time_histories=None, units={}, summary=summary)


def test_paper_set_has_every_target_scenario_with_the_idealised_actuator():
    for t in load_targets(ROOT / "validation_data" / "paper_targets.yaml"):
        for name in filter(None, (t.scenario, t.reference)):
            scenario = load_scenario(ROOT / "scenarios" / "paper" / f"{name}.yaml")
            assert scenario["headrest.actuator"] == "head_force", name
            assert scenario["contacts.head_headrest.law"] == "foam", name
            # its own results folder: a paper run does not replace the default set's
            assert scenario.name == f"paper_{name}"


def test_comparison_puts_sets_side_by_side():
    target = Target(
        "peak",
        "a",
        "head_acceleration_resultant_peak",
        200.0,
        "m/s^2",
        {"relative": 0.2},
        "Section 4.2",
    )
    sets = {}
    for label, peak in (("default", 150.0), ("paper", 210.0)):
        runs = {"a": _run(peak, 20.0 if label == "default" else 25.0)}
        sets[label] = (evaluate([target], runs), runs)
    table = comparison_tables(sets)
    assert "| peak | 200 m/s^2 | 150 **no** | 210 | +-20% |" in table
    assert "| targets met | | 0 of 1 | 1 of 1 | |" in table
    # per scenario: head peak, NIC and Nkm (absent here: left empty) for both sets
    assert "| a | 150 | 210 | 20.0 | 25.0 |  |  |" in table
