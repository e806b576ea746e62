"""Typed, frozen parameters of the model's parts, made from a scenario once.

A part's parameters are a frozen dataclass whose fields name the scenario field they come from
(``scenario_field("interior.backrest_stiffness")``). Sources and units stay in the scenario
and its schema; a part reads ``seat.stiffness`` (SI), not a string path. One scenario field is
one attribute of one parameter class (``tests/unit/test_model_parts.py`` checks it), so a tool
or a reader can follow a field from the scenario into the part that uses it.

A path may hold ``{name}`` placeholders for a part that appears once per vehicle
(``"{vehicle}.mass"``), filled from the part's ``names`` in the parts list.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from typing import Any, TypeVar

P = TypeVar("P")


_REQUIRED = object()


def scenario_field(path: str, absent: Any = _REQUIRED) -> Any:
    """A dataclass field taken from the scenario's SI value at ``path``. ``absent``: its value
    where the schema has no such field (a shared parameter class whose ``{placeholder}`` path
    exists for some pairs only, e.g. the head-headrest pad's bottoming); without it the field
    must exist."""
    metadata = {"path": path} if absent is _REQUIRED else {"path": path, "absent": absent}
    return dataclasses.field(metadata=metadata)


def from_scenario(cls: type[P], scenario: Any, names: Mapping[str, str] | None = None) -> P:
    """An instance of the parameter class ``cls`` with every field read from ``scenario``;
    a field without a path (``vehicle``) takes the value of the same name in ``names``."""
    names = names or {}
    values = {}
    for attribute, path, absent in _fields(cls):
        if path is None:
            values[attribute] = names[attribute]
            continue
        where = path.format(**names)
        optional = absent is not _REQUIRED
        values[attribute] = absent if optional and where not in scenario else scenario[where]
    return cls(**values)


@functools.cache
def _fields(cls: type) -> tuple[tuple[str, str | None, Any], ...]:
    # dataclasses.fields costs more than the scenario look-ups: once per class
    return tuple(
        (f.name, f.metadata.get("path"), f.metadata.get("absent", _REQUIRED))
        for f in dataclasses.fields(cls)
    )


def field_paths(cls: type, names: Mapping[str, str] | None = None) -> dict[str, str]:
    """Attribute name -> scenario path of every scenario field of ``cls``."""
    names = names or {}
    return {
        f.name: f.metadata["path"].format(**names)
        for f in dataclasses.fields(cls)
        if "path" in f.metadata
    }


def optional_paths(cls: type, names: Mapping[str, str] | None = None) -> set[str]:
    """The scenario paths of ``cls``'s fields that may be absent (``scenario_field``'s
    ``absent``)."""
    names = names or {}
    return {
        f.metadata["path"].format(**names)
        for f in dataclasses.fields(cls)
        if "absent" in f.metadata
    }
