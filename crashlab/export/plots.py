"""Figures of a run (matplotlib, Agg, no pyplot): PNG, and SVG or PDF on request.

Figures are made with :class:`matplotlib.figure.Figure` and an Agg canvas directly, so nothing
touches pyplot's global figure registry (no leaks in long sessions, no GUI backend, and it is
faster). Each ``*_figure`` function builds the Figure from a RunResult (for reports); each
``plot_*`` function writes it as a PNG to a target path and returns the path. A plot is always
written: a missing signal is left out, and a plot with no signal at all says "no data".
Time axes are in milliseconds, the usual unit of crash pulses. PNGs are drawn at
``output.plot_dpi`` (default 150); ``output.vector_plots: svg`` (or ``pdf``) writes a vector copy
of each figure next to its PNG, for papers.
"""

from __future__ import annotations

import dataclasses
import io
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from crashlab.export.animation import TITLE_Y
from crashlab.export.page import sensor_filtered
from crashlab.export.tables import decimate
from crashlab.result import STICK_FIGURE_GROUPS
from crashlab.runtime.atomic import atomic_write_bytes

if TYPE_CHECKING:  # pragma: no cover
    from crashlab.model.settings import RunSettings
    from crashlab.result import RunResult

PLOT_SAMPLE_RATE = 2000.0  # Hz, what the PNGs draw
DPI = 150  # default of output.plot_dpi: print quality
G = 9.80665  # standard gravity [m/s^2], for the secondary g axis
DEFAULT_HEAD_RADIUS = 0.095  # [m], 50th-percentile male head, if the run's drawing has none
KMH_PER_MPS = 3.6

PLOT_FILES = (
    "head_acceleration.png",
    "vehicle_velocities.png",
    "sensor_trigger.png",
    "head_torso_rotation.png",
    "kinematics.png",
)

_GROUP_STYLE = {
    "seat": {"color": "0.45", "lw": 3.0, "label": "seat"},
    "headrest": {"color": "tab:orange", "lw": 4.0, "label": "headrest"},
    "occupant": {"color": "tab:blue", "lw": 2.0, "label": "occupant", "marker": "o", "ms": 3},
}


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------
def _figure(width: float = 6.4, height: float = 3.6, layout: str | None = None) -> Figure:
    """A Figure [inches] with its own Agg canvas (not registered with pyplot).

    Fixed margins by default: a layout engine draws every figure twice (a third of the
    plotting time), and these plots all have one axes with the same labels.
    """
    fig = Figure(figsize=(width, height), dpi=DPI, layout=layout)
    FigureCanvasAgg(fig)
    if layout is None:
        fig.subplots_adjust(left=0.12, right=0.88, bottom=0.14, top=0.9)  # room for a twin axis
    return fig


_OUTPUT = {"dpi": DPI, "vector": "none"}  # set by write_plots from the run's settings


def _save(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Render to PNG in memory, then write atomically (a crash never leaves half a PNG); also
    the SVG or PDF next to it when ``output.vector_plots`` asks for one."""
    buf = io.BytesIO()
    # zlib's fastest level: the same pixels, ~10% larger files, 40% less encoding time
    # (measured on kinematics.png: 26 ms against 45 ms at Pillow's default level 6)
    fig.savefig(buf, format="png", dpi=_OUTPUT["dpi"], pil_kwargs={"compress_level": 1})
    target = atomic_write_bytes(path, buf.getvalue())
    vector = _OUTPUT["vector"]
    if vector in ("svg", "pdf"):
        buf = io.BytesIO()
        # text stays text in an SVG (editable, searchable); fonts are embedded in a PDF
        with matplotlib.rc_context({"svg.fonttype": "none"}):
            fig.savefig(buf, format=vector)
        atomic_write_bytes(Path(path).with_suffix(f".{vector}"), buf.getvalue())
    return target


def _col(result: RunResult, name: str) -> np.ndarray | None:
    """Column ``name`` as float array, or None if absent or all NaN."""
    th = result.time_histories
    if name not in th.columns:
        return None
    v = th[name].to_numpy(dtype=np.float64)
    return v if np.isfinite(v).any() else None


def _time_ms(result: RunResult) -> np.ndarray:
    return result.time_histories["time"].to_numpy(dtype=np.float64) * 1e3


def _title(result: RunResult, what: str) -> str:
    name = getattr(result, "name", None) or getattr(result.scenario, "name", None)
    return f"{name}: {what}" if name else what


def _no_data(ax: Axes, what: str) -> None:
    ax.text(
        0.5, 0.5, f"no data: {what}", ha="center", va="center", transform=ax.transAxes, color="0.4"
    )


def _finish_time_axes(ax: Axes, ylabel: str, legend: bool) -> None:
    ax.set_xlabel("time [ms]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.tick_params(labelsize=9)
    if legend:
        ax.legend(loc="best", fontsize="small")


def _line_figure(
    result: RunResult,
    series: list[tuple[str, str, float]],
    ylabel: str,
    title: str,
    decorate: Callable[[Axes], None] | None = None,
) -> Path:
    """Plot ``(column, label, scale)`` series against time; missing columns are skipped."""
    fig = _figure()
    ax = fig.add_subplot()
    t = _time_ms(result)
    drawn = 0
    for column, label, scale in series:
        v = _col(result, column)
        if v is not None:
            ax.plot(t, v * scale, label=label, lw=1.3)
            drawn += 1
    if drawn == 0:
        _no_data(ax, ", ".join(c for c, _, _ in series))
    elif decorate is not None:
        decorate(ax)
    ax.set_title(_title(result, title), y=TITLE_Y)
    _finish_time_axes(ax, ylabel, legend=drawn > 1)
    return fig


# --------------------------------------------------------------------------------------------
# the five plots
# --------------------------------------------------------------------------------------------
def head_acceleration_figure(result: RunResult) -> Figure:
    """Head acceleration x, z and resultant [m/s^2] (head frame) vs time; g on the right."""

    def g_axis(ax: Axes) -> None:
        ax.axhline(0.0, color="0.6", lw=0.8)
        g_axis = ax.secondary_yaxis("right", functions=(lambda a: a / G, lambda g: g * G))
        g_axis.set_ylabel("head acceleration [g]")
        g_axis.tick_params(labelsize=9)

    return _line_figure(
        result,
        [
            ("head_acceleration_x", "x", 1.0),
            ("head_acceleration_z", "z", 1.0),
            ("head_acceleration_resultant", "resultant", 1.0),
        ],
        "head acceleration [m/s²]",
        "head acceleration",
        g_axis,
    )


def vehicle_velocities_figure(result: RunResult) -> Figure:
    """Both vehicles' x velocities (global frame) in km/h vs time."""
    return _line_figure(
        result,
        [
            ("vehicle_1_velocity_x", "vehicle 1 (struck)", KMH_PER_MPS),
            ("vehicle_2_velocity_x", "vehicle 2 (striker)", KMH_PER_MPS),
        ],
        "velocity [km/h]",
        "vehicle velocities",
    )


def _threshold_level(threshold: float, signal: np.ndarray) -> float:
    """The threshold [m/s^2] on the side of zero where the sensor pulse lies.

    The scenario gives a magnitude; a rear impact pushes the struck car forward (+x), a
    frontal one decelerates it (-x), so the line is drawn where the signal can cross it.
    A threshold given with a sign is drawn as given.
    """
    if threshold < 0:
        return threshold
    finite = signal[np.isfinite(signal)]
    if finite.size and abs(finite.min()) > abs(finite.max()):
        return -threshold
    return threshold


def sensor_trigger_figure(result: RunResult) -> Figure:
    """Sensor acceleration [m/s²] with the trigger threshold (dashed) and the trigger time
    (vertical line); the filtered signal only where a filter is applied (without one it is the
    raw signal, and a second line would hide the first). The title says "not triggered" if the
    headrest never fired."""
    fig = _figure()
    ax = fig.add_subplot()
    t = _time_ms(result)
    raw = _col(result, "sensor_acceleration_x")
    filt = _col(result, "sensor_acceleration_x_filtered")
    if filt is not None and not sensor_filtered(result.settings):
        filt = None  # no filter: the "filtered" column is the raw signal as the trigger saw it
    if raw is not None:
        ax.plot(
            t,
            raw,
            lw=0.8 if filt is not None else 1.3,
            color="tab:blue",
            alpha=0.45 if filt is not None else 1.0,
            label="sensor, raw" if filt is not None else "sensor",
        )
    if filt is not None:
        ax.plot(t, filt, lw=1.5, color="tab:blue", label="sensor, filtered")
    signal = filt if filt is not None else raw

    threshold = result.settings.headrest_threshold
    if signal is not None:
        level = _threshold_level(float(threshold), signal)
        ax.axhline(level, color="tab:red", ls="--", lw=1.2, label=f"threshold {level:g} m/s²")
    elif signal is None:
        _no_data(ax, "sensor_acceleration_x")

    trigger = result.events.get("trigger_time")
    if trigger is not None:
        t_ms = float(trigger) * 1e3
        ax.axvline(t_ms, color="tab:red", lw=1.2)
        # x in data, y in axes fraction: the label stays at the top whatever the y range.
        ax.text(
            t_ms,
            0.97,
            f" trigger {t_ms:.1f} ms",
            transform=ax.get_xaxis_transform(),
            ha="left",
            va="top",
            color="tab:red",
            fontsize="small",
        )
        status = f"triggered at {t_ms:.1f} ms"
    else:
        mode = result.settings.headrest_mode
        status = "not triggered" + (" (passive headrest)" if mode == "passive" else "")
    ax.set_title(_title(result, f"sensor, {status}"), y=TITLE_Y)
    _finish_time_axes(ax, "sensor acceleration x [m/s²]", legend=signal is not None)
    return fig


def head_torso_rotation_figure(result: RunResult) -> Figure:
    """Head rotation relative to the torso [deg] vs time."""

    def zero(ax: Axes) -> None:
        ax.axhline(0.0, color="0.6", lw=0.8)

    return _line_figure(
        result,
        [("head_torso_rotation_deg", "head-torso rotation", 1.0)],
        "head–torso rotation [°]",
        "head-torso rotation (+ extension, head rearward)",
        zero,
    )


def _kinematics_indices(t: np.ndarray, times: list[float]) -> list[int]:
    """Nearest sample to each requested time [s]; times outside the record (e.g. after a
    solver failure) are dropped rather than shown as the last state under a wrong label."""
    if t.size == 0:
        return []
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    tol = 0.5 * dt + 1e-9
    out = []
    for tr in times:
        i = int(np.argmin(np.abs(t - tr)))
        if abs(t[i] - tr) <= tol:
            out.append(i)
    return out


def _scene(result: RunResult, times: np.ndarray | None = None) -> object | None:
    """The animation's geometry of a run, or None where the result carries no drawing of
    its model (a bare result, a T1-driven run: the stick figure is drawn instead)."""
    from crashlab.export.animation import run_scene

    if result.drawing is None or result.drawing.cabin is None:
        return None
    return run_scene(result, times=times)


def kinematics_figure(result: RunResult) -> Figure:
    """The seat, interior and occupant at ``output.kinematics_times`` side by side (the
    paper's Figs. 9, 13 and 18), drawn as the animation draws them: to scale, with the model's
    contact geometry (see :mod:`crashlab.export.animation`).

    Each panel is the nearest sample to a requested time, titled with that sample's time in
    ms; positions are in the vehicle-1 frame [m] (x forward, z up), equal aspect and the same
    limits in every panel. Without the design parameters (a bare result) it draws the stick
    figure of the recorded points, the head a circle of ``occupant.head_radius``.
    """
    th = result.time_histories
    t = th["time"].to_numpy(dtype=np.float64)
    times = [float(x) for x in result.settings.kinematics_times]
    indices = _kinematics_indices(t, times)
    scene = _scene(result, t[indices]) if indices else None
    if scene is None:
        return _stick_figure(result, indices)
    from crashlab.export.scene import cabin_limits, draw_cabin

    x_lo, x_hi, z_lo, z_hi = cabin_limits(scene)
    limits = (x_lo, x_hi, z_lo, z_hi)
    fig, axes = _panel_row(len(indices), limits, 2.0, (0.8, 1.4), (0.6, 0.85))
    for k, (ax, i) in enumerate(zip(axes, indices, strict=True)):
        draw_cabin(ax, scene, k)
        _style_panel(ax, k, limits, t[i], labelsize=8)
    fig.text(
        0.5, 0.02,
        "pads indented by the contact penetration · dotted: infinite contact planes · "
        "dashed: chin–chest patch · dots: point contacts",
        ha="center", fontsize="x-small", color="0.35",
    )  # fmt: skip
    fig.suptitle(_title(result, "kinematics (vehicle-1 frame, x forward)"), fontsize="medium")
    return fig


def _panel_row(
    n: int,
    limits: tuple[float, float, float, float],
    panel_width: float,
    extra: tuple[float, float],
    margins: tuple[float, float],
) -> tuple[Figure, list]:
    """A row of ``n`` equal-aspect kinematics panels ``panel_width`` [in] wide for the x, z
    ``limits`` [m]; ``extra`` (width, height) [in] around them; ``margins`` (left, bottom)
    [in]. Fixed margins instead of constrained layout: half the time for six panels, and the
    panels are all alike, so there is nothing for a layout engine to balance."""
    x_lo, x_hi, z_lo, z_hi = limits
    panel_height = panel_width * (z_hi - z_lo) / (x_hi - x_lo)
    width = max(panel_width * n + extra[0], 4.0)
    height = min(panel_height + extra[1], 8.0)
    fig = _figure(width, height, layout=None)
    fig.subplots_adjust(
        left=margins[0] / width, right=1 - 0.1 / width, bottom=margins[1] / height,
        top=1 - 0.55 / height, wspace=0.08,
    )  # fmt: skip
    return fig, list(fig.subplots(1, n, squeeze=False)[0])


def _style_panel(
    ax, k: int, limits: tuple[float, float, float, float], time: float, labelsize
) -> None:
    """Limits [m], equal aspect, the panel's time [s] as its title in ms, axis labels on the
    first panel only."""
    ax.set_xlim(limits[0], limits[1])
    ax.set_ylim(limits[2], limits[3])
    ax.set_aspect("equal", adjustable="box")
    ax.set_title(f"{time * 1e3:.0f} ms", fontsize="medium", y=TITLE_Y)
    ax.set_xlabel("x [m]")
    ax.tick_params(labelsize=labelsize)
    ax.grid(True, alpha=0.25)
    if k == 0:
        ax.set_ylabel("z [m]")
    else:
        ax.tick_params(labelleft=False)


def _stick_figure(result: RunResult, indices: list[int]) -> Figure:
    """Stick figures of the recorded points (seat, headrest, occupant) side by side."""
    th = result.time_histories
    t = th["time"].to_numpy(dtype=np.float64)
    head = result.drawing.sites.get("head") if result.drawing is not None else None
    head_r = head.radius if head is not None else DEFAULT_HEAD_RADIUS

    groups = {
        g: [p for p in pts if f"{p}_x" in th.columns and f"{p}_z" in th.columns]
        for g, pts in STICK_FIGURE_GROUPS.items()
    }
    columns = [c for pts in groups.values() for p in pts for c in (f"{p}_x", f"{p}_z")]
    if not indices or not columns:
        fig = _figure(6.4, 2.5)
        ax = fig.add_subplot()
        ax.set_axis_off()
        _no_data(ax, "stick-figure points" if not columns else "kinematics_times in record")
        ax.set_title(_title(result, "kinematics"), y=TITLE_Y)
        return fig

    xs = th[[c for c in columns if c.endswith("_x")]].to_numpy(dtype=np.float64)[indices]
    zs = th[[c for c in columns if c.endswith("_z")]].to_numpy(dtype=np.float64)[indices]
    pad = head_r + 0.05
    x_lo, x_hi = np.nanmin(xs) - pad, np.nanmax(xs) + pad
    z_lo, z_hi = np.nanmin(zs) - pad, np.nanmax(zs) + pad
    if not np.isfinite([x_lo, x_hi, z_lo, z_hi]).all():
        x_lo, x_hi, z_lo, z_hi = -1.0, 1.0, -1.0, 1.0

    limits = (x_lo, x_hi, z_lo, z_hi)
    fig, axes = _panel_row(len(indices), limits, 1.9, (0.7, 1.3), (0.55, 0.8))
    for k, (ax, i) in enumerate(zip(axes, indices, strict=True)):
        for g, pts in groups.items():
            if not pts:
                continue
            style = dict(_GROUP_STYLE.get(g, {"color": "k", "lw": 1.5}))
            label = style.pop("label", g)
            ax.plot(
                [th[f"{p}_x"].iat[i] for p in pts],
                [th[f"{p}_z"].iat[i] for p in pts],
                solid_capstyle="round",
                label=label if k == 0 else None,
                **style,
            )
        if "head_cg" in groups["occupant"]:
            centre = (th["head_cg_x"].iat[i], th["head_cg_z"].iat[i])
            if np.isfinite(centre).all():
                ax.add_patch(Circle(centre, head_r, fc="lightsteelblue", ec="tab:blue", lw=1.5))
        _style_panel(ax, k, limits, t[i], labelsize="x-small")
    fig.legend(loc="lower center", ncol=3, fontsize="small", frameon=False)
    fig.suptitle(_title(result, "kinematics (vehicle-1 frame, x forward)"), fontsize="medium")
    return fig


def plot_head_acceleration(result: RunResult, path: str | os.PathLike[str]) -> Path:
    """Write ``head_acceleration.png`` (see :func:`head_acceleration_figure`)."""
    return _save(head_acceleration_figure(result), path)


def plot_vehicle_velocities(result: RunResult, path: str | os.PathLike[str]) -> Path:
    """Write ``vehicle_velocities.png`` (see :func:`vehicle_velocities_figure`)."""
    return _save(vehicle_velocities_figure(result), path)


def plot_sensor_trigger(result: RunResult, path: str | os.PathLike[str]) -> Path:
    """Write ``sensor_trigger.png`` (see :func:`sensor_trigger_figure`)."""
    return _save(sensor_trigger_figure(result), path)


def plot_head_torso_rotation(result: RunResult, path: str | os.PathLike[str]) -> Path:
    """Write ``head_torso_rotation.png`` (see :func:`head_torso_rotation_figure`)."""
    return _save(head_torso_rotation_figure(result), path)


def plot_kinematics(result: RunResult, path: str | os.PathLike[str]) -> Path:
    """Write ``kinematics.png`` (see :func:`kinematics_figure`)."""
    return _save(kinematics_figure(result), path)


def write_plots(result: RunResult, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write all five PNGs (``PLOT_FILES``) into ``out_dir``; return their paths.

    At ``output.plot_dpi`` (default 150), with an SVG or PDF copy of each where
    ``output.vector_plots`` asks for one.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _OUTPUT["dpi"] = float(result.settings.plot_dpi)
    _OUTPUT["vector"] = str(result.settings.vector_plots)
    # 2,000 samples per second are more than the ~1,000 px of a plot can show (and more than
    # the solver's own steps): drawing them instead of the 10 kHz grid halves the plot time
    thinned, _ = decimate(result.time_histories, PLOT_SAMPLE_RATE)
    result = dataclasses.replace(result, time_histories=thinned)
    # Looked up by module global at call time, so tests can monkeypatch a single plot.
    return [
        plot_head_acceleration(result, out / PLOT_FILES[0]),
        plot_vehicle_velocities(result, out / PLOT_FILES[1]),
        plot_sensor_trigger(result, out / PLOT_FILES[2]),
        plot_head_torso_rotation(result, out / PLOT_FILES[3]),
        plot_kinematics(result, out / PLOT_FILES[4]),
    ]


def wanted(settings: RunSettings) -> dict[str, bool]:
    """Which visual outputs a run's settings ask for: ``plots``, ``animation``, ``report``."""
    return {
        "plots": bool(settings.plots),
        "animation": bool(settings.animation),
        "report": bool(settings.report),
    }


def write_visuals(result: RunResult, out_dir: str | os.PathLike[str]) -> list[Path]:
    """The figures, the animation and ``report.html`` the scenario asks for (:func:`wanted`),
    in that order (the page embeds the animation). Returns the written paths (vector copies of
    the figures are not listed: they sit next to their PNGs)."""
    out = Path(out_dir)
    want = wanted(result.settings)
    written: list[Path] = []
    if want["plots"]:
        written += write_plots(result, out)
        vector = _OUTPUT["vector"]
        if vector in ("svg", "pdf"):
            written += [p.with_suffix(f".{vector}") for p in written if p.suffix == ".png"]
    movie = None
    # a T1-driven run (neck and head on a measured T1 motion) has no vehicle, seat or
    # restraint to draw (no drawing): its figures and page, no animation
    drawable = result.drawing is not None and result.drawing.cabin is not None
    if want["animation"] and drawable and result.time_histories.shape[0] > 1:
        from crashlab.export.animation import write_run_animation

        movie = write_run_animation(result, out)
        if movie is not None:
            written.append(movie)
    if want["report"]:
        from crashlab.export.page import write_run_page

        written.append(write_run_page(result, out, movie))
    return written
