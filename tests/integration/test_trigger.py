"""Active headrest trigger: in the model (rear 20 km/h) and HeadrestController on its own."""

from __future__ import annotations

import math

import numpy as np
import pytest

from crashlab.model.headrest import HeadrestController

ACTIVE = "rear_20kmh_active"
SHORT = "collision.duration=0.4 s"  # the trigger is near 0.07 s; the impact is over by 0.2 s


# ---- in the model --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def active(crash):
    return crash(ACTIVE, SHORT)


def test_trigger_is_first_sample_above_threshold(active):
    controller = active.model.controller
    history = active.raw.controller_history
    above = np.nonzero(history[:, 2] > controller.threshold)[0]
    assert above.size, "the 20 km/h pulse must exceed the 50 m/s^2 threshold"
    # exact: the controller stores the sample time it fired at
    assert controller.trigger_time == history[above[0], 0]
    assert active.result.events["trigger_time"] == controller.trigger_time
    assert active.result.summary["trigger_time"].value == controller.trigger_time
    # it fires in the impact phase (first vehicle contact at 0.05 s)
    assert 0.05 < controller.trigger_time < 0.15


def test_force_is_a_latched_step(active):
    controller = active.model.controller
    history = active.raw.controller_history
    before = history[:, 0] < controller.trigger_time
    force = active.model.p("headrest.force")
    assert np.all(history[before, 3] == 0.0)
    # step profile, no delay, latched for hold_time = 1 s (> the 0.4 s run): F_max exactly,
    # also after the sensor signal has dropped back below the threshold
    assert np.all(history[~before, 3] == force)
    after = history[:, 0] > controller.trigger_time
    assert np.any(history[after, 2] < controller.threshold)
    # the headrest moves forward within its stroke
    th = active.result.time_histories
    stroke = th["headrest_stroke"].to_numpy()
    # the end stop is a penalty spring: arriving at speed v the headrest (mass m) runs
    # v * sqrt(m / k_stop) into it, plus the static (F_max - k_guide * stroke) / k_stop
    p = active.model.p
    speed = np.max(np.abs(np.gradient(stroke, th["time"].to_numpy())))
    overshoot = speed * np.sqrt(p("interior.headrest_mass") / p("headrest.stop_stiffness")) + (
        max(force - p("headrest.guide_stiffness") * p("headrest.stroke"), 0.0)
        / p("headrest.stop_stiffness")
    )
    assert 0.01 < stroke.max() <= p("headrest.stroke") + overshoot


def test_high_threshold_never_fires(crash):
    run = crash(ACTIVE, SHORT, "headrest.threshold=1000 m/s^2")
    history = run.raw.controller_history
    assert run.model.controller.trigger_time is None
    assert np.all(history[:, 2] < 1000.0)
    assert np.all(history[:, 3] == 0.0)
    assert np.all(run.result.time_histories["headrest_actuator_force"] == 0.0)
    assert math.isnan(run.result.summary["trigger_time"].value)


def test_sensor_filter_lags_and_triggers_no_earlier(crash, active):
    run = crash(ACTIVE, SHORT, "headrest.sensor_filter_cutoff=100 Hz")
    history = run.raw.controller_history
    raw, filtered = history[:, 1], history[:, 2]
    # a first-order low-pass output is a running convex combination of the samples: it can
    # never exceed the largest raw sample, and its peak comes no earlier
    assert filtered.max() <= raw.max()
    assert history[np.argmax(filtered), 0] >= history[np.argmax(raw), 0]
    # the filtered signal lags: it crosses any level of the rising edge no earlier
    threshold = run.model.controller.threshold
    first_raw = history[np.argmax(raw > threshold), 0]
    first_filtered = history[np.argmax(filtered > threshold), 0]
    assert first_filtered >= first_raw
    # ... and is not the raw signal (the filter is active)
    assert np.max(np.abs(filtered - raw)) > 1.0
    assert run.model.controller.trigger_time == first_filtered
    assert run.model.controller.trigger_time >= active.model.controller.trigger_time


def test_controller_samples_are_stamped_with_their_state_time(active):
    # without a filter the controller's raw and filtered samples are the sensor signal; the
    # result's recorded sensor column at the same time must be the same number
    th_time = active.time
    histories = active.result.time_histories
    sensor = np.interp(th_time, histories["time"], histories["sensor_acceleration_x"])
    history = active.raw.controller_history
    sampled = np.interp(history[:, 0], th_time, sensor)
    assert np.max(np.abs(history[:, 1] - sampled)) < 1e-6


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


def test_unit_below_threshold_never_fires():
    c = HeadrestController(threshold=150.0, force=400.0)
    history = feed(c, pulse(TIME))
    assert c.trigger_time is None
    assert np.all(history[:, 3] == 0.0)
    assert c.command(1.0) == 0.0


def test_unit_disabled_never_fires():
    c = HeadrestController(threshold=50.0, force=400.0, enabled=False)
    history = feed(c, pulse(TIME))
    assert c.trigger_time is None and np.all(history[:, 3] == 0.0)


def test_unit_latched_step():
    signal = pulse(TIME)
    c = HeadrestController(threshold=50.0, force=400.0)
    history = feed(c, signal)
    assert c.trigger_time == first_above(signal, 50.0)
    on = TIME >= c.trigger_time
    assert np.all(history[~on, 3] == 0.0) and np.all(history[on, 3] == 400.0)


def test_unit_unlatched_follows_eq13_literally():
    # Eq. 13: F = F_max while a > a_thresh, else 0
    signal = pulse(TIME)
    c = HeadrestController(threshold=50.0, force=400.0, latch=False)
    history = feed(c, signal)
    expected = np.where(signal > 50.0, 400.0, 0.0)
    np.testing.assert_array_equal(history[:, 3], expected)
    assert c.command(TIME[-1]) == 0.0  # off once the signal has dropped


def test_unit_unlatched_refires_on_second_pulse():
    signal = pulse(TIME) + pulse(TIME, 0.18, 0.25, 80.0)
    c = HeadrestController(threshold=50.0, force=400.0, latch=False)
    history = feed(c, signal)
    np.testing.assert_array_equal(history[:, 3], np.where(signal > 50.0, 400.0, 0.0))


@pytest.mark.parametrize("delay", [0.0, 0.005, 0.0123])
def test_unit_delay_shifts_onset(delay):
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


def test_unit_ramp_reaches_fmax_after_ramp_time():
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


def test_unit_hold_time_switches_off():
    signal = pulse(TIME)
    c = HeadrestController(threshold=50.0, force=400.0, hold_time=0.03, delay=0.002)
    history = feed(c, signal)
    start = c.trigger_time + 0.002
    assert c.command(start + 0.0299) == 400.0
    assert c.command(start + 0.0301) == 0.0
    on = history[:, 3] > 0.0
    assert TIME[on][-1] <= start + 0.03 + 1e-12
    assert TIME[on][-1] > start + 0.03 - DT


def test_unit_filter_is_first_order_lowpass():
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
