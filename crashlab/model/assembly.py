"""The shared state of a model being built: the Exudyn system, its trees and registries.

Parts (``crashlab.model.parts``) add their bodies, joints, forces and sensors here, and only
here. Two phases, in the order of the parts list:

1. **Bodies.** Parts add kinematic trees and links (``add_tree``, ``Tree.add``), rigid payload
   on links (``attach``), and name the surfaces and points others may act on
   (``add_surface``, ``add_site``: MJCF's geoms and sites). Nothing is in Exudyn yet.
2. **Forces.** The first marker or force element a part asks for puts every tree into the
   Exudyn system (Exudyn's ``ObjectKinematicTree`` takes its links at once); from then on a
   part that adds a link is refused. Parts add force elements (``add_contact``,
   ``add_spring``, ``add_road``: evaluated from the trees' coordinates, see
   ``crashlab.model.forces``), other Exudyn items, loads and sensors; each force element
   registers the law that gives its stored energy.

``finish`` adds the recorded coordinates and the force elements' object, assembles the system
and returns the frozen :class:`CrashModel` (Drake's ``Finalize``): after it nothing is added.

Exudyn's camelCase API stays in this module and in the parts.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from crashlab.errors import ModelError
from crashlab.model.contact import Bottoming, ContactDefaults, FoamCurve, contact_force
from crashlab.model.finished import (  # noqa: F401 (other modules import them from here)
    ConnectorLaw,
    CrashModel,
    HeadLoad,
    Patch,
)
from crashlab.model.forces import (
    Anchor,
    ForceElements,
    RoadElement,
    RoadForce,
    SpringElement,
    Tension,
)
from crashlab.model.geometry import CabinGeometry, VehicleGeometry
from crashlab.model.headrest import HeadrestController
from crashlab.model.pulse import Pulse
from crashlab.model.record import (
    SECTIONS,
    Column,
    Drive,
    Events,
    Record,
    Summary,
    SummaryValues,
    Values,
)
from crashlab.model.topology import (  # noqa: F401 (the parts import them from here)
    Drawing,
    Guide,
    Shape,
    Site,
    Surface,
)
from crashlab.model.tree import (  # noqa: F401 (the parts import them from here)
    Link,
    Payload,
    Tree,
    _inertia,
    combine,
    v3,
)

# Far point behind each contact surface: the spring-damper length between it and the contact
# point is the gap to second order in sliding (error s^2 / 2L: 0.1 m slide -> 0.1 mm).
FAR_DISTANCE = 50.0
# Penalty that holds the vehicles' x while the occupant settles [N/m].
SETTLE_HOLD_STIFFNESS = 1.0e8
# mbs.variables key that is True during the static settle (crashlab.solve.settle): bounded
# contacts then act as unbounded planes
SETTLING = "crashlab_settling"
# mbs.variables key that is True during either settle, static or dynamic: time then runs over
# the settle's own 0-1 s, and prescribed motions (the sled's pulse) hold their t = 0 state
AT_REST = "crashlab_at_rest"

ContactLaw = Callable[[float, float], float]  # (penetration [m], rate [m/s]) -> push [N]


def contact_tension(
    stiffness: float,
    damping: float,
    width: float,
    kind: str,
    law: ContactLaw | None = None,
    bottoming: Bottoming | None = None,
) -> Tension:
    """Tension [N] of a contact's spring element (its length minus the reference is the gap
    [m]): Eq. 14 (with ``bottoming`` when given), or ``law`` (a foam pad's curve) when given.
    A contact pushes: the tension is minus the compressive force."""
    if law is not None:

        def tension(gap: float, gap_rate: float) -> float:
            return -law(-gap, -gap_rate)

        return tension

    def eq14(gap: float, gap_rate: float) -> float:  # one call less in every residual
        return -contact_force(-gap, -gap_rate, stiffness, damping, width, kind, bottoming)

    return eq14


class Assembly:
    """A model being built from parts; the only state parts share (see the module doc).

    ``cabin`` is the seat and occupant design geometry in the model frame, ``vehicle_cabin``
    the same in vehicle 1's frame (origin at its CG), ``struck_cg`` vehicle 1's CG in the model
    frame [m]; without a vehicle to carry the cabin (a T1-driven neck) ``vehicle`` and
    ``vehicle_cabin`` are None and ``cabin`` is in its own design frame. ``settings`` are the
    run's solver and output settings, carried to the model.
    """

    def __init__(
        self,
        settings: Any,
        vehicle: VehicleGeometry | None,
        vehicle_cabin: CabinGeometry | None,
        cabin: CabinGeometry,
        struck_cg: np.ndarray,
        gravity: float,
    ):
        self.settings = settings
        self.vehicle, self.vehicle_cabin, self.cabin = vehicle, vehicle_cabin, cabin
        self.struck_cg = struck_cg
        self.gravity = gravity
        self.system = exu.SystemContainer()
        self._mbs = self.system.AddSystem()
        self.trees: dict[str, Tree] = {}
        self.tree_objects: dict[str, int] = {}
        self.tree_nodes: dict[str, int] = {}
        self.surfaces: dict[str, Surface] = {}
        self.sites: dict[str, Site] = {}
        self.guides: dict[str, Guide] = {}
        self.shapes: dict[str, Shape] = {}
        self.forces = ForceElements(self.trees, SETTLING)
        self.laws: dict[str, ConnectorLaw] = {}
        self.head_loads: list[HeadLoad] = []
        self.sensors: dict[str, int] = {}
        self.params: dict[str, Any] = {}
        self.records: list[Record] = []
        self.events: dict[str, Any] = {}
        self.drives: list[Drive] = []
        self.summaries: list[Summary] = []
        self.notes: dict[str, str] = {}
        self.contacts: dict[str, tuple[str, str]] = {}
        self.part = ""  # the part being added (set by crashlab.model.build)
        # the contacts' shared settings (set by crashlab.model.build from the scenario)
        self.contact_defaults = ContactDefaults("none", 0.0)
        self.settle_hold: list[tuple[str, int]] = []
        # tree -> link -> its coordinate at the settle's start / its velocity at the run's
        self.initial_coordinates: dict[str, dict[str, float]] = {}
        self.initial_velocity: dict[str, dict[str, float]] = {}
        # the headrest's controller, shared by the actuator parts (the model carries it in its
        # trigger event, crashlab.model.record.Trigger)
        self.controller: HeadrestController | None = None
        # +1 the striker heads +x (rear impact), -1 -x (frontal): the striker part sets it
        self.striker_direction = 1.0
        self.sled_pulse: Pulse | None = None
        self._ground: int | None = None
        self._finished = False
        # tree name -> its ObjectKinematicTree forceUserFunction, made from the closed tree,
        # and the energy those forces store (CrashModel.joint_energy)
        self.tree_forces: dict[str, Callable[[Tree], Callable]] = {}
        self.joint_energy: dict[str, Callable[[np.ndarray, Tree], np.ndarray]] = {}
        self.joint_dissipation: dict[str, Callable[..., np.ndarray]] = {}  # and take out

    @property
    def mbs(self) -> exu.MainSystem:
        """The Exudyn system, for items no registry holds (constraints, loads); asking for it
        ends the bodies phase (every tree goes into the system)."""
        if self._ground is None or self._finished:
            self._close_bodies()
        return self._mbs

    # ---- bodies ---------------------------------------------------------------------------
    def add_tree(self, tree: Tree) -> Tree:
        """Register a kinematic tree (its links may still be added until forces start)."""
        self._check_open()
        if self._ground is not None:
            raise ModelError(f"tree {tree.name!r} added after forces: bodies come first")
        if tree.name in self.trees:
            raise ModelError(f"two parts add a tree named {tree.name!r}")
        self.trees[tree.name] = tree
        return tree

    def attach(self, tree: str, link: str, mass: float, com: np.ndarray, inertia: float) -> None:
        """Join a rigid mass [kg] with its COM [m, link frame] and I_zz [kg m^2] to a link."""
        target = self.trees[tree].links[self.trees[tree].index[link]]
        if target.payload is None or self.trees[tree].closed:
            raise ModelError(f"{tree}.{link} takes no attached masses (or is already built)")
        target.payload.append((mass, com, inertia))

    def link_mass(self, tree: str, link: str) -> float:
        """Mass [kg] of a link including what is attached to it so far."""
        target = self.trees[tree].links[self.trees[tree].index[link]]
        return combine(target.payload)[0] if target.payload else target.mass

    def add_surface(self, name: str, surface: Surface) -> None:
        self._unique(name, self.surfaces, "surface")
        self.surfaces[name] = surface

    def add_site(self, name: str, site: Site) -> None:
        self._unique(name, self.sites, "site")
        self.sites[name] = site

    def add_guide(self, name: str, guide: Guide) -> None:
        """A link's straight travel, for the drawing (``Drawing.guides``)."""
        self._unique(name, self.guides, "guide")
        self.guides[name] = guide

    def add_shape(self, name: str, shape: Shape) -> None:
        """A body's or pad's outline, for the drawing and the outline check (``Drawing.shapes``)."""
        self._unique(name, self.shapes, "shape")
        self.shapes[name] = shape

    # ---- forces ---------------------------------------------------------------------------
    def marker(self, tree: str, link: str, point: np.ndarray) -> int:
        """Rigid marker at ``point`` (model frame at design) on ``link`` of ``tree``."""
        mbs = self.mbs
        t = self.trees[tree]
        return mbs.AddMarker(
            eii.MarkerKinematicTreeRigid(
                objectNumber=self.tree_objects[tree],
                linkNumber=t.index[link],
                localPosition=v3(t.local(link, point)),
            )
        )

    def coordinate_marker(self, tree: str, link: str) -> int:
        """Marker on the joint coordinate of ``link`` of ``tree``."""
        return self.mbs.AddMarker(
            eii.MarkerNodeCoordinate(
                nodeNumber=self.tree_nodes[tree], coordinate=self.trees[tree].index[link]
            )
        )

    def anchor(self, tree: str, link: str, point: np.ndarray) -> Anchor:
        """A point at ``point`` (model frame at design) fixed to ``link`` of ``tree``."""
        t = self.trees[tree]
        x, y = t.local(link, point)
        return Anchor(tree, t.index[link], (float(x), float(y)))

    def add_spring(
        self,
        name: str,
        far: Anchor,
        point: Anchor,
        reference: float,
        tension: Tension,
        law: ConnectorLaw,
        patch: tuple[Anchor, float, float] | None = None,
    ) -> None:
        """A spring-damper force element from ``far`` to ``point`` (see
        ``crashlab.model.forces``); ``law`` gives its stored energy (recorded as ``name``:
        tension [N], ``name_length`` [m])."""
        self._check_forces(name)
        self.forces.add_spring(
            SpringElement(
                name, far, point, reference, tension, patch, touching_only=law.kind == "contact"
            )
        )
        self.laws[name] = law
        # its force is the adding part's column: compressive positive for a contact, holding
        # the occupant back for a belt (its far anchor is ahead); the elements report tension
        sign = -1.0  # a contact's push, a far-ahead belt's hold: minus the element's tension
        if law.kind == "contact":
            column = Column(name, "N", f"compressive force of {name.removeprefix('contact_')}")
        else:
            column = Column(f"{name}_force", "N", f"tension of {name}")
            sign = 1.0 if law.kind == "strap" else -1.0  # a strap's tension is its pull
        self.add_record("force", (column,), lambda rec: [sign * rec.sensors[name][: rec.steps, 1]])

    def add_road(
        self, name: str, tree: str, link: str, point: np.ndarray, force: RoadForce, law
    ) -> None:
        """A road force element on the wheel centre ``point`` (see ``crashlab.model.forces``)."""
        self._check_forces(name)
        self.forces.add_road(RoadElement(name, self.anchor(tree, link, point), force))
        self.laws[name] = law

    def _check_forces(self, name: str) -> None:
        self._close_bodies()  # forces come after bodies: the trees are closed
        self._unique(name, self.laws, "force element")

    def add_contact(
        self,
        name: str,
        surface: Surface,
        site: Site,
        stiffness: float,
        damping: float,
        smoothing_width: float | None = None,
        smoothing: str | None = None,
        curve: FoamCurve | None = None,
        bottoming: Bottoming | None = None,
    ) -> None:
        """Eq. 14 contact of ``site`` (a point or a sphere) with ``surface`` (stiffening by
        ``bottoming`` when given), or the foam law of ``curve`` when given (stiffness and
        damping then unused, and ``bottoming`` None: a curve carries its own); pushes only.
        The smoothing is the contacts' default set (``contact_defaults``) unless given.

        A contact on the occupant's head is registered as a head load (upper-neck loads).
        """
        plane, point, radius = surface.plane, site.point, site.radius
        # the far point sits behind the contact point's foot on the surface, so the
        # spring length is the gap exactly at design and to second order in sliding
        gap = float(np.dot(point - plane.point, plane.normal)) - radius
        if gap < -1e-9:
            raise ModelError(
                f"impossible geometry: {name.removeprefix('contact_')} starts "
                f"{-1000 * gap:.1f} mm inside its contact surface (check interior.* and "
                "occupant.* dimensions)"
            )
        foot = point - (gap + radius) * plane.normal
        far = foot - FAR_DISTANCE * plane.normal
        defaults = self.contact_defaults
        width = defaults.smoothing_width if smoothing_width is None else smoothing_width
        kind = defaults.smoothing if smoothing is None else smoothing
        k, c = stiffness, damping
        far_anchor = self.anchor(surface.tree, surface.link, far)
        point_anchor = self.anchor(site.tree, site.link, point)
        push = None if curve is None else curve.contact_force
        patch = None
        bounds = None
        if surface.extent is not None:
            # the extent is measured from the plane's point; the element measures the slide
            # from this point's foot. On a patch only: an infinite plane would catch the chin
            # behind the chest in extension, or the head on the seat back's plane above it
            tangent = np.array([-plane.normal[1], plane.normal[0]])
            offset = float(np.dot(foot - plane.point, tangent))
            extent = (surface.extent[0] - offset, surface.extent[1] - offset)
            bounds = (self.anchor(surface.tree, surface.link, foot), extent[0], extent[1])
            patch = Patch(
                surface.tree, surface.link, far, foot, site.tree, site.link, point, extent
            )
        law = ConnectorLaw(
            "contact",
            k,
            FAR_DISTANCE + radius,
            width,
            kind,
            bounded=surface.extent is not None,
            curve=curve,
            patch=patch,
            bottoming=bottoming,
        )
        named = (_name_of(surface, self.surfaces), _name_of(site, self.sites))
        if None not in named:  # (the vehicles' contact uses unnamed ones)
            self.contacts[name] = named
        if (site.tree, site.link) == ("occupant", "head"):
            self.head_loads.append(HeadLoad(name, surface.tree, surface.link, far, point))
        self.add_spring(
            name,
            far_anchor,
            point_anchor,
            FAR_DISTANCE + radius,
            contact_tension(k, c, width, kind, push, bottoming),
            law,
            bounds,
        )

    def add_acceleration_sensor(self, name: str, tree: str, link: str, point: np.ndarray) -> int:
        """Sensor of the model-frame acceleration [m/s^2] of ``point`` (design position) on
        ``link``: kinematic, without gravity; stored every step."""
        self.mbs  # noqa: B018 (the trees must be in the system first)
        t = self.trees[tree]
        return self.add_sensor(
            name,
            eii.SensorKinematicTree(
                objectNumber=self.tree_objects[tree],
                linkNumber=t.index[link],
                localPosition=v3(t.local(link, point)),
                outputVariableType=exu.OutputVariableType.Acceleration,
                storeInternal=True,
                writeToFile=False,
            ),
        )

    def add_sensor(self, name: str, item: Any) -> int:
        """Add an Exudyn sensor (item interface object) recorded under ``name``."""
        self._unique(name, self.sensors, "sensor")
        self.sensors[name] = self.mbs.AddSensor(item)
        return self.sensors[name]

    def add_record(self, section: str, columns: tuple[Column, ...], values: Values) -> None:
        """Columns of the part being added, in ``section`` (``crashlab.model.record``), and
        the function that computes them from a ``crashlab.model.recording.Recording``, one
        array per column."""
        if section not in SECTIONS:
            raise ModelError(f"part {self.part!r}: unknown results section {section!r}")
        self.records.append(Record(self.part, section, tuple(columns), values))

    def add_drive(self, drive: Drive) -> None:
        """A prescribed motion's constraint whose work enters the energy balance."""
        self.drives.append(drive)

    def add_summary(self, values: SummaryValues) -> None:
        """Summary entries of the part being added (``crashlab.model.record.Summary``)."""
        self.summaries.append(Summary(self.part, values))

    def add_event(self, kind: str, event: Any) -> None:
        """A solver event (``trigger``, ``end_stop``, ``touch_down``, ``lock``, ``rest`` or
        ``time_zero``, see ``crashlab.model.record``), declared by a part's ``finish``; one
        of each kind."""
        if kind not in Events.__dataclass_fields__:
            raise ModelError(f"unknown solver event {kind!r}")
        if kind in self.events:
            raise ModelError(f"two parts declare the solver event {kind!r}")
        self.events[kind] = event

    # ---- finish ---------------------------------------------------------------------------
    def _drawing(self) -> Drawing:
        """The finished model's drawable geometry: what the parts added, and their design."""
        return Drawing(
            dict(self.surfaces),
            dict(self.sites),
            dict(self.contacts),
            cabin=self.vehicle_cabin,
            vehicle=self.vehicle,
            vehicle_1_cg=np.asarray(self.struck_cg, dtype=float),
            headings={name: tree.heading for name, tree in self.trees.items()},
            guides=dict(self.guides),
            shapes=dict(self.shapes),
        )

    def finish(self) -> CrashModel:
        """Record every tree's coordinates, add the force elements, assemble, freeze."""
        self._check_open()
        mbs = self.mbs
        sensors = {}
        for name in self.trees:
            for suffix, variable in (
                ("q", exu.OutputVariableType.Coordinates),
                ("q_t", exu.OutputVariableType.Coordinates_t),
                ("q_tt", exu.OutputVariableType.Coordinates_tt),
            ):
                sensors[f"{name}_{suffix}"] = eii.SensorNode(
                    nodeNumber=self.tree_nodes[name],
                    outputVariableType=variable,
                    storeInternal=True,
                    writeToFile=False,
                )
        for key, item in sensors.items():
            self.add_sensor(key, item)
        for name, make in self.tree_forces.items():
            mbs.SetObjectParameter(
                self.tree_objects[name], "forceUserFunction", make(self.trees[name])
            )
        self.forces.add_to_system(mbs, self.tree_nodes)
        mbs.Assemble()
        self._finished = True
        return CrashModel(
            system=self.system,
            mbs=mbs,
            cabin=self.cabin,
            vehicle=self.vehicle,
            trees=self.trees,
            tree_objects=self.tree_objects,
            tree_nodes=self.tree_nodes,
            forces=self.forces,
            sensors=self.sensors,
            settle_hold=self.settle_hold,
            initial_velocity=self.initial_velocity,
            gravity=self.gravity,
            settings=self.settings,
            drawing=self._drawing(),
            events=Events(**self.events),
            records=tuple(self.records),
            laws=self.laws,
            sled_pulse=self.sled_pulse,
            head_loads=self.head_loads,
            params=self.params,
            initial_coordinates=self.initial_coordinates,
            drives=tuple(self.drives),
            summaries=tuple(self.summaries),
            joint_energy=self.joint_energy,
            joint_dissipation=self.joint_dissipation,
            notes=self.notes,
        )

    # ---- internals ------------------------------------------------------------------------
    def _check_open(self) -> None:
        if self._finished:
            raise ModelError("the model is finished: no part can be added after finish()")

    @staticmethod
    def _unique(name: str, registry: dict, what: str) -> None:
        if name in registry:
            raise ModelError(f"two parts add a {what} named {name!r}")

    def _close_bodies(self) -> None:
        """Put every tree into the Exudyn system (once), then the ground."""
        self._check_open()
        if self._ground is not None:
            return
        for name, tree in self.trees.items():
            for link in tree.links:
                if link.payload is not None:
                    link.mass, link.com, link.inertia = combine(link.payload)
            tree.closed = True
            self.tree_objects[name], self.tree_nodes[name] = _add_tree(
                self._mbs, tree, self.gravity
            )
        self._ground = self._mbs.AddObject(eii.ObjectGround())


def _name_of(item: Any, registry: dict[str, Any]) -> str | None:
    return next((name for name, value in registry.items() if value is item), None)


def _add_tree(mbs: exu.MainSystem, tree: Tree, gravity: float) -> tuple[int, int]:
    links = tree.links
    n = len(links)
    node = mbs.AddNode(
        eii.NodeGenericODE2(
            numberOfODE2Coordinates=n,
            referenceCoordinates=[0.0] * n,
            initialCoordinates=[0.0] * n,
            initialCoordinates_t=[0.0] * n,
        )
    )
    transformations = []
    for link in links:
        c, s = math.cos(link.rotation), math.sin(link.rotation)
        transformations.append(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]))
    offsets = [v3(tree.joint_offset(i)) for i in range(n)]
    obj = mbs.AddObject(
        eii.ObjectKinematicTree(
            name=tree.name,
            nodeNumber=node,
            gravity=[0.0, -gravity, 0.0],
            baseOffset=v3(tree.base),
            jointTypes=[link.joint for link in links],
            linkParents=[link.parent for link in links],
            jointTransformations=exu.Matrix3DList(transformations),
            jointOffsets=exu.Vector3DList(offsets),
            linkInertiasCOM=exu.Matrix3DList([_inertia(link.inertia) for link in links]),
            linkCOMs=exu.Vector3DList([v3(link.com) for link in links]),
            linkMasses=[link.mass for link in links],
            jointPControlVector=[link.stiffness for link in links],
            jointDControlVector=[link.damping for link in links],
            jointPositionOffsetVector=[link.spring_zero for link in links],
            jointVelocityOffsetVector=[0.0] * n,
            visualization=eii.VObjectKinematicTree(show=False),
        )
    )
    return obj, node
