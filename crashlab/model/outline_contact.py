"""A body's outline against a surface patch as a force element of the model (issue 20).

``crashlab.model.surface_contact`` has the law and geometry; this module turns a named surface
(``Assembly.add_surface``) and an outline on a link into a force element
(``crashlab.model.forces.OutlineElement``) with its energy bookkeeping. The outline is given in
the model frame at design (centre [m], axes' angle [rad]) and carried by the link.

The static settle treats bounded contacts as unbounded planes (``crashlab.solve.settle``), the
outline contacts too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from crashlab.errors import ModelError
from crashlab.model.assembly import Assembly, ConnectorLaw, Surface
from crashlab.model.contact import Bottoming, FoamCurve, contact_force
from crashlab.model.force_code import BlockCode
from crashlab.model.forces import Anchor, OutlineElement
from crashlab.model.geometry import rotate
from crashlab.model.record import Column
from crashlab.model.surface_contact import (
    VERTEX_REACH,
    Block,
    Outline,
    Segment,
    block_gap,
    evaluate,
    evaluate_block,
    plane_gap,
    vertex_axis,
)


@dataclass(frozen=True)
class DesignOutline:
    """An ellipse on a link at design: semi-axes ``a``, ``b`` [m], centre [m] and the angle
    of its ``a`` axis [rad] from the model's x axis, model frame."""

    a: float
    b: float
    centre: np.ndarray
    angle: float = 0.0


def add_outline_contact(
    asm: Assembly,
    name: str,
    surface: Surface,
    tree: str,
    link: str,
    outline: DesignOutline,
    stiffness: float,
    damping: float,
    smoothing_width: float,
    smoothing: str,
    curve: FoamCurve | None = None,
    named: tuple[str, str] | None = None,
    block: np.ndarray | None = None,
    bottoming: Bottoming | None = None,
) -> None:
    """The contact of ``outline`` (on ``link`` of ``tree``) with ``surface``: Eq. 14 with
    ``stiffness`` [N/m], ``damping`` [N s/m], the smoothing and ``bottoming`` (the pad's
    densification, when given), or ``curve``'s foam law (its own bottoming: ``bottoming``
    must then be None, as the parts pass it); the
    force acts at the contact point (recorded as ``name``, ``name_length`` and
    ``name_vector``, see ``crashlab.model.forces``; its compressive force is the part's column
    ``name``). ``named``: the names of the surface and the site it stands for (the
    head-headrest pair's touch-down event and the drawing find the contact by them).

    ``block``: the pad as a convex block (its vertices [m], model frame at design, on the
    surface's link; ``crashlab.model.surface_contact.evaluate_block``) rather than the
    surface's patch alone; the surface's plane then serves the touch-down event and the
    settle."""
    body_tree, surface_tree = asm.trees[tree], asm.trees[surface.tree]
    body_rotation = body_tree.links[body_tree.index[link]].rotation
    surface_rotation = surface_tree.links[surface_tree.index[surface.link]].rotation
    shape = Outline(
        outline.a,
        outline.b,
        tuple(float(v) for v in body_tree.local(link, outline.centre)),
        outline.angle - body_rotation,
    )
    plane = surface.plane
    low, high = surface.extent if surface.extent is not None else (-math.inf, math.inf)
    segment = Segment(
        tuple(float(v) for v in surface_tree.local(surface.link, plane.point)),
        tuple(float(v) for v in rotate(plane.normal, -surface_rotation)),
        low,
        high,
    )
    law = _law(stiffness, damping, smoothing_width, smoothing, curve, bottoming)
    pad = None
    if block is not None:
        pad = Block(tuple(tuple(float(v) for v in surface_tree.local(surface.link, p))
                          for p in block))  # fmt: skip
    _check_design_gap(name, shape, segment, body_tree, link, surface_tree, surface.link, pad)
    contact, gap = _functions(shape, segment, pad, surface.tree == tree, law)
    # the element's frames are the links' joint frames: the anchors' local points are unused
    body_anchor = Anchor(tree, body_tree.index[link], (0.0, 0.0))
    surface_anchor = Anchor(surface.tree, surface_tree.index[surface.link], (0.0, 0.0))
    # as Assembly.add_spring registers a spring: after the bodies, a unique name, its law
    # (the energy bookkeeping reads the penetration from name_length: reference 0)
    asm._check_forces(name)
    asm.laws[name] = ConnectorLaw(
        "contact", stiffness, 0.0, smoothing_width, smoothing, curve=curve, bottoming=bottoming
    )

    code = None if pad is None else _block_code(shape, pad, law)
    element = OutlineElement(name, body_anchor, surface_anchor, contact, gap, block=code)
    asm.forces.add_outline(element)
    if named is not None:
        asm.contacts[name] = named
    column = Column(name, "N", f"compressive force of {name.removeprefix('contact_')} (outline)")
    asm.add_record("force", (column,), lambda rec: [-rec.sensors[name][: rec.steps, 1]])


def _functions(shape: Outline, segment: Segment, pad: Block | None, own: bool, law):
    """The element's contact(body, motion, patch, motion, settling) and gap(body, patch)
    functions: on the block when there is one, else on the patch."""
    normals = pad.axes if pad is not None else ()
    reach = None
    if pad is not None:
        kx, kz, radius = pad.bound
        reach = (kx, kz, radius + max(shape.a, shape.b))
    # while the model settles a seat's or pad's patch is an unbounded plane, as the point
    # contacts' are (crashlab.solve.settle): the static solver's iterates may step past its
    # end. Not the body's own patches (the chest under the head): unbounded, the chest front
    # would cut through the face above it
    plane_segment = segment if own else Segment(segment.point, segment.normal, -math.inf, math.inf)

    def contact(body, body_motion, patch, patch_motion, settling=False):
        if pad is not None and not (settling and not own):
            return evaluate_block(
                shape, pad, normals, body, body_motion, patch, patch_motion, law, reach
            )
        face = plane_segment if settling else segment
        return evaluate(shape, face, body, body_motion, patch, patch_motion, law)

    def gap(body, patch):
        if pad is not None:
            return block_gap(shape, pad, normals, body, patch)
        return plane_gap(shape, segment, body, patch)

    return contact, gap


def _block_code(shape: Outline, pad: Block, law) -> BlockCode:
    """The block contact's constants for the generated force function: those
    :func:`_functions`' ``contact`` passes to ``evaluate_block``."""
    kx, kz, radius = pad.bound
    return BlockCode(
        shape.a,
        shape.b,
        shape.centre,
        shape.angle,
        pad.vertices,
        pad.axes,
        (kx, kz, radius + max(shape.a, shape.b)),
        VERTEX_REACH * VERTEX_REACH,
        law,
        vertex_axis,
    )


def _law(
    stiffness: float,
    damping: float,
    width: float,
    kind: str,
    curve: FoamCurve | None,
    bottoming: Bottoming | None = None,
):
    """(penetration [m], rate [m/s]) -> compressive force [N] >= 0."""
    if curve is not None:
        return curve.contact_force

    def eq14(depth: float, rate: float) -> float:
        return contact_force(depth, rate, stiffness, damping, width, kind, bottoming)

    return eq14


def _check_design_gap(
    name, shape, segment, body_tree, link, surface_tree, surface_link, pad=None
) -> None:
    """Refuse an outline that starts inside its patch or block (as ``Assembly.add_contact``
    does)."""
    body_origin = body_tree.origin[link]
    surface_origin = surface_tree.origin[surface_link]
    body_rotation = body_tree.links[body_tree.index[link]].rotation
    surface_rotation = surface_tree.links[surface_tree.index[surface_link]].rotation
    frames = (
        (float(body_origin[0]), float(body_origin[1]), body_rotation),
        (0.0, 0.0, 0.0),
        (float(surface_origin[0]), float(surface_origin[1]), surface_rotation),
        (0.0, 0.0, 0.0),
        lambda depth, rate: 0.0,
    )
    if pad is None:
        found = evaluate(shape, segment, *frames)
    else:
        found = evaluate_block(shape, pad, pad.axes, *frames)
    if found is not None and found[0] > 1e-9:
        raise ModelError(
            f"impossible geometry: {name.removeprefix('contact_')} starts "
            f"{1000 * found[0]:.1f} mm inside its contact surface (check occupant.head_outline_* "
            "and interior.* dimensions)"
        )
