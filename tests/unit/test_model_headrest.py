"""HeadrestController (Eq. 13 logic) on synthetic sensor signals, without Exudyn."""

from __future__ import annotations

import math

import numpy as np
import pytest

from crashlab.model.headrest import HeadrestController

# ---- HeadrestController on synthetic signals -----------------------------------------------

DT = 1e-3
TIME = np.arange(0.0, 0.3, DT)


def pulse(t: np.ndarray, start=0.05, end=0.12, peak=100.0) -> np.ndarray:
    """Half-sine acceleration pulse [m/s^2] between start and end [s]."""
    inside = (t >= start) & (t <= end)
    return np.where(inside, peak * np.sin(np.pi * (t - start) / (end - start)), 0.0)


def feed(controller: HeadrestController, signal: np.ndarray) -> np.ndarray:
    for t, a in zip(TIME, signal, strict=True):
        controller.update(float(t), float(a))
    return np.array(controller.history)


def first_above(signal, threshold):
    return TIME[np.argmax(signal > threshold)]


def test_below_threshold_never_fires():
    c = HeadrestController(threshold=150.0, force=400.0)
    history = feed(c, pulse(TIME))
    assert c.trigger_time is None
    assert np.all(history[:, 3] == 0.0)
    assert c.command(1.0) == 0.0


def test_disabled_never_fires():
    c = HeadrestController(threshold=50.0, force=400.0, enabled=False)
    history = feed(c, pulse(TIME))
    assert c.trigger_time is None and np.all(history[:, 3] == 0.0)


def test_latched_step():
    signal = pulse(TIME)
    c = HeadrestController(threshold=50.0, force=400.0)
    history = feed(c, signal)
    assert c.trigger_time == first_above(signal, 50.0)
    on = TIME >= c.trigger_time
    assert np.all(history[~on, 3] == 0.0) and np.all(history[on, 3] == 400.0)


def test_unlatched_follows_eq13_literally():
    # Eq. 13: F = F_max while a > a_thresh, else 0
    signal = pulse(TIME)
    c = HeadrestController(threshold=50.0, force=400.0, latch=False)
    history = feed(c, signal)
    expected = np.where(signal > 50.0, 400.0, 0.0)
    np.testing.assert_array_equal(history[:, 3], expected)
    assert c.command(TIME[-1]) == 0.0  # off once the signal has dropped


def test_unlatched_refires_on_second_pulse():
    signal = pulse(TIME) + pulse(TIME, 0.18, 0.25, 80.0)
    c = HeadrestController(threshold=50.0, force=400.0, latch=False)
    history = feed(c, signal)
    np.testing.assert_array_equal(history[:, 3], np.where(signal > 50.0, 400.0, 0.0))


@pytest.mark.parametrize("delay", [0.0, 0.005, 0.0123])
def test_delay_shifts_onset(delay):
    signal = pulse(TIME)
    c = HeadrestController(threshold=50.0, force=400.0, delay=delay)
    history = feed(c, signal)
    onset = TIME[np.argmax(history[:, 3] > 0.0)]
    crossing = first_above(signal, 50.0)
    # exactly the delay, to within one sample (the onset is seen at the next sample)
    assert crossing + delay - 1e-12 <= onset < crossing + delay + DT
    # and continuously: command() between samples switches exactly at crossing + delay
    assert c.command(crossing + delay - 1e-9) == 0.0
    assert c.command(crossing + delay) == 400.0


def test_ramp_reaches_fmax_after_ramp_time():
    signal = pulse(TIME)
    c = HeadrestController(threshold=50.0, force=400.0, profile="ramp", ramp_time=0.01)
    feed(c, signal)
    start = c.trigger_time
    assert c.command(start) == 0.0
    assert c.command(start + 0.005) == pytest.approx(200.0)
    assert c.command(start + 0.01) == pytest.approx(400.0)
    assert c.command(start + 0.05) == 400.0
    ramp = [c.command(start + x) for x in np.linspace(0.0, 0.01, 11)]
    assert np.all(np.diff(ramp) > 0.0)  # rising monotonically


def test_hold_time_switches_off():
    signal = pulse(TIME)
    c = HeadrestController(threshold=50.0, force=400.0, hold_time=0.03, delay=0.002)
    history = feed(c, signal)
    start = c.trigger_time + 0.002
    assert c.command(start + 0.0299) == 400.0
    assert c.command(start + 0.0301) == 0.0
    on = history[:, 3] > 0.0
    assert TIME[on][-1] <= start + 0.03 + 1e-12
    assert TIME[on][-1] > start + 0.03 - DT


def test_filter_is_first_order_lowpass():
    # a step input: the update treats each sample as held over the interval that ENDS at it
    # (the sample at the step's first instant already counts for one dt), so the exact
    # discretisation gives 1 - exp(-2 pi fc (t - t_step + dt)) at the sample times
    cutoff = 50.0
    step = np.where(TIME >= 0.01, 1.0, 0.0)
    c = HeadrestController(threshold=0.5, force=1.0, cutoff=cutoff)
    history = feed(c, step)
    after = TIME >= 0.01
    expected = 1.0 - np.exp(-2 * np.pi * cutoff * (TIME[after] - 0.01 + DT))
    np.testing.assert_allclose(history[after, 2], expected, atol=1e-12)
    # so it crosses 0.5 at ln 2 / (2 pi fc) = 2.2 ms after the step, to within a sample
    assert c.trigger_time == pytest.approx(0.01 + math.log(2) / (2 * math.pi * cutoff), abs=DT)


def test_rejected_step_is_forgotten():
    # the solver rejects a step and repeats it from an earlier time: samples from then on
    # are dropped, and a trigger that happened in the rejected step is undone
    c = HeadrestController(threshold=50.0, force=800.0)
    for t, a in ((0.000, 0.0), (0.001, 10.0), (0.002, 60.0)):
        c.update(t, a)
    assert c.trigger_time == 0.002
    c.update(0.0015, 20.0)  # repeated with a smaller step
    assert c.trigger_time is None
    assert [h[0] for h in c.history] == [0.0, 0.001, 0.0015]
    c.update(0.002, 55.0)
    assert c.trigger_time == 0.002 and c.command(0.002) == 800.0
