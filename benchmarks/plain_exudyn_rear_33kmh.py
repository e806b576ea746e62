"""The rear 33 km/h model of scenarios/rear_33kmh.yaml written the obvious way in plain Exudyn.

The reference peer of benchmarks/bench_speed.py (issue 13): no crashlab import, literal
parameters, Python user functions for the contacts, Exudyn's default solver settings apart
from the step, the end time and the spectral radius. The tables below are crashlab's
assembled model of that scenario (the same bodies, joints, points and laws, dumped once from
``crashlab.model.build`` on 2026-12-15 and rounded to 1e-12), so the two runs solve the same
equations and their head peaks must agree.

Run: ``python benchmarks/plain_exudyn_rear_33kmh.py [--newton full|modified] [--step S]``.
Prints the settle and solve wall times [s], Exudyn's solver counters and the peak resultant
head acceleration [m/s^2], as one JSON line (bench_speed.py reads it).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

TREES = {
    "vehicle_1": {
        "base": [0.0, 0.0],
        # joint, parent, joint rotation [rad], joint offset in the parent's frame [m],
        # mass [kg], COM [m], I_zz [kg m^2], joint spring [N/m | N m/rad], damper, spring zero
        "links": [
            ("PrismaticX", -1, 0.0, [0.0, 0.0], 0.0, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0),
            ("PrismaticY", 0, 0.0, [0.0, 0.55], 0.0, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0),
            (
                "RevoluteZ",
                1,
                0.0,
                [0.0, 0.0],
                1332.0,
                [0.013438438438, 0.008964339758],
                1948.247194842658,
                0.0,
                0.0,
                0.0,
            ),
            (
                "PrismaticY",
                2,
                0.06981317008,
                [1.1, -0.24],
                40.0,
                [0.0, 0.0],
                1.922,
                60000.0,
                6000.0,
                -0.130988280869,
            ),
            (
                "PrismaticY",
                2,
                -0.0,
                [-1.65, -0.24],
                40.0,
                [0.0, 0.0],
                1.922,
                60000.0,
                6000.0,
                -0.0871128,
            ),
            (
                "RevoluteZ",
                2,
                0.0,
                [-0.22, -0.07],
                38.0,
                [-0.137649240259, 0.316015215217],
                1.674472889526,
                11459.155902616465,
                572.957795130823,
                0.0,
            ),
        ],
    },
    "occupant": {
        "base": [-0.1, 0.0],
        # joint, parent, joint rotation [rad], joint offset in the parent's frame [m],
        # mass [kg], COM [m], I_zz [kg m^2], joint spring [N/m | N m/rad], damper, spring zero
        "links": [
            ("PrismaticX", -1, 0.0, [0.0, 0.0], 0.0, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0),
            ("PrismaticY", 0, 0.0, [0.0, 0.53], 0.0, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0),
            ("RevoluteZ", 1, 0.0, [0.0, 0.0], 25.0, [0.0, 0.0], 0.35, 0.0, 0.0, 0.0),
            (
                "RevoluteZ",
                2,
                0.0,
                [-0.042261826174, 0.090630778704],
                40.0,
                [-0.095089108892, 0.203919252083],
                1.0,
                28.647889756541,
                2.864788975654,
                0.0,
            ),
            (
                "RevoluteZ",
                3,
                0.0,
                [-0.190178217783, 0.407838504166],
                0.2,
                [0.00404404758, 0.015092591036],
                0.0001,
                85.943669269623,
                1.145915590262,
                0.0,
            ),
            (
                "RevoluteZ",
                4,
                0.0,
                [0.008088095159, 0.030185182072],
                0.2,
                [0.00404404758, 0.015092591036],
                0.0001,
                85.943669269623,
                1.145915590262,
                0.0,
            ),
            (
                "RevoluteZ",
                5,
                0.0,
                [0.008088095159, 0.030185182072],
                0.2,
                [0.00404404758, 0.015092591036],
                0.0001,
                85.943669269623,
                1.145915590262,
                0.0,
            ),
            (
                "RevoluteZ",
                6,
                0.0,
                [0.008088095159, 0.030185182072],
                0.2,
                [0.00404404758, 0.015092591036],
                0.0001,
                85.943669269623,
                1.145915590262,
                0.0,
            ),
            (
                "RevoluteZ",
                7,
                0.0,
                [0.008088095159, 0.030185182072],
                5.0,
                [0.02, 0.05],
                0.025,
                85.943669269623,
                1.145915590262,
                0.0,
            ),
        ],
    },
    "vehicle_2": {
        "base": [-5.158333333333, 0.0],
        # joint, parent, joint rotation [rad], joint offset in the parent's frame [m],
        # mass [kg], COM [m], I_zz [kg m^2], joint spring [N/m | N m/rad], damper, spring zero
        "links": [
            ("PrismaticX", -1, 0.0, [0.0, 0.0], 0.0, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0),
            ("PrismaticY", 0, 0.0, [0.0, 0.55], 0.0, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0),
            ("RevoluteZ", 1, 0.0, [0.0, 0.0], 1450.0, [0.0, 0.0], 2265.625, 0.0, 0.0, 0.0),
            (
                "PrismaticY",
                2,
                0.06981317008,
                [1.1, -0.24],
                40.0,
                [0.0, 0.0],
                1.922,
                60000.0,
                6000.0,
                -0.142592347793,
            ),
            (
                "PrismaticY",
                2,
                -0.0,
                [-1.65, -0.24],
                40.0,
                [0.0, 0.0],
                1.922,
                60000.0,
                6000.0,
                -0.09483,
            ),
        ],
    },
}
# spring-dampers between a far point behind a surface and a body point (length - reference
# = gap): name, far (tree, link, local point), point, reference length [m], k [N/m], d [N s/m],
# contact smoothing width [m] (None: a linear two-sided belt spring), bounded patch or None
SPRINGS = [
    (
        "contact_head_headrest",
        ("vehicle_1", 5, [-50.21508766332, 0.719210011156]),
        ("occupant", 8, [0.02, 0.05]),
        50.095,
        29194.0,  # scenarios/base.yaml: calibrated (issue 11); Table 7 gives 8000 N/m
        131.27,  # calibrated; Table 7 gives 100 N s/m
        0.005,
        None,
    ),
    (
        "contact_head_upper_seat",
        ("vehicle_1", 5, [-45.59263336378, -20.512964744261]),
        ("occupant", 8, [0.02, 0.05]),
        50.095,
        10000.0,
        1000.0,
        0.005,
        None,
    ),
    (
        "contact_head_dashboard",
        ("vehicle_1", 2, [50.45, 0.649210011156]),
        ("occupant", 8, [0.02, 0.05]),
        50.095,
        100000.0,
        1000.0,
        0.005,
        None,
    ),
    (
        "contact_head_upper_body",
        ("occupant", 3, [-45.4505936562, -20.653690950287]),
        ("occupant", 8, [0.077, -0.026]),
        50.0,
        10000.0,
        1000.0,
        0.005,
        (("occupant", 3, [-0.135204304368, 0.477222136748]), (-0.3, 0.02)),
    ),
    (
        "contact_upper_body_dashboard",
        ("vehicle_1", 2, [50.45, 0.366048072612]),
        ("occupant", 3, [-0.005349996226, 0.295417293909]),
        50.0,
        100000.0,
        1000.0,
        0.005,
        None,
    ),
    (
        "contact_lower_body_lower_seat_rear",
        ("vehicle_1", 2, [-0.2, -50.12]),
        ("occupant", 2, [-0.1, -0.1]),
        50.0,
        10000.0,
        1000.0,
        0.005,
        None,
    ),
    (
        "contact_lower_body_lower_seat_front",
        ("vehicle_1", 2, [0.0, -50.12]),
        ("occupant", 2, [0.1, -0.1]),
        50.0,
        10000.0,
        1000.0,
        0.005,
        None,
    ),
    (
        "contact_lower_body_backrest",
        ("vehicle_1", 5, [-45.327794702108, -21.080913087035]),
        ("occupant", 2, [-0.132405350275, 0.0]),
        50.0,
        50000.0,
        1000.0,
        0.005,
        None,
    ),
    (
        "contact_upper_body_backrest_lower",
        ("vehicle_1", 5, [-45.374934845118, -20.979820724115]),
        ("occupant", 3, [-0.137283667112, 0.010461584216]),
        50.0,
        50000.0,
        1000.0,
        0.005,
        None,
    ),
    (
        "contact_upper_body_backrest_upper",
        ("vehicle_1", 5, [-45.479532864899, -20.755509546824]),
        ("occupant", 3, [-0.241881686893, 0.234772761508]),
        50.0,
        50000.0,
        1000.0,
        0.005,
        None,
    ),
    (
        "contact_vehicle_vehicle",
        ("vehicle_1", 2, [47.35, -0.05]),
        ("vehicle_2", 2, [2.05, -0.05]),
        50.0,
        500000.0,
        80000.0,
        0.31,
        None,
    ),
    (
        "seatbelt_torso",
        ("vehicle_1", 2, [49.8523881776, 0.366048072612]),
        ("occupant", 3, [-0.005349996226, 0.295417293909]),
        50.0,
        50000.0,
        1000.0,
        None,
        None,
    ),
    (
        "seatbelt_lap",
        ("vehicle_1", 2, [50.0, -0.02]),
        ("occupant", 2, [0.1, 0.0]),
        50.0,
        50000.0,
        1000.0,
        None,
        None,
    ),
]
# wheel-road contacts: (tree, wheel link), radius [m], k [N/m], d [N s/m], braked from [s] (None: no
# brake), friction coefficient
ROADS = [
    (("vehicle_1", 3), 0.31, 200000.0, 200000.0, None, 0.7997268093781855),
    (("vehicle_1", 4), 0.31, 200000.0, 200000.0, None, 0.7997268093781855),
    (("vehicle_2", 3), 0.31, 200000.0, 200000.0, 0.2, 0.3398838939857288),
    (("vehicle_2", 4), 0.31, 200000.0, 200000.0, 0.2, 0.3398838939857288),
]
HEAD_SENSOR = ("occupant", 8, [0.02, 0.05])  # head COM
INITIAL_SPEED = {"vehicle_1": 0.0, "occupant": 0.0, "vehicle_2": 9.166666666666668}  # [m/s] along x

GRAVITY = 9.81  # [m/s^2]
DURATION = 1.0  # [s]
HOLD_STIFFNESS = 1.0e8  # [N/m] holds the vehicles' x while the occupant settles


def smoothstep_contact(penetration: float, rate: float, k: float, d: float, width: float) -> float:
    """Eq. 14 of the paper: compressive force [N] >= 0, smoothstep over the width [m]."""
    if penetration <= 0.0:
        return 0.0
    x = min(penetration / width, 1.0)
    force = x * x * (3.0 - 2.0 * x) * (k * penetration + d * rate)
    return max(force, 0.0)


def build(mbs: exu.MainSystem):
    """All items; returns (tree objects, nodes, head sensor)."""
    objects, nodes = {}, {}
    for name, tree in TREES.items():
        links = tree["links"]
        n = len(links)
        nodes[name] = mbs.AddNode(
            eii.NodeGenericODE2(
                numberOfODE2Coordinates=n,
                referenceCoordinates=[0.0] * n,
                initialCoordinates=[0.0] * n,
                initialCoordinates_t=[0.0] * n,
            )
        )
        rotations = []
        for link in links:
            c, s = math.cos(link[2]), math.sin(link[2])
            rotations.append(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]))
        objects[name] = mbs.AddObject(
            eii.ObjectKinematicTree(
                nodeNumber=nodes[name],
                gravity=[0.0, -GRAVITY, 0.0],
                baseOffset=tree["base"] + [0.0],
                jointTypes=[getattr(exu.JointType, link[0]) for link in links],
                linkParents=[link[1] for link in links],
                jointTransformations=exu.Matrix3DList(rotations),
                jointOffsets=exu.Vector3DList([link[3] + [0.0] for link in links]),
                linkInertiasCOM=exu.Matrix3DList([np.eye(3) * link[6] for link in links]),
                linkCOMs=exu.Vector3DList([link[5] + [0.0] for link in links]),
                linkMasses=[link[4] for link in links],
                jointPControlVector=[link[7] for link in links],
                jointDControlVector=[link[8] for link in links],
                jointPositionOffsetVector=[link[9] for link in links],
                jointVelocityOffsetVector=[0.0] * n,
            )
        )

    def marker(where):
        tree, link, local = where
        return mbs.AddMarker(
            eii.MarkerKinematicTreeRigid(
                objectNumber=objects[tree], linkNumber=link, localPosition=local + [0.0]
            )
        )

    def contact_law(k, d, width):
        def force(mbs, t, item, deltaL, deltaL_t, stiffness, damping, offset):  # noqa: N803
            return -smoothstep_contact(-deltaL, -deltaL_t, k, d, width)

        return force

    def patch_law(k, d, width, far, point, foot, extent):
        # the chin-chest contact acts only while the chin is over the chest patch
        low, high = extent

        def force(mbs, t, item, deltaL, deltaL_t, stiffness, damping, offset):  # noqa: N803
            if deltaL >= 0.0:
                return 0.0
            pos = exu.OutputVariableType.Position
            a, b, f = (mbs.GetMarkerOutput(m, pos) for m in (far, point, foot))
            nx, ny = b[0] - a[0], b[1] - a[1]
            slide = ((b[0] - f[0]) * -ny + (b[1] - f[1]) * nx) / math.hypot(nx, ny)
            if not low <= slide <= high:
                return 0.0
            return -smoothstep_contact(-deltaL, -deltaL_t, k, d, width)

        return force

    for name, far, point, reference, k, d, width, patch in SPRINGS:
        far_marker, point_marker = marker(far), marker(point)
        extra = {}
        if patch is not None:
            extra["springForceUserFunction"] = patch_law(
                k, d, width, far_marker, point_marker, marker(patch[0]), patch[1]
            )
        elif width is not None:
            extra["springForceUserFunction"] = contact_law(k, d, width)
        mbs.AddObject(
            eii.ObjectConnectorSpringDamper(
                name=name,
                markerNumbers=[far_marker, point_marker],
                referenceLength=reference,
                stiffness=k,
                damping=d,
                **extra,
            )
        )

    ground = mbs.AddObject(eii.ObjectGround())
    ground_marker = mbs.AddMarker(
        eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0])
    )
    for (tree, link), radius, k, d, brake_start, friction in ROADS:

        def road(
            mbs,
            t,
            item,
            u,
            v,
            stiffness,
            damping,
            offset,
            radius=radius,
            k=k,
            d=d,
            brake_start=brake_start,
            friction=friction,
        ):
            normal = max(k * (radius - u[1]) - d * v[1], 0.0) if u[1] < radius else 0.0
            if normal == 0.0:
                return [0.0, 0.0, 0.0]
            drag = 0.0
            if brake_start is not None and t >= brake_start:
                drag = friction * normal * math.tanh(v[0] / 0.1)
            return [drag, -normal, 0.0]

        mbs.AddObject(
            eii.ObjectConnectorCartesianSpringDamper(
                markerNumbers=[ground_marker, marker((tree, link, [0.0, 0.0]))],
                stiffness=[0.0, k, 0.0],
                damping=[0.0, d, 0.0],
                springForceUserFunction=road,
            )
        )

    tree, link, local = HEAD_SENSOR
    head = mbs.AddSensor(
        eii.SensorKinematicTree(
            objectNumber=objects[tree],
            linkNumber=link,
            localPosition=local + [0.0],
            outputVariableType=exu.OutputVariableType.Acceleration,
            storeInternal=True,
            writeToFile=False,
        )
    )
    return objects, nodes, head


def quiet(settings: exu.SimulationSettings) -> None:
    settings.timeIntegration.verboseMode = 0
    settings.staticSolver.verboseMode = 0
    settings.solution.file.write = False
    settings.show.statistics = False
    settings.show.computationTime = False


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--newton",
        choices=("full", "modified"),
        default="full",
        help="Exudyn's default full Newton, or modified Newton",
    )
    parser.add_argument("--step", type=float, default=0.002, help="time step [s]")
    args = parser.parse_args()

    t0 = time.perf_counter()
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    objects, nodes, head = build(mbs)
    mbs.Assemble()
    t1 = time.perf_counter()

    # settle the occupant on the seat under gravity, the vehicles held in x
    def hold(stiffness):
        for name in ("vehicle_1", "vehicle_2"):
            gains = np.array(mbs.GetObjectParameter(objects[name], "jointPControlVector"))
            gains[0] = stiffness
            mbs.SetObjectParameter(objects[name], "jointPControlVector", gains)

    hold(HOLD_STIFFNESS)
    static = exu.SimulationSettings()
    quiet(static)
    static.staticSolver.numberOfLoadSteps = 10
    static.staticSolver.adaptiveStep = True
    static.staticSolver.stabilizerODE2term = 1.0  # contacts at zero gap have zero stiffness
    static.staticSolver.newton.relativeTolerance = 1e-8
    static.staticSolver.newton.absoluteTolerance = 1e-6
    static.staticSolver.newton.maxIterations = 50
    mbs.SolveStatic(static)
    hold(0.0)
    q = mbs.systemData.GetODE2Coordinates()
    start = 0
    for name in TREES:
        n = len(TREES[name]["links"])
        velocity = [0.0] * n
        velocity[0] = INITIAL_SPEED[name]
        mbs.SetNodeParameter(nodes[name], "initialCoordinates", list(q[start : start + n]))
        mbs.SetNodeParameter(nodes[name], "initialCoordinates_t", velocity)
        start += n
    mbs.Assemble()
    t2 = time.perf_counter()
    cpu = time.process_time()

    settings = exu.SimulationSettings()
    quiet(settings)
    settings.timeIntegration.endTime = DURATION
    settings.timeIntegration.numberOfSteps = int(round(DURATION / args.step))
    settings.timeIntegration.generalizedAlpha.spectralRadius = 0.8
    settings.timeIntegration.newton.useModifiedNewton = args.newton == "modified"
    settings.solution.sensors.writePeriod = args.step * 0.999
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    t3 = time.perf_counter()
    cpu = time.process_time() - cpu

    data = np.array(mbs.GetSensorStoredData(head))
    magnitude = np.hypot(data[:, 1], data[:, 2])
    i = int(np.argmax(magnitude))
    peak = float(magnitude[i])
    if 0 < i < len(magnitude) - 1:  # the parabola through the three samples at the maximum
        a, b, c = magnitude[i - 1 : i + 2]
        if a - 2 * b + c < 0:
            peak = b - (a - c) ** 2 / (8 * (a - 2 * b + c))
    it = mbs.sys["dynamicSolver"].it
    print(
        json.dumps(
            {
                "build": t1 - t0,
                "settle": t2 - t1,
                "solve": t3 - t2,
                "solve_cpu": cpu,
                "steps": int(it.currentStepIndex),
                "newton": int(it.newtonStepsCount),
                "jacobians": int(it.newtonJacobiCount),
                "newton_mode": args.newton,
                "step": args.step,
                "head_peak_raw": float(magnitude[i]),
                "head_peak": peak,
                "head_peak_time": float(data[i, 0]),
            }
        )
    )


if __name__ == "__main__":
    main()
