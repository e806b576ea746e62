"""Contacts, belts and the wheel-road contacts as one Exudyn object, evaluated from the trees'
coordinates (issue 13).

Each force element acts between points fixed to links of the kinematic trees. Until issue 13
every element was an Exudyn connector between two ``MarkerKinematicTreeRigid`` markers; Exudyn
evaluates every marker's tree kinematics and Jacobian on its own, and the 17 connectors of the
rear 33 km/h model took about 240 of the 325 microseconds of a residual. Here the link frames
of every tree are computed once per residual (planar trees: a few float operations per link),
every element's force follows from them, and its generalized forces (the transposed point
Jacobian times the force) go to one ``ObjectGenericODE2`` over all tree nodes.

The formulas are the connectors' own, so the equations are unchanged:

- a **spring element** (contact, belt) is Exudyn's spring-damper between a far point and a
  point: length L = |p - p_far|, rate L' = (v - v_far) . n with n = (p - p_far) / L, a
  tension T(L - L0, L') that pulls the point toward the far point (force -T n on the point,
  +T n on the far point);
- a **road element** is Exudyn's Cartesian spring-damper from the ground origin to a wheel
  centre: its force function gets the wheel centre's position and velocity and returns the
  connector force f; the wheel gets -f.

After the solve :meth:`ForceElements.record` turns the stored coordinates into the same
arrays the connectors' sensors gave (force and length, or force and displacement vectors), so
the signals are computed as before.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

Tension = Callable[[float, float], float]  # (L - L0 [m], L' [m/s]) -> tension [N]
# (t [s], x, y [m], vx, vy [m/s]) of the wheel centre -> connector force (fx, fy) [N]
RoadForce = Callable[[float, float, float, float, float], tuple[float, float]]

PRISMATIC_X, PRISMATIC_Y, REVOLUTE = 0, 1, 2


@dataclass(frozen=True)
class Anchor:
    """A point fixed to a link: tree ``tree`` (its name), link index, position in the link's
    joint frame [m]."""

    tree: str
    link: int
    local: tuple[float, float]


@dataclass(frozen=True)
class SpringElement:
    """A spring-damper between ``far`` and ``point`` with reference length [m].

    ``patch``: a bounded contact's (foot anchor, low, high): the tension acts only while the
    point's slide from the foot along the tangent (the normal turned +90 deg) lies within
    [low, high] [m], except while the model settles (``settling``).
    """

    name: str
    far: Anchor
    point: Anchor
    reference: float
    tension: Tension
    patch: tuple[Anchor, float, float] | None = None
    touching_only: bool = False  # zero tension while L >= L0 (a contact): skip the rest


@dataclass(frozen=True)
class RoadElement:
    """A wheel centre held by the road (see the module doc)."""

    name: str
    wheel: Anchor
    force: RoadForce


@dataclass
class _TreeSpec:
    """A tree's constant data in plain floats, for the residual."""

    start: int  # index of its first coordinate in the object's coordinate vector
    base: tuple[float, float]
    parent: list[int]
    joint: list[int]
    offset: list[tuple[float, float]]
    rotation: list[float]
    chain: list[list[int]]  # each link's ancestors, itself first
    # per link, its ancestors (itself first) as (coordinate index, link, revolute?)
    columns: list[list[tuple[int, int, bool]]] = field(default_factory=list)


def _joint_code(joint: exu.JointType) -> int:
    if joint == exu.JointType.PrismaticX:
        return PRISMATIC_X
    if joint == exu.JointType.PrismaticY:
        return PRISMATIC_Y
    if joint == exu.JointType.RevoluteZ:
        return REVOLUTE
    raise ValueError(f"joint type {joint} is not planar")


class ForceElements:
    """The model's spring and road elements and the Exudyn object that applies them."""

    def __init__(self, trees: dict, settling_key: str):
        self.trees = trees  # name -> crashlab.model.assembly.Tree, in the system's order
        self.springs: list[SpringElement] = []
        self.roads: list[RoadElement] = []
        self.settling_key = settling_key
        self.object_number: int | None = None
        self._specs: dict[str, _TreeSpec] = {}
        self._plan: list = []
        self.size = 0

    @property
    def names(self) -> list[str]:
        return [e.name for e in self.springs] + [e.name for e in self.roads]

    def add_spring(self, element: SpringElement) -> None:
        self.springs.append(element)

    def add_road(self, element: RoadElement) -> None:
        self.roads.append(element)

    # ---- into the system ------------------------------------------------------------------
    def add_to_system(self, mbs: exu.MainSystem, tree_nodes: dict[str, int]) -> None:
        """One ObjectGenericODE2 over every tree node (in the trees' order) whose force user
        function returns all elements' generalized forces; nothing when there are none."""
        start = 0
        for name, tree in self.trees.items():
            links = tree.links
            chains = []
            for i in range(len(links)):
                chain, j = [], i
                while j >= 0:
                    chain.append(j)
                    j = links[j].parent
                chains.append(chain)
            self._specs[name] = _TreeSpec(
                start=start,
                base=(float(tree.base[0]), float(tree.base[1])),
                parent=[link.parent for link in links],
                joint=[_joint_code(link.joint) for link in links],
                offset=[tuple(float(v) for v in tree.joint_offset(i)) for i in range(len(links))],
                rotation=[float(link.rotation) for link in links],
                chain=chains,
                columns=[
                    [(start + j, j, links[j].joint == exu.JointType.RevoluteZ) for j in chain]
                    for chain in chains
                ],
            )
            start += len(links)
        self.size = start
        # per tree: (name, base, per link (parent, joint, offset x, y, rotation, coordinate))
        self._plan = [
            (
                name,
                spec.base,
                [
                    (
                        spec.parent[i],
                        spec.joint[i],
                        *spec.offset[i],
                        spec.rotation[i],
                        spec.start + i,
                    )
                    for i in range(len(spec.parent))
                ],
            )
            for name, spec in self._specs.items()
        ]
        if not self.springs and not self.roads:
            return
        self.object_number = mbs.AddObject(
            eii.ObjectGenericODE2(
                name="force_elements",
                nodeNumbers=[tree_nodes[name] for name in self.trees],
                forceUserFunction=self._user_function(),
                visualization=eii.VObjectGenericODE2(show=False),
            )
        )

    def _user_function(self):
        specs = self._specs
        springs, roads = self.springs, self.roads
        size = self.size
        key = self.settling_key
        frames = self._frames

        def force(mbs, t, item, q, q_t):
            out = [0.0] * size
            fr = frames(q, q_t)
            settling = mbs.variables.get(key, False)
            for e in springs:
                _spring(e, fr, specs, out, settling)
            for r in roads:
                _road(r, t, fr, specs, out)
            return out

        return force

    def _frames(
        self, q, q_t, only: frozenset[str] | None = None
    ) -> dict[str, tuple[list[float], ...]]:
        """Per tree (those in ``only``, else all): link origin x, y, angle cosine, sine, origin
        velocity x, y, angular velocity, and each link's joint axis (x, y) (prismatic) in the
        model frame."""
        q = q.tolist() if hasattr(q, "tolist") else list(q)  # plain floats: faster below
        q_t = q_t.tolist() if hasattr(q_t, "tolist") else list(q_t)
        cos, sin = math.cos, math.sin
        out = {}
        for name, (bx, by), links in self._plan:
            if only is not None and name not in only:
                continue
            n = len(links)
            ox, oy, cs, sn = [0.0] * n, [0.0] * n, [1.0] * n, [0.0] * n
            vx, vy, w, ax, ay = [0.0] * n, [0.0] * n, [0.0] * n, [0.0] * n, [0.0] * n
            angle = [0.0] * n
            for i, (p, joint, jx, jy, rotation, k) in enumerate(links):
                if p < 0:
                    px, py, pa, pc, ps, pvx, pvy, pw = bx, by, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0
                else:
                    px, py, pa, pc, ps = ox[p], oy[p], angle[p], cs[p], sn[p]
                    pvx, pvy, pw = vx[p], vy[p], w[p]
                rx = pc * jx - ps * jy
                ry = ps * jx + pc * jy
                x, y = px + rx, py + ry
                ux, uy = pvx - pw * ry, pvy + pw * rx
                a = pa + rotation
                qi, qdi = q[k], q_t[k]
                if joint == REVOLUTE:
                    a += qi
                    c, s = cos(a), sin(a)
                    wi = pw + qdi
                else:
                    if a == pa:
                        c, s = pc, ps
                    else:
                        c, s = cos(a), sin(a)
                    if joint == PRISMATIC_X:
                        axx, axy = c, s
                    else:
                        axx, axy = -s, c
                    ax[i], ay[i] = axx, axy
                    x += qi * axx
                    y += qi * axy
                    # the slider's own motion, plus its frame's rotation carrying the offset
                    ux += qdi * axx - pw * axy * qi
                    uy += qdi * axy + pw * axx * qi
                    wi = pw
                ox[i], oy[i], angle[i], cs[i], sn[i] = x, y, a, c, s
                vx[i], vy[i], w[i] = ux, uy, wi
            out[name] = (ox, oy, cs, sn, vx, vy, w, ax, ay)
        return out

    # ---- after the solve ------------------------------------------------------------------
    def record(self, sensors: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The connectors' sensor arrays from the stored coordinates (time in column 0):
        spring ``name`` (tension [N]) and ``name_length`` (L [m]); road ``name`` (connector
        force vector [N], 3 columns) and ``name_length`` (displacement from the ground
        origin [m], 3 columns)."""
        from crashlab.model.kinematics import tree_frames  # it imports the assembly

        key = next(iter(self.trees))
        time = sensors[f"{key}_q"][:, 0]
        steps = min(len(sensors[f"{n}_q"]) for n in self.trees)
        steps = min(steps, min(len(sensors[f"{n}_q_t"]) for n in self.trees))
        time = time[:steps]
        frames = {}
        for name, tree in self.trees.items():
            q = sensors[f"{name}_q"][:steps, 1:]
            q_t = sensors[f"{name}_q_t"][:steps, 1:]
            frames[name] = tree_frames(tree, q, q_t)
        out = {}
        # a blown-up run (inf or NaN coordinates, reported by the solve) records NaN quietly
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            for e in self.springs:
                far, v_far = self._point_series(frames, e.far)
                point, v_point = self._point_series(frames, e.point)
                d = point - far
                length = np.hypot(d[:, 0], d[:, 1])
                rate = np.sum((v_point - v_far) * d, axis=1) / length
                delta = length - e.reference
                tension = np.zeros(steps)
                on = np.ones(steps, dtype=bool)
                if e.touching_only:
                    on = delta < 0.0
                if e.patch is not None:
                    foot, _ = self._point_series(frames, e.patch[0])
                    off = point - foot
                    along = off[:, 0] * -d[:, 1] + off[:, 1] * d[:, 0]
                    slide = along / length
                    on &= (slide >= e.patch[1]) & (slide <= e.patch[2])
                for k in np.flatnonzero(on):
                    tension[k] = e.tension(float(delta[k]), float(rate[k]))
                out[e.name] = np.column_stack([time, tension])
                out[f"{e.name}_length"] = np.column_stack([time, length])
            for r in self.roads:
                position, velocity = self._point_series(frames, r.wheel)
                force = np.zeros((steps, 3))
                for k in range(steps):
                    force[k, :2] = r.force(
                        float(time[k]),
                        position[k, 0],
                        position[k, 1],
                        velocity[k, 0],
                        velocity[k, 1],
                    )
                out[r.name] = np.column_stack([time, force])
                out[f"{r.name}_length"] = np.column_stack([time, position, np.zeros(steps)])
        return out

    def _point_series(self, frames: dict, anchor: Anchor) -> tuple[np.ndarray, np.ndarray]:
        """Position and velocity [T, 2] of an anchor from the trees' frames over time."""
        f = frames[anchor.tree]
        i = anchor.link
        c, s = np.cos(f.angle[i]), np.sin(f.angle[i])
        lx, ly = anchor.local
        r = np.column_stack([c * lx - s * ly, s * lx + c * ly])
        position = f.origin[i] + r
        w = f.angular_velocity[i][:, None]
        velocity = f.velocity[i] + w * np.column_stack([-r[:, 1], r[:, 0]])
        return position, velocity

    def length(self, mbs: exu.MainSystem, name: str) -> float:
        """Spring element ``name``'s length L [m] at the system's current state."""
        e = next(e for e in self.springs if e.name == name)
        q = mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Current)
        # called after every step (the touch-down event): only the element's two trees, and
        # velocities are not needed for a length
        fr = self._frames(q, q, frozenset((e.far.tree, e.point.tree)))
        x0, y0, _, _ = _position(fr, e.far)
        x1, y1, _, _ = _position(fr, e.point)
        return math.hypot(x1 - x0, y1 - y0)

    def state(self, mbs: exu.MainSystem) -> dict[str, tuple[float, np.ndarray, np.ndarray]]:
        """Every spring element at the system's current state: (tension [N], far point,
        point [m, model frame])."""
        q = mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Current)
        q_t = mbs.systemData.GetODE2Coordinates_t(exu.ConfigurationType.Current)
        fr = self._frames(q, q_t)
        settling = mbs.variables.get(self.settling_key, False)
        out = {}
        for e in self.springs:
            x0, y0, _, _ = _position(fr, e.far)
            x1, y1, _, _ = _position(fr, e.point)
            tension = _spring(e, fr, self._specs, None, settling)
            out[e.name] = (tension, np.array([x0, y0]), np.array([x1, y1]))
        return out


def _position(fr, anchor: Anchor) -> tuple[float, float, float, float]:
    """Position (x, y) of an anchor and its lever (rx, ry) from the link origin [m]."""
    ox, oy, cs, sn = fr[anchor.tree][:4]
    i = anchor.link
    lx, ly = anchor.local
    c, s = cs[i], sn[i]
    rx, ry = c * lx - s * ly, s * lx + c * ly
    return ox[i] + rx, oy[i] + ry, rx, ry


def _velocity(fr, anchor: Anchor, rx: float, ry: float) -> tuple[float, float]:
    f = fr[anchor.tree]
    i = anchor.link
    w = f[6][i]
    return f[4][i] - w * ry, f[5][i] + w * rx


def _apply(fr, specs, anchor: Anchor, x: float, y: float, fx: float, fy: float, out) -> None:
    """Generalized forces of the force (fx, fy) [N] at (x, y) on the anchor's link: the
    point Jacobian's columns are the prismatic axes and ez x (p - joint origin)."""
    f = fr[anchor.tree]
    ox, oy, ax, ay = f[0], f[1], f[7], f[8]
    for k, j, revolute in specs[anchor.tree].columns[anchor.link]:
        if revolute:
            out[k] += fy * (x - ox[j]) - fx * (y - oy[j])
        else:
            out[k] += fx * ax[j] + fy * ay[j]


def _spring(e: SpringElement, fr, specs, out, settling: bool) -> float:
    """The element's tension [N]; its generalized forces added to ``out`` (unless None)."""
    x0, y0, r0x, r0y = _position(fr, e.far)
    x1, y1, r1x, r1y = _position(fr, e.point)
    dx, dy = x1 - x0, y1 - y0
    length = math.sqrt(dx * dx + dy * dy)
    delta = length - e.reference
    if e.touching_only and delta >= 0.0:
        return 0.0
    if not length > 0.0:  # a blown-up state (NaN): the solver reports it
        return 0.0
    nx, ny = dx / length, dy / length
    if e.patch is not None and not settling:
        # the static settle: the occupant rests on its patches at design, but Newton's
        # iterates may stray off them; the unbounded plane brings them back (measured: the
        # sleds' settle went to a head 34 m below the car with the patches on)
        foot, low, high = e.patch
        fx_, fy_, _, _ = _position(fr, foot)
        slide = (x1 - fx_) * -ny + (y1 - fy_) * nx
        if not low <= slide <= high:
            return 0.0
    u0x, u0y = _velocity(fr, e.far, r0x, r0y)
    u1x, u1y = _velocity(fr, e.point, r1x, r1y)
    rate = (u1x - u0x) * nx + (u1y - u0y) * ny
    tension = e.tension(delta, rate)
    if tension != 0.0 and out is not None:
        fx, fy = tension * nx, tension * ny
        _apply(fr, specs, e.point, x1, y1, -fx, -fy, out)
        _apply(fr, specs, e.far, x0, y0, fx, fy, out)
    return tension


def _road(r: RoadElement, t: float, fr, specs, out) -> None:
    x, y, rx, ry = _position(fr, r.wheel)
    ux, uy = _velocity(fr, r.wheel, rx, ry)
    fx, fy = r.force(t, x, y, ux, uy)
    if fx != 0.0 or fy != 0.0:
        _apply(fr, specs, r.wheel, x, y, -fx, -fy, out)
