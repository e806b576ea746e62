"""PNG plots of the export package, on a synthetic RunResult (analytic signals)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
from fake_settings import settings_of
from matplotlib.patches import Circle

from crashlab.export import PLOT_FILES, RUN_FILE, plots, write_plots, write_results
from crashlab.model.topology import Drawing, Site
from crashlab.result import STICK_FIGURE_GROUPS, RunResult, SummaryValue

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
RATE = 10_000.0  # [Hz]


class FakeScenario:
    """The members of Scenario the plots use."""

    name = "fake_frontal"
    file = None
    collision_type = "frontal"

    def __init__(self, **values: Any) -> None:
        self._values: dict[str, Any] = {
            "headrest.threshold": 30.0,  # [m/s^2], a magnitude
            "headrest.mode": "active",
            "output.sample_rate": RATE,
            "output.spreadsheet_sample_rate": 2000.0,
            "output.kinematics_times": [0.0, 0.05, 0.1, 0.2],
            "output.plots": True,
            "output.animation": False,
            "output.report": False,
            "occupant.head_radius": 0.1,
        }
        self._values.update(values)

    def __getitem__(self, path: str) -> Any:
        return self._values[path]

    def to_yaml(self) -> str:
        return "name: fake_frontal\n"

    def hash(self) -> str:
        return "feed"

    def parameter_table(self) -> pd.DataFrame:
        return pd.DataFrame(columns=["path", "value", "unit", "given", "source"])


def make_result(
    duration: float = 0.25, trigger: float | None = 0.01, drop: tuple[str, ...] = (), **sc: Any
) -> RunResult:
    """Frontal pulse: vehicle 1 decelerates with a 100 ms half-sine of 150 m/s^2 peak; the
    columns ``drop`` left out."""
    t = np.arange(int(round(duration * RATE)) + 1) / RATE
    on = t < 0.1
    a1 = np.where(on, -150.0 * np.sin(np.pi * t / 0.1), 0.0)
    v1 = 15.0 + np.where(on, -15.0 / np.pi * (1 - np.cos(np.pi * t / 0.1)), -30.0 / np.pi)
    cols: dict[str, np.ndarray] = {
        "time": t,
        "vehicle_1_velocity_x": v1,
        "vehicle_2_velocity_x": -v1 * 0.5,
        "sensor_acceleration_x": a1 + 8 * np.sin(2 * np.pi * 400 * t),
        "sensor_acceleration_x_filtered": a1,
        "head_acceleration_x": -1.4 * a1,
        "head_acceleration_z": 0.2 * a1,
        "head_acceleration_resultant": np.hypot(1.4 * a1, 0.2 * a1),
        "head_torso_rotation_deg": 20 * np.sin(np.pi * np.clip(t / 0.2, 0, 1)),
    }
    lean = 0.4 * np.sin(np.pi * np.clip(t / 0.2, 0, 1))  # forward flexion [rad]
    points = [p for pts in STICK_FIGURE_GROUPS.values() for p in pts]
    for k, p in enumerate(points):
        x0, z0 = -0.3 + 0.02 * k, 0.05 * k
        cols[f"{p}_x"] = x0 + z0 * np.sin(lean)
        cols[f"{p}_z"] = z0 * np.cos(lean)
    cols = {c: v for c, v in cols.items() if c not in drop}
    scenario = FakeScenario(**sc)
    # a bare result's drawing: the head's contact circle, no seat to draw (a stick figure)
    head = Site("occupant", "head", np.zeros(2), scenario["occupant.head_radius"])
    return RunResult(
        scenario=scenario,
        time_histories=pd.DataFrame(cols),
        units={c: "m" for c in cols} | {"time": "s"},
        summary={"HIC15": SummaryValue(100.0, "-", "head injury criterion")},
        events={"trigger_time": trigger},
        drawing=Drawing({}, {"head": head}),
        settings=settings_of(scenario._values),
    )


def assert_valid_png(path: Path, width: int | None = None, height: int | None = None) -> None:
    data = path.read_bytes()
    assert len(data) > 1000 and data[:8] == PNG_SIGNATURE
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    if width is not None:
        assert img.shape[1] == width
    if height is not None:
        assert img.shape[0] == height
    assert np.ptp(img[..., :3]) > 0.5  # something is drawn, not a blank canvas


def test_write_plots_files(tmp_path: Path) -> None:
    paths = write_plots(make_result(), tmp_path)
    assert [p.name for p in paths] == list(PLOT_FILES)
    for p in paths:
        assert_valid_png(p)
    assert_valid_png(tmp_path / "head_acceleration.png", width=960, height=540)  # 150 dpi
    assert sorted(x.name for x in tmp_path.iterdir()) == sorted(PLOT_FILES)  # no temp files


def test_no_pyplot_figures_leak(tmp_path: Path) -> None:
    import matplotlib.pyplot as plt

    before = plt.get_fignums()
    write_plots(make_result(), tmp_path)
    assert plt.get_fignums() == before


def test_vehicle_velocities_in_kmh_with_legend() -> None:
    result = make_result()
    ax = plots.vehicle_velocities_figure(result).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["vehicle 1 (struck)", "vehicle 2 (striker)"]
    v1 = ax.get_lines()[0].get_ydata()
    assert v1[0] == pytest.approx(15.0 * 3.6)  # m/s -> km/h
    assert ax.get_lines()[0].get_xdata()[-1] == pytest.approx(250.0)  # time in ms


def test_sensor_trigger_line_and_threshold() -> None:
    ax = plots.sensor_trigger_figure(make_result(trigger=0.01)).axes[0]
    assert "triggered at 10.0 ms" in ax.get_title()
    xs = [ln.get_xdata() for ln in ax.get_lines()]
    ys = [ln.get_ydata() for ln in ax.get_lines()]
    assert any(np.allclose(x, 10.0) for x in xs)  # vertical trigger line at 10 ms
    # Frontal pulse is negative, so the 30 m/s^2 threshold is drawn at -30.
    assert any(np.allclose(y, -30.0) for y in ys)
    assert any("trigger 10.0 ms" in t.get_text() for t in ax.texts)


def test_sensor_not_triggered_title() -> None:
    ax = plots.sensor_trigger_figure(make_result(trigger=None)).axes[0]
    assert "not triggered" in ax.get_title()
    ax = plots.sensor_trigger_figure(
        make_result(trigger=None, **{"headrest.mode": "passive"})
    ).axes[0]
    assert "not triggered (passive headrest)" in ax.get_title()


def test_kinematics_panels() -> None:
    # 0.3 s is past the end of a 0.25 s record (a failed run): that panel is dropped.
    result = make_result(**{"output.kinematics_times": [0.0, 0.05, 0.10003, 0.2, 0.3]})
    fig = plots.kinematics_figure(result)
    axes = fig.axes
    assert [ax.get_title() for ax in axes] == ["0 ms", "50 ms", "100 ms", "200 ms"]
    for ax in axes:
        circles = [p for p in ax.patches if isinstance(p, Circle)]
        assert len(circles) == 1 and circles[0].get_radius() == pytest.approx(0.1)
        assert ax.get_aspect() == 1.0
        assert ax.get_xlim() == axes[0].get_xlim()  # same scale in every panel
    # Head circle at head_cg of the nearest sample (t = 0.1 s for 0.10003 s, between samples).
    th = result.time_histories
    centre = [p for p in axes[2].patches if isinstance(p, Circle)][0].center
    assert centre == pytest.approx((th["head_cg_x"].iat[1000], th["head_cg_z"].iat[1000]))


def test_default_head_radius() -> None:
    result = make_result()
    result.drawing = None  # no model: the stick figure's head is a 50th-percentile male's
    ax = plots.kinematics_figure(result).axes[0]
    assert [p for p in ax.patches if isinstance(p, Circle)][0].get_radius() == 0.095


def test_missing_columns_still_write(tmp_path: Path) -> None:
    """Only time: every plot is written with a 'no data' note instead of failing."""
    result = make_result()
    result.time_histories = result.time_histories[["time", "head_acceleration_x"]]
    paths = write_plots(result, tmp_path)
    for p in paths:
        assert_valid_png(p)
    ax = plots.vehicle_velocities_figure(result).axes[0]
    assert any("no data" in t.get_text() for t in ax.texts)
    assert any("no data" in t.get_text() for t in plots.kinematics_figure(result).axes[0].texts)


def test_plot_failure_keeps_previous_results(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "results"
    write_results(make_result(), out)
    before = {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert RUN_FILE in before and "kinematics.png" in before

    def broken(result: RunResult, path: Path) -> Path:
        Path(path).write_bytes(b"\x89PNG half")  # a half-written file inside the temp folder
        raise MemoryError("renderer died")

    monkeypatch.setattr(plots, "plot_kinematics", broken)
    with pytest.raises(MemoryError):
        write_results(make_result(trigger=None), out)
    assert {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


def test_resolution_and_vector_copies_on_request(tmp_path: Path) -> None:
    result = make_result(**{"output.plot_dpi": 300.0, "output.vector_plots": "svg"})
    write_plots(result, tmp_path)
    assert_valid_png(tmp_path / "head_acceleration.png", width=1920, height=1080)
    svg = (tmp_path / "head_acceleration.svg").read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    # text stays text (svg.fonttype none): the axis label can be found and edited
    assert "head acceleration [m/s²]" in svg
    pdf = make_result(**{"output.vector_plots": "pdf"})
    write_plots(pdf, tmp_path / "pdf")
    assert (tmp_path / "pdf" / "kinematics.pdf").read_bytes()[:5] == b"%PDF-"


def test_axis_labels_carry_unit_symbols() -> None:
    result = make_result()
    for figure in (plots.head_acceleration_figure, plots.sensor_trigger_figure):
        ax = figure(result).axes[0]
        assert ax.get_xlabel() == "time [ms]"
        assert "[m/s²]" in ax.get_ylabel() and "^" not in ax.get_ylabel()
    assert plots.head_torso_rotation_figure(result).axes[0].get_ylabel().endswith("[°]")


def test_sensor_without_filter_is_one_line() -> None:
    # no filter (cutoff 0): the "filtered" column is the raw signal sampled by the trigger; a
    # second line would hide the first under the label "filtered"
    result = make_result(**{"headrest.sensor_filter_cutoff": 0.0})
    ax = plots.sensor_trigger_figure(result).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[0] == "sensor" and not any("filtered" in lb for lb in labels)
    result = make_result(**{"headrest.sensor_filter_cutoff": 100.0})
    ax = plots.sensor_trigger_figure(result).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:2] == ["sensor, raw", "sensor, filtered"]


def test_unit_symbols_and_cells() -> None:
    from crashlab.export.page import _cell, label_text, unit_symbol

    assert unit_symbol("m/s^2") == "m/s²"
    assert unit_symbol("m^2/s^2") == "m²/s²"
    assert unit_symbol("N*m") == "N·m"
    assert label_text("nic_max") == "NIC max"
    # the peak of an all-zero signal negated (a compression of 0 N) is -0.0: shown as 0
    assert _cell(-0.0) == "0" and _cell(-1.5) == "-1.5"


@pytest.mark.parametrize(
    "result",
    [
        make_result(),
        make_result(trigger=None),  # not triggered: no trigger line and label
        # the velocities missing: a "no data" plot between two drawn ones
        make_result(drop=("vehicle_1_velocity_x", "vehicle_2_velocity_x")),
    ],
    ids=["triggered", "not-triggered", "no-velocities"],
)
def test_written_plots_are_the_figure_functions_own(tmp_path: Path, result: RunResult) -> None:
    """Each PNG write_plots writes is pixel for pixel its figure function's, drawn alone
    (write_plots once drew them on one shared, emptied axes: that must not come back
    unnoticed)."""
    import dataclasses
    import io

    from crashlab.export.tables import decimate

    paths = write_plots(result, tmp_path)
    thinned, _ = decimate(result.time_histories, plots.PLOT_SAMPLE_RATE)  # as write_plots does
    thinned = dataclasses.replace(result, time_histories=thinned)
    makers = (plots.head_acceleration_figure, plots.vehicle_velocities_figure,
              plots.sensor_trigger_figure, plots.head_torso_rotation_figure)  # fmt: skip
    for path, make in zip(paths, makers, strict=False):
        fresh = io.BytesIO()
        make(thinned).savefig(fresh, format="png", dpi=plots.DPI)
        fresh.seek(0)
        assert np.array_equal(mpimg.imread(path), mpimg.imread(fresh, format="png")), path.name
