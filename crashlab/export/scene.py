"""A run as drawable geometry: vehicles, seat and occupant at every frame of its animation.

The drawing is made from what the model uses, its ``Drawing`` (``crashlab.model.topology``,
on the run's result): the head is the contact circle of its site's radius about its centre
of mass; the torso's back edge passes through its two backrest contact points (it is
``torso_depth`` deep, its axis in the middle); every contact surface on vehicle 1 that a
contact pairs with a point of the occupant is a pad whose front face is that surface. A
bounded surface (the headrest pad, the seat back) is drawn as its patch, exactly; an
unbounded plane (the cushion, the dashboard, the airbag) over the points that touch it, and
dotted beyond. A contact is a penalty spring: where it pushes, the occupant is inside the
surface by ``force / stiffness``, and the pad's face is drawn indented by exactly that (the
foam's compression), so nothing is hidden and nothing floats.

Every rigid part is placed from two recorded points of its body (``<point>_x``/``_z`` columns,
vehicle-1 frame); the vehicles from their recorded centres of mass, pitch and wheel centres.
The design geometry comes from one function, :func:`design_geometry`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from crashlab.errors import ExportError
from crashlab.model.geometry import CabinGeometry, VehicleGeometry
from crashlab.model.topology import Drawing
from crashlab.result import STICK_FIGURE_GROUPS

DEFAULT_FRAME_STEP = 0.005  # [s] of simulated time per frame
VEHICLE_1 = "vehicle_1"  # the tree whose frame the results' points are recorded in

# drawn sizes [m] of what the model treats as surfaces or points (their contact faces are the
# model's; only the blocks' depth behind them is chosen for the drawing)
BACKREST_DEPTH = 0.12
CUSHION_DEPTH = 0.12
HEADREST_DEPTH = 0.10
DASHBOARD_DEPTH = 0.30
AIRBAG_DEPTH = 0.25
PAD_DEPTH = 0.08  # a surface no style names (a new part's)
PLANE_MARGIN = 0.05  # [m] an unbounded plane is drawn this far beyond the points it touches
PLANE_REACH = 0.35  # [m] the dotted continuation of an unbounded plane beyond its pad
GUIDE_BELOW = 0.02  # [m] the headrest's guide is drawn this far below the pad's lower end
SHOWN_DEPTH = 0.12  # [m] of a pad's block the cabin's view holds at least
TAPER = 0.03  # [m] an indentation at a contact point fades out over this length of the face

COLOURS = {
    "vehicle_1": "#4c78a8",
    "vehicle_2": "#e45756",
    "seat": "#8c8c8c",
    "headrest": "#f58518",
    "headrest_active": "#d62728",
    "dashboard": "#6b6b6b",
    "airbag": "#eeca3b",
    "belt": "#2f2f2f",
    "body": "#9ecae9",
    "body_edge": "#1f4e79",
    "cursor": "#d62728",
}


@dataclass(frozen=True)
class PadStyle:
    """How a contact surface is drawn: the pad's name, its block's depth [m] and colour, and
    for an unbounded plane the cabin points (``CabinGeometry`` names) its face reaches to."""

    name: str
    depth: float
    colour: str
    reach: tuple[str, ...] = ()


# the model's surface names -> their drawing (any other surface: a grey pad of its own name)
PAD_STYLES = {
    "cushion": PadStyle(
        "cushion", CUSHION_DEPTH, COLOURS["seat"], ("pelvis_back", "cushion_front")
    ),
    "backrest_face": PadStyle("backrest", BACKREST_DEPTH, COLOURS["seat"]),
    "headrest_face": PadStyle("headrest", HEADREST_DEPTH, COLOURS["headrest"]),
    "dashboard_face": PadStyle("dashboard", DASHBOARD_DEPTH, COLOURS["dashboard"]),
    "airbag_face": PadStyle("airbag", AIRBAG_DEPTH, COLOURS["airbag"]),
}

# each moving link's two recorded points (its parts' outline columns), for its motion
LINK_POINTS = {
    (VEHICLE_1, "backrest"): ("backrest_pivot", "backrest_top"),
    (VEHICLE_1, "headrest"): ("headrest_bottom", "headrest_top"),
    ("occupant", "lower_body"): ("hpoint", "lumbar"),
    ("occupant", "upper_body"): ("lumbar", "neck_0"),
    ("occupant", "head"): ("neck_4", "head_cg"),
}


# --------------------------------------------------------------------------------------------
# geometry: where every part is at every frame
# --------------------------------------------------------------------------------------------
def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class RigidMotion:
    """A body's planar motion [T]: design point p goes to R(angle) (p - anchor) + position."""

    anchor: np.ndarray  # (2,) design position of the first recorded point [m]
    position: np.ndarray  # (T, 2) its recorded position [m]
    angle: np.ndarray  # (T,) rotation from the design posture [rad]

    def __post_init__(self) -> None:
        # every frame's rotation at once (apply and inverse are called ~20 times a frame)
        c, s = np.cos(self.angle), np.sin(self.angle)
        object.__setattr__(self, "_rotations", np.stack([c, -s, s, c], axis=-1).reshape(-1, 2, 2))

    def apply(self, points: np.ndarray, i: int) -> np.ndarray:
        """Design points (N, 2) [m] at frame ``i``."""
        r = self._rotations[i]
        return (np.asarray(points, dtype=float) - self.anchor) @ r.T + self.position[i]

    def inverse(self, points: np.ndarray, i: int) -> np.ndarray:
        """Points at frame ``i`` (N, 2) back to the body's design frame."""
        r = self._rotations[i]
        return (np.asarray(points, dtype=float) - self.position[i]) @ r + self.anchor


def _motion(cols: pd.DataFrame, a: str, b: str, design_a: np.ndarray, design_b: np.ndarray):
    """The motion of the body that carries recorded points ``a`` and ``b``."""
    pa = np.column_stack([cols[f"{a}_x"], cols[f"{a}_z"]])
    pb = np.column_stack([cols[f"{b}_x"], cols[f"{b}_z"]])
    d0 = np.asarray(design_b) - np.asarray(design_a)
    d = pb - pa
    angle = np.arctan2(d[:, 1], d[:, 0]) - math.atan2(d0[1], d0[0])
    return RigidMotion(np.asarray(design_a, dtype=float), pa, angle)


def _circle_depth(s: np.ndarray, centre_s: float, centre_n: float, radius: float) -> np.ndarray:
    """How far a circle (centre at face coordinates s, n; n > 0 outside) is inside the face."""
    inside = np.clip(radius**2 - (s - centre_s) ** 2, 0.0, None)
    surface = centre_n - np.sqrt(inside)
    return np.where((np.abs(s - centre_s) < radius) & (surface < 0), -surface, 0.0)


def _polygon_depth(s: np.ndarray, poly_s: np.ndarray, poly_n: np.ndarray) -> np.ndarray:
    """How far a closed polygon (vertices at face coordinates s, n; n > 0 outside) is inside
    the face at each s: minus its lowest boundary n there, where that is below the face."""
    if poly_n.min() > 1e-9:  # every vertex clear of the face (1 nm is far more than the
        return np.zeros_like(s)  # rounding of the edges' n below): nothing inside it
    s0, n0 = poly_s, poly_n
    # the next vertex of each (np.roll(-1), which costs several times more than this)
    s1, n1 = np.concatenate([s0[1:], s0[:1]]), np.concatenate([n0[1:], n0[:1]])
    lo, hi = np.minimum(s0, s1), np.maximum(s0, s1)
    span = np.where(hi > lo, s1 - s0, 1.0)
    t = (s[:, None] - s0[None, :]) / span[None, :]
    n = n0[None, :] + t * (n1 - n0)[None, :]
    on = (s[:, None] >= lo[None, :]) & (s[:, None] <= hi[None, :]) & (hi > lo)[None, :]
    lowest = np.where(on, n, np.inf).min(axis=1)
    return np.where(lowest < 0.0, -lowest, 0.0)


def _points_depth(s: np.ndarray, points_s: np.ndarray, points_n: np.ndarray) -> np.ndarray:
    """Inward depth of contact points (radius 0) on a face, linear between them, fading out
    over :data:`TAPER` beyond the outermost ones."""
    inside = np.clip(-np.asarray(points_n, dtype=float), 0.0, None)
    if not inside.any():
        return np.zeros_like(s)
    order = np.argsort(points_s)
    ps, pn = np.asarray(points_s)[order], inside[order]
    ps = np.concatenate([[ps[0] - TAPER], ps, [ps[-1] + TAPER]])
    pn = np.concatenate([[0.0], pn, [0.0]])
    return np.interp(s, ps, pn, left=0.0, right=0.0)


@dataclass
class Pad:
    """A seat or interior part: a block behind a contact face (design, vehicle-1 frame)."""

    name: str
    face: np.ndarray  # (2, 2) the face's ends [m]
    normal: np.ndarray  # outward unit normal of the face
    depth: float  # [m] of the block behind the face
    motion: RigidMotion | None  # None: fixed to vehicle 1's body
    colour: str
    dotted: bool = True  # draw the unbounded plane's continuation
    surface: str = ""  # the model's surface (``Drawing.surfaces``) it draws

    def __post_init__(self) -> None:
        # the face's axis, length, sample points and the block's back: the same every frame
        self.length = float(np.linalg.norm(self.face[1] - self.face[0]))
        self.axis = (self.face[1] - self.face[0]) / self.length
        self.samples = np.linspace(0.0, self.length, 25)
        self.back = self.face[::-1] - self.depth * self.normal
        reach = PLANE_REACH * self.axis
        self.line = np.array([self.face[0] - reach, self.face[1] + reach])
        self._along = self.face[0] + np.outer(self.samples, self.axis)  # the face, not indented

    def outline(self, i: int, indentation: Callable[[np.ndarray], np.ndarray] | None) -> np.ndarray:
        """Polygon (N, 2) at frame ``i``: the face (indented where pushed) and the block."""
        s = self.samples
        depth = indentation(s) if indentation is not None else np.zeros_like(s)
        depth = np.minimum(depth, 0.8 * self.depth)  # inward [m], at s along the face
        front = self._along - np.outer(depth, self.normal)
        poly = np.vstack([front, self.back])
        return self.motion.apply(poly, i) if self.motion is not None else poly

    def plane(self, i: int) -> np.ndarray:
        """The contact plane's line (2, 2) at frame ``i``, reaching beyond the pad."""
        return self.motion.apply(self.line, i) if self.motion is not None else self.line

    def to_face(self, points: np.ndarray, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Frame-``i`` points as face coordinates: s along the face, n outward (> 0 clear)."""
        local = self.motion.inverse(points, i) if self.motion is not None else np.asarray(points)
        rel = local - self.face[0]
        return rel @ self.axis, rel @ self.normal


def design_geometry(drawing: Drawing) -> tuple[CabinGeometry, VehicleGeometry]:
    """The cabin's (vehicle-1 frame) and the vehicles' design geometry of a finished model's
    drawing, exactly as the model was built from it (the one place the drawing reads the
    model's geometry). Raises ExportError for a drawing without it (a bare result)."""
    if drawing.cabin is None or drawing.vehicle is None:
        raise ExportError("the run's drawing has no design geometry to draw")
    return drawing.cabin, drawing.vehicle


def _interp_frame(th: pd.DataFrame, times: np.ndarray) -> dict[str, np.ndarray]:
    """Every numeric column linearly interpolated at the frame times [s]."""
    t = th["time"].to_numpy(dtype=float)
    out = {"time": times}
    for c in th.columns:
        if c != "time":
            v = th[c].to_numpy()
            if np.issubdtype(v.dtype, np.number):
                out[c] = np.interp(times, t, v.astype(float))
    return out


@dataclass
class Scene:
    """One run as drawable geometry at frame times ``times`` [s].

    Built from the finished model's ``drawing`` (design geometry, contact surfaces, sites and
    pairs) and the run's time histories (recorded points, vehicle motion, signals); ``label``
    names it in a side-by-side view. Without ``times``, frames are ``frame_step`` [s] apart;
    ``threshold`` is the trigger's (Eq. 13) [m/s^2], drawn on the sensor's plot.
    """

    drawing: Drawing
    histories: pd.DataFrame  # the run's time histories (SI), any sample rate
    trigger_time: float | None
    label: str
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    frame_step: float = DEFAULT_FRAME_STEP
    threshold: float | None = None

    def __post_init__(self) -> None:
        self.cabin, self.vehicle = design_geometry(self.drawing)
        if self.times.size == 0:
            step = float(self.frame_step)
            end = self.finite_end()
            self.times = np.arange(0.0, end + 0.5 * step, step) if end >= 0 else np.zeros(0)
        self.frames = _interp_frame(self.histories, self.times)
        self.motions = self._motions()
        self.pads = self._pads()
        self._contacts: dict[int, np.ndarray] = {}
        self._shapes: dict[str, tuple] = {}  # shape(): each declared outline's constants
        self._touching: dict[str, tuple] = {}  # pad_outline(): each pad's sites by kind
        self._silhouettes: dict[str, np.ndarray] = {}  # vehicle_outline(): each body's shape

    def design(self, point: np.ndarray) -> np.ndarray:
        """A model-frame design point [m] in vehicle 1's frame (the recorded points')."""
        return np.asarray(point, dtype=float) - self.drawing.vehicle_1_cg

    def _motions(self) -> dict[tuple[str, str], RigidMotion | None]:
        """Each link's motion (tree, link), from two recorded points of it; vehicle 1's body
        is the frame itself (None)."""
        c, d = self.cabin, self.drawing
        design = {"backrest_pivot": c.backrest_pivot, "backrest_top": c.backrest_top,
                  "hpoint": c.hpoint, "lumbar": c.lumbar, "neck_0": c.t1,
                  "neck_4": c.neck_joints[-1], "head_cg": c.head_com}  # fmt: skip
        pad = d.patch("headrest_face") if "headrest_face" in d.surfaces else None
        if pad is not None:  # the pad's outline points are its ends
            design["headrest_bottom"], design["headrest_top"] = (self.design(p) for p in pad)
        motions: dict[tuple[str, str], RigidMotion | None] = {(VEHICLE_1, "vehicle_1_body"): None}
        for key, (a, b) in LINK_POINTS.items():  # KeyError: histories without the points
            if a in design and b in design:
                motions[key] = _motion(self.frames, a, b, design[a], design[b])
        return motions

    def finite_end(self) -> float:
        """The last time [s] up to which every drawn point is finite (a run that blew up
        has NaN from its failure on), -1 if none is."""
        th = self.histories
        points = [p for pts in STICK_FIGURE_GROUPS.values() for p in pts if f"{p}_x" in th]
        values = th[[f"{p}_{a}" for p in points for a in ("x", "z")]].to_numpy(dtype=float)
        # a blow-up runs through huge finite values before NaN: 1 km is no crash position
        ok = np.isfinite(values).all(axis=1) & (np.abs(values) < 1e3).all(axis=1)
        if not ok.any():
            return -1.0
        bad = np.nonzero(~ok)[0]
        last = (bad[0] - 1) if bad.size else len(ok) - 1
        return float(th["time"].iloc[last]) if last >= 0 else -1.0

    def __len__(self) -> int:
        return len(self.times)

    # ---- the parts ---------------------------------------------------------------------------
    def touching(self, surface: str) -> list[str]:
        """The sites the model's contacts press onto ``surface``, in the drawing's order."""
        return [site for s, site in self.drawing.contacts.values() if s == surface]

    def _pads(self) -> dict[str, Pad]:
        """A pad for every surface on vehicle 1 that a contact pairs with a point of another
        tree (the occupant): its face the surface's patch, or for an unbounded plane the span
        of the points that touch it (and its style's cabin points) and a margin."""
        pads = {}
        for name, surface in self.drawing.surfaces.items():
            sites = [s for s in self.touching(name) if self.drawing.sites[s].tree != VEHICLE_1]
            key = (surface.tree, surface.link)
            if surface.tree != VEHICLE_1 or not sites or key not in self.motions:
                continue
            style = PAD_STYLES.get(name, PadStyle(name, PAD_DEPTH, COLOURS["dashboard"]))
            plane = surface.plane
            tangent = np.array([-plane.normal[1], plane.normal[0]])
            patch = self.drawing.patch(name)
            if patch is None:
                face = self._span(plane.point, tangent, sites, style.reach)
            else:
                face = np.array([self.design(p) for p in patch])
            pads[style.name] = Pad(style.name, face, np.asarray(plane.normal, dtype=float),
                                   style.depth, self.motions[key], style.colour,
                                   dotted=patch is None, surface=name)  # fmt: skip
        return pads

    def _span(
        self, point: np.ndarray, tangent: np.ndarray, sites: list[str], reach: tuple[str, ...]
    ) -> np.ndarray:
        """The drawn face (2, 2) [m] of an unbounded plane through ``point`` (model frame):
        along ``tangent`` over the design positions of the touching ``sites`` (each with its
        radius) and the cabin points ``reach``, :data:`PLANE_MARGIN` beyond."""
        origin = self.design(point)
        ends = []
        for name in sites:
            site = self.drawing.sites[name]
            along = float(np.dot(self.design(site.point) - origin, tangent))
            ends += [along - site.radius, along + site.radius]
        ends += [float(np.dot(getattr(self.cabin, p) - origin, tangent)) for p in reach]
        low, high = min(ends) - PLANE_MARGIN, max(ends) + PLANE_MARGIN
        return np.array([origin + low * tangent, origin + high * tangent])

    def point(self, name: str, i: int) -> np.ndarray:
        f = self.frames
        return np.array([f[f"{name}_x"][i], f[f"{name}_z"][i]])

    def site(self, name: str, i: int) -> np.ndarray:
        """The model's site ``name`` at frame ``i`` [m], vehicle-1 frame (moved with its
        link)."""
        site = self.drawing.sites[name]
        motion = self.motions[(site.tree, site.link)]
        design = self.design(site.point)[None, :]
        return (motion.apply(design, i) if motion is not None else design)[0]

    def shape(self, name: str, i: int) -> np.ndarray | None:
        """The outline the parts declared as ``name`` (``Drawing.shapes``: the head's braincase
        and jaw, the torso) at frame ``i`` [m], vehicle-1 frame, moved with its two recorded
        carrier points as the outline check moves it; None when no part declared it."""
        carried = self._shapes.get(name)
        if carried is None:
            shape = self.drawing.shapes.get(name)
            if shape is None:
                return None
            carried = self._shapes[name] = _carried(shape)
        polygon, carrier, design_angle, rel = carried
        if carrier is None:
            return polygon.copy()
        a, b = carrier
        f = self.frames
        ax, az = float(f[f"{a}_x"][i]), float(f[f"{a}_z"][i])
        turn = math.atan2(float(f[f"{b}_z"][i]) - az, float(f[f"{b}_x"][i]) - ax) - design_angle
        c, s = math.cos(turn), math.sin(turn)
        out = np.empty_like(rel)
        out[:, 0] = c * rel[:, 0] - s * rel[:, 1] + ax
        out[:, 1] = s * rel[:, 0] + c * rel[:, 1] + az
        return out

    def head_centre(self, i: int) -> np.ndarray:
        """Head centre of mass at frame ``i`` [m], vehicle-1 frame (the recorded point)."""
        return self.point("head_cg", i)

    def torso_outline(self, i: int) -> np.ndarray:
        """The torso from the lumbar joint to T1, ``torso_depth`` deep about its axis (its
        declared outline, cut from T1 to the sternal notch, when the occupant part gave one)."""
        declared = self.shape("torso", i)
        if declared is not None:
            return declared
        c = self.cabin
        n, half = c.backrest_normal, 0.5 * c.torso_depth
        corners = np.array([c.lumbar - half * n, c.t1 - half * n, c.t1 + half * n,
                            c.lumbar + half * n])  # fmt: skip
        return self.motions[("occupant", "upper_body")].apply(corners, i)

    def chest_patch(self, i: int) -> np.ndarray:
        """The chin-chest contact patch (the bounded surface the chin lands on) at frame
        ``i``, or its plane's line where the model leaves it unbounded."""
        chest = self.drawing.surfaces["chest"]
        ends = self.drawing.patch("chest")
        if ends is None:
            ends = (chest.plane.point, chest.plane.point)
        patch = np.array([self.design(p) for p in ends])
        return self.motions[(chest.tree, chest.link)].apply(patch, i)

    def pelvis_outline(self, i: int) -> np.ndarray:
        c = self.cabin
        rear, front = c.pelvis_points
        n = c.backrest_normal
        half = 0.5 * c.torso_depth
        poly = np.array(
            [rear, front, front + [0.05, 0.06], c.lumbar + half * n, c.lumbar - half * n,
             c.pelvis_back]
        )  # fmt: skip
        return self.motions[("occupant", "lower_body")].apply(poly, i)

    def contact_points(self, i: int) -> np.ndarray:
        """Every point (radius-zero site) the model's contacts act on, at frame ``i``, in the
        drawing's order of contacts (pelvis, torso back, chest, chin)."""
        cached = self._contacts.get(i)  # asked several times a frame (the pads and the dots)
        if cached is not None:
            return cached
        points = np.array([self.site(name, i) for name in self.point_sites()])
        self._contacts = {i: points}  # the last frame's only
        points.flags.writeable = False  # shared by the callers
        return points

    def point_sites(self) -> list[str]:
        """The names of the occupant's radius-zero sites a contact uses, each once."""
        names: list[str] = []
        for _, site in self.drawing.contacts.values():
            s = self.drawing.sites[site]
            if s.radius == 0.0 and s.tree != VEHICLE_1 and site not in names:
                if (s.tree, s.link) in self.motions:
                    names.append(site)
        return names

    def belt(self, i: int) -> np.ndarray:
        """The belt on the body: shoulder, the torso belt's point, the lap belt's point."""
        c = self.cabin
        half = 0.5 * c.torso_depth
        shoulder = c.t1 + half * c.backrest_normal - 0.03 * c.torso_axis
        ub = self.motions[("occupant", "upper_body")].apply(np.array([shoulder, c.chest_front]), i)
        lap = self.motions[("occupant", "lower_body")].apply(np.array([c.lap_point]), i)
        return np.vstack([ub, lap])

    def neck(self, i: int) -> np.ndarray:
        return np.array([self.point(f"neck_{k}", i) for k in range(5)])

    def chin(self, i: int) -> np.ndarray:
        return self.motions[("occupant", "head")].apply(np.array([self.cabin.chin]), i)[0]

    def pad_outline(self, name: str, i: int) -> np.ndarray:
        """A pad's outline, its face indented by what the model's contacts push into it: the
        head's declared profile (its braincase, ``Drawing.shapes``) or else a circle for a site
        with a radius (the head), linear between points (radius zero)."""
        pad = self.pads[name]
        kinds = self._touching.get(name)
        if kinds is None:
            sites, shapes = self.drawing.sites, self.drawing.shapes
            names = [s for s in self.touching(pad.surface) if sites[s].tree != VEHICLE_1]
            kinds = self._touching[name] = (
                [n for n in names if n in shapes],
                [(n, sites[n].radius) for n in names if sites[n].radius > 0.0 and n not in shapes],
                [n for n in names if sites[n].radius == 0.0],
            )
        profiles = [self.shape(n, i) for n in kinds[0]]
        circles = [(self.site(n, i), radius) for n, radius in kinds[1]]
        points = [self.site(n, i) for n in kinds[2]]

        def indentation(s: np.ndarray) -> np.ndarray:
            depth = np.zeros_like(s)
            for outline in profiles:
                ps, pn = pad.to_face(outline, i)
                depth = np.maximum(depth, _polygon_depth(s, ps, pn))
            for centre, radius in circles:
                s0, n0 = pad.to_face(centre[None, :], i)
                depth = np.maximum(depth, _circle_depth(s, float(s0[0]), float(n0[0]), radius))
            if points:
                ps, pn = pad.to_face(np.array(points), i)
                depth = np.maximum(depth, _points_depth(s, ps, pn))
            return depth

        return pad.outline(i, indentation)

    def stroke_guide(self, i: int) -> np.ndarray | None:
        """The headrest's guide (the model's, where it has one): from the pad's design place
        to the stroke, drawn just below the pad [m]."""
        guide = self.drawing.guides.get("headrest_guide")
        if guide is None:
            return None
        start = self.design(guide.start)
        below = np.zeros(2)
        if "headrest" in self.pads:  # under the pad's lower end, where it does not hide it
            low = min(float(p[1]) for p in self.pads["headrest"].face)
            below = np.array([0.0, low - start[1] - GUIDE_BELOW])
        line = np.array([start, self.design(guide.end)]) + below
        motion = self.motions[(guide.tree, guide.link)]
        return motion.apply(line, i) if motion is not None else line

    def value(self, column: str, i: int) -> float:
        values = self.frames.get(column)
        return float(values[i]) if values is not None else math.nan

    # ---- vehicles (model frame) --------------------------------------------------------------
    def vehicle_outline(self, k: int, i: int) -> tuple[np.ndarray, list[np.ndarray]] | None:
        """Body silhouette (N, 2) and wheel centres of vehicle ``k`` (1 or 2), model frame [m]."""
        name = f"vehicle_{k}"
        f = self.frames
        if f"{name}_x" not in f:
            return None
        local = self._silhouettes.get(name)
        if local is None:  # the same every frame
            heading = self.drawing.headings.get(name, 1.0)
            v = self.vehicle
            rear, front = v.rear_bumper[0], v.front_bumper[0]
            ground = v.ground_z
            # a sedan's side view: (fraction of the length from the rear, height above the road)
            shape = [(0.0, 0.22), (0.0, 0.78), (0.05, 0.85), (0.2, 0.9), (0.31, 1.4),
                     (0.6, 1.43), (0.74, 0.98), (0.96, 0.86), (1.0, 0.74), (1.0, 0.22)]  # fmt: skip
            local = np.array([[rear + u * (front - rear), ground + h] for u, h in shape])
            local[:, 0] *= heading
            self._silhouettes[name] = local
        pitch = (
            math.radians(self.value(f"{name}_pitch_deg", i)) if f"{name}_pitch_deg" in f else 0.0
        )
        centre = np.array([self.value(f"{name}_x", i), self.value(f"{name}_z", i)])
        body = local @ _rotation(pitch).T + centre
        wheels = [
            np.array([self.value(f"{name}_{a}_wheel_x", i), self.value(f"{name}_{a}_wheel_z", i)])
            for a in ("front", "rear")
        ]
        return body, wheels


def _carried(shape: Any) -> tuple:
    """A declared outline's constants for :meth:`Scene.shape`: its polygon [m], its carrier
    points' names (None: fixed), their design direction's angle and the polygon relative to
    the first of them."""
    polygon = np.asarray(shape.polygon, dtype=float)
    if shape.carrier is None or shape.carrier_design is None:
        return polygon, None, 0.0, polygon
    (da, db) = shape.carrier_design
    d0 = np.asarray(db) - np.asarray(da)
    return polygon, tuple(shape.carrier), math.atan2(d0[1], d0[0]), polygon - np.asarray(da)


def run_scene(result: Any, label: str = "", times: np.ndarray | None = None) -> Scene:
    """The Scene of a RunResult: its model's drawing, its histories, at ``times`` [s] or
    every ``output.animation_frame_step``. Raises ExportError for a result without a drawing
    (a T1-driven run)."""
    if result.drawing is None:
        raise ExportError("the run carries no drawing of its model (a T1-driven run)")
    settings = result.settings
    return Scene(
        result.drawing,
        result.time_histories,
        result.events.get("trigger_time"),
        label or str(getattr(result.scenario, "name", "")),
        times=np.zeros(0) if times is None else np.asarray(times, dtype=float),
        frame_step=settings.animation_frame_step if settings else DEFAULT_FRAME_STEP,
        threshold=settings.headrest_threshold if settings else None,
    )


def draw_cabin(ax: Any, scene: Scene, i: int) -> None:
    """Seat, interior and occupant of frame ``i`` onto a matplotlib axes (vehicle-1 frame) --
    the same parts as the animation, as vector patches (for the kinematics strip).

    The patches do not widen the axes' data limits (``add_artist``, not ``add_patch``, whose
    limit update of each patch's path was a tenth of the kinematics figure's time): the
    caller sets the limits (:func:`cabin_limits`)."""
    from matplotlib.patches import Circle, Polygon

    add = ax.add_artist  # see the docstring

    fired = scene.value("headrest_actuator_force", i) > 0
    for name, pad in scene.pads.items():
        colour = COLOURS["headrest_active"] if name == "headrest" and fired else pad.colour
        if pad.dotted:
            line = pad.plane(i)
            ax.plot(line[:, 0], line[:, 1], ls=":", lw=0.8, color=colour, zorder=1)
        add(
            Polygon(scene.pad_outline(name, i), closed=True, fc=colour, ec="k", lw=0.6,
                    alpha=0.6 if name == "airbag" else 0.9, zorder=2,
                    label=name if i == 0 else None)
        )  # fmt: skip
    guide = scene.stroke_guide(i)
    if guide is not None:
        ax.plot(guide[:, 0], guide[:, 1], color=COLOURS["headrest_active"], lw=1.5, marker="|",
                zorder=3)  # fmt: skip
    for outline in (scene.pelvis_outline(i), scene.torso_outline(i)):
        add(Polygon(outline, closed=True, fc=COLOURS["body"], ec=COLOURS["body_edge"],
                             lw=0.9, zorder=4))  # fmt: skip
    patch = scene.chest_patch(i)
    ax.plot(patch[:, 0], patch[:, 1], ls="--", lw=0.8, color=COLOURS["body_edge"], zorder=5)
    belt = scene.belt(i)
    ax.plot(belt[:, 0], belt[:, 1], color=COLOURS["belt"], lw=2.0, zorder=6)
    neck = scene.neck(i)
    ax.plot(neck[:, 0], neck[:, 1], color=COLOURS["body_edge"], lw=3.0, zorder=5,
            solid_capstyle="round")  # fmt: skip
    centre, chin = scene.head_centre(i), scene.chin(i)
    profile = [p for p in (scene.shape("head", i), scene.shape("jaw", i)) if p is not None]
    for outline in profile:  # the head's profile the contacts use (braincase and jaw)
        add(Polygon(outline, closed=True, fc=COLOURS["body"], ec=COLOURS["body_edge"],
                             lw=1.2, zorder=7))  # fmt: skip
    if not profile:
        add(Circle(tuple(centre), scene.cabin.head_radius, fc=COLOURS["body"],
                            ec=COLOURS["body_edge"], lw=1.2, zorder=7))  # fmt: skip
    ax.plot([centre[0], chin[0]], [centre[1], chin[1]], color=COLOURS["body_edge"], lw=1.0,
            zorder=8)  # fmt: skip
    dots = scene.contact_points(i)  # the chin's among them
    ax.plot(dots[:, 0], dots[:, 1], "o", color="k", ms=1.8, zorder=8)


def cabin_limits(scene: Scene) -> tuple[float, float, float, float]:
    """x and z limits [m] that hold the seat, interior and occupant over the whole scene."""
    f, c = scene.frames, scene.cabin
    points = [p for pts in STICK_FIGURE_GROUPS.values() for p in pts if f"{p}_x" in f]
    xs = np.concatenate([f[f"{p}_x"] for p in points])
    zs = np.concatenate([f[f"{p}_z"] for p in points])
    r = c.head_radius
    # every pad's face at design and up to SHOWN_DEPTH of its block (the moving ones stay
    # near their design place: the seat back's recline, the headrest's stroke)
    pads = np.vstack([np.vstack([p.face, p.face - min(p.depth, SHOWN_DEPTH) * p.normal])
                      for p in scene.pads.values()])  # fmt: skip
    x_lo = min(np.nanmin(xs) - r, pads[:, 0].min()) - 0.08
    x_hi = max(np.nanmax(xs) + r, pads[:, 0].max()) + 0.05
    z_lo = min(np.nanmin(zs), pads[:, 1].min()) - 0.06
    z_hi = max(np.nanmax(zs), c.head_com[1]) + r + 0.1
    return x_lo, x_hi, z_lo, z_hi
