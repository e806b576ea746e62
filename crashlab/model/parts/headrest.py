"""Headrest pad: rigidly part of the backrest when passive, on its own guide when active
with a guided actuator (with ``head_force`` the pad stays fixed, the force is on the head).

The pad is at its centre in both modes, so the two differ only by the guide and the actuator
(the actuator part). The guide is a prismatic joint along the headrest's forward normal with
the Table 7 head-headrest stiffness and damping (Eqs. 10-12 reuse k_hr, d_hr).
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu

from crashlab.model.assembly import Assembly, Link, Surface
from crashlab.model.params import scenario_field

HEADREST_INERTIA = 0.01  # kg m^2 about its centre: a 3 kg pad of about 0.2 m x 0.1 m


@dataclass(frozen=True)
class Params:
    mode: str = scenario_field("headrest.mode")  # passive | active
    actuator: str = scenario_field("headrest.actuator")  # guided: on a guide | head_force
    pad_height: float = scenario_field("interior.headrest_pad_height")  # [m]
    mass: float = scenario_field("interior.headrest_mass")  # [kg]
    guide_stiffness: float = scenario_field("headrest.guide_stiffness")  # [N/m]
    guide_damping: float = scenario_field("headrest.guide_damping")  # [N s/m]


def add(asm: Assembly, params: Params) -> None:
    c = asm.cabin
    # only a guided actuator moves the pad; the paper's head_force pushes the head directly
    if params.mode == "active" and params.actuator == "guided":
        link = "headrest"
        asm.trees["vehicle_1"].add(
            Link(
                link,
                exu.JointType.PrismaticX,
                mass=params.mass,
                inertia=HEADREST_INERTIA,
                stiffness=params.guide_stiffness,
                damping=params.guide_damping,
            ),
            "backrest",
            c.headrest_centre,
        )
    else:
        link = "backrest"
        centre = c.headrest_centre - c.backrest_pivot  # in the backrest's joint frame
        asm.attach("vehicle_1", "backrest", params.mass, centre, HEADREST_INERTIA)
    # the pad is finite: the head touches it only within its height, centred on the headrest
    # (the face's tangent is up), not on the plane above or below it
    half = 0.5 * params.pad_height
    asm.add_surface("headrest_face", Surface("vehicle_1", link, c.headrest_face, (-half, half)))
    asm.declare_outputs(
        "headrest",
        "headrest_stroke",
        "headrest_bottom_x",
        "headrest_bottom_z",
        "headrest_top_x",
        "headrest_top_z",
    )
