"""On-demand calibration searches behind the calibrated values in scenarios/base.yaml.

    python benchmarks/calibration.py headrest            # F_max x stroke grid (headrest.force)
    python benchmarks/calibration.py search --points 70  # Latin hypercube over open parameters

``headrest``: the Section 5 peak reduction, active vs passive, at 20, 31 and 40 km/h for
F_max 400-1200 N and stroke 40-80 mm (1 ms steps for speed); base.yaml takes the best mean.
``search``: a Latin-hypercube sample over the parameters the paper leaves open, each point run
on all eight shipped scenarios and scored against validation_data/paper_targets.yaml; prints
the targets met per point. Neither changes any file.
"""

from __future__ import annotations

import argparse
import itertools
import math
from pathlib import Path

from scipy.stats import qmc

from crashlab.pipeline import simulate
from crashlab.reproduction import evaluate, load_targets
from crashlab.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = REPO / "scenarios"
PEAK = "head_acceleration_resultant_peak"

# name, low, high, unit: log-uniform ranges of the open parameters
SEARCH = [
    ("interior.backset", 0.02, 0.15, "m"),
    ("occupant.chin_clearance", 0.03, 0.12, "m"),
    ("occupant.neck_angle", 1.0, 30.0, "deg"),
    ("contacts.upper_body_backrest.stiffness", 2e4, 3e5, "N/m"),
    ("headrest.force", 300.0, 1500.0, "N"),
    ("headrest.stroke", 0.03, 0.10, "m"),
]


def peak(name: str, overrides: list[str]) -> float:
    return simulate(load_scenario(SCENARIOS / f"{name}.yaml", overrides)).summary[PEAK].value


def headrest_grid(step: str) -> None:
    speeds = (20, 31, 40)
    passive = {v: peak(f"rear_{v}kmh_passive", [f"solver.step={step}"]) for v in speeds}
    print("passive peaks [m/s^2]:", {v: round(p, 1) for v, p in passive.items()})
    print("F_max [N]  stroke [mm]  reductions at 20/31/40 km/h [%]  mean [%]")
    for force, stroke in itertools.product((400, 600, 800, 1000, 1200), (40, 60, 80)):
        over = [f"headrest.force={force} N", f"headrest.stroke={stroke} mm", f"solver.step={step}"]
        reduction = [100 * (1 - peak(f"rear_{v}kmh_active", over) / passive[v]) for v in speeds]
        cells = " ".join(f"{r:6.1f}" for r in reduction)
        print(f"{force:9d}  {stroke:11d}  {cells}  {sum(reduction) / 3:8.1f}", flush=True)


def search(points: int, seed: int, step: str) -> None:
    targets = load_targets(REPO / "validation_data" / "paper_targets.yaml")
    names = sorted({t.scenario for t in targets} | {t.reference for t in targets if t.reference})
    sampler = qmc.LatinHypercube(d=len(SEARCH), seed=seed)
    for row in sampler.random(points):
        values = [lo * (hi / lo) ** u for (_, lo, hi, _), u in zip(SEARCH, row, strict=True)]
        over = [f"{n}={v:.6g} {unit}" for (n, _, _, unit), v in zip(SEARCH, values, strict=True)]
        over.append(f"solver.step={step}")
        results = {n: simulate(load_scenario(SCENARIOS / f"{n}.yaml", over)) for n in names}
        if not all(r.complete for r in results.values()):
            print("incomplete:", over, flush=True)
            continue
        outcomes = evaluate(targets, results)
        met = sum(o.met for o in outcomes)
        shown = ", ".join(f"{v:.4g}" for v in values)
        values_met = " ".join(
            f"{o.value:.3g}" if math.isfinite(o.value) else "nan" for o in outcomes
        )
        print(f"met {met:2d}/{len(outcomes)}  [{shown}]  {values_met}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    grid = sub.add_parser("headrest", help="F_max x stroke grid")
    grid.add_argument("--step", default="1 ms")
    lhs = sub.add_parser("search", help="Latin hypercube over the open parameters")
    lhs.add_argument("--points", type=int, default=70)
    lhs.add_argument("--seed", type=int, default=21)
    lhs.add_argument("--step", default="2 ms")
    args = parser.parse_args()
    if args.what == "headrest":
        headrest_grid(args.step)
    else:
        search(args.points, args.seed, args.step)


if __name__ == "__main__":
    main()
