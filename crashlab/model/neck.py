"""The neck joints' moment-angle laws: the paper's Table 5 spring, or the neck calibrated on the
NBDL 15 g volunteers (``occupant.neck_model``).

Five joints in series (T1, three intervertebral, occipital condyle). Each joint's moment is
M = -k_j theta - d_j theta_dot - k_end sign(theta) max(|theta| - theta_end, 0)^2 [N m], theta
its rotation [rad] from the design posture; the last term is the stiffening end (zero for the
Table 5 neck). The linear part is the kinematic tree's own joint P/D control; the stiffening end
is the tree's force user function.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from crashlab.model.geometry import NECK_JOINTS


@dataclass(frozen=True)
class NeckLaw:
    """Per-joint stiffness [N m/rad] and damping [N m s/rad], the stiffening end (k_end
    [N m/rad^2], theta_end [rad]) and where the numbers come from."""

    linear_stiffness: tuple[float, ...]
    damping: tuple[float, ...]
    end_stiffness: float = 0.0
    end_angle: float = 0.0
    source: str = ""

    @property
    def nonlinear(self) -> bool:
        return self.end_stiffness > 0.0

    def end_moment(self, theta: np.ndarray) -> np.ndarray:
        """The stiffening end's moment on each joint [N m] (restoring, so opposite theta)."""
        excess = np.clip(np.abs(theta) - self.end_angle, 0.0, None)
        return -self.end_stiffness * np.sign(theta) * excess**2

    def end_energy(self, theta: np.ndarray) -> np.ndarray:
        """Energy [J] stored by the stiffening end: k_end (|theta| - theta_end)^3 / 3."""
        excess = np.clip(np.abs(theta) - self.end_angle, 0.0, None)
        return self.end_stiffness * excess**3 / 3.0

    def tree_user_function(self, first: int, size: int) -> Callable:
        """Exudyn ObjectKinematicTree forceUserFunction: the stiffening end on the NECK_JOINTS
        coordinates starting at ``first`` of ``size``."""
        joints = slice(first, first + NECK_JOINTS)

        def force(mbs, t, item, q, q_t):  # Exudyn's signature
            f = np.zeros(size)
            f[joints] = self.end_moment(np.asarray(q)[joints])
            return f.tolist()

        return force

    def extra_energy(self, q: np.ndarray, tree) -> np.ndarray:
        """Stiffening-end energy [J] over time for coordinates q [T, n] of ``tree``."""
        if not self.nonlinear:
            return np.zeros(q.shape[0])
        first = tree.index["vertebra_1"]
        return self.end_energy(q[:, first : first + NECK_JOINTS]).sum(axis=1)


# Calibrated on the seven NBDL 15 g volunteers (validation_data/nbdl_15g): per joint, uniform
# over the five neck joints, the best of a 6 x 5 x 3 grid (stiffness 1.5-18 N m/deg, damping
# 0.02-1 N m s/deg, stiffening end none or 0.01/0.05 N m/deg^2 beyond 15 deg) on the mean
# ISO/TS 18571 rating of head x acceleration and head rotation against the corridor mean
# (studies/nbdl_neck/calibrate.py; README "Validation on real people"). Nelder-Mead from there
# (2.86 N m/deg, 0.279 N m s/deg, end 0.042 N m/deg^2 beyond 13.8 deg) gained 0.0015: the
# round grid point is kept, and no stiffening end (it changed the score by < 0.002). Leave-one-
# out over the seven subjects picks the same stiffness and damping every time.
_DEG = math.pi / 180.0
NBDL_CALIBRATED: dict = {
    "stiffness": 3.0 / _DEG,  # [N m/rad] per joint (3.0 N m/deg)
    "damping": 0.3 / _DEG,  # [N m s/rad] per joint (0.3 N m s/deg)
    "end_stiffness": 0.0,
    "end_angle": 0.0,
    "source": (
        "NBDL 15 g volunteers (Ewing & Thomas 1972), calibrated by studies/nbdl_neck/"
        "calibrate.py: 3.0 N*m/deg and 0.3 N*m*s/deg at each of the 5 neck joints"
    ),
}


def neck_law(
    model: str,
    stiffness: float,
    damping: float,
    applies_to: str,
    end_stiffness: float,
    end_angle: float,
) -> NeckLaw:
    """The NeckLaw of ``occupant.neck_model`` from the occupant's neck fields (SI).

    ``table5``: ``stiffness``/``damping`` at each joint (or, ``applies_to == "whole_neck"``,
    as the whole neck's: each of the joints in series then carries NECK_JOINTS times it) and
    the stiffening end of ``end_stiffness``/``end_angle``. ``nbdl_calibrated``: the numbers of
    :data:`NBDL_CALIBRATED` (the fields are not used).
    """
    if model == "nbdl_calibrated":
        c = NBDL_CALIBRATED
        return NeckLaw(
            (c["stiffness"],) * NECK_JOINTS,
            (c["damping"],) * NECK_JOINTS,
            c["end_stiffness"],
            c["end_angle"],
            source=c["source"],
        )
    per_joint = NECK_JOINTS if applies_to == "whole_neck" else 1
    return NeckLaw(
        (per_joint * stiffness,) * NECK_JOINTS,
        (per_joint * damping,) * NECK_JOINTS,
        end_stiffness,
        end_angle,
        source="occupant.neck_stiffness, neck_damping, neck_end_stiffness, neck_end_angle",
    )
