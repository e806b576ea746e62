"""Calibrate the neck joints on the NBDL 15 g volunteers (occupant.neck_model: nbdl_calibrated).

    python studies/nbdl_neck/calibrate.py [--out results/nbdl_neck]

Procedure (README, "Validation on the NBDL volunteers"):

1. Every combination of the grid below is run for each of the seven subjects
   (scenarios/nbdl_15g_frontal.yaml, t1.subject=<id>, solver step 0.5 ms: the ratings equal
   the 0.1 ms run's to 1e-4, measured on subject 1635). Per joint, uniform over the five neck
   joints: stiffness k, damping d, and a stiffening end k_end (|angle| - angle_end)^2.
2. Each simulated channel is filtered at CFC 180 (as validate filters it) and sampled at the
   tests' 2 kHz times (validate's 10 kHz grid gives the same ranking and costs 5 times more).
3. Score of a combination on a set of subjects: the mean of the ISO/TS 18571 overall ratings
   of the subjects' mean simulated curve against their corridor mean, on head x acceleration
   and head rotation (the issue's goal channels).
4. Best of the grid on all seven, then refined by Nelder-Mead (scipy) from it.
5. Over-fitting check, leave-one-out: for each subject the best grid combination on the other
   six is picked; its rating against the left-out subject's own curves is compared with the
   rating the all-seven calibration gives that subject (and with the Table 5 neck's).

Writes ``calibration.json`` (grid scores, best, refined, leave-one-out) into ``--out``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

import crashlab
from crashlab.measured import load_test
from crashlab.metrics.cfc import cfc_filter
from crashlab.metrics.iso18571 import rate as iso_rate
from crashlab.pipeline import simulate

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "nbdl_15g_frontal.yaml"
DATA = ROOT / "validation_data" / "nbdl_15g"
SUBJECTS = ("1635", "1636", "1637", "1638", "1639", "1641", "1644")
CHANNELS = ("head_acceleration_sled_x", "head_rotation_deg")
SIM_RATE = 10_000.0  # [Hz] output rate of the runs, filtered there at CFC 180
CFC = 180
# grid, per joint: stiffness [N*m/deg], damping [N*m*s/deg], (end stiffness [N*m/deg^2],
# end angle [deg])
STIFFNESS = (1.5, 3.0, 5.0, 8.0, 12.0, 18.0)
DAMPING = (0.02, 0.1, 0.3, 0.6, 1.0)
ENDS = ((0.0, 0.0), (0.01, 15.0), (0.05, 15.0))


def overrides(k: float, d: float, k_end: float, angle_end: float) -> list[str]:
    return [
        "solver.step=0.5 ms",
        f"output.sample_rate={SIM_RATE:g} Hz",
        "occupant.neck_model=table5",
        f"occupant.neck_stiffness={k:.6g} N*m/deg",
        f"occupant.neck_damping={d:.6g} N*m*s/deg",
        f"occupant.neck_end_stiffness={k_end:.6g} N*m/deg^2",
        f"occupant.neck_end_angle={angle_end:.6g} deg",
    ]


def load_tests() -> tuple[np.ndarray, np.ndarray]:
    """(test time [s], curves [subject, channel, sample]) in crashlab's SI and signs."""
    tests = [load_test(DATA / f"subject_{s}") for s in SUBJECTS]
    time_ = tests[0].channels[CHANNELS[0]].time
    curves = np.array([[t.channels[c].values for c in CHANNELS] for t in tests])
    return time_, curves


def simulate_subjects(params: tuple[float, ...], test_time: np.ndarray) -> np.ndarray:
    """Simulated curves [subject, channel, sample] at the test times."""
    out = []
    for s in SUBJECTS:
        sc = crashlab.load_scenario(SCENARIO, [*overrides(*params), f"t1.subject={s}"])
        result = simulate(sc)
        if not result.complete:
            raise RuntimeError(f"{params} subject {s}: {result.failure}")
        th = result.time_histories
        t = th["time"].to_numpy()
        row = []
        for c in CHANNELS:
            filtered = cfc_filter(th[c].to_numpy(), SIM_RATE, CFC)
            row.append(np.interp(test_time, t, filtered))
        out.append(row)
    return np.array(out)


def rating(time_: np.ndarray, reference: np.ndarray, candidate: np.ndarray) -> float:
    return float(iso_rate(time_, reference, candidate).overall)


def score(time_: np.ndarray, tests: np.ndarray, sims: np.ndarray, members) -> list[float]:
    """Per channel: rating of the members' mean simulation against their corridor mean."""
    idx = list(members)
    return [
        rating(time_, tests[idx, c].mean(axis=0), sims[idx, c].mean(axis=0))
        for c in range(len(CHANNELS))
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "results" / "nbdl_neck"))
    parser.add_argument("--maxiter", type=int, default=60, help="Nelder-Mead iterations")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    test_time, tests = load_tests()
    everyone = range(len(SUBJECTS))

    grid = [(k, d, ke, ae) for k, d, (ke, ae) in itertools.product(STIFFNESS, DAMPING, ENDS)]
    sims = {}
    rows = []
    for n, params in enumerate(grid):
        sims[params] = simulate_subjects(params, test_time)
        s = score(test_time, tests, sims[params], everyone)
        rows.append({"params": params, "score": float(np.mean(s)), "channels": s})
        print(f"{n + 1}/{len(grid)} {params}: {np.round(s, 3)}", flush=True)
    best = max(rows, key=lambda r: r["score"])

    # refine on all seven: log-parameters, Nelder-Mead from the best grid point
    def loss(x: np.ndarray) -> float:
        k, d, ke = np.exp(x[:3])
        ae = float(np.clip(x[3], 0.0, 60.0))
        try:
            sim = simulate_subjects((k, d, ke, ae), test_time)
        except RuntimeError:
            return 1.0
        return -float(np.mean(score(test_time, tests, sim, everyone)))

    k0, d0, ke0, ae0 = best["params"]
    x0 = np.array([np.log(k0), np.log(d0), np.log(max(ke0, 1e-3)), ae0 if ke0 else 15.0])
    opt = minimize(loss, x0, method="Nelder-Mead", options={"maxiter": args.maxiter})
    k, d, ke = (float(v) for v in np.exp(opt.x[:3]))
    refined = (k, d, ke, float(np.clip(opt.x[3], 0.0, 60.0)))
    refined_sims = simulate_subjects(refined, test_time)
    refined_score = score(test_time, tests, refined_sims, everyone)

    # leave-one-out over the grid
    table5 = (1.5, 0.02, 0.0, 0.0)
    table5_sims = sims.get(table5)
    if table5_sims is None:
        table5_sims = simulate_subjects(table5, test_time)
    loo = []
    for j, subject in enumerate(SUBJECTS):
        others = [i for i in everyone if i != j]
        scored = [(np.mean(score(test_time, tests, sims[p], others)), p) for p in grid]
        in_sample, pick = max(scored)
        own = [rating(test_time, tests[j, c], sims[pick][j, c]) for c in range(len(CHANNELS))]
        full = [rating(test_time, tests[j, c], refined_sims[j, c]) for c in range(len(CHANNELS))]
        paper = [rating(test_time, tests[j, c], table5_sims[j, c]) for c in range(len(CHANNELS))]
        loo.append(
            {
                "left_out": subject,
                "picked": pick,
                "in_sample_score": float(in_sample),
                "left_out_rating": own,
                "all_seven_calibration_rating": full,
                "table5_rating": paper,
            }
        )
        print(f"leave out {subject}: pick {pick}, in-sample {in_sample:.3f}, left-out {own}")

    result = {
        "channels": CHANNELS,
        "grid": rows,
        "best_grid": best,
        "refined": {"params": refined, "channels": refined_score, "nelder_mead": opt.message},
        "leave_one_out": loo,
        "units": "stiffness N*m/deg, damping N*m*s/deg, end stiffness N*m/deg^2, end angle deg",
        "wall_time_s": time.perf_counter() - started,
    }
    text = json.dumps(result, indent=2, default=float) + "\n"
    (out / "calibration.json").write_text(text)
    print(json.dumps({k: result[k] for k in ("best_grid", "refined")}, indent=2, default=float))


if __name__ == "__main__":
    main()
