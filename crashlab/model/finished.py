"""The finished model (:class:`CrashModel`, what ``Assembly.finish`` returns) and the
bookkeeping it carries for the signals: each force element's law (:class:`ConnectorLaw`), a
bounded contact's patch (:class:`Patch`), the contacts on the head (:class:`HeadLoad`).

Plain data: the solver, the signals and a drawing read these; nothing is added to them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import exudyn as exu
import numpy as np

from crashlab.model.contact import Bottoming, FoamCurve
from crashlab.model.forces import ForceElements
from crashlab.model.geometry import CabinGeometry, VehicleGeometry
from crashlab.model.pulse import Pulse
from crashlab.model.record import Drive, Events, Record, Summary
from crashlab.model.settings import RunSettings
from crashlab.model.topology import Drawing

if TYPE_CHECKING:  # pragma: no cover (the assembly makes the trees and imports this module)
    from crashlab.model.assembly import Tree


@dataclass(frozen=True)
class HeadLoad:
    """A contact that pushes on the head, as the signals need it for the upper-neck loads.

    The force acts at ``point`` (design position on the head link, model frame) along the
    line from ``far`` (design position on ``surface_link`` of ``surface_tree``) to it.
    """

    name: str
    surface_tree: str
    surface_link: str
    far: np.ndarray
    point: np.ndarray


@dataclass(frozen=True)
class ConnectorLaw:
    """What a connector's recorded length means, for energy bookkeeping.

    kind: 'contact' (gap = length - reference), 'belt' (stretch = reference - length, far
    anchor ahead), 'strap' (stretch = length - reference, a belt to its real anchor) or
    'road' (penetration = reference - vertical displacement).
    """

    kind: str
    stiffness: float
    reference: float
    width: float = 0.0
    smoothing: str = "none"
    one_sided: bool = True
    bounded: bool = False  # a surface of finite extent: stores energy only on its patch
    bump: tuple[float, float, float] = (0.0, 0.0, 1.0)  # road: (height, start x, length) [m]
    curve: FoamCurve | None = None  # contact law 'foam': its elastic energy is the curve's
    bottoming: Bottoming | None = None  # Eq. 14's added stiffening: its energy is added
    patch: Patch | None = None  # bounded contacts: where the patch is, for the bookkeeping


@dataclass(frozen=True)
class Patch:
    """A bounded contact's geometry, so the energy bookkeeping can tell when the point is on
    its patch: the point (``point_tree``, ``point_link``, design ``point``), the surface's far
    point and the point's design foot on ``surface_link`` (model frame), and the patch's
    ``extent`` along the tangent measured from that foot [m]."""

    surface_tree: str
    surface_link: str
    far: np.ndarray
    foot: np.ndarray
    point_tree: str
    point_link: str
    point: np.ndarray
    extent: tuple[float, float]


@dataclass(frozen=True)
class CrashModel:
    """An assembled, finished model: the Exudyn system and everything solver, signals and
    export read (they read nothing from the scenario).

    ``params`` holds each part's typed parameters by part name; ``records`` the columns each
    part declares with the functions that compute them (``crashlab.model.record``), which
    ``crashlab.signals`` gathers (``outputs``: their names by part); ``events`` the solver
    events the parts declared at finish (the headrest's controller is its trigger's);
    ``drives`` the prescribed motions whose work enters the energy balance; ``summaries``
    the parts' own summary entries; ``drawing`` the contact surfaces and points as the
    contacts use them; ``settings`` the solver and output settings.

    The start: ``initial_coordinates`` and ``initial_velocity`` by tree and link (m or rad,
    m/s or rad/s; a coordinate not named starts at 0), the settle starts from the former and
    the run from the settled state with the latter.
    """

    system: exu.SystemContainer
    mbs: exu.MainSystem
    cabin: CabinGeometry
    vehicle: VehicleGeometry | None  # None: no vehicle (a T1-driven neck)
    trees: dict[str, Tree]
    tree_objects: dict[str, int]
    tree_nodes: dict[str, int]
    forces: ForceElements  # contacts, belts, road: one Exudyn object (crashlab.model.forces)
    sensors: dict[str, int]
    settle_hold: list[tuple[str, int]]  # (tree, coordinate) held during settling
    initial_velocity: dict[str, dict[str, float]]
    gravity: float  # [m/s^2]
    settings: RunSettings
    drawing: Drawing
    events: Events = field(default_factory=Events)
    records: tuple[Record, ...] = ()
    laws: dict[str, ConnectorLaw] = field(default_factory=dict)
    sled_pulse: Pulse | None = None  # collision.type sled: vehicle 1's prescribed pulse
    head_loads: list[HeadLoad] = field(default_factory=list)  # external forces on the head
    params: dict[str, Any] = field(default_factory=dict)
    initial_coordinates: dict[str, dict[str, float]] = field(default_factory=dict)
    drives: tuple[Drive, ...] = ()
    summaries: tuple[Summary, ...] = ()
    # tree -> the energy [J, T] its joints store beyond their linear springs, of q [T, n]
    # (a nonlinear neck's: crashlab.model.neck.NeckLaw.extra_energy)
    joint_energy: dict[str, Callable[[np.ndarray, Tree], np.ndarray]] = field(
        default_factory=dict
    )
    # tree -> the power [W, T] its joints' nonlinear laws take out, of q, q_t [T, n] (a
    # hysteretic neck's: crashlab.model.neck.NeckLaw.extra_dissipation_rate)
    joint_dissipation: dict[str, Callable[[np.ndarray, np.ndarray, Tree], np.ndarray]] = field(
        default_factory=dict
    )
    notes: dict[str, str] = field(default_factory=dict)  # the parts' lines in the solver stats

    @property
    def outputs(self) -> dict[str, tuple[str, ...]]:
        """The names of the columns each part records, by part, in declaration order."""
        names: dict[str, tuple[str, ...]] = {}
        for record in self.records:
            names[record.part] = names.get(record.part, ()) + tuple(c.name for c in record.columns)
        return names

    @property
    def clock(self) -> str:
        """The sensor whose first column is the solver's time grid: the first tree's
        coordinates (every tree's are recorded every step)."""
        return f"{next(iter(self.trees))}_q"
