"""Issue 24: a speed change must leave the solve's numbers as they were, bit for bit.

Solves a set of runs (the shipped scenarios, some with the ``validated`` neck) with this
checkout's crashlab and with another package (``--before DIR``, e.g. ``git archive <commit>
crashlab | tar -x -C DIR``), each side in a fresh interpreter whose working folder holds no
crashlab (``python -m`` or ``-c`` would put the working folder first on the path), and
compares every raw sensor array, the controller's history and the settled coordinates by
their bytes. The golden test (``tests/integration/test_golden.py``) allows 1e-9; this allows
nothing. Prints each run's settle+solve CPU on both sides, every array that differs with its
largest difference relative to its column's scale, and exits 1 if any does.

    python benchmarks/check_bit_identical.py --before DIR [--after DIR] [--scenarios DIR]
        [case ...]
    python benchmarks/check_bit_identical.py --before DIR --study studies/headrest_design.yaml
        [--runs 12]

``--study FILE``: instead of the cases, the study's first ``--runs`` points, solved one after
the other in one interpreter per side, as a sweep's worker solves them (so that what a process
keeps from one run for the next, such as the compiled force code, is in play), each compared
as above.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
VALIDATED = ["occupant.neck_model=validated"]
CASES: dict[str, tuple[str, list[str]]] = {
    "rear33": ("rear_33kmh.yaml", []),
    "rear33_validated": ("rear_33kmh.yaml", VALIDATED),
    "rear33_table5": ("rear_33kmh.yaml", ["occupant.neck_model=table5"]),
    "rear33_segment_tables": ("rear_33kmh.yaml", ["occupant.neck_model=segment_tables"]),
    "rear31_active": ("rear_31kmh_active.yaml", []),
    "rear31_active_validated": ("rear_31kmh_active.yaml", VALIDATED),
    "rear20_active_validated": ("rear_20kmh_active.yaml", VALIDATED),
    "rear40_passive_validated": ("rear_40kmh_passive.yaml", VALIDATED),
    "frontal35": ("frontal_35kmh.yaml", []),
    "frontal35_validated": ("frontal_35kmh.yaml", VALIDATED),
    "sled_high": ("sled_euroncap_high_24kmh.yaml", []),
    "sled_high_validated": ("sled_euroncap_high_24kmh.yaml", VALIDATED),
    "sled_medium": ("sled_euroncap_medium_16kmh.yaml", []),
    "nbdl15g": ("nbdl_15g_frontal.yaml", []),
    "stemper": ("stemper_2004_rear_2.6ms.yaml", []),
}

# both dumps: one solve, its CPU time on stdout and every raw array into an .npz
SOLVE_AND_SAVE = """
import sys, time
import numpy as np
import crashlab.solve as s
from crashlab.model.build import build_model


def solve_and_save(scenario, path):
    model = build_model(scenario)
    start = time.process_time()
    raw = s.solve(model)
    print(f"{time.process_time() - start:.3f}")
    arrays = {f"sensor/{k}": v for k, v in raw.sensors.items()}
    arrays["controller"] = raw.controller_history
    arrays.update({f"settled/{k}": v for k, v in raw.settled_coordinates.items()})
    np.savez(path, **arrays)
"""

DUMP = SOLVE_AND_SAVE + """
from crashlab.scenario import load_scenario
out, scenario, overrides = sys.argv[1], sys.argv[2], sys.argv[3:]
solve_and_save(load_scenario(scenario, overrides), out)
"""


DUMP_STUDY = SOLVE_AND_SAVE + """
from crashlab.study.carry import apply_overrides, base_scenario
from crashlab.study.design import design_points
from crashlab.study.spec import load_study
out, path, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
study = load_study(path)
base = str(study.base.resolve())
for run, point in enumerate(design_points(study)[:runs]):
    scenario = apply_overrides(base_scenario(base, study.fixed), point.overrides)
    solve_and_save(scenario, f"{out}-{run}.npz")
"""


def dump_study(
    source: Path, study: Path, runs: int, folder: Path
) -> tuple[list[Path], list[float]]:
    """The study's first ``runs`` points solved one after the other by the crashlab in
    ``source``, in one interpreter: their arrays' files and settle+solve CPU."""
    out = folder / f"study-{abs(hash(source))}"
    env = dict(os.environ, PYTHONPATH=str(source))
    done = subprocess.run(
        [sys.executable, "-c", DUMP_STUDY, str(out), str(study), str(runs)],
        capture_output=True, text=True, env=env, cwd=folder, check=True,
    )  # fmt: skip
    cpus = [float(x) for x in done.stdout.split()]
    return [Path(f"{out}-{k}.npz") for k in range(len(cpus))], cpus


def dump(source: Path, case: str, folder: Path, scenarios: Path) -> tuple[Path, float]:
    """The case's arrays solved by the crashlab in ``source`` (a folder holding it)."""
    scenario, overrides = CASES[case]
    out = folder / f"{case}-{abs(hash(source))}.npz"
    env = dict(os.environ, PYTHONPATH=str(source))
    done = subprocess.run(
        [sys.executable, "-c", DUMP, str(out), str(scenarios / scenario), *overrides],
        capture_output=True, text=True, env=env, cwd=folder, check=True,
    )  # fmt: skip
    return out, float(done.stdout.split()[-1])


def differences(before: Path, after: Path) -> list[str]:
    """One line per array whose bytes differ (or which one side lacks)."""
    a, b = np.load(before), np.load(after)
    lines = [f"  only one side: {k}" for k in sorted(set(a.files) ^ set(b.files))]
    for k in sorted(set(a.files) & set(b.files)):
        x, y = a[k], b[k]
        if x.shape == y.shape and x.dtype == y.dtype and x.tobytes() == y.tobytes():
            continue
        if x.shape != y.shape:
            lines.append(f"  {k}: shape {x.shape} -> {y.shape}")
            continue
        with np.errstate(all="ignore"):
            scale = np.nanmax(np.abs(x), axis=0)
            rel = np.nanmax(np.abs(x - y) / np.where(scale > 0, scale, 1.0))
        lines.append(f"  {k}: max difference {rel:.3g} of its column's scale")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", type=Path, required=True, help="folder holding crashlab")
    parser.add_argument("--after", type=Path, default=ROOT, help="default: this checkout")
    parser.add_argument("--scenarios", type=Path, default=ROOT / "scenarios")
    parser.add_argument("cases", nargs="*", help=f"default: all of {', '.join(CASES)}")
    parser.add_argument("--study", type=Path, default=None, help="a study file, see above")
    parser.add_argument("--runs", type=int, default=12, help="its first points (1-200)")
    args = parser.parse_args()
    if args.study is not None:
        if not 1 <= args.runs <= 200:
            parser.error("--runs must be from 1 to 200")
        return compare_study(args.before.resolve(), args.after.resolve(), args.study, args.runs)
    unknown = set(args.cases) - set(CASES)
    if unknown:
        parser.error(f"unknown cases {sorted(unknown)}")
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for case in args.cases or CASES:
            old, cpu_old = dump(args.before.resolve(), case, folder, args.scenarios.resolve())
            new, cpu_new = dump(args.after.resolve(), case, folder, args.scenarios.resolve())
            lines = differences(old, new)
            bad += bool(lines)
            state = "DIFFERENT" if lines else "bit-identical"
            print(f"{case:26s} {state:13s} settle+solve CPU {cpu_old:.3f} -> {cpu_new:.3f} s")
            print("\n".join(lines), end="\n" if lines else "")
    print(f"{bad} run(s) differ; load {os.getloadavg()[0]:.2f}")
    return 1 if bad else 0


def compare_study(before: Path, after: Path, study: Path, runs: int) -> int:
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        old, cpu_old = dump_study(before, study.resolve(), runs, folder)
        new, cpu_new = dump_study(after, study.resolve(), runs, folder)
        for k, (a, b) in enumerate(zip(old, new, strict=True)):
            lines = differences(a, b)
            bad += bool(lines)
            state = "DIFFERENT" if lines else "bit-identical"
            print(f"{study.stem} run {k:3d}   {state:13s} settle+solve CPU "
                  f"{cpu_old[k]:.3f} -> {cpu_new[k]:.3f} s")  # fmt: skip
            print("\n".join(lines), end="\n" if lines else "")
    print(f"{bad} of {len(old)} run(s) differ; load {os.getloadavg()[0]:.2f}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
