"""One occupant contact on the body's surface (option ``contacts.<pair>.law: outline``,
``crashlab.model.options``; issue 20): Eq. 14 with the pair's Table 7 stiffness and damping,
the force where the body's outline (``crashlab.model.body_outline``) meets the patch
(``crashlab.model.surface_contact``), so it gives a moment about the body's centre of mass
and rolls continuously over the patch's ends. The pair's names are as for ``contact_eq14``;
the site says which outline:

- ``head``: the braincase on the pad (headrest, seat back, airbag);
- the chin-chest pair (``head_upper_body``): the jaw (``contact_head_upper_body``) and the
  braincase (``contact_head_upper_body_cranium``) on the torso's outline, so the head cannot
  enter the torso;
- a back point (``torso_back_*``, ``pelvis_back``): its bearing circle on the seat back.

Each pad is a convex block, not its face alone: the headrest pad and the seat back their faces
with the drawn depth behind (``headrest_fixed.HEADREST_DEPTH``, ``backrest.BACKREST_DEPTH``),
the torso its outline (``crashlab.model.body_outline.torso_polygon``). A head that rolls over
the pad's top meets its top and back, continuously (no force jump at an edge: no energy
created, ``crashlab.model.surface_contact.evaluate_block``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from crashlab.model.assembly import Assembly, Surface
from crashlab.model.body_outline import (
    HeadProfile,
    TorsoProfile,
    bearing,
    front_bearing,
    torso_polygon,
)
from crashlab.model.contact import FoamCurve
from crashlab.model.outline_contact import DesignOutline, add_outline_contact
from crashlab.model.parts import contact_eq14
from crashlab.model.parts.backrest import BACKREST_DEPTH
from crashlab.model.parts.headrest_fixed import HEADREST_DEPTH

CHIN_CHEST = "head_upper_body"
# the chin-chest pair's elements: the head's outline -> the name's suffix
CHEST_ELEMENTS = {"jaw": "", "cranium": "_cranium"}
CHEST_SITES = {"jaw": "chin", "cranium": "head"}  # the site each stands for (the drawing's)
# the torso's sites on its front (a bearing inside the chest, not the back)
FRONT_SITES = ("chest_front", "torso_front_lower")
# the pads' depth behind their faces [m]: the blocks the outlines meet
PAD_DEPTH = {"headrest_face": HEADREST_DEPTH, "backrest_face": BACKREST_DEPTH}


@dataclass(frozen=True)
class Params(contact_eq14.Params, HeadProfile, TorsoProfile):
    pass


def add(asm: Assembly, params: Params) -> None:
    add_outline(asm, params, None)


def _outline(asm: Assembly, params: Params) -> DesignOutline:
    """The outline of the pair's site at design (model frame)."""
    c = asm.cabin
    if params.site == "head":
        return params.cranium(c.head_com)
    side = front_bearing if params.site in FRONT_SITES else bearing
    return side(c, asm.sites[params.site].point, params.back_radius)


def pad_block(surface: Surface, depth: float) -> np.ndarray:
    """A pad's block (model frame at design) [m, (4, 2)]: its patch's two ends and the two
    points ``depth`` behind them."""
    normal = surface.plane.normal
    tangent = np.array([-normal[1], normal[0]])
    low, high = surface.extent
    ends = [surface.plane.point + t * tangent for t in (low, high)]
    return np.array([ends[0], ends[1], ends[1] - depth * normal, ends[0] - depth * normal])


def add_outline(asm: Assembly, params: Params, curve: FoamCurve | None) -> None:
    """The pair's outline on its surface: Eq. 14, or ``curve``'s foam law."""
    if params.surface in contact_eq14.OPTIONAL_SURFACES and params.surface not in asm.surfaces:
        return
    site = asm.sites[params.site]
    common = (
        params.stiffness,
        params.damping,
        asm.contact_defaults.smoothing_width,
        asm.contact_defaults.smoothing,
        curve,
    )
    if params.table == CHIN_CHEST:
        com = asm.cabin.head_com
        head = {"jaw": params.jaw(com), "cranium": params.cranium(com)}
        torso = torso_polygon(asm.cabin, params)
        for outline, suffix in CHEST_ELEMENTS.items():
            add_outline_contact(
                asm, f"contact_{params.contact}{suffix}", asm.surfaces["torso_front"],
                site.tree, site.link, head[outline], *common,
                named=("torso_front", CHEST_SITES[outline]), block=torso,
            )  # fmt: skip
        return
    bottoming = (
        None if curve is not None else params.bottoming(asm.contact_defaults.smoothing_width)
    )
    surface = asm.surfaces[params.surface]
    depth = PAD_DEPTH.get(params.surface)
    block = pad_block(surface, depth) if depth is not None and surface.extent else None
    add_outline_contact(
        asm,
        f"contact_{params.contact}",
        surface,
        site.tree,
        site.link,
        _outline(asm, params),
        *common,
        named=(params.surface, params.site),
        block=block,
        bottoming=bottoming,
    )
