"""The settled occupant is at rest and the seat carries its weight.

The striker starts 5 s of closing speed away (collision.contact_time = 5 s: ~46 m), so
nothing happens in a 0.3 s run: whatever moves is a settling error.
"""

from __future__ import annotations

import numpy as np
import pytest

QUIET = ("collision.duration=0.3 s", "collision.contact_time=5 s")


@pytest.fixture(scope="module")
def quiet(crash):
    return crash("rear_33kmh", *QUIET)


def test_no_contact_in_quiet_run(quiet):
    assert np.all(quiet.result.time_histories["contact_vehicle_vehicle"] == 0.0)
    assert quiet.result.events["first_contact_time"] is None


def test_occupant_stays_put(quiet):
    q = quiet.coordinates("occupant")
    q_t = quiet.coordinates("occupant", "q_t")
    index = quiet.model.trees["occupant"].index
    drift = np.max(np.abs(q - q[0]), axis=0)
    # 1 mm / 0.1 deg over 0.3 s: a settling residual of 1 N on the ~2e4-5e4 N/m seat
    # contacts would already show as 0.02-0.05 mm; the static solve is converged to 1e-8
    # relative, so anything near these bounds means the occupant is not in equilibrium
    # (measured: < 1e-12 m and rad)
    for name in ("pelvis_x", "pelvis_z"):
        assert drift[index[name]] < 1e-3, (name, drift[index[name]])
    for name in (
        "lower_body",
        "upper_body",
        "vertebra_1",
        "vertebra_2",
        "vertebra_3",
        "vertebra_4",
        "head",
    ):
        assert drift[index[name]] < np.radians(0.1), (name, drift[index[name]])
    # velocities: ~0 (1 mm/s, 0.1 deg/s; measured ~1e-12)
    speed = np.max(np.abs(q_t), axis=0)
    assert speed[index["pelvis_x"]] < 1e-3 and speed[index["pelvis_z"]] < 1e-3
    assert np.all(speed[index["lower_body"] :] < np.radians(0.1))


def test_vehicle_1_at_rest_too(quiet):
    q = quiet.coordinates("vehicle_1")
    assert np.max(np.abs(q - q[0])) < 1e-6  # m and rad
    assert np.max(np.abs(quiet.coordinates("vehicle_1", "q_t"))) < 1e-6


def _occupant_weight(run) -> float:
    g = run.model.p("environment.gravity")
    return g * sum(link.mass for link in run.model.trees["occupant"].links)


def _occupant_elements(run):
    """Spring elements (contacts, belts) between the occupant and something else."""
    return [
        e.name
        for e in run.model.forces.springs
        if e.point.tree == "occupant" and e.far.tree != "occupant"
    ]


def test_external_forces_carry_the_weight_exactly(quiet):
    """Sum of vertical force components on the occupant from all its external contacts and
    belts, each along its actual line of action (tests/unit/test_model_forces.py holds the
    points to Exudyn's own tree kinematics), = weight."""
    state = quiet.model.forces.state(quiet.model.mbs)  # the state at the run's end
    vertical = 0.0
    names = _occupant_elements(quiet)
    for name in names:
        tension, p0, p1 = state[name]
        # a tension pulls the point (occupant) toward the far point
        force_on_occupant = -tension * (p1 - p0) / np.linalg.norm(p1 - p0)
        vertical += force_on_occupant[1]  # Exudyn y is up
    assert {"seatbelt_torso", "seatbelt_lap", "contact_lower_body_lower_seat_rear"} <= set(names)
    # 1e-4 relative (0.07 N): the static Newton tolerance is 1e-8 relative / 1e-6 N and the
    # state is unchanged after 0.3 s (previous test), so only roundoff is left
    assert vertical == pytest.approx(_occupant_weight(quiet), rel=1e-4)


def test_seat_contacts_at_t0_carry_the_weight(quiet):
    """From the recorded result at t = 0: cushion + backrest contacts, projected on their
    surface normals (rotated with vehicle pitch and backrest recline), = weight."""
    th = quiet.result.time_histories.iloc[0]
    run = quiet
    cabin = run.model.cabin
    q1 = run.coordinates("vehicle_1")[0]
    i1 = run.model.trees["vehicle_1"].index
    pitch = q1[i1["vehicle_1_body"]]
    backrest = pitch + q1[i1["backrest"]]

    def up(normal, angle):  # vertical component of a normal rotated by angle (rad)
        return np.sin(angle) * normal[0] + np.cos(angle) * normal[1]

    cushion = th["contact_lower_body_lower_seat_rear"] + th["contact_lower_body_lower_seat_front"]
    back = (
        th["contact_upper_body_backrest_lower"]
        + th["contact_upper_body_backrest_upper"]
        + th["contact_lower_body_backrest"]  # the pelvis on the backrest face
    )
    vertical = cushion * up(cabin.cushion.normal, pitch) + back * up(
        cabin.backrest_face.normal, backrest
    )
    # both carry load: the reclined backrest (normal ~25 deg from horizontal) takes ~20 %
    assert cushion > 0.5 * _occupant_weight(run) and back > 0.0
    # every other occupant contact is open at rest (head free, chest off the dashboard)
    for name in (
        "contact_head_headrest",
        "contact_head_upper_seat",
        "contact_head_dashboard",
        "contact_upper_body_dashboard",
    ):
        assert th[name] == 0.0, name
    # the belts are horizontal springs (far anchor 50 m ahead at the same height): no
    # vertical share. The projection uses the design normals rotated by the joint angles;
    # the contact line also tilts by slide / 50 m (< 1e-3 rad for < 5 cm of slide), so
    # 0.5 % (3.5 N) is generous for the projection error yet catches a missing contact
    assert vertical == pytest.approx(_occupant_weight(run), rel=5e-3)
