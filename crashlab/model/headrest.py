"""Active headrest control logic (paper Section 3.4, Eq. 13), free of Exudyn.

The controller sees one sample of the longitudinal sensor acceleration per solver step,
low-pass filters it (optional), compares it with the threshold and, once fired, commands the
actuator force after the activation delay, for the hold time (latched) or only while the
signal stays above the threshold (unlatched, the literal Eq. 13).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class HeadrestController:
    """Threshold trigger and actuator force command.

    threshold [m/s^2], force [N], cutoff [Hz] (0: no filter), delay, hold_time, ramp_time [s].
    """

    threshold: float
    force: float
    cutoff: float = 0.0
    delay: float = 0.0
    latch: bool = True
    hold_time: float = math.inf
    profile: str = "step"
    ramp_time: float = 0.0
    enabled: bool = True
    trigger_time: float | None = None
    _filtered: float | None = None
    _last_time: float | None = None
    _above: bool = False
    _on_since: float | None = None
    history: list[tuple[float, float, float, float]] = field(default_factory=list)

    def update(self, time: float, acceleration: float) -> None:
        """Feed one sensor sample: time [s], longitudinal acceleration [m/s^2].

        A sample at or before the last one means the solver rejected a step and repeats it:
        the controller forgets everything from that time on first.
        """
        if self._last_time is not None and time <= self._last_time:
            self._rewind(time)
        if self._filtered is None or self._last_time is None or self.cutoff <= 0.0:
            filtered = acceleration
        else:
            # first-order low-pass, exact discretisation for a sample held over dt
            dt = max(time - self._last_time, 0.0)
            alpha = 1.0 - math.exp(-2.0 * math.pi * self.cutoff * dt)
            filtered = self._filtered + alpha * (acceleration - self._filtered)
        self._filtered, self._last_time = filtered, time
        self._above = filtered > self.threshold
        if self.enabled and self._above and self.trigger_time is None:
            self.trigger_time = time
        if self.enabled and not self.latch:
            if self._above and self._on_since is None:
                self._on_since = time
            elif not self._above:
                self._on_since = None
        self.history.append((time, acceleration, filtered, self.command(time)))

    def _rewind(self, time: float) -> None:
        while self.history and self.history[-1][0] >= time:
            self.history.pop()
        if self.history:
            self._last_time, _, self._filtered, _ = self.history[-1]
            self._above = self._filtered > self.threshold
        else:
            self._last_time, self._filtered, self._above = None, None, False
        if self.trigger_time is not None and self.trigger_time >= time:
            self.trigger_time = None
        if self._on_since is not None and self._on_since >= time:
            self._on_since = None

    def command(self, time: float) -> float:
        """Actuator force [N] commanded at ``time`` [s]."""
        if not self.enabled or self.trigger_time is None:
            return 0.0
        start = self.trigger_time if self.latch else self._on_since
        if start is None:
            return 0.0
        start += self.delay
        if time < start or (self.latch and time > start + self.hold_time):
            return 0.0
        if self.profile == "ramp" and self.ramp_time > 0.0:
            return self.force * min((time - start) / self.ramp_time, 1.0)
        return self.force
