"""Calibration of the reproduction set's open values (scenarios/paper/base.yaml).

The paper gives neither the head-headrest pad's curve that its Figs. 14 and 19-21 imply nor
the actuator force F_max. This script identifies them against the paper's numbers in
validation_data/paper_targets.yaml, in two documented stages, with scipy's bounded optimisers:

1. the foam pad (head-headrest, law: foam): the forces at the knee (8 mm) and at the end of the
   plateau (40 mm) of a 50 mm pad, against the four passive rear peaks (Section 4.2: 33 km/h;
   Section 5: 20, 31, 40 km/h). Nelder-Mead on the largest deviation in units of each
   target's tolerance (a minimax: below 1 means every peak within its band). A least-squares
   fit would not do: the paper's 240 m/s^2 at 31 km/h and 200 at 33 km/h contradict each
   other, and the squared error settles with 33 km/h just outside its band.
2. the head_force actuator's F_max, against the three active peaks and the three reductions
   of Section 5 (each deviation in units of its tolerance, the reductions' tolerance taken
   as the issue's 10 percentage points), with the stage-1 pad: the same minimax, by a bounded
   scalar search over 300-800 N.

Runs are shortened to the impact phase (0.30 s: every passive and active peak lies before
0.2 s) at 0.5 ms steps; the shipped scenarios keep their own duration and step (their peaks
are within 1% of these, tests/integration/test_paper_set.py checks convergence). Run from the
repository root (about 5 minutes on one core):

    python scenarios/paper/calibrate.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from crashlab.pipeline import simulate
from crashlab.reproduction import load_targets
from crashlab.scenario import load_scenario

HERE = Path(__file__).resolve().parent
SHORT = ("collision.duration=0.30 s", "solver.step=0.5 ms", "output.plots=false")
KNEE, PLATEAU, BOTTOM = 0.008, 0.040, 0.050  # m: the pad's curve points (50 mm pad)
BOTTOM_FORCE = 3000.0  # N at 50 mm: bottoming (the last slope continues beyond)
TARGETS = {
    t.id: t for t in load_targets(HERE.parents[1] / "validation_data" / "paper_targets.yaml")
}
PASSIVE = {
    "rear_33kmh": "rear_head_peak",
    "rear_20kmh_passive": "s5_20_passive_peak",
    "rear_31kmh_passive": "s5_31_passive_peak",
    "rear_40kmh_passive": "s5_40_passive_peak",
}
ACTIVE = {
    "rear_20kmh_active": ("s5_20_active_peak", "s5_20_reduction", "rear_20kmh_passive"),
    "rear_31kmh_active": ("s5_31_active_peak", "s5_31_reduction", "rear_31kmh_passive"),
    "rear_40kmh_active": ("s5_40_active_peak", "s5_40_reduction", "rear_40kmh_passive"),
}


def foam_overrides(knee: float, plateau: float) -> list[str]:
    """--set overrides for a pad with ``knee`` [N] at 8 mm and ``plateau`` [N] at 40 mm."""
    return [
        "contacts.head_headrest.foam_deflection="
        f"[0 mm, {1e3 * KNEE:g} mm, {1e3 * PLATEAU:g} mm, {1e3 * BOTTOM:g} mm]",
        f"contacts.head_headrest.foam_force=[0 N, {knee:.1f} N, {plateau:.1f} N, "
        f"{BOTTOM_FORCE:g} N]",
    ]


def peak(name: str, overrides: list[str]) -> float:
    """Head resultant peak [m/s^2] of scenarios/paper/<name>.yaml with the overrides."""
    scenario = load_scenario(HERE / f"{name}.yaml", [*SHORT, *overrides])
    return simulate(scenario).summary["head_acceleration_resultant_peak"].value


def passive_peaks(knee: float, plateau: float) -> dict[str, float]:
    return {name: peak(name, foam_overrides(knee, plateau)) for name in PASSIVE}


def band(value: float, target_id: str, tolerance: float | None = None) -> float:
    """|deviation| in units of the target's tolerance half-width (below 1: within it)."""
    target = TARGETS[target_id]
    lo, hi = target.bounds()
    half = tolerance if tolerance is not None else 0.5 * (hi - lo)
    return abs(value - target.value) / half


def passive_error(x: np.ndarray) -> float:
    knee, plateau = float(x[0]), float(x[1])
    if not 50.0 <= knee <= plateau <= 0.9 * BOTTOM_FORCE:  # a pad that stiffens, below bottoming
        return 1e3
    peaks = passive_peaks(knee, plateau)
    value = max(band(peaks[n], t) for n, t in PASSIVE.items())
    shown = ", ".join(f"{peaks[n]:.0f}" for n in PASSIVE)
    print(f"  knee {knee:6.1f} N, plateau {plateau:6.1f} N: {shown}  worst {value:.3f}", flush=True)
    return value


def active_error(force: float, foam: list[str], passive: dict[str, float]) -> float:
    worst, shown = 0.0, []
    for name, (peak_id, reduction_id, reference) in ACTIVE.items():
        value = peak(name, [*foam, f"headrest.force={force:.1f} N"])
        reduction = 100.0 * (1.0 - value / passive[reference])
        worst = max(worst, band(value, peak_id), band(reduction, reduction_id, 10.0))
        shown.append(f"{value:.0f} ({reduction:.0f}%)")
    print(f"  F_max {force:6.1f} N: " + ", ".join(shown) + f"  worst {worst:.3f}", flush=True)
    return worst


def main() -> int:
    start = time.perf_counter()
    print("stage 1: the pad's curve against the passive peaks (Nelder-Mead)")
    first = minimize(
        passive_error,
        x0=np.array([350.0, 600.0]),
        method="Nelder-Mead",
        options={
            "xatol": 5.0,
            "fatol": 1e-3,
            "maxfev": 14,
            "initial_simplex": [[350.0, 600.0], [320.0, 600.0], [350.0, 660.0]],
        },
    )
    knee, plateau = (float(v) for v in first.x)
    foam = foam_overrides(knee, plateau)
    passive = {
        n: peak(n, foam) for n in ("rear_20kmh_passive", "rear_31kmh_passive", "rear_40kmh_passive")
    }
    print("stage 2: F_max against the active peaks and reductions (bounded scalar search)")
    second = minimize_scalar(
        active_error,
        bounds=(300.0, 800.0),
        args=(foam, passive),
        method="bounded",
        options={"xatol": 5.0, "maxiter": 10},
    )
    print(
        f"\nknee {knee:.0f} N at 8 mm, plateau {plateau:.0f} N at 40 mm, "
        f"F_max {second.x:.0f} N ({time.perf_counter() - start:.0f} s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
