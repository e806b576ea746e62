"""One-sided contact force laws: the paper's Eq. 14 with an explicit smoothing s(d), and a
foam pad (a tabulated force-deflection curve with Hunt-Crossley damping, :class:`FoamCurve`).

f_n = s(d) * (k d + b d'),  f_n >= 0 (contacts push, never pull).

A pad of finite thickness can be given a bottoming (:class:`Bottoming`): beyond a depth d_b the
spring stiffens by k_b, f_n = s(d) * (k d + k_b max(d - d_b, 0) + b d').

d is the penetration [m] (positive when the bodies overlap), d' its rate [m/s]. The paper does
not define s(d); crashlab offers three choices over a transition width w [m]:

- ``none``: s = 1 while d > 0 (plain Kelvin-Voigt; the damping term jumps to b*d' at touch);
- ``linear``: s = min(d / w, 1);
- ``smoothstep``: s = 3x^2 - 2x^3 with x = min(d / w, 1) (C1 at both ends).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

from crashlab.model.params import scenario_field

SMOOTHING_FUNCTIONS = ("none", "linear", "smoothstep")


@dataclass(frozen=True)
class ContactDefaults:
    """The occupant contacts' shared settings, one default set (MJCF's ``<default class>``):
    every contact a part adds takes them unless it gives its own."""

    smoothing: str = scenario_field("contacts.smoothing")  # none | linear | smoothstep
    smoothing_width: float = scenario_field("contacts.smoothing_width")  # [m]


def smoothing(penetration: float, width: float, kind: str) -> float:
    """s(d) in [0, 1] for penetration d [m] over the transition width [m]."""
    if penetration <= 0.0:
        return 0.0
    if kind == "none" or width <= 0.0 or penetration >= width:
        return 1.0
    x = penetration / width
    if kind == "linear":
        return x
    if kind == "smoothstep":
        return x * x * (3.0 - 2.0 * x)
    raise ValueError(f"unknown smoothing {kind!r}; expected one of {SMOOTHING_FUNCTIONS}")


@dataclass(frozen=True)
class Bottoming:
    """A pad's densification added to Eq. 14's spring: beyond ``depth`` [m] of penetration its
    stiffness grows by ``stiffness`` [N/m] (a foam's stress rises steeply once its cells have
    collapsed, Gibson and Ashby 1997, ch. 5). No damping of its own."""

    depth: float
    stiffness: float

    def __post_init__(self) -> None:
        if not (self.depth > 0.0 and self.stiffness >= 0.0):
            raise ValueError(
                f"a bottoming needs a depth > 0 and a stiffness >= 0, got {self.depth} m, "
                f"{self.stiffness} N/m"
            )

    def force(self, penetration: float) -> float:
        """Its added elastic force [N] at penetration d [m]."""
        beyond = penetration - self.depth
        return self.stiffness * beyond if beyond > 0.0 else 0.0

    def energy(self, penetration: np.ndarray) -> np.ndarray:
        """Its added elastic energy [J] at each penetration d [m]."""
        beyond = np.clip(np.asarray(penetration, dtype=float) - self.depth, 0.0, None)
        return 0.5 * self.stiffness * beyond**2


def contact_force(
    penetration: float,
    penetration_rate: float,
    stiffness: float,
    damping: float,
    width: float,
    kind: str,
    bottoming: Bottoming | None = None,
) -> float:
    """Compressive normal force [N] >= 0 of Eq. 14, with ``bottoming``'s stiffening when given.

    penetration [m], penetration_rate [m/s], stiffness [N/m], damping [N*s/m], width [m].
    """
    s = smoothing(penetration, width, kind)
    if s == 0.0:
        return 0.0
    elastic = stiffness * penetration
    if bottoming is not None:
        elastic += bottoming.force(penetration)
    force = s * (elastic + damping * penetration_rate)
    return force if force > 0.0 else 0.0


@dataclass(frozen=True)
class FoamCurve:
    """A compliant pad's contact law: f = F(d) (1 + alpha d'), never below zero.

    ``deflection`` [m] and ``force`` [N] tabulate the quasi-static curve F(d) from (0, 0),
    linear between the points; beyond the last point the last segment's slope continues (the
    pad bottoming out, when that slope is steep). ``damping`` alpha [s/m] is Hunt-Crossley
    damping (Hunt and Crossley 1975): proportional to the elastic force, so the force is zero
    at touch (no jump, unlike Eq. 14's b d'), largest near full compression, and it never
    pulls: on unloading faster than 1/alpha the clip at zero lets the head leave the pad
    (a foam recovers slower than that).
    """

    deflection: tuple[float, ...]
    force: tuple[float, ...]
    damping: float = 0.0

    def __post_init__(self) -> None:
        d, f = self.deflection, self.force
        if len(d) < 2 or len(d) != len(f) or d[0] != 0.0 or f[0] != 0.0:
            raise ValueError("a foam curve needs >= 2 (deflection, force) points from (0, 0)")
        if any(b <= a for a, b in zip(d[:-1], d[1:], strict=True)) or any(
            b < a for a, b in zip(f[:-1], f[1:], strict=True)
        ):
            raise ValueError("foam deflections must increase and forces must not decrease")

    @property
    def end_slope(self) -> float:
        """Slope beyond the last point [N/m] (bottoming)."""
        d, f = self.deflection, self.force
        return (f[-1] - f[-2]) / (d[-1] - d[-2])

    def elastic(self, penetration: float) -> float:
        """Quasi-static force F(d) [N] at penetration d [m] (0 when not touching)."""
        d, f = self.deflection, self.force
        if penetration <= 0.0:
            return 0.0
        if penetration >= d[-1]:
            return f[-1] + self.end_slope * (penetration - d[-1])
        i = bisect.bisect_right(d, penetration) - 1
        return f[i] + (f[i + 1] - f[i]) * (penetration - d[i]) / (d[i + 1] - d[i])

    def contact_force(self, penetration: float, penetration_rate: float) -> float:
        """Compressive force [N] >= 0 at penetration d [m] and its rate d' [m/s]."""
        elastic = self.elastic(penetration)
        if elastic == 0.0:
            return 0.0
        force = elastic * (1.0 + self.damping * penetration_rate)
        return force if force > 0.0 else 0.0

    def energy(self, penetration: np.ndarray) -> np.ndarray:
        """Elastic energy [J], the integral of F(d) from 0 to each penetration d [m]."""
        d, f = np.asarray(self.deflection), np.asarray(self.force)
        x = np.clip(np.asarray(penetration, dtype=float), 0.0, None)
        at_points = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(d))])
        slopes = np.append(np.diff(f) / np.diff(d), self.end_slope)
        i = np.searchsorted(d, x, side="right") - 1  # segment (the last one runs on)
        dx = x - d[i]
        return at_points[i] + f[i] * dx + 0.5 * slopes[i] * dx**2
