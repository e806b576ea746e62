"""One-sided contact force law of the paper's Eq. 14, with an explicit smoothing s(d).

f_n = s(d) * (k d + b d'),  f_n >= 0 (contacts push, never pull).

d is the penetration [m] (positive when the bodies overlap), d' its rate [m/s]. The paper does
not define s(d); crashlab offers three choices over a transition width w [m]:

- ``none``: s = 1 while d > 0 (plain Kelvin-Voigt; the damping term jumps to b*d' at touch);
- ``linear``: s = min(d / w, 1);
- ``smoothstep``: s = 3x^2 - 2x^3 with x = min(d / w, 1) (C1 at both ends).
"""

from __future__ import annotations

SMOOTHING_FUNCTIONS = ("none", "linear", "smoothstep")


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


def contact_force(
    penetration: float,
    penetration_rate: float,
    stiffness: float,
    damping: float,
    width: float,
    kind: str,
) -> float:
    """Compressive normal force [N] >= 0 of Eq. 14.

    penetration [m], penetration_rate [m/s], stiffness [N/m], damping [N*s/m], width [m].
    """
    s = smoothing(penetration, width, kind)
    if s == 0.0:
        return 0.0
    force = s * (stiffness * penetration + damping * penetration_rate)
    return force if force > 0.0 else 0.0
