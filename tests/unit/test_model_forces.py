"""The force elements' generated code (crashlab.model.forces) against Exudyn's kinematics.

Contacts, belts and the road are computed from the trees' coordinates by Python code generated
once per model (issue 13), no longer through Exudyn's tree markers: the generated points must be
where Exudyn's markers are and move as fast, and the generated force function's generalized
forces must be the transposed point Jacobian times each element's force, with a bounded
contact acting only on its patch (unless the model settles) and a blown-up state giving none.
"""

from __future__ import annotations

import math

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest

from crashlab.model.assembly import SETTLING
from crashlab.model.build import build_model
from crashlab.scenario import load_scenario

SCENARIO = "scenarios/rear_33kmh.yaml"
H = 1e-6  # [m, rad] central-difference step


# the paper's point contacts (scenarios/paper/ keeps them): their spring elements are what
# this module tests; the default contacts on the body's surface are outline elements
# (tests/unit/test_model_outline_contact.py), summed with the rest below
POINTS = [
    "contacts.head_headrest.law=eq14",
    "contacts.head_upper_seat.law=eq14",
    "contacts.head_upper_body.law=foam",
    "contacts.upper_body_backrest.law=eq14",
    "contacts.lower_body_backrest.law=eq14",
]


@pytest.fixture(scope="module")
def model():
    # the guided active headrest adds a prismatic link on a rotating frame (the headrest, on
    # the backrest), which carries the head-headrest contact; the front wheels slide on a
    # rotated frame
    return build_model(load_scenario(SCENARIO, ["headrest.mode=active", *POINTS]))


@pytest.fixture(scope="module")
def surface_model():
    """The default set's model: its head, back and chin contacts are outline elements."""
    return build_model(load_scenario(SCENARIO, ["headrest.mode=active"]))


@pytest.fixture(scope="module")
def anchors(model) -> dict:
    """Every anchor of the model's force elements (the patches' feet too), by a name."""
    out = {}
    for e in model.forces.springs:
        out[f"{e.name}/far"], out[f"{e.name}/point"] = e.far, e.point
        if e.patch is not None:
            out[f"{e.name}/foot"] = e.patch[0]
    for e in model.forces.roads:
        out[f"{e.name}/wheel"] = e.wheel
    return out


def _random_state(model, seed: int = 3, scale: float = 1.0) -> tuple[list, list]:
    """Coordinates and velocities as Exudyn passes them to the user function (lists)."""
    rng = np.random.default_rng(seed)
    n = model.forces.size
    # large angles and slides: a wrong sign or frame shows at first order, not hidden
    q, q_t = rng.uniform(-0.6, 0.6, n) * scale, rng.uniform(-3.0, 3.0, n) * scale
    return q.tolist(), q_t.tolist()


def _forces(model, function, q, q_t, settling: bool, t: float = 0.0) -> np.ndarray:
    model.mbs.variables[SETTLING] = settling
    try:
        return np.array(function(model.mbs, t, 0, q, q_t))
    finally:
        model.mbs.variables[SETTLING] = False


def _point_jacobian(points, q: list, q_t: list, which: int) -> np.ndarray:
    """d(position of anchor ``which``)/dq [2, n] by central differences of ``points``."""
    n = len(q)
    out = np.zeros((2, n))
    for j in range(n):
        plus, minus = list(q), list(q)
        plus[j] += H
        minus[j] -= H
        a, b = points(plus, q_t)[which], points(minus, q_t)[which]
        out[:, j] = [(a[0] - b[0]) / (2 * H), (a[1] - b[1]) / (2 * H)]
    return out


def test_generated_points_and_velocities_are_exudyns(model, anchors):
    mbs = model.mbs
    markers = [
        mbs.AddMarker(
            eii.MarkerKinematicTreeRigid(
                objectNumber=model.tree_objects[a.tree],
                linkNumber=a.link,
                localPosition=[a.local[0], a.local[1], 0.0],
            )
        )
        for a in anchors.values()
    ]
    mbs.Assemble()
    points = model.forces.points_function(list(anchors.values()))
    for seed in (3, 4):
        q, q_t = _random_state(model, seed)
        mbs.systemData.SetODE2Coordinates(q, exu.ConfigurationType.Current)
        mbs.systemData.SetODE2Coordinates_t(q_t, exu.ConfigurationType.Current)
        for key, marker, (x, y, vx, vy) in zip(anchors, markers, points(q, q_t), strict=True):
            position = mbs.GetMarkerOutput(marker, exu.OutputVariableType.Position)
            velocity = mbs.GetMarkerOutput(marker, exu.OutputVariableType.Velocity)
            # 1e-12 m, m/s: both are the same few dozen float operations (roundoff only)
            np.testing.assert_allclose([x, y], position[:2], rtol=0, atol=1e-12, err_msg=key)
            np.testing.assert_allclose([vx, vy], velocity[:2], rtol=0, atol=1e-12, err_msg=key)


def _spring_expected(model, e, q, q_t) -> tuple[float, np.ndarray]:
    """(tension [N], Q = J_point^T (-T n) + J_far^T (T n)) of spring element ``e`` from the
    generated points (checked against Exudyn above) and its own law, J by central
    differences."""
    points = model.forces.points_function([e.far, e.point])
    (x0, y0, u0x, u0y), (x1, y1, u1x, u1y) = points(q, q_t)
    length = math.hypot(x1 - x0, y1 - y0)
    n = np.array([x1 - x0, y1 - y0]) / length
    rate = float(np.dot([u1x - u0x, u1y - u0y], n))
    delta = length - e.reference
    if e.touching_only and delta >= 0.0:
        return 0.0, np.zeros(len(q))
    tension = e.tension(delta, rate)
    jacobians = [_point_jacobian(points, q, q_t, k) for k in (0, 1)]
    return tension, tension * (n @ jacobians[0]) - tension * (n @ jacobians[1])


def test_generalized_forces_are_the_transposed_jacobian(model):
    """Each spring element's generated function (settling: patches unbounded) against
    Q = J_point^T (-T n) + J_far^T (T n)."""
    forces = model.forces
    q, q_t = _random_state(model, seed=5)
    checked = 0
    for e in forces.springs:
        tension, expected = _spring_expected(model, e, q, q_t)
        out = _forces(model, forces.force_function([e], [], []), q, q_t, settling=True)
        if tension == 0.0:
            assert not np.any(out), e.name
            continue
        # central differences of smooth trigonometry: error ~h^2 = 1e-12 relative, the
        # rounding of the quotient ~1e-16 / 1e-6 = 1e-10 relative; 1e-6 of the largest term
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(out, expected, rtol=0, atol=1e-6 * scale, err_msg=e.name)
        checked += 1
    assert checked >= 5  # the random state presses most contacts in


def test_a_bounded_contact_acts_on_its_patch_only(model):
    """Off its patch a pressed bounded contact gives no force, except while the model
    settles; on it, the same force either way (random states until both cases are seen)."""
    forces = model.forces
    seen = {"on": 0, "off": 0}
    for seed in range(40):
        q, q_t = _random_state(model, seed)
        for e in (e for e in forces.springs if e.patch is not None):
            foot, low, high = e.patch
            (x0, y0, *_), (x1, y1, *_), (fx, fy, *_) = forces.points_function(
                [e.far, e.point, foot]
            )(q, q_t)
            length = math.hypot(x1 - x0, y1 - y0)
            if length >= e.reference:
                continue  # not pressed in
            nx, ny = (x1 - x0) / length, (y1 - y0) / length
            slide = (x1 - fx) * -ny + (y1 - fy) * nx  # along the tangent (normal +90 deg)
            function = forces.force_function([e], [], [])
            settling = _forces(model, function, q, q_t, settling=True)
            impact = _forces(model, function, q, q_t, settling=False)
            if not np.any(settling):
                continue  # pressed in, but pulled out fast enough that Eq. 14 gives 0
            on = low <= slide <= high
            seen["on" if on else "off"] += 1
            if on:
                assert np.array_equal(impact, settling), e.name
            else:
                assert not np.any(impact), e.name
    assert seen["on"] >= 3 and seen["off"] >= 3, seen


def test_road_generalized_forces_are_the_transposed_jacobian(model):
    """A wheel gets -f of its road connector's force f: Q = J_wheel^T (-f), J by central
    differences of the wheel centre's position (the review found only the golden run covered
    this)."""
    forces = model.forces
    wheels, braked = set(), False
    for seed in range(20):  # random states: some press each wheel into the road
        # near the design state, where the wheels touch the road
        q, q_t = _random_state(model, seed=seed, scale=0.05)
        q_t = (np.array(q_t) * 4.0).tolist()  # 0.2 of the random velocities
        # the road pushes up; at 0.5 s the striker brakes (base.yaml: from 0.25 s), which
        # gives its wheels a horizontal force too
        for r, t in ((r, t) for r in forces.roads for t in (0.0, 0.5)):
            out = _forces(model, forces.force_function([], [r], []), q, q_t, False, t)
            points = forces.points_function([r.wheel])
            fx, fy = r.force(t, *points(q, q_t)[0])
            braked |= fx != 0.0
            if fx == 0.0 and fy == 0.0:
                assert not np.any(out), r.name
                continue
            expected = -np.array([fx, fy]) @ _point_jacobian(points, q, q_t, 0)
            # as for the springs: central differences of smooth trigonometry, 1e-6 of the
            # largest term is far above their error and far below a wrong sign or lever
            scale = np.max(np.abs(expected))
            np.testing.assert_allclose(out, expected, rtol=0, atol=1e-6 * scale, err_msg=r.name)
            wheels.add(r.name)
    assert len(wheels) == len(forces.roads) == 4  # every wheel checked at least once
    assert braked  # and a horizontal force among them


@pytest.mark.parametrize("which", ["points", "surface"])
def test_the_model_function_is_the_sum_of_its_elements(which, model, surface_model):
    """The function Exudyn calls (all elements in one) against the one-element functions,
    with the point contacts and with the default contacts on the body's surface."""
    model = model if which == "points" else surface_model
    forces = model.forces
    assert (len(forces.outlines) >= 5) == (which == "surface")
    total = forces.force_function()
    single = [forces.force_function([e], [], []) for e in forces.springs]
    single += [forces.force_function([], [r], []) for r in forces.roads]
    # the contacts on the body's surface (issue 20), each alone
    single += [forces.force_function([], [], [o]) for o in forces.outlines]
    # random states of three sizes; a state counts where 4 or more elements act (a sum of
    # fewer tells little), and at least three such states are checked
    checked = 0
    for seed, scale in ((s, sc) for s in range(5, 15) for sc in (1.0, 0.2, 0.05)):
        q, q_t = _random_state(model, seed, scale)
        for settling in (True, False):
            out = _forces(model, total, q, q_t, settling, 0.5)
            parts = [_forces(model, f, q, q_t, settling, 0.5) for f in single]
            if sum(np.any(p) for p in parts) < 4:
                continue
            # the same terms summed in another order: roundoff of the largest only
            scale_q = max(np.max(np.abs(p)) for p in parts)
            np.testing.assert_allclose(out, sum(parts), rtol=0, atol=1e-12 * scale_q)
            checked += 1
        if checked >= 6:
            break
    assert checked >= 3, checked


def test_a_blown_up_state_gives_no_force(model):
    """NaN coordinates (a diverged Newton iterate): no element acts and nothing raises (the
    solver reports the blow-up)."""
    nan = [math.nan] * model.forces.size
    q, q_t = _random_state(model)
    for coordinates, velocities in ((nan, nan), (q, nan)):
        out = _forces(model, model.forces.force_function(), coordinates, velocities, False)
        if velocities is nan and coordinates is nan:
            assert np.array_equal(out, np.zeros(model.forces.size))
        else:
            # finite positions, NaN rates: an acting element's force is NaN or zero, never a
            # finite wrong number
            assert np.all(np.isnan(out) | (out == 0.0))


def test_length_state_and_values_are_the_elements(model):
    """The touch-down event's length, the settle check's state and the per-element values
    from their generated code against the generated points and the elements' own laws."""
    forces = model.forces
    mbs = model.mbs
    q, q_t = _random_state(model, seed=8, scale=0.2)
    mbs.systemData.SetODE2Coordinates(q, exu.ConfigurationType.Current)
    mbs.systemData.SetODE2Coordinates_t(q_t, exu.ConfigurationType.Current)
    state = forces.state(mbs)
    values = forces.element_values(0.5, q, q_t)
    assert set(values) == set(forces.names)
    for e in forces.springs:
        (x0, y0, *_), (x1, y1, *_) = forces.points_function([e.far, e.point])(q, q_t)
        assert forces.length(mbs, e.name) == pytest.approx(math.hypot(x1 - x0, y1 - y0), abs=1e-15)
        tension, far, point = state[e.name]
        np.testing.assert_allclose(np.r_[far, point], [x0, y0, x1, y1], rtol=0, atol=1e-15)
        assert values[e.name] == tension
        if e.patch is None:  # bounded contacts: the patch test above
            assert tension == pytest.approx(_spring_expected(model, e, q, q_t)[0], rel=1e-12)
    for r in forces.roads:
        assert values[r.name] == r.force(0.5, *forces.points_function([r.wheel])(q, q_t)[0])


def test_compiled_sources_keep_their_traceback_lines_only_while_cached(monkeypatch):
    # a long calibration over geometries compiles a new source per geometry: the lines kept
    # for tracebacks must go with the code the cache drops
    import linecache

    from crashlab.model import force_code

    monkeypatch.setattr(force_code, "CODE_CACHE_SIZE", 3)
    monkeypatch.setattr(force_code, "_CODE_CACHE", type(force_code._CODE_CACHE)())
    names = []
    for k in range(6):
        code = force_code._code(f"def f():\n    return {k}\n", "f")
        names.append(code.co_filename)
        assert code.co_filename in linecache.cache
    assert len(force_code._CODE_CACHE) == 3
    assert [n in linecache.cache for n in names] == [False] * 3 + [True] * 3
    # a hit returns the cached code, and keeps its lines
    assert force_code._code("def f():\n    return 5\n", "f").co_filename == names[-1]


def test_the_generated_block_contact_is_evaluate_block_bit_for_bit(surface_model):
    """The solve's outline contacts on blocks are written into the generated force function
    (force_code.block_code, issue 24); while settling, the function calls the contact's own
    evaluate_block instead. For the chin-chest pair (the jaw and the braincase on the torso's
    block, both on the occupant: its settle keeps the block) the two paths must give the same
    doubles on any state: random states of three sizes, every element that acts compared with
    np.array_equal (any reordering of a float operation would show here)."""
    own = [e for e in surface_model.forces.outlines if e.name.startswith("contact_head_upper_body")]
    assert len(own) == 2  # the jaw and the braincase
    acting = 0
    for element in own:
        function = surface_model.forces.force_function([], [], [element])
        for seed, scale in ((s, sc) for s in range(40) for sc in (0.05, 0.2, 1.0)):
            q, q_t = _random_state(surface_model, seed, scale)
            generated = _forces(surface_model, function, q, q_t, settling=False)
            evaluated = _forces(surface_model, function, q, q_t, settling=True)
            assert np.array_equal(generated, evaluated), (element.name, seed, scale)
            acting += bool(np.any(generated))
    assert acting >= 5, acting  # the states press the chin or the head into the torso


def _exec_plain(source: str, name: str, namespace: dict):
    """``source``'s function compiled from its own text, no cache (the reference)."""
    scope = {"sqrt": math.sqrt, "cos": math.cos, "sin": math.sin, "hypot": math.hypot}
    scope.update(inf=math.inf, **namespace)
    exec(compile(source, "<plain>", "exec"), scope)
    return scope[name]


def test_sources_that_differ_in_float_constants_share_one_code(monkeypatch):
    # a study's geometries give force sources that differ in a few constants: the second and
    # later ones reuse one code with those constants read by name, which must compute the same
    # doubles as each source compiled from its text; strings, comments and names with digits
    # are not constants
    from crashlab.model import force_code

    monkeypatch.setattr(force_code, "_CODE_CACHE", type(force_code._CODE_CACHE)())
    monkeypatch.setattr(force_code, "_TEMPLATES", type(force_code._TEMPLATES)())
    template = (
        "def f(x1, q2):\n"
        "    y1e5 = x1 * {a} - q2 * -{b}  # 2.5 in a comment\n"
        "    z = (y1e5 + {c}) ** 2 + 2.0 * {a} + {d}\n"
        "    return [z, '1.5', \"3.0e-3\", x1 ** 0.5, -{b}]\n"
    )
    values = [
        dict(a="0.1", b="1.6500000000000004", c="1e-05", d="3.0"),
        dict(a="0.1", b="1.6499999999999995", c="1e-05", d="3.0"),  # b differs
        dict(a="0.30000000000000004", b="7.25", c="1e-05", d="3.0"),  # a, b differ
        dict(a="0.30000000000000004", b="7.25", c="3e-08", d="4.0"),  # and c, d
    ]
    codes = []
    for k, v in enumerate(values):
        source = template.format(**v)
        for x1, q2 in ((0.7, -1.3), (1e-3, 2.0), (3.0, 0.0)):
            cached = force_code._compiled(source, "f", {})(x1, q2)
            plain = _exec_plain(source, "f", {})(x1, q2)
            assert [float(a).hex() if isinstance(a, float) else a for a in cached] == [
                float(b).hex() if isinstance(b, float) else b for b in plain
            ], (k, x1, q2)
        code, constants = force_code._code_and_constants(source, "f")
        codes.append(code)
        assert all(not isinstance(c, str) for c in constants.values())
    assert codes[0] is not codes[1]  # the first source compiled as it is
    assert len(force_code._TEMPLATES) == 1  # one template for all four
    # the constants by (line, index): a, b on line 1; c, 2.0, a, d on line 2; 0.5, b on line
    # 3; named: b's for the second source, a's and b's for the third (a new code), and c and d
    # too for the fourth
    b, a = [(1, 1), (3, 1)], [(1, 0), (2, 2)]
    variants = next(iter(force_code._TEMPLATES.values())).variants
    assert [sorted(v) for v in variants] == [
        sorted(b),
        sorted(a + b),
        sorted(a + b + [(2, 0), (2, 3)]),
    ]
    # a name's digits differ (the text without digits is the same): compiled as it is
    other = template.format(**values[1]).replace("y1e5", "y2e5")
    assert force_code._compiled(other, "f", {})(0.7, -1.3) == _exec_plain(other, "f", {})(0.7, -1.3)
    assert force_code._code_and_constants(other, "f")[1] == {}
    assert len(variants) == 3


@pytest.mark.parametrize("backsets", [("90.07 mm", "41.05 mm", "56.59 mm")])
def test_force_functions_of_other_geometries_are_bit_identical_to_their_own_source(
    monkeypatch, backsets
):
    # headrest_design's runs differ in the backset: the second and third models' force
    # functions come from the first one's template with the differing constants by name, and
    # must give the same doubles as each model's source compiled from its text, on random
    # states, settling and not
    from crashlab.model import force_code, forces

    monkeypatch.setattr(force_code, "_CODE_CACHE", type(force_code._CODE_CACHE)())
    monkeypatch.setattr(force_code, "_TEMPLATES", type(force_code._TEMPLATES)())
    seen: list[tuple[str, str, dict]] = []
    real = forces._compiled

    def spy(source: str, name: str, namespace: dict):
        seen.append((source, name, namespace))
        return real(source, name, namespace)

    monkeypatch.setattr(forces, "_compiled", spy)
    codes = []
    for backset in backsets:
        m = build_model(
            load_scenario(SCENARIO, ["headrest.mode=active", f"interior.backset={backset}"])
        )
        function = m.forces._model_function()
        source, name, namespace = next(s for s in reversed(seen) if s[1] == "force")
        plain = _exec_plain(source, name, namespace)
        codes.append(function.__code__)
        for seed, scale in ((s, sc) for s in range(10) for sc in (0.05, 0.3, 1.0)):
            q, q_t = _random_state(m, seed, scale)
            for settling in (False, True):
                a = _forces(m, function, q, q_t, settling)
                b = _forces(m, plain, q, q_t, settling)
                assert a.tobytes() == b.tobytes(), (backset, seed, scale, settling)
    assert codes[1] is codes[2] and codes[0] is not codes[1]
