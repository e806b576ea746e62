"""The force elements' own tree kinematics (crashlab.model.forces) against Exudyn's.

Contacts, belts and the road are computed from the trees' coordinates in Python (issue 13),
no longer through Exudyn's tree markers: their points must be where Exudyn's markers are, move
as fast, and their generalized forces must be the transposed point Jacobian times the force.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest

from crashlab.model.build import build_model
from crashlab.model.forces import _position, _road, _spring, _velocity
from crashlab.scenario import load_scenario

SCENARIO = "scenarios/rear_33kmh.yaml"


@pytest.fixture(scope="module")
def model():
    # the guided active headrest adds a prismatic link on a rotated frame (the headrest)
    return build_model(load_scenario(SCENARIO, ["headrest.mode=active"]))


def _random_state(model, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    n = model.forces.size
    # large angles and slides: a wrong sign or frame shows at first order, not hidden
    return rng.uniform(-0.6, 0.6, n), rng.uniform(-3.0, 3.0, n)


def test_points_and_velocities_are_exudyns(model):
    mbs = model.mbs
    anchors = {}
    for e in model.forces.springs:
        anchors[f"{e.name}/far"], anchors[f"{e.name}/point"] = e.far, e.point
    for e in model.forces.roads:
        anchors[f"{e.name}/wheel"] = e.wheel
    markers = {
        key: mbs.AddMarker(
            eii.MarkerKinematicTreeRigid(
                objectNumber=model.tree_objects[a.tree],
                linkNumber=a.link,
                localPosition=[a.local[0], a.local[1], 0.0],
            )
        )
        for key, a in anchors.items()
    }
    mbs.Assemble()
    q, q_t = _random_state(model)
    mbs.systemData.SetODE2Coordinates(q.tolist(), exu.ConfigurationType.Current)
    mbs.systemData.SetODE2Coordinates_t(q_t.tolist(), exu.ConfigurationType.Current)
    frames = model.forces._frames(q, q_t)
    for key, a in anchors.items():
        x, y, rx, ry = _position(frames, a)
        vx, vy = _velocity(frames, a, rx, ry)
        position = mbs.GetMarkerOutput(markers[key], exu.OutputVariableType.Position)
        velocity = mbs.GetMarkerOutput(markers[key], exu.OutputVariableType.Velocity)
        # 1e-12 m, m/s: both are the same few dozen float operations (roundoff only)
        np.testing.assert_allclose([x, y], position[:2], rtol=0, atol=1e-12, err_msg=key)
        np.testing.assert_allclose([vx, vy], velocity[:2], rtol=0, atol=1e-12, err_msg=key)


def test_generalized_forces_are_the_transposed_jacobian(model):
    """Q = J_point^T (-T n) + J_far^T (T n), J by central differences of the positions."""
    forces = model.forces
    q, q_t = _random_state(model, seed=5)
    frames = forces._frames(q, q_t)
    checked = 0
    for e in forces.springs:
        out = [0.0] * forces.size
        tension = _spring(e, frames, forces._specs, out, settling=True)
        if tension == 0.0:
            continue
        x0, y0, _, _ = _position(frames, e.far)
        x1, y1, _, _ = _position(frames, e.point)
        n = np.array([x1 - x0, y1 - y0]) / np.hypot(x1 - x0, y1 - y0)
        expected = np.zeros(forces.size)
        h = 1e-6
        for j in range(forces.size):
            dq = np.zeros(forces.size)
            dq[j] = h
            plus, minus = forces._frames(q + dq, q_t), forces._frames(q - dq, q_t)
            for anchor, sign in ((e.point, -1.0), (e.far, 1.0)):
                dp = np.subtract(_position(plus, anchor)[:2], _position(minus, anchor)[:2])
                expected[j] += sign * tension * float(n @ dp) / (2 * h)
        # central differences of smooth trigonometry: error ~h^2 = 1e-12 relative, the
        # rounding of the quotient ~1e-16 / 1e-6 = 1e-10 relative; 1e-6 of the largest term
        scale = np.max(np.abs(expected))
        np.testing.assert_allclose(out, expected, rtol=0, atol=1e-6 * scale, err_msg=e.name)
        checked += 1
    assert checked >= 5  # the random state presses most contacts in


def test_road_generalized_forces_are_the_transposed_jacobian(model):
    """A wheel gets -f of its road connector's force f: Q = J_wheel^T (-f), J by central
    differences of the wheel centre's position (the review found only the golden run covered
    this)."""
    forces = model.forces
    wheels, braked = set(), False
    for seed in range(20):  # random states: some press each wheel into the road
        q, q_t = _random_state(model, seed=seed)
        q, q_t = 0.05 * q, 0.2 * q_t  # near the design state, where the wheels touch the road
        frames = forces._frames(q, q_t)
        # the road pushes up; at 0.5 s the striker brakes (base.yaml: from 0.25 s), which
        # gives its wheels a horizontal force too
        for r, t in ((r, t) for r in forces.roads for t in (0.0, 0.5)):
            out = [0.0] * forces.size
            _road(r, t, frames, forces._specs, out)
            x, y, rx, ry = _position(frames, r.wheel)
            fx, fy = r.force(t, x, y, *_velocity(frames, r.wheel, rx, ry))
            braked |= fx != 0.0
            if fx == 0.0 and fy == 0.0:
                continue
            expected = np.zeros(forces.size)
            h = 1e-6
            for j in range(forces.size):
                dq = np.zeros(forces.size)
                dq[j] = h
                plus, minus = forces._frames(q + dq, q_t), forces._frames(q - dq, q_t)
                dp = np.subtract(_position(plus, r.wheel)[:2], _position(minus, r.wheel)[:2])
                expected[j] = -(fx * dp[0] + fy * dp[1]) / (2 * h)
            # as for the springs: central differences of smooth trigonometry, 1e-6 of the
            # largest term is far above their error and far below a wrong sign or lever
            scale = np.max(np.abs(expected))
            np.testing.assert_allclose(out, expected, rtol=0, atol=1e-6 * scale, err_msg=r.name)
            wheels.add(r.name)
    assert len(wheels) == len(forces.roads) == 4  # every wheel checked at least once
    assert braked  # and a horizontal force among them
