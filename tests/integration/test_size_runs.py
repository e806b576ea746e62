"""The 5F and 95M occupants (occupant.size, crashlab/scenario/sizes.py) with the same parts as
the 50M, in the rear 31 km/h crash of the population study (studies/headrest_population.yaml)
passive and active, with the headrest at 0.72 and 0.80 m: they settle to a seated rest, their
energy never grows beyond what the actuator puts in, the shipped step is converged within 1%
(tests/integration/test_convergence.py's criterion) and no outline enters another beyond its
pair's allowance (crashlab/signals/outlines.py).

The cases that fail are marked ``xfail(strict=True)`` with the measured reason, on the condition
of their cause (the contact law that makes them fail): with another law the mark lapses and the
case must pass; with the same law a pass is an XPASS failure, and the mark must be revisited.
"""

from __future__ import annotations

import numpy as np
import pytest
from crashcases import SCENARIOS

from crashlab.scenario import load_scenario
from crashlab.signals import mechanical_energy
from crashlab.signals.outlines import ALLOWED

pytestmark = pytest.mark.slow

SIZES = ("5F", "95M")
MODES = ("passive", "active")
HEIGHTS = ("0.72 m", "0.80 m")  # interior.headrest_height: the study's two positions
BASE = "rear_31kmh_passive"  # the study's base (1 ms shipped step); active by headrest.mode
# as tests/integration/test_energy.py: 5000 ulp of E[0] for the summation order
RISE_TOLERANCE = 1e-12
# as tests/integration/test_convergence.py: the criterion every shipped solver.step meets
STEP_TOLERANCE = 0.01
SHORT = ("collision.duration=0.3 s", "output.kinematics_times=[0.1 s]")
QUIET = ("collision.duration=0.3 s", "collision.contact_time=5 s")
# every pair the outline check can make; a car crash with the airbag off checks these at least
PAIRS = tuple(ALLOWED)
CORE_PAIRS = (
    ("head", "headrest"),
    ("head", "backrest"),
    ("head", "torso"),
    ("torso", "backrest"),
    ("pelvis", "cushion"),
    ("pelvis", "backrest"),
)


def _law(pair: str) -> str:
    """The base scenario's force law of a contact pair ('eq14' where the pair has no option)."""
    parameter = load_scenario(SCENARIOS / f"{BASE}.yaml").parameters.get(f"contacts.{pair}.law")
    return "eq14" if parameter is None else str(parameter.value)


# Why the marked cases fail, and while which contact laws (measured at 1 ms, rear 31 km/h; the
# marks are conditional so that they lapse with their cause, and strict so that a case that
# passes while its cause is still there is reported):
# the 95M's head (CG 0.664 m up) rides over the top edge of the pad set at 0.72 m (top
# 0.666 m), 10 mm behind its face, and drops back below it: a point-contact pad law (eq14,
# foam) is cut off at the pad's edge, so it switches on at full penetration (0 -> 3587 N in
# one step), which puts energy in (passive +127 J at 142 ms, active +385 J at 156 ms) and
# lets the head 100 mm into the 50 mm pad. The outline laws hold across the pad's ends.
POINT_PAD = _law("head_headrest") in ("eq14", "foam")
PAD_EDGE = (
    "95M head re-enters the 0.72 m pad past its top edge, where the point-contact pad law is "
    "cut off (outline laws hold across it)"
)
# the 5F's head passes under the pad at 0.80 m and strikes the seat back's top (passive only:
# the active pad catches it); the solver refines its step around the head-headrest touch-down
# only, not this one, so the 1 ms step misses the strike's peak: head 643 m/s^2 at 1 ms, 717
# at 0.5, 739.0 at 0.25, 739.6 at 0.125 ms (measured, 0.3 s runs, Eq. 14 head-seat back)
POINT_SEAT_BACK = _law("head_upper_seat") == "eq14"
SEAT_BACK_STRIKE = (
    "5F head strikes the seat back under the 0.80 m pad: a touch-down the event stepper does "
    "not refine (643 m/s^2 at 1 ms, 739 converged at 0.25 ms)"
)
# every size, the 50M too, while the chin is a point on a chest patch: the head's circle has
# no chin and enters the torso's top corner in the rebound (measured 37-41 mm for the 5F,
# 58-81 mm for the 95M; allowed 30 mm)
POINT_CHIN = _law("head_upper_body") in ("eq14", "foam")
NO_CHIN = "the head's circle has no chin: it enters the torso's top corner (issue 20)"
# at the pad's edge the force jumps (PAD_EDGE), and the peak depends on where a step lands:
# 95M passive 520.7 / 527.7 / 529.4 / 531.9 m/s^2 at 1 / 0.5 / 0.25 / 0.125 ms
# the 5F with the active pad at 0.80 m failed here until the impact's Newton tolerances were
# tightened (crashlab/solve.py, issue 21): at 1e-4 and 1e-2 N the half-step run's upper neck
# joints flipped sign from step to step (+-1e4 rad/s^2), one head sample 2.5% above the
# plateau (267.1 / 273.8 / 269.4 / 266.2 m/s^2 at 1 / 0.5 / 0.25 / 0.125 ms); at 1e-5 and
# 1e-3 N, 268.5 / 268.5 / 268.4 (measured). Numerical damping (spectral radius 0.6) had not
# removed it: an unconverged step, not a mode of the neck.
KNOWN_STEP = {
    ("5F", "passive", "0.80 m"): (POINT_SEAT_BACK, SEAT_BACK_STRIKE),
    ("95M", "passive", "0.72 m"): (POINT_PAD, PAD_EDGE),
    ("95M", "active", "0.72 m"): (POINT_PAD, PAD_EDGE),
}
KNOWN_ENERGY = {
    ("95M", "passive", "0.72 m"): (POINT_PAD, PAD_EDGE),
    ("95M", "active", "0.72 m"): (POINT_PAD, PAD_EDGE),
}
KNOWN_OUTLINE = {
    **{
        (s, m, h, "head", "torso"): (POINT_CHIN, NO_CHIN)
        for s in SIZES
        for m in MODES
        for h in HEIGHTS
    },
    ("95M", "passive", "0.72 m", "head", "headrest"): (POINT_PAD, PAD_EDGE),
    ("95M", "active", "0.72 m", "head", "headrest"): (POINT_PAD, PAD_EDGE),
}


def _cases(known: dict | None = None, pairs: bool = False) -> list:
    """(size, mode, height[, pair]) parameters, the ones in ``known`` marked xfail while the
    condition beside their reason holds."""
    out = []
    for size in SIZES:
        for mode in MODES:
            for height in HEIGHTS:
                for pair in PAIRS if pairs else ((),):
                    key = (size, mode, height, *pair)
                    marks = []
                    if key in (known or {}):
                        condition, reason = known[key]  # type: ignore[index]
                        marks = [pytest.mark.xfail(condition, reason=reason, strict=True)]
                    out.append(pytest.param(*key, marks=marks, id="-".join(key).replace(" ", "")))
    return out


def _run(crash, size: str, mode: str, height: str, *more: str):
    run = crash(
        BASE,
        f"occupant.size={size}",
        f"headrest.mode={mode}",
        f"interior.headrest_height={height}",
        *more,
    )
    return run


@pytest.mark.parametrize(("size", "mode", "height"), _cases(KNOWN_ENERGY))
def test_energy_never_grows_beyond_the_actuators_work(crash, size, mode, height):
    """Passive: the total never rises. Active: a step's rise is at most what the actuator can
    have done in it, |F| |ds| with F its larger end value (its power is F times the pad's
    speed along the guide, ds/dt)."""
    run = _run(crash, size, mode, height)
    assert run.result.complete, run.result.failure  # the run's own energy check
    energy = mechanical_energy(run.model, run.raw)
    total = energy["total"].to_numpy()
    rise = np.diff(total)
    histories = run.raw_histories
    n = len(total)
    force = np.abs(histories["headrest_actuator_force"].to_numpy()[:n])
    stroke = histories["headrest_stroke"].to_numpy()[:n]
    work = np.maximum(force[1:], force[:-1]) * np.abs(np.diff(stroke))
    if mode == "passive":
        assert np.all(work == 0.0)
    excess = rise - work - RISE_TOLERANCE * abs(total[0])
    worst = int(np.argmax(excess))
    t = energy["time"].to_numpy()
    assert excess[worst] <= 0.0, (
        f"energy rises by {rise[worst]:.3g} J at t = {t[worst + 1]:.4f} s "
        f"(actuator work bound {work[worst]:.3g} J)"
    )


@pytest.mark.parametrize(("size", "mode", "height"), _cases(KNOWN_STEP))
def test_step_within_one_percent_of_half_step(crash, size, mode, height):
    peaks = []
    for step in ("1 ms", "0.5 ms"):
        run = _run(crash, size, mode, height, *SHORT, f"solver.step={step}")
        assert run.result.complete, run.result.failure
        summary = run.result.summary
        peaks.append(summary["head_acceleration_resultant_peak"].value)
        # an interior maximum of the shortened run, not its end
        assert 0.05 < summary["head_acceleration_resultant_peak_time"].value < 0.25
    assert abs(peaks[0] - peaks[1]) < STEP_TOLERANCE * abs(peaks[1]), peaks


@pytest.mark.parametrize(("size", "mode", "height", "first", "second"), _cases(KNOWN_OUTLINE, True))
def test_outline_within_its_allowance(crash, size, mode, height, first, second):
    """The outline check (crashlab/signals/outlines.py, in every run's summary) of one pair of
    outlines, on the whole run even where its energy check refused it (the 95M active at
    0.72 m)."""
    run = _run(crash, size, mode, height)
    summary = run.result.summary
    checked = {k for k in summary if k.startswith("outline_") and k.endswith("_overlap")}
    assert {f"outline_{a}_{b}_overlap" for a, b in CORE_PAIRS} <= checked, sorted(checked)
    key = f"outline_{first}_{second}_overlap"
    if key not in checked:
        pytest.skip(f"this model has no {first}-{second} pair (airbag off, or no jaw outline)")
    depth, allowed = summary[key].value, ALLOWED[(first, second)][0]
    when = summary[f"{key}_time"].value
    assert depth <= allowed, f"{1e3 * depth:.1f} mm > {1e3 * allowed:.0f} mm at {when:.3f} s"


def test_the_95m_bottoms_the_pad_without_going_through_it(crash):
    """The population study's deepest pad case, the 95M passive at 40 km/h with the headrest
    at 0.80 m: with a linear pad (no bottoming) his head went 52.6 mm into the 50 mm pad
    (measured). The pad's bottoming (contacts.head_headrest.bottoming_*) stops it inside the
    pad, the energy still never grows, and the case does bottom (beyond the 40 mm depth:
    otherwise this test would not test the bottoming)."""
    run = _run(crash, "95M", "passive", "0.80 m", "collision.striker_speed=40 km/h", *SHORT)
    assert run.result.complete, run.result.failure
    summary = run.result.summary
    depth = summary["outline_head_headrest_overlap"].value
    allowed = ALLOWED[("head", "headrest")][0]
    bottoming = run.result.scenario["contacts.head_headrest.bottoming_depth"]
    assert bottoming < depth <= allowed, f"{1e3 * depth:.1f} mm"
    total = mechanical_energy(run.model, run.raw)["total"].to_numpy()
    assert np.max(np.diff(total)) <= RISE_TOLERANCE * abs(total[0])


@pytest.mark.parametrize("size", SIZES)
def test_settles_to_rest(crash, size):
    """Nothing hits the car within 0.3 s: whatever moves is a settling error (bounds as in
    tests/integration/test_settle.py: 1 mm and 0.1 deg, 1 mm/s and 0.1 deg/s)."""
    run = crash("rear_33kmh", *QUIET, f"occupant.size={size}")
    q, q_t = run.coordinates("occupant"), run.coordinates("occupant", "q_t")
    index = run.model.trees["occupant"].index
    drift = np.max(np.abs(q - q[0]), axis=0)
    speed = np.max(np.abs(q_t), axis=0)
    for name in ("pelvis_x", "pelvis_z"):
        assert drift[index[name]] < 1e-3 and speed[index[name]] < 1e-3, name
    angles = slice(index["lower_body"], None)
    assert np.all(drift[angles] < np.radians(0.1)) and np.all(speed[angles] < np.radians(0.1))


def test_same_parts_for_every_size(crash):
    """No second occupant model: the 5F's model has the 50M's bodies, joints and force
    elements, by name, with other numbers."""
    small, mid = crash("rear_33kmh", *QUIET, "occupant.size=5F"), crash("rear_33kmh", *QUIET)
    links = lambda run: [link.name for link in run.model.trees["occupant"].links]  # noqa: E731
    springs = lambda run: [e.name for e in run.model.forces.springs]  # noqa: E731
    assert links(small) == links(mid) and springs(small) == springs(mid)
    masses = [link.mass for link in small.model.trees["occupant"].links]
    assert masses != [link.mass for link in mid.model.trees["occupant"].links]


def _sled_settled(name: str, size: str, method: str):
    from crashlab.model.build import build_model
    from crashlab.scenario import load_scenario
    from crashlab.solve import settle

    sc = load_scenario(SCENARIOS / f"{name}.yaml", [f"occupant.size={size}"])
    model = build_model(sc)
    return model, settle(model, method)  # raises SolverError if the settle check fails


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize(
    "name", ["sled_euroncap_low_16kmh", "sled_euroncap_medium_16kmh", "sled_euroncap_high_24kmh"]
)
def test_sled_sizes_settle_statically_to_the_dynamic_rest(name, size, capfd):
    """On the Euro NCAP sleds the static settle's first Newton step took the 5F and 95M
    through the held seat, and Newton came back to no seated state (the settle check refused
    it: 5F pelvis 0.206 m away, 95M lower body -40 deg; with the outline contacts the first try
    does not converge, for the 50M too). The retried, damped static settle (crashlab/solve.py,
    SETTLE_RETRY_STABILIZER) reaches the rest the dynamic settle reaches, and the failed
    first try leaves nothing on stdout (Exudyn's SolveStatic printed a failure banner)."""
    model, static = _sled_settled(name, size, "static")
    assert capfd.readouterr().out == ""
    _, dynamic = _sled_settled(name, size, "dynamic")
    index = model.trees["occupant"].index
    a, b = static["occupant"], dynamic["occupant"]
    # seated: the pelvis within 5 cm of its design place, every joint within 10 deg
    assert abs(a[index["pelvis_z"]]) < 0.05
    assert np.all(np.abs(a[index["lower_body"] :]) < np.radians(10.0))
    # the same rest: the dynamic settle stops at 1 s with the neck still swinging (measured
    # for the 95M: 0.06 rad/s, C7-T1 1.1 deg off the static rest, 0.1 deg after 3 s; pelvis
    # within 0.1 mm), so 1 mm and 1.5 deg
    for name_ in ("pelvis_x", "pelvis_z"):
        assert abs(a[index[name_]] - b[index[name_]]) < 1e-3, name_
    assert np.all(np.abs(a[index["lower_body"] :] - b[index["lower_body"] :]) < np.radians(1.5))
