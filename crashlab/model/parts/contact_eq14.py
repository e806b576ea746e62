"""One occupant-interior contact of Table 7 with the paper's Eq. 14 law (option
``contacts.<pair>.law: eq14`` where the pair has the option, ``crashlab.model.options``).

Like MJCF's ``<contact><pair>``: the seat, headrest, dashboard, airbag and occupant parts name
their surfaces and points; each contact entry of the parts list (``crashlab.model.build``)
pairs one surface with one point, under the names ``contact`` (its force element and results
column ``contact_<contact>``), ``table`` (the Table 7 pair whose stiffness and damping it
takes), ``surface`` and ``site``. A pair whose surface no part added (the airbag when it is
off) is left out. The smoothing is the contacts' default set (``contacts.smoothing``,
``contacts.smoothing_width``: ``crashlab.model.contact.ContactDefaults``).
"""

from __future__ import annotations

from dataclasses import dataclass

from crashlab.errors import ModelError
from crashlab.model.assembly import Assembly
from crashlab.model.contact import Bottoming, FoamCurve
from crashlab.model.params import scenario_field

OPTIONAL_SURFACES = ("airbag_face",)  # added only by some scenarios (interior.airbag_enabled)


@dataclass(frozen=True)
class Params:
    contact: str  # the contact's name (from the parts list)
    table: str  # its Table 7 pair
    surface: str
    site: str
    stiffness: float = scenario_field("contacts.{table}.stiffness")  # [N/m]
    damping: float = scenario_field("contacts.{table}.damping")  # [N s/m]
    # a pad's bottoming (the head-headrest pair's; the other pairs have none): depth [m] and
    # added stiffness [N/m]; the foam laws' curves carry their own
    bottoming_depth: float = scenario_field("contacts.{table}.bottoming_depth", absent=0.0)
    bottoming_stiffness: float = scenario_field("contacts.{table}.bottoming_stiffness", absent=0.0)

    def bottoming(self, smoothing_width: float) -> Bottoming | None:
        """The pair's bottoming, or None (no added stiffness). Refused inside the smoothing's
        width, where the energy bookkeeping's s(d) = 1 would not hold."""
        if self.bottoming_stiffness == 0.0:
            return None
        if self.bottoming_depth < smoothing_width:
            raise ModelError(
                f"contacts.{self.table}.bottoming_depth: {1e3 * self.bottoming_depth:g} mm is "
                f"inside the contacts' smoothing width ({1e3 * smoothing_width:g} mm); expected "
                "a depth at least that"
            )
        return Bottoming(self.bottoming_depth, self.bottoming_stiffness)


def add(asm: Assembly, params: Params) -> None:
    add_pair(asm, params, None)


def add_pair(asm: Assembly, params: Params, curve: FoamCurve | None) -> None:
    """The contact of ``params``' pair: Eq. 14, or the foam law of ``curve`` when given."""
    if params.surface in OPTIONAL_SURFACES and params.surface not in asm.surfaces:
        return
    bottoming = (
        None if curve is not None else params.bottoming(asm.contact_defaults.smoothing_width)
    )
    asm.add_contact(
        f"contact_{params.contact}",
        asm.surfaces[params.surface],
        asm.sites[params.site],
        params.stiffness,
        params.damping,
        curve=curve,
        bottoming=bottoming,
    )
