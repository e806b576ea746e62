"""crashlab's planar forward kinematics (used for all post-processed positions, velocities,
energies) against Exudyn's own kinematic-tree sensors on the same solved run."""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest
from crashcases import solve_case

from crashlab.model.kinematics import point_position, point_velocity, tree_frames

# (tree, link, design point) -- head CG (the recorded head signals), a suspension wheel
# (joint frame rotated along the strut: exercises the rotated-frame code path), the backrest
# top (revolute on the pitching body), the active headrest (prismatic on the backrest) and
# the striker's front wheel (mirrored vehicle).
POINTS = [
    ("occupant", "head", lambda m: m.cabin.head_com),
    ("occupant", "vertebra_2", lambda m: m.cabin.neck_joints[2]),
    (
        "vehicle_1",
        "vehicle_1_front_wheel",
        lambda m: m.trees["vehicle_1"].origin["vehicle_1_front_wheel"] + np.array([0.1, 0.05]),
    ),
    ("vehicle_1", "backrest", lambda m: m.cabin.backrest_top),
    ("vehicle_1", "headrest", lambda m: m.cabin.headrest_centre),
    (
        "vehicle_2",
        "vehicle_2_front_wheel",
        lambda m: m.trees["vehicle_2"].origin["vehicle_2_front_wheel"],
    ),
]
# 1e-9 m and 1e-9 m/s: both sides evaluate the same rigid-body formulas in double precision
# on the same recorded coordinates (positions ~1-10 m: roundoff ~1e-15 m), so any real
# disagreement (a wrong offset or frame rotation) shows up as mm, not nm
TOLERANCE = 1e-9


def _local(tree, link: str, point: np.ndarray) -> list[float]:
    # design point -> link joint frame, undoing a constant joint-frame rotation
    i = tree.index[link]
    r = point - tree.origin[link]
    a = tree.links[i].rotation
    c, s = np.cos(a), np.sin(a)
    return [c * r[0] + s * r[1], -s * r[0] + c * r[1], 0.0]


@pytest.fixture(scope="module")
def sensed():
    added = {}

    def add_sensors(model):
        # added after build_model: solve() re-assembles the system (_initial_state) before
        # integrating, so the new sensors are recorded at every step like the built-in ones
        for k, (tree_name, link, point) in enumerate(POINTS):
            tree = model.trees[tree_name]
            for kind in ("Position", "Velocity"):
                added[(k, kind)] = model.mbs.AddSensor(
                    eii.SensorKinematicTree(
                        objectNumber=model.tree_objects[tree_name],
                        linkNumber=tree.index[link],
                        localPosition=_local(tree, link, point(model)),
                        outputVariableType=getattr(exu.OutputVariableType, kind),
                        storeInternal=True,
                        writeToFile=False,
                    )
                )

    # active headrest (to have its link), rear impact: all three trees move and rotate
    run = solve_case("rear_20kmh_active", ("collision.duration=0.3 s",), prepare=add_sensors)
    return run, added


@pytest.mark.parametrize("k", range(len(POINTS)), ids=[p[1] for p in POINTS])
def test_fk_matches_exudyn(sensed, k):
    run, added = sensed
    tree_name, link, point = POINTS[k]
    tree = run.model.trees[tree_name]
    frames = tree_frames(tree, run.coordinates(tree_name), run.coordinates(tree_name, "q_t"))
    design = point(run.model)
    position = point_position(tree, frames, link, design)
    velocity = point_velocity(tree, frames, link, design)
    exu_position = np.array(run.model.mbs.GetSensorStoredData(added[(k, "Position")]))
    exu_velocity = np.array(run.model.mbs.GetSensorStoredData(added[(k, "Velocity")]))
    assert len(exu_position) == run.steps
    np.testing.assert_array_equal(exu_position[:, 0], run.time)
    # the comparison is meaningful: the point really moves (impact at 0.05 s)
    assert np.ptp(position[:, 0]) > 0.01
    np.testing.assert_allclose(position, exu_position[:, 1:3], rtol=0, atol=TOLERANCE)
    np.testing.assert_allclose(velocity, exu_velocity[:, 1:3], rtol=0, atol=TOLERANCE)
    # at design (before settling) the FK reproduces the design point exactly
    zero = np.zeros((1, len(tree.links)))
    np.testing.assert_allclose(
        point_position(tree, tree_frames(tree, zero), link, design)[0], design, atol=1e-12
    )
