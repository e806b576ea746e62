"""What the NBDL-calibrated neck does to the paper's crash runs: rear 33 km/h (Section 4.2) and
the Section 5 study (rear 20/31/40 km/h, passive and active headrest), each with the Table 5
neck (the scenarios' default) and with ``occupant.neck_model=nbdl_calibrated``.

    python studies/nbdl_neck/crash_effect.py [--out results/nbdl_neck]

Writes ``crash_effect.json`` and prints one line per scenario: peak resultant head
acceleration, NIC, Nkm, peak head-torso rotation, with each neck.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import crashlab

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ["rear_33kmh"] + [
    f"rear_{v}kmh_{mode}" for v in (20, 31, 40) for mode in ("passive", "active")
]
KEYS = ("head_acceleration_resultant_peak", "nic_max", "nkm_max", "head_torso_rotation_peak")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "results" / "nbdl_neck"))
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = {}
    for name in SCENARIOS:
        row = {}
        for neck in ("table5", "nbdl_calibrated"):
            sc = crashlab.load_scenario(
                ROOT / "scenarios" / f"{name}.yaml", [f"occupant.neck_model={neck}"]
            )
            result = crashlab.simulate(sc)
            if not result.complete:
                raise SystemExit(f"{name} ({neck}): {result.failure}")
            row[neck] = {k: result.summary[k].value for k in KEYS}
        rows[name] = row
        a, b = row["table5"], row["nbdl_calibrated"]
        print(
            f"{name}: "
            + ", ".join(
                f"{k} {a[k]:.4g} -> {b[k]:.4g} ({100 * (b[k] / a[k] - 1):+.0f}%)" for k in KEYS
            ),
            flush=True,
        )
    (out / "crash_effect.json").write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
