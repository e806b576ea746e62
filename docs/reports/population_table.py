"""The headrest population study's answer table, from a finished study's study.xlsx.

    python docs/reports/population_table.py results/headrest_population/study.xlsx

Prints, per group (5F, 50M, 95M, the sampled adults), the range of the active headrest's
change against the passive one over the paired runs (its speeds and headrest heights) and in
how many pairs it lowers the load, as docs/reports/headrest_population.md gives it; then the
outline check's failures and the deepest pad overlap of each group. Change in % = (active -
passive) / passive, from the study's own ``reductions`` sheet (reduction = -change).
"""

from __future__ import annotations

import sys

import pandas as pd

ROWS = (
    ("upper_neck_tension_z_max", "upper-neck tension Fz"),
    ("upper_neck_moment_y_extension_max", "upper-neck extension moment"),
    ("nkm_max", "Nkm (own scaled intercepts)"),
    ("upper_neck_shear_x_max", "upper-neck shear Fx"),
    ("head_acceleration_resultant_peak", "head acceleration (resultant peak)"),
    ("nic_max", "NIC"),
    ("upper_neck_moment_y_flexion_max", "upper-neck flexion moment"),
)
GROUPS = (("5F", "5F"), ("50M", "50M"), ("95M", "95M"), ("custom", "8 sampled adults (31 km/h)"))


def _group(label: str) -> str:
    return label.split(",", 1)[0].removeprefix("size=")


def table(path: str) -> str:
    reductions = pd.read_excel(path, sheet_name="reductions")
    reductions["size"] = reductions["group"].map(_group)
    lines = [
        "| active vs passive | " + " | ".join(name for _, name in GROUPS) + " |",
        "|---" * (len(GROUPS) + 1) + "|",
    ]
    for output, name in ROWS:
        cells = []
        for size, _ in GROUPS:
            rows = reductions[(reductions["size"] == size) & (reductions["output"] == output)]
            change = -rows["reduction_percent"].dropna()
            if change.empty:
                cells.append("–")
                continue
            lower = int((change < 0.0).sum())
            cells.append(f"{change.min():+.0f} to {change.max():+.0f}% ({lower} of {len(change)})")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    runs = pd.read_excel(path, sheet_name="runs")
    lines.append("")
    status = runs["status"].value_counts().to_dict()
    lines.append(f"runs: {len(runs)}, status {status}")
    failures = runs[runs["outline_check_failures [-]"] > 0]
    lines.append(f"runs failing the outline check: {len(failures)}")
    for _, run in failures.iterrows():
        lines.append(
            f"  {run['occupant.size']} {run['headrest.mode']} "
            f"{run['collision.striker_speed [km/h]']:.0f} km/h, headrest "
            f"{run['interior.headrest_height [m]']:.2f} m: worst excess "
            f"{1e3 * run['outline_worst_excess [m]']:.1f} mm"
        )
    deepest = runs.loc[runs["outline_head_headrest_overlap [m]"].idxmax()]
    depth = 1e3 * deepest["outline_head_headrest_overlap [m]"]
    lines.append(
        f"deepest head-headrest overlap: {depth:.1f} mm "
        f"({deepest['occupant.size']} {deepest['headrest.mode']} "
        f"{deepest['collision.striker_speed [km/h]']:.0f} km/h, headrest "
        f"{deepest['interior.headrest_height [m]']:.2f} m)"
    )
    return "\n".join(lines)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    print(table(sys.argv[1]))
