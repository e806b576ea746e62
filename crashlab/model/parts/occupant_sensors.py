"""The occupant's accelerometers: head CG and T1 (as a dummy's), kinematic (no gravity).

T1 (first thoracic vertebra, top of the torso link) is the NIC's and Euro NCAP's T1. Like
MJCF's ``<sensor>`` section, this part names the sites it measures.
"""

from __future__ import annotations

from dataclasses import dataclass

from crashlab.model.assembly import Assembly


@dataclass(frozen=True)
class Params:
    """No scenario fields: the sensors sit on the occupant's named sites."""


def add(asm: Assembly, params: Params) -> None:
    for sensor, site_name in (("head_acceleration", "head"), ("t1_acceleration", "t1")):
        site = asm.sites[site_name]
        asm.add_acceleration_sensor(sensor, site.tree, site.link, site.point)
