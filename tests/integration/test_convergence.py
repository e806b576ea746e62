"""The rear 33 km/h head acceleration peak converges as the solver step halves."""

from __future__ import annotations

import pytest
from crashcases import SCENARIOS

from crashlab.scenario import load_scenario

pytestmark = pytest.mark.slow

STEPS_MS = (4, 2, 1)
# 0.4 s covers the head peak (~0.12 s, checked below) and the rebound off the headrest
DURATION = "collision.duration=0.4 s"


@pytest.fixture(scope="module")
def peaks(crash):
    out = {}
    for step in STEPS_MS:
        summary = crash("rear_33kmh", DURATION, f"solver.step={step} ms").result.summary
        out[step] = (
            summary["head_acceleration_resultant_peak"].value,
            summary["head_acceleration_resultant_peak_time"].value,
        )
    return out


def test_peak_inside_the_shortened_run(peaks):
    # the peak must be an interior maximum of the 0.4 s window, not its end; a 1 s run
    # finds it at ~0.116 s too (well before 0.4 s)
    for step, (_, when) in peaks.items():
        assert 0.08 < when < 0.2, (step, when)


def test_peak_converges_as_step_halves(peaks):
    p4, p2, p1 = (peaks[s][0] for s in STEPS_MS)
    # either the successive differences shrink, or both are already below 1 % (the
    # step-size calibration criterion in base.yaml)
    shrinking = abs(p2 - p1) < abs(p4 - p2)
    both_small = abs(p2 - p1) < 0.01 * p1 and abs(p4 - p2) < 0.01 * p1
    assert shrinking or both_small, (p4, p2, p1)


def test_default_step_within_one_percent_of_1ms(peaks):
    # base.yaml's solver.step (2 ms) claims: peak within 1 % of the 1 ms run
    p2, p1 = peaks[2][0], peaks[1][0]
    assert abs(p2 - p1) < 0.01 * abs(p1), (p2, p1)


def test_default_step_is_2ms():
    # the 2 ms run above stands for the shipped default
    assert load_scenario(SCENARIOS / "rear_33kmh.yaml")["solver.step"] == pytest.approx(0.002)
