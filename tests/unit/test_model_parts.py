"""The model's parts and their assembly (crashlab/model/build.py, assembly.py, params.py)."""

from __future__ import annotations

import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

from crashlab.errors import ModelError
from crashlab.model.assembly import Link
from crashlab.model.build import PARTS, build_model, chosen_parts
from crashlab.model.options import OPTIONS
from crashlab.model.params import field_paths, optional_paths
from crashlab.scenario import load_scenario
from crashlab.scenario.schema import FIELDS

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "integration"))
from crashcases import ADDED_SINCE_GOLDEN, solve_case  # noqa: E402

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
# Read outside the model: by the solver, the signals and criteria, the export.
NOT_MODEL = ("solver.", "settle.", "output.", "criteria.", "collision.duration")
# The occupant's size: expanded by the loader into the occupant fields the parts read
# (crashlab/scenario/sizes.py), never read by a part itself.
OCCUPANT_SIZE = ("occupant.size", "occupant.sex", "occupant.stature", "occupant.body_mass")


def _attribute_of_each_field() -> dict[str, set[str]]:
    owners: dict[str, set[str]] = defaultdict(set)
    from crashlab.model.build import World
    from crashlab.model.contact import ContactDefaults
    from crashlab.model.geometry import CabinDimensions, VehicleDimensions

    for cls in (World, VehicleDimensions, CabinDimensions, ContactDefaults):
        for attribute, path in field_paths(cls).items():
            owners[path].add(f"{cls.__name__}.{attribute}")
    # every collision type's parts (the T1 drive of a t1_driven run among them)
    modules = [
        (module, part.names)
        for parts in PARTS.values()
        for part in parts
        for module in part.variants()
    ]
    for module, names in modules:
        optional = optional_paths(module.Params, names)
        for attribute, path in field_paths(module.Params, names).items():
            if path in optional and path not in FIELDS:  # the pair has no such field
                continue
            owners[path].add(f"{module.__name__.rsplit('.', 1)[1]}.{attribute}")
    # the options that choose a part's variant are read by the parts list itself
    for path in OPTIONS:
        owners[path].add("options.option")
    return owners


def test_every_model_field_is_one_part_attribute():
    owners = _attribute_of_each_field()
    model_fields = [p for p in FIELDS if not p.startswith(NOT_MODEL) and p not in OCCUPANT_SIZE]
    unread = [p for p in model_fields if p not in owners]
    assert not unread, f"scenario fields no part reads: {unread}"
    unknown = [p for p in owners if p not in FIELDS]
    assert not unknown, f"parts read fields the schema lacks: {unknown}"
    # a field may be read by several parts (both vehicles' pitch radius) but under one name
    names = {p: {o.split(".", 1)[1] for o in v} for p, v in owners.items()}
    split = {p: n for p, n in names.items() if len(n) > 1}
    assert not split, f"fields under several attribute names: {split}"


@pytest.mark.parametrize("collision", ["rear", "frontal", "sled"])
def test_each_part_once_and_bodies_before_forces(collision):
    names = [part.name for part in PARTS[collision]]
    assert len(names) == len(set(names))
    assert names.index("occupant") < names.index("contact_head_headrest")


def test_the_model_is_the_parts_list():
    scenario = load_scenario(SCENARIOS / "rear_33kmh.yaml")
    model = build_model(scenario)
    assert list(model.params) == [part.name for part in chosen_parts(scenario, "rear")]
    assert model.params["backrest"].stiffness == scenario["interior.backrest_stiffness"]
    # trees in the order of their parts: that is the order of the solver's coordinates
    assert list(model.trees) == ["vehicle_1", "occupant", "vehicle_2"]
    outputs = [s for signals in model.outputs.values() for s in signals]
    assert len(outputs) == len(set(outputs)), "two parts claim one signal"
    assert model.outputs["contact_head_headrest"] == ("contact_head_headrest",)


def test_no_link_after_forces_and_nothing_after_finish():
    """Drake's Finalize: the topology is fixed once forces are added, and after finish."""
    from crashlab.model import build

    scenario = load_scenario(SCENARIOS / "rear_33kmh.yaml")
    real = build.Assembly.finish
    seen = {}

    def keep(asm):
        seen["asm"] = asm
        return real(asm)

    build.Assembly.finish = keep
    try:
        build_model(scenario)
    finally:
        build.Assembly.finish = real
    asm = seen["asm"]
    import exudyn as exu

    with pytest.raises(ModelError, match="finished"):
        asm.marker("occupant", "head", np.zeros(2))
    tree = asm.trees["occupant"]
    with pytest.raises(ModelError, match="after it went into the system"):
        tree.add(Link("extra", exu.JointType.RevoluteZ), "head", np.zeros(2))


def test_sled_needs_the_trapezoidal_rule():
    scenario = load_scenario(
        SCENARIOS / "sled_euroncap_medium_16kmh.yaml", ["solver.method=generalized_alpha"]
    )
    with pytest.raises(ModelError, match="trapezoidal"):
        build_model(scenario)


@pytest.mark.parametrize("name", ["rear_33kmh", "sled_euroncap_medium_16kmh"])
def test_every_signal_is_declared_by_one_part(name):
    """Each part names the signals it produces; the histories are exactly those (and time),
    in the order the golden reference recorded them."""
    stored = np.load(Path(__file__).resolve().parents[1] / "data" / "golden" / "rear_33kmh.npz")
    # a reference re-recorded since issue 14 holds the added columns too: the order is the rest
    golden_order = [
        k.removeprefix("history/")
        for k in stored.files
        if k.startswith("history/") and k.removeprefix("history/") not in ADDED_SINCE_GOLDEN
    ]
    run = solve_case(name, ("collision.duration=0.02 s", "output.kinematics_times=[0.01]"))
    columns = list(run.raw_histories.columns)
    declared = [s for signals in run.model.outputs.values() for s in signals]
    assert sorted(declared) == sorted(c for c in columns if c != "time")
    if name == "rear_33kmh":
        # the golden order, then the columns added since it was recorded (issue 14)
        assert columns[: len(golden_order)] == golden_order
        assert sorted(columns[len(golden_order) :]) == sorted(ADDED_SINCE_GOLDEN)


def test_each_option_is_documented_once_and_every_choice_builds_a_part():
    """The options (crashlab/model/options.py) list exactly the schema's choices (plus 'none',
    a passive headrest), and every Choice in the parts list maps exactly those choices."""
    from crashlab.model.build import Choice
    from crashlab.model.options import HEADREST_ACTUATOR

    for path, option in OPTIONS.items():
        extra = {"none"} if path == HEADREST_ACTUATOR else set()
        assert set(option.choices) == set(FIELDS[path].choices) | extra, path
    entries = [e for parts in PARTS.values() for e in parts if isinstance(e, Choice)]
    assert {e.option for e in entries} == set(OPTIONS)
    for entry in entries:
        assert set(entry.modules) == set(OPTIONS[entry.option].choices), entry.name


@pytest.mark.parametrize(
    ("overrides", "headrest", "drive"),
    [
        ([], "headrest_fixed", None),
        (["headrest.mode=active"], "headrest_guided", "actuator_locking"),
        (
            ["headrest.mode=active", "headrest.actuator=guided"],
            "headrest_guided",
            "actuator_guided",
        ),
        (
            ["headrest.mode=active", "headrest.actuator=head_force"],
            "headrest_fixed",
            "actuator_head_force",
        ),
    ],
)
def test_the_headrest_actuator_option_picks_the_parts(overrides, headrest, drive):
    scenario = load_scenario(SCENARIOS / "rear_33kmh.yaml", overrides)
    parts = {p.name: p.module.__name__.rsplit(".", 1)[1] for p in chosen_parts(scenario, "rear")}
    assert parts["headrest"] == headrest
    assert parts.get("actuator_drive") == drive
    model = build_model(scenario)
    # the guide's end stop is a solver event only where there is a guide
    assert (model.events.end_stop is not None) == (headrest == "headrest_guided")
    assert model.events.touch_down.contact == "contact_head_headrest"


def test_a_solver_event_is_declared_once():
    """Two parts declaring one kind of event, or an unknown kind, is a model error."""
    from crashlab.model.record import EndStop

    def finish_twice(asm, params):
        asm.add_event("end_stop", EndStop("vehicle_1", "backrest", 0.0, 0.1))
        asm.add_event("end_stop", EndStop("vehicle_1", "backrest", 0.0, 0.2))

    import types

    from crashlab.model import build

    module = types.ModuleType("twice")
    module.Params = build.World  # any parameter class: World reads two shipped fields
    module.add = lambda asm, params: None
    module.finish = finish_twice
    scenario = load_scenario(SCENARIOS / "rear_33kmh.yaml")
    original = build.PARTS["rear"]
    build.PARTS["rear"] = (*original, build.Part("twice", module))
    try:
        with pytest.raises(ModelError, match="two parts declare the solver event 'end_stop'"):
            build_model(scenario)
    finally:
        build.PARTS["rear"] = original
    module.finish = lambda asm, params: asm.add_event("landing", None)
    build.PARTS["rear"] = (*original, build.Part("twice", module))
    try:
        with pytest.raises(ModelError, match="unknown solver event 'landing'"):
            build_model(scenario)
    finally:
        build.PARTS["rear"] = original


def test_crush_law_unloads_below_its_loading_curve():
    """The vehicles' crush law (issue 20): loads along k d, never pulls, gives back less."""
    from crashlab.model.parts.vehicle_contact import crush_curve

    law = crush_curve(360e3, 0.02, 1.1)
    d = 0.3
    # crushing at 2 m/s: the loading curve times its small rate factor (1 + alpha d')
    assert law.contact_force(d, 2.0) == pytest.approx(360e3 * d * 1.04)
    # continuous where the crush turns round: the same force at d' = 0 from either side
    assert law.contact_force(d, -1e-9) == pytest.approx(law.contact_force(d, 0.0), rel=1e-8)
    # springing back: below the loading curve (it only takes energy out), zero once the
    # structure recovers faster than 1/beta, and never a pull
    assert law.contact_force(d, -0.5) == pytest.approx(360e3 * d * (1.0 - 0.55))
    assert law.contact_force(d, -1.0 / 1.1) == pytest.approx(0.0, abs=1e-6)
    assert law.contact_force(d, -5.0) == 0.0
    assert law.contact_force(-0.01, 3.0) == 0.0
    # its stored energy is the loading curve's integral: what the bookkeeping counts
    assert float(law.energy(d)) == pytest.approx(0.5 * 360e3 * d**2)


def test_a_bottoming_inside_the_smoothing_width_is_refused_by_name():
    """Within the smoothing's width s(d) < 1 scales the bottoming's force, and its energy in
    the bookkeeping (crashlab.model.contact.Bottoming.energy) would not be that force's."""
    scenario = load_scenario(
        SCENARIOS / "rear_33kmh.yaml", ["contacts.head_headrest.bottoming_depth=2 mm"]
    )
    with pytest.raises(ModelError, match=r"contacts\.head_headrest\.bottoming_depth: 2 mm"):
        build_model(scenario)


def test_pairs_without_a_bottoming_in_the_schema_get_none():
    """The bottoming fields exist for the head-headrest pad only; every other pair's Eq. 14
    law stays linear (its parameters read the absent fields as 0)."""
    model = build_model(load_scenario(SCENARIOS / "rear_33kmh.yaml"))
    laws = {name: law.bottoming for name, law in model.laws.items() if law.kind == "contact"}
    assert laws.pop("contact_head_headrest") is not None
    assert laws and all(b is None for b in laws.values()), laws
