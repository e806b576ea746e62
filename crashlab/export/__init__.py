"""Writing a run's results to disk.

:func:`write_results` builds the whole results folder -- ``results.xlsx``, ``results.csv``,
``scenario.resolved.yaml``, the PNG plots and, last, ``run.json`` -- in a hidden sibling folder
and swaps it in only when everything was written, so a failure never leaves a half-written
folder and never destroys the previous results. The single writers are exported as well;
each writes its one file atomically.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import TYPE_CHECKING

from crashlab.export import plots, tables
from crashlab.export.atomic import (
    atomic_directory,
    atomic_path,
    atomic_write_bytes,
    atomic_write_text,
)
from crashlab.export.plots import (
    PLOT_FILES,
    plot_head_acceleration,
    plot_head_torso_rotation,
    plot_kinematics,
    plot_sensor_trigger,
    plot_vehicle_velocities,
    write_plots,
)
from crashlab.export.tables import (
    CSV_FILE,
    RUN_FILE,
    SCENARIO_FILE,
    SHEET_NAMES,
    XLSX_FILE,
    decimate,
    run_info,
    write_csv,
    write_run_json,
    write_scenario_yaml,
    write_xlsx,
)

if TYPE_CHECKING:  # pragma: no cover
    from crashlab.result import RunResult

__all__ = [
    "CSV_FILE",
    "PLOT_FILES",
    "RUN_FILE",
    "SCENARIO_FILE",
    "SHEET_NAMES",
    "XLSX_FILE",
    "atomic_directory",
    "atomic_path",
    "atomic_write_bytes",
    "atomic_write_text",
    "decimate",
    "plot_head_acceleration",
    "plot_head_torso_rotation",
    "plot_kinematics",
    "plot_sensor_trigger",
    "plot_vehicle_velocities",
    "run_info",
    "write_csv",
    "write_plots",
    "write_results",
    "write_run_json",
    "write_scenario_yaml",
    "write_xlsx",
]


def write_results(
    result: RunResult, out_dir: str | os.PathLike[str], *, plots_enabled: bool | None = None
) -> dict[str, Path]:
    """Write every output of ``result`` into ``out_dir`` (created or replaced atomically).

    Args:
        result: the run (complete or partial after a solver failure).
        out_dir: results folder. An existing folder is replaced only if it is empty or holds a
            ``run.json`` (an earlier results folder); anything else raises ExportError.
        plots_enabled: write the PNGs; ``None`` follows the scenario's ``output.plots``
            (default True).

    Returns:
        File name -> final path (e.g. ``"results.xlsx" -> out_dir/results.xlsx``), in writing
        order, ``run.json`` last.

    Raises:
        ExportError: a file or the folder could not be written; the previous folder is intact.
    """
    final = Path(out_dir)
    if plots_enabled is None:
        plots_enabled = bool(tables.scenario_value(result.scenario, "output.plots", True))
    started = time.perf_counter()
    with atomic_directory(final) as tmp:
        # Module-attribute calls (not the names imported above) so a monkeypatched writer is
        # the one used -- the atomicity tests rely on that.
        written = [
            tables.write_scenario_yaml(result, tmp / SCENARIO_FILE),
            tables.write_csv(result, tmp / CSV_FILE),
            tables.write_xlsx(result, tmp / XLSX_FILE),
        ]
        if plots_enabled:
            written += plots.write_plots(result, tmp)
        # run.json last: it lists the other files and marks the folder as crashlab results.
        result.wall_times["export"] = time.perf_counter() - started
        written.append(tables.write_run_json(result, tmp / RUN_FILE, [p.name for p in written]))
    return {p.name: final / p.name for p in written}
