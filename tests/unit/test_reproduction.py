"""Paper targets: loading, tolerances and met/missed on hand-made summaries."""

from pathlib import Path

import pytest

from crashlab.errors import ScenarioError
from crashlab.reproduction import Outcome, Target, evaluate, load_targets, markdown_table
from crashlab.result import RunResult, SummaryValue

TARGETS = Path(__file__).resolve().parents[2] / "validation_data" / "paper_targets.yaml"


def _result(name: str, peak: float) -> RunResult:
    summary = {"head_acceleration_resultant_peak": SummaryValue(peak, "m/s^2", "")}
    return RunResult(scenario=None, time_histories=None, units={}, summary=summary)


def test_shipped_targets_load_and_name_shipped_scenarios():
    targets = load_targets(TARGETS)
    scenarios = Path(TARGETS).parents[1] / "scenarios"
    assert len(targets) >= 16
    for t in targets:
        assert (scenarios / f"{t.scenario}.yaml").exists(), t.id
        assert t.source


def test_relative_tolerance_bounds():
    t = Target("x", "s", "q", 200.0, "m/s^2", {"relative": 0.2}, "Section 4.2")
    assert t.bounds() == pytest.approx((160.0, 240.0))
    assert Outcome(t, 161.0).met and not Outcome(t, 159.0).met
    assert Outcome(t, 150.0).deviation == pytest.approx(-0.25)


def test_negative_peak_deviation_is_on_the_magnitude():
    t = Target("f", "s", "q", -80.0, "m/s^2", {"relative": 0.2}, "Section 4.1")
    assert Outcome(t, -120.0).deviation == pytest.approx(0.5)
    assert not Outcome(t, -120.0).met and Outcome(t, -70.0).met


def test_reduction_target_from_two_runs():
    t = Target(
        "r",
        "active",
        "head_acceleration_resultant_peak",
        37.0,
        "%",
        {"relative": 0.2},
        "Section 5",
        kind="reduction",
        reference="passive",
    )
    results = {"active": _result("active", 110.0), "passive": _result("passive", 175.0)}
    (outcome,) = evaluate([t], results)
    assert outcome.value == pytest.approx(100 * (1 - 110 / 175))  # 37.1 %
    assert outcome.met
    assert "yes" in markdown_table([outcome])


def test_missing_run_is_a_miss_not_a_crash():
    t = Target("x", "absent", "q", 1.0, "s", {"range": [0.1, 0.2]}, "Section 4")
    (outcome,) = evaluate([t], {})
    assert not outcome.met


def test_bad_targets_file(tmp_path):
    bad = tmp_path / "t.yaml"
    bad.write_text("targets:\n  - id: a\n    nonsense: 1\n")
    with pytest.raises(ScenarioError, match=r"targets\[0\]"):
        load_targets(bad)
