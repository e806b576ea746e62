"""Converged by default: every shipped scenario, in both headrest modes, gives a head peak
within 1% of the run at half its shipped solver step (issue 13).

The active mode is what a user gets with ``--set headrest.mode=active``; before crashlab
refined the step around the headrest's events, rear_33kmh active was 5% off at its 2 ms.
"""

from __future__ import annotations

import pytest
from crashcases import SCENARIOS

from crashlab.scenario import load_scenario

pytestmark = pytest.mark.slow

# The Section 5 pairs differ only in headrest.mode, so the passive file run in both modes
# stands for its active twin too (checked below).
SHIPPED = (
    "rear_33kmh",
    "frontal_35kmh",
    "rear_20kmh_passive",
    "rear_31kmh_passive",
    "rear_40kmh_passive",
    "sled_euroncap_low_16kmh",
    "sled_euroncap_medium_16kmh",
    "sled_euroncap_high_24kmh",
)
TWINS = {f"rear_{v}kmh_active": f"rear_{v}kmh_passive" for v in (20, 31, 40)}
MODES = ("passive", "active")
# 0.3 s covers every head peak (0.10-0.14 s, checked below) and the head's first rebound;
# the runs are cut there to keep the suite short
SHORT = ("collision.duration=0.3 s", "output.kinematics_times=[0.1 s]")
# the calibration criterion of every shipped solver.step (base.yaml, scenarios/*.yaml)
TOLERANCE = 0.01


def _peak(crash, scenario: str, mode: str, step_ms: float):
    run = crash(scenario, *SHORT, f"headrest.mode={mode}", f"solver.step={step_ms:g} ms")
    assert run.result.complete, run.result.failure
    summary = run.result.summary
    return (
        summary["head_acceleration_resultant_peak"].value,
        summary["head_acceleration_resultant_peak_time"].value,
    )


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("scenario", SHIPPED)
def test_shipped_step_within_one_percent_of_half_step(crash, scenario, mode):
    step_ms = 1e3 * load_scenario(SCENARIOS / f"{scenario}.yaml")["solver.step"]
    peak, when = _peak(crash, scenario, mode, step_ms)
    half, half_when = _peak(crash, scenario, mode, step_ms / 2)
    # an interior maximum of the shortened run, not its end
    assert 0.05 < when < 0.25 and 0.05 < half_when < 0.25, (when, half_when)
    assert abs(peak - half) < TOLERANCE * abs(half), (scenario, mode, step_ms, peak, half)


@pytest.mark.parametrize("active", sorted(TWINS))
def test_active_twins_differ_from_their_passive_file_only_in_the_mode(active):
    a = load_scenario(SCENARIOS / f"{active}.yaml")
    p = load_scenario(SCENARIOS / f"{TWINS[active]}.yaml", ["headrest.mode=active"])
    differ = [k for k in a.parameters if str(a[k]) != str(p[k])]
    assert differ == [], differ
