"""Design geometry from the base scenario: the seat and the occupant fit together."""

from pathlib import Path

import numpy as np
import pytest

from crashlab.errors import ModelError
from crashlab.model.geometry import (
    NECK_JOINTS,
    CabinDimensions,
    VehicleDimensions,
    cabin_geometry,
    vehicle_geometry,
)
from crashlab.model.params import from_scenario
from crashlab.scenario import load_scenario

BASE = Path(__file__).resolve().parents[2] / "scenarios" / "base.yaml"


@pytest.fixture(scope="module")
def base():
    return load_scenario(BASE)


def test_vehicle_points(base):
    v = vehicle_geometry(from_scenario(VehicleDimensions, base))
    # wheelbase and overall length from the scenario, to float precision
    assert v.front_axle[0] - v.rear_axle[0] == pytest.approx(base["vehicle_geometry.wheelbase"])
    length = v.front_bumper[0] - v.rear_bumper[0]
    assert length == pytest.approx(4.70, abs=1e-12)
    # caster: the front strut leans rearward by the Table 4 angle (4 deg)
    assert np.degrees(np.arctan2(-v.front_suspension_axis[0], v.front_suspension_axis[1])) == (
        pytest.approx(4.0, abs=1e-12)
    )


def test_occupant_touches_seat_and_clears_headrest(base):
    c = cabin_geometry(from_scenario(CabinDimensions, base))
    # torso back points lie on the backrest face: gap zero at design (float precision)
    for point in c.torso_back_points:
        assert np.dot(point - c.backrest_face.point, c.backrest_face.normal) == pytest.approx(
            0.0, abs=1e-12
        )
    # backset: head back to headrest face along x equals the scenario's value
    gap = (c.head_com[0] - c.head_radius) - c.headrest_face.point[0]
    assert gap == pytest.approx(base["interior.backset"], abs=1e-12)
    assert len(c.neck_joints) == NECK_JOINTS
    # neck length is the sum of the four segments
    segments = np.linalg.norm(np.diff(np.array(c.neck_joints), axis=0), axis=1)
    assert segments.sum() == pytest.approx(base["occupant.neck_length"], rel=1e-12)


def test_headrest_far_from_head_height_is_impossible(base):
    sc = base.with_overrides(["interior.headrest_height=0.3 m"])
    with pytest.raises(ModelError, match="headrest"):
        cabin_geometry(from_scenario(CabinDimensions, sc))


def test_airbag_behind_the_face_is_impossible(base):
    sc = base.with_overrides(["interior.airbag_x=-0.3 m"])
    with pytest.raises(ModelError, match="airbag"):
        cabin_geometry(from_scenario(CabinDimensions, sc))
