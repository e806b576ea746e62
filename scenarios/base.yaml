# crashlab base scenario: the paper's tables, written once.
#
# Paper: Radu, Tolea, Beles, Scurt, Tusinean, "Design and Validation of an Active Headrest
# System with Integrated Sensing in Rear-End Crash Scenarios", Sensors 2025, 25, 4291.
#
# Every numeric parameter is {value: "<number> <unit>", source: "..."}; the unit is the one the
# paper writes, converted to SI when the scenario is loaded. A source is a table or equation of
# the paper, or "assumed: ..." / "calibrated: ..." with the reason. A scenario that extends this
# file states only what differs (a plain "<number> <unit>" there takes the scenario file as its
# source).
#
# Frames: planar (sagittal) model. Vehicle frame: x forward, z up, origin at the body's centre
# of mass. Vehicle 1 is the struck car with the occupant, vehicle 2 the striker.

name: base
description: Paper's Tables 3-7 and the documented geometry; extended by the shipped scenarios.

collision:
  type: rear                      # frontal | rear (Section 4)
  striker_speed: {value: 33 km/h, source: "Table 4 (33 km/h rear validation case)"}
  struck_speed: {value: 0 km/h, source: "Table 4 (vehicle 1 stationary)"}
  contact_time: {value: 50 ms, source: "assumed: first vehicle contact at 0.05 s, where the paper's impact phase starts (Section 4.1, Figs. 10-12); the vehicles start this far apart at their closing speed"}
  duration: {value: 1.0 s, source: "assumed: the paper's plots span about 1 s"}

# Used only with collision.type: sled (scenarios/sled_*.yaml): vehicle 1 is a sled that follows
# this acceleration pulse, on rails (no pitch or heave), with no striking car.
sled:
  pulse: triangle                 # triangle | trapezoid | half_sine | table
  delta_v: {value: 16 km/h, source: "assumed: the 16 km/h rear-impact sled tests of Euro NCAP/IIHS (field-facts); the sled scenarios set their own"}
  peak_acceleration: {value: 5 g, source: "assumed: placeholder of the base file; the sled scenarios set their own"}
  rise_fraction: 0.3              # trapezoid only: share of the duration spent rising
  fall_fraction: 0.3              # trapezoid only: share of the duration spent falling
  start_time: {value: 50 ms, source: "assumed: as collision.contact_time, so time zero means the same in sled and car runs"}
  pulse_file: ""                  # table only: CSV (time, acceleration), next to the scenario file
  pulse_time_unit: s
  pulse_acceleration_unit: g

# Used only with collision.type: t1_driven (scenarios/nbdl_15g_frontal.yaml): the occupant's neck
# and head on a T1 body that follows measured curves; no vehicle, seat or belt.
t1:
  motion_file: ""                 # CSV next to the scenario: time and the T1 curves
  subject: ""                     # replaces {subject} in the column names
  time_column: "time"
  time_unit: s
  x_column: "x"
  x_input: acceleration           # acceleration (integrated from rest) | displacement
  x_unit: m/s^2
  x_sign: 1
  z_column: "z"
  z_input: displacement
  z_unit: m
  z_sign: 1
  rotation_column: "rotation"
  rotation_input: displacement
  rotation_unit: deg
  rotation_sign: 1                # crashlab's angles are positive in extension (x toward z)
  sled_x_column: ""               # T1 x relative to the sled; empty: outputs in the drive's frame
  sled_x_unit: m

environment:
  gravity: {value: 9.81 m/s^2, source: "Table 4"}
  # One cosine road bump (robustness of the headrest trigger); height 0 is the paper's flat road.
  road_bump_height: {value: 0 mm, source: "assumed: flat road, as in the paper"}
  road_bump_position: {value: 3.0 m, source: "assumed: start of the bump, model x (vehicle 1's CG starts at 0)"}
  road_bump_length: {value: 0.5 m, source: "assumed: a speed-bump-like length"}

# Both vehicles have identical geometry (Section 3.1, Figure 3). Figure 4 shows but does not list
# the dimensions: average mid-size sedan values (paper ref. [50], 'standard sedan class').
vehicle_geometry:
  front_axle_to_cg: {value: 1.10 m, source: "assumed: mid-size sedan, about 60/40 front/rear static axle load"}
  wheelbase: {value: 2.75 m, source: "assumed: mid-size sedan average"}
  front_overhang: {value: 0.95 m, source: "assumed: mid-size sedan average (length 4.70 m)"}
  rear_overhang: {value: 1.00 m, source: "assumed: mid-size sedan average (length 4.70 m)"}
  cg_height: {value: 0.55 m, source: "assumed: sedan body centre of mass above ground"}
  bumper_height: {value: 0.50 m, source: "assumed: upper end of the 16-20 in bumper zone (US Part 581)"}
  wheel_radius: {value: 0.31 m, source: "assumed: 205/55 R16 tyre"}
  pitch_radius_of_gyration: {value: 1.25 m, source: "assumed: gives I_yy of about 2,000-2,400 kg*m^2, typical of sedans"}
  caster_angle: {value: 4 deg, source: "Table 4 (front suspension axis inclination)"}

vehicle_1:
  mass: {value: 1236 kg, source: "Table 3 (M_1, body without interior and wheels)"}
  brake:
    enabled: false
    start_time: {value: 0.3 s, source: "assumed"}
    deceleration: {value: 0.8 g, source: "assumed: full braking on dry road"}

vehicle_2:
  mass: {value: 1450 kg, source: "Table 3 (M_2)"}
  brake:
    enabled: false
    start_time: {value: 0.25 s, source: "assumed: the paper's striker braked after impact (Section 4.2)"}
    deceleration: {value: 0.8 g, source: "assumed: full braking on dry road"}

wheels:
  mass: {value: 20 kg, source: "Table 3 (M_w, per wheel)"}
  suspension_stiffness: {value: 30000 N/m, source: "Table 5 (vehicle suspension, per wheel)"}
  suspension_damping: {value: 3000 N*s/m, source: "Table 5 (vehicle suspension, per wheel)"}
  road_stiffness: {value: 100000 N/m, source: "Table 7 (wheels-road surface, per wheel)"}
  road_damping: {value: 100000 N*s/m, source: "Table 7 (wheels-road surface, per wheel)"}

vehicle_contact:
  # The default set's pulse (issue 20): Table 7's k and b (500 kN/m, 80 kN*s/m) are overdamped
  # (damping ratio 2.05 on the cars' reduced mass): Delta-v went from 10 to 90% in 32.6 ms at
  # 33 km/h, and every occupant result inherited that short, front-loaded pulse. The crush law
  # (crashlab/model/parts/vehicle_contact.py) loads along k d and unloads below it, so the cars
  # part slowly, as crushed structures do. Calibrated against the IIWPG / Euro NCAP medium
  # 16 km/h rear-impact pulse (peak about 10 g; Ellway, Euro NCAP, UNECE GTR7-06-08, 2011;
  # scenarios/pulses/euroncap_medium_16kmh.csv: 10-90% Delta-v in 50.1 ms, 90.6 ms long, mean
  # 5 g), and the paper's rear test
  # (Section 4.2: the struck car reaches about 18 km/h from a 33-34 km/h striker). Crash pulse
  # recorders in 22 real rear impacts measured 2.7-14.7 g peaks (Krafft et al., "Crash pulse
  # recorders in rear impacts: real life data", abstract) and durations
  # that vary widely for one Delta-v (Linder, Avery, Krafft, Kullgren, ESV 2003, paper 285).
  # Measured (full runs, tests/integration/test_pulse.py, tolerances +-10% on the 10-90% time
  # and the duration above 5% of the peak, +-15% on the peak): rear 33 km/h Delta-v 18.3 km/h,
  # 10-90% in 49.4 ms, 84.4 ms long, peak 9.7 g; frontal 35 km/h 19.3 km/h, 49.0 ms, 84.2 ms,
  # 10.3 g (the source's: 50.1 ms, 86.0 ms, 10 g; the same structure struck at its front: no
  # frontal car-to-car pulse was found in a primary document here). Two-mass model: combined
  # crush of both cars 0.42 m at 33 km/h.
  law: {value: crush, source: "calibrated: a crush law with unloading gives the IIWPG 16 km/h pulse's 10-90% time (50 ms) and 10 g peak with the paper's 18 km/h struck-car speed (Table 7's eq14 is overdamped: 32.7 ms)"}
  stiffness: {value: 360 kN/m, source: "calibrated: 10-90% Delta-v in 49.4 ms at 33 km/h (IIWPG / Euro NCAP medium 16 km/h pulse, 50.1 ms; Ellway, UNECE GTR7-06-08, 2011); peak 9.7 g (the pulse's 10 g). Table 7's 500 kN/m is scenarios/paper's"}
  damping: {value: 80000 N*s/m, source: "Table 7 (vehicle 1-vehicle 2); used only by law: eq14"}
  loading_damping: {value: 0.02 s/m, source: "assumed: a little strain-rate stiffening while crushing (force x 1.18 at the 9 m/s closing speed, fading as the crush slows); without it the integrator's discrete energy rose by up to 0.56 J per step in the undamped loading (tests/integration/test_energy.py)"}
  unloading_damping: {value: 1.1 s/m, source: "calibrated: the struck car's Delta-v 18.3 km/h at 33 km/h (restitution 0.10), the paper's rear test reaching about 18 km/h (Section 4.2, Fig. 16); the cars part at 1/beta = 0.9 m/s at most"}
  # law: eq14 only. Eq. 14: f = s(d) (k d + b d'). The paper does not give s(d); a smoothstep
  # over this penetration width keeps the damping term from jumping to b*v at first contact.
  smoothing: smoothstep           # none | linear | smoothstep
  smoothing_width: {value: 310 mm, source: "calibrated: peak crush at 35 km/h equals the Table 8 EES average deformation of 0.217 m (two-mass model: struck 1521 kg and striker 1530 kg, the Table 3 masses with wheels, interior and occupant; Table 7 k and b); used only by law: eq14"}

interior:
  dashboard_mass: {value: 50 kg, source: "Table 3 (M_dnh)"}
  airbag_mass: {value: 0.5 kg, source: "Table 3 (M_arb)"}
  lower_seat_mass: {value: 46 kg, source: "Table 3 (M_ls)"}
  upper_seat_mass: {value: 35 kg, source: "Table 3 (M_us)"}
  headrest_mass: {value: 3 kg, source: "Table 3 (M_hr)"}
  airbag_enabled: false           # frontal validation case: true (Section 4.1)
  seat_reference_x: {value: -100 mm, source: "Section 3.1, Figure 4 (seat reference 100 mm rearward of the vehicle reference point)"}
  seat_reference_z: {value: -20 mm, source: "assumed: H-point about 0.53 m above ground, sedan front seat"}
  cushion_height: {value: -100 mm, source: "assumed: cushion surface 0.10 m below the H-point (pelvis depth)"}
  backrest_pivot_x: {value: -120 mm, source: "assumed: recliner pivot behind the H-point"}
  backrest_pivot_z: {value: -50 mm, source: "assumed: recliner pivot below the H-point"}
  backrest_angle: {value: 25 deg, source: "assumed: SAE J826 design torso angle of 25 deg"}
  backrest_length: {value: 0.62 m, source: "assumed: seat back height of a sedan front seat"}
  backrest_inertia: {value: 1.1 kg*m^2, source: "assumed: 35 kg spread evenly over 0.62 m (m L^2 / 12), about its centre of mass"}
  backrest_stiffness: {value: 200 N*m/deg, source: "Table 5 (upper seat-lower seat)"}
  backrest_damping: {value: 10 N*m*s/deg, source: "Table 5 (upper seat-lower seat)"}
  headrest_height: {value: 0.80 m, source: "assumed: headrest centre along the backrest from the pivot, level with the head centre of mass"}
  backset: {value: 60 mm, source: "assumed: typical sedan backset (IIHS geometry 'good' below 70 mm)"}
  headrest_pad_height: {value: 0.20 m, source: "assumed: headrest pad height of a sedan front seat (0.18-0.22 m); the head-headrest contact acts only on it"}
  dashboard_x: {value: 0.45 m, source: "assumed: dashboard/steering-wheel face 0.55 m ahead of the H-point (vehicle-frame x)"}
  airbag_height: {value: 0.60 m, source: "assumed: the face of a deployed driver airbag in side view, about its 0.6 m diameter (a 60 l bag); the patch the head meets, nothing beyond its edges"}
  airbag_centre_z: {value: -0.15 m, source: "assumed: the bag centred on the steering-wheel hub, 0.15 m below the head's centre of mass (chin level of a seated 50th male): its face reaches from the upper chest to above the head"}
  airbag_x: {value: -0.06 m, source: "assumed: deployed airbag rear face 0.125 m ahead of the face at design (vehicle-frame x), reached in flexion"}

occupant:
  # 50th percentile male, total 71 kg without limbs (Table 3); segment sizes and inertias from
  # the Hybrid III 50th male where the paper gives none. Another occupant: occupant.size
  # (5F | 50M | 95M | custom, default 50M; docs/howto/occupant_sizes.md) scales the fields
  # below when the scenario is loaded; set it in the scenario that extends this file.
  lower_body_mass: {value: 25 kg, source: "Table 3 (M_LB)"}
  upper_body_mass: {value: 40 kg, source: "Table 3 (M_UB)"}
  vertebra_mass: {value: 0.2 kg, source: "Table 3 (M_n, each of 4)"}
  head_mass: {value: 5 kg, source: "Table 3 (M_h)"}
  lower_body_inertia: {value: 0.35 kg*m^2, source: "assumed: 25 kg block of 0.3 m x 0.3 m"}
  upper_body_inertia: {value: 1.0 kg*m^2, source: "assumed: 40 kg torso 0.50 m x 0.25 m"}
  vertebra_inertia: {value: 1.0e-4 kg*m^2, source: "assumed: 0.2 kg disc of 30 mm radius"}
  head_inertia: {value: 0.025 kg*m^2, source: "assumed: Hybrid III 50th head I_yy about 0.023-0.025 kg*m^2"}
  lumbar_height: {value: 0.10 m, source: "assumed: lumbar joint above the H-point along the torso"}
  torso_length: {value: 0.45 m, source: "assumed: lumbar joint to T1, seated 50th male"}
  torso_depth: {value: 0.24 m, source: "assumed: chest depth, 50th male"}
  neck_length: {value: 0.125 m, source: "assumed: T1 to occipital condyle, 50th male (5 joints, 4 vertebrae)"}
  neck_angle: {value: 15 deg, source: "assumed: neck leaning forward of vertical in a normal seated posture (50th male, torso at 25 deg)"}
  head_cg_forward: {value: 0.02 m, source: "assumed: Hybrid III head CG ahead of the occipital condyle"}
  head_cg_up: {value: 0.05 m, source: "assumed: Hybrid III head CG above the occipital condyle"}
  head_radius: {value: 0.095 m, source: "assumed: half of a 0.19 m head length"}
  # The body's outlines the contacts act on (issue 20; crashlab/model/body_outline.py): the
  # head's profile is its braincase (an ellipse) and its jaw (a circle), with the throat
  # between them free for the neck; the torso's front-top corner is cut from T1 to the
  # sternal notch; the back meets the seat back at bearing circles.
  head_outline_length: {value: 0.195 m, source: "Pheasant and Haslegrave 2006, Bodyspace 3rd ed., head length (glabella to the back of the head), British men aged 19-65, 50th percentile: 195 mm"}
  head_outline_height: {value: 0.170 m, source: "assumed: the braincase from the vertex, half of a 0.23 m head height (vertex to chin; Pheasant and Haslegrave 2006, unconfirmed: the table was not reached) above the CG, down to the skull base 5 mm below the occipital condyle (occupant.head_cg_up)"}
  head_outline_forward: {value: 2.5 mm, source: "documented choice: the braincase's back occupant.head_radius behind the CG, where interior.backset is measured from (half the head length less the radius)"}
  head_outline_up: {value: 30 mm, source: "documented choice: the braincase's centre half way between the vertex (115 mm above the CG) and the skull base (55 mm below it)"}
  head_jaw_radius: {value: 35 mm, source: "assumed: the chin's sagittal curvature, a 70 mm wide mandibular symphysis region"}
  head_jaw_forward: {value: 50 mm, source: "assumed: the chin 85 mm ahead of the CG (its front), with the 35 mm radius"}
  head_jaw_up: {value: -80 mm, source: "assumed: the menton 115 mm below the CG, the lower half of a 0.23 m head height (vertex to chin), with the 35 mm radius"}
  sternal_notch_drop: {value: 60 mm, source: "assumed: the suprasternal notch at the T2-T3 level, about 60 mm below T1 along the spine (standard surface anatomy)"}
  back_radius: {value: 0.10 m, source: "assumed: the back's sagittal curvature over the shoulder blades, the lower back and the sacrum, about 0.1 m; it acts only where the back rolls over the seat back's ends"}
  chin_clearance: {value: 60 mm, source: "assumed: chin to upper chest, seated 50th male in normal posture"}
  lumbar_stiffness: {value: 0.5 N*m/deg, source: "Table 5 (upper body-lower body)"}
  lumbar_damping: {value: 0.05 N*m*s/deg, source: "Table 5 (upper body-lower body)"}
  neck_stiffness: {value: 1.5 N*m/deg, source: "Table 5 (head-neck), applied at each of the 5 neck joints"}
  neck_damping: {value: 0.02 N*m*s/deg, source: "Table 5 (head-neck), applied at each of the 5 neck joints"}
  neck_spring_applies_to: each_joint   # or whole_neck: Table 5 read as head-to-torso stiffness
  # validated (issue 19): the segment tables calibrated on NBDL 15 g flexion and Stemper 2004
  # rear extension together (crashlab/scenario/necks.py; docs/reports/validation.md); it
  # ignores neck_stiffness/neck_damping above (Table 5's, which table5 takes) and the
  # segment_tables fields below; another size writes it out as those fields and scales them.
  # table5 | nbdl_calibrated | segment_tables | validated (crashlab/model/neck.py)
  neck_model: {value: validated, source: "documented choice (issues 19, 20): the neck validated in flexion (NBDL 15 g) and extension (Stemper 2004); with Table 5's the frontal jaw sank 31 mm into the chest (30 mm allowed), with it 23 mm; scenarios/paper keeps Table 5"}
  neck_end_stiffness: {value: 0 N*m/deg^2, source: "Table 5 (a linear spring: no stiffening end)"}
  neck_end_angle: {value: 0 deg, source: "Table 5 (unused while neck_end_stiffness is 0)"}
  # neck_model segment_tables only (crashlab/model/neck_tables.py): the Nightingale 2007 /
  # Panjabi 2001 joint tables' moments times these, and an axial spring along the neck
  neck_flexion_scale: {value: 1, source: "Nightingale 2007 / Panjabi 2001 joint tables as published (used by neck_model segment_tables)"}
  neck_extension_scale: {value: 1, source: "Nightingale 2007 / Panjabi 2001 joint tables as published (used by neck_model segment_tables)"}
  neck_axial_stiffness: {value: 0 N/m, source: "rigid: no axial joint (used by neck_model segment_tables)"}
  neck_axial_damping: {value: 0 N*s/m, source: "no axial damper (used by neck_model segment_tables)"}
  neck_unloading_ratio: {value: 1, source: "elastic tables: unloading on the loading curve (used by neck_model segment_tables)"}
  neck_muscle_tone: {value: 0, source: "none: the neck springs alone carry the head (Table 5)"}
  neck_hysteresis_rate: {value: 1 rad/s, source: "assumed: loading and unloading told apart above about 1 rad/s of joint speed (used by neck_model segment_tables while neck_unloading_ratio < 1)"}

seatbelt:
  # The paper's belts (Table 5, Eq. 5): two-sided springs along the car's x axis. They pull the
  # occupant forward in a rear crash (-3,053 N at 100 ms at 33 km/h), which webbing cannot do;
  # a one-sided belt along x alone holds nothing down (the occupant ramped up the reclined seat
  # back, H-point +0.34 m; +0.28 m with the crush-law pulse). geometry: anchored with
  # tension_only: true is the physical belt (straps to the floor anchor and the D-ring that
  # only pull; crashlab/model/parts/belt.py).
  # It is not yet the default (issue 20, measured at 33 km/h rear) because the seat has no
  # friction: the paper's two-sided belt is what holds the seated posture. At rest it carries
  # 103 N (torso) and 251 N (lap); straps that only pull let the pelvis slide 3 cm forward and
  # the torso recline 12 deg until the torso strap carries 427 N, where a real belt at rest
  # carries only its retractor's pull and the seat's friction holds the occupant. The static
  # settle then diverges (vehicle 1 turned over; settle.method: dynamic settles it), and the
  # results move (rear 33: head peak 215 -> 162 m/s^2, head-torso extension 62 -> 21 deg, the
  # H-point still 0.16 m up the seat back; frontal 35: head peak 138 -> 360 m/s^2 in the
  # rebound into the headrest). Seat friction first (cushion and backrest parts).
  geometry: x_only                # x_only (Table 5, Eq. 5) | anchored (straps to real anchors)
  tension_only: false             # the paper's belt is a linear spring (Table 5, Eq. 5)
  lap_angle: {value: 55 deg, source: "assumed: geometry anchored only. Lap belt 55 deg above the horizontal in side view, mid-range of the 30-80 deg that UN Regulation 14 allows front-seat lap anchorages (unconfirmed here)"}
  lap_length: {value: 0.25 m, source: "assumed: geometry anchored only. Lap point (0.10 m ahead of the H-point) to the floor anchor beside the seat, about 0.2 m below the H-point"}
  upper_anchor_x: {value: -0.25 m, source: "assumed: geometry anchored only. The shoulder belt's upper anchorage (D-ring on the B-pillar) 0.25 m behind the H-point, about 0.14 m behind the shoulder of a 50th male at a 25 deg torso angle"}
  upper_anchor_z: {value: 0.62 m, source: "assumed: geometry anchored only. The D-ring 0.62 m above the H-point, about 0.1 m above the shoulder (mid-size sedan front seat)"}
  torso_stiffness: {value: 50000 N/m, source: "Table 5 (seatbelt)"}
  torso_damping: {value: 1000 N*s/m, source: "Table 5 (seatbelt)"}
  lap_stiffness: {value: 50000 N/m, source: "Table 5 (seatbelt), also for the lap part"}
  lap_damping: {value: 1000 N*s/m, source: "Table 5 (seatbelt), also for the lap part"}

contacts:
  # Table 7; all one-sided (push, never pull), Eq. 14 with the smoothing below.
  head_headrest:
    # Table 7 gives 8000 N/m and 100 N*s/m; with them the head meets the headrest after the
    # pulse and the passive rear peaks are 35-55% low (penetrations 36-75 mm, which would
    # bottom out a real pad). Calibrated against the passive rear peaks (Sections 4.2 and 5)
    # with the head's braincase on the pad (law: outline, issue 20): 60 evaluations (tpe,
    # seed 1), Pareto front of 18; evaluation 20 is its stiffest point with all four passive
    # peaks inside their +-20% bands at the calibration's 1 ms (20/31/40/33 km/h: 142.6,
    # 223.9, 287.1, 238.1 m/s^2), the force peaking on the pad's compression, 10-12 ms after
    # touch-down. The point-contact calibration before it (29.194 kN/m, 131.27 N*s/m,
    # evaluation 36) gave 255 m/s^2 at 33 km/h with the outline (docs/reports/occupant.md).
    # Re-checked with the pad's bottoming below (issue 21), same 1 ms and 0.3 s: 145.1, 220.8,
    # 330.9, 233.4 m/s^2, still all four in their bands (the 40 km/h one now set by the pad
    # bottoming: 1686 N against 1196 N). Re-calibrated with the bottoming (60 evaluations,
    # same seed): its only in-band points are softer, 13.1-13.2 kN/m, where the 33 km/h
    # validation test's head reaches the bottoming too (41.6 mm); the stiffest in-band point
    # is still this one, kept (docs/explanation/decisions.md).
    stiffness: {value: 21.735 kN/m, source: "calibrated: crashlab calibrate calibrations/rear_headrest_contact.yaml with contacts.head_headrest.law outline (issue 20), evaluation 20 of 60, objective section5_passive = 0.570 (weighted RMS deviation in tolerance half-widths of s5_20_passive_peak, s5_31_passive_peak, s5_40_passive_peak); crash_test_33kmh = 0.885 (rear_head_peak x2, rear_head_peak_time); the stiffest Pareto point with every passive peak in its band"}
    damping: {value: 193.23 N*s/m, source: "calibrated: crashlab calibrate calibrations/rear_headrest_contact.yaml with contacts.head_headrest.law outline (issue 20), evaluation 20 of 60, objective section5_passive = 0.570; crash_test_33kmh = 0.885; the stiffest Pareto point with every passive peak in its band"}
    # laws eq14 and outline: the 50 mm pad bottoms out (f = k d + k_b (d - d_b) + b d' beyond
    # d_b), so a head cannot go through it; the foam laws' curves below carry their own
    bottoming_depth: {value: 40 mm, source: "assumed: as the foam curve below, a 50 mm pad densifies at about 80% strain"}
    bottoming_stiffness: {value: 200 kN/m, source: "assumed: as the foam curve below (law: foam), 200 kN/m beyond 80% strain; the paper set's calibrated pad curve bottoms at 240 kN/m (scenarios/paper/base.yaml)"}
    # eq14 (the k and b above) | foam (the curve below), both at the head's centre of mass
    # (the paper's point contact: no moment on the head) | outline | outline_foam: the same
    # laws on the head's outline (occupant.head_outline_*), the force at the contact point.
    # outline by default (issue 20): the pad meets the back of the head, gives a moment about
    # its CG and holds across the pad's ends (scenarios/paper/ keeps the point contact)
    law: outline
    # law: foam only. A headrest pad's force-deflection curve, then its last slope: Table 7's
    # 8 kN/m up to 40 mm, bottoming beyond (a 50 mm pad densifies at about 80% strain).
    foam_deflection: {value: [0 mm, 40 mm, 50 mm], source: "assumed: Table 7's 8 kN/m over a 50 mm pad that bottoms at 40 mm (used only with law: foam)"}
    foam_force: {value: [0 N, 320 N, 2320 N], source: "assumed: Table 7's 8 kN/m to 40 mm, then 200 kN/m (bottoming; used only with law: foam)"}
    foam_damping: {value: 0.5 s/m, source: "assumed: Hunt-Crossley alpha = 3 (1 - e) / (2 v) for restitution e = 0.3 at v = 2 m/s (used only with law: foam)"}
  # the head on the seat back: its braincase (outline) or its CG (eq14)
  head_upper_seat: {stiffness: {value: 10000 N/m, source: "Table 7"}, damping: {value: 1000 N*s/m, source: "Table 7"}, law: outline}
  head_airbag:
    stiffness: {value: 8000 N/m, source: "Table 7"}
    damping: {value: 10 N*s/m, source: "Table 7"}
    # eq14: at the head's centre of mass (the paper's point contact) | outline: on the head's
    # outline, the force at the contact point (a moment about the head's centre of mass) |
    # foam, outline_foam: the curve below. The face is a finite patch (interior.airbag_*).
    law: eq14
    foam_deflection: {value: [0 mm, 100 mm], source: "Table 7 (linear, k = 8 kN/m; used only with law: foam or outline_foam)"}
    foam_force: {value: [0 N, 800 N], source: "Table 7 (linear, k = 8 kN/m; used only with law: foam or outline_foam)"}
    foam_damping: {value: 0.5 s/m, source: "assumed: as the other pads (Hunt-Crossley alpha for restitution 0.3 at 2 m/s; used only with law: foam or outline_foam)"}
  # the chest on the airbag (not in Table 7; only with interior.airbag_enabled): the bag's face
  # reaches the chest (interior.airbag_*), and in the frontal case the torso's outline entered
  # it 52 mm with no force; outline: bearing circles (occupant.back_radius) tangent to the
  # chest's front at two points, the chest_front and a quarter of the torso up; none: the
  # paper's model (scenarios/paper)
  upper_body_airbag:
    stiffness: {value: 8000 N/m, source: "documented choice: the bag's own stiffness, Table 7's head-airbag 8 kN/m (the same bag; Table 7 has no torso-airbag pair)"}
    damping: {value: 10 N*s/m, source: "documented choice: Table 7's head-airbag damping (the same bag)"}
    law: {value: outline, source: "documented choice (issue 20): the chest meets the bag where its outline does"}
  head_upper_body:                # chin on chest
    stiffness: {value: 10000 N/m, source: "Table 7"}
    damping: {value: 1000 N*s/m, source: "Table 7 (not used by law: foam)"}
    # Eq. 14 with Table 7's b made the frontal flexion peak a contact spike: the chin closes
    # at 2.3 m/s and b d' jumps to 1.7 kN within 2 ms (5 mm smoothing), at 1 mm penetration,
    # while k d is 10 N. The foam law keeps Table 7's k and damps in proportion to the force
    # (Hunt-Crossley): zero at touch, largest near full compression, never pulling.
    # outline_foam by default (issue 20): the head's braincase and jaw on the torso's upper
    # chest and chest front, so the head cannot enter the torso (foam: the chin's point on a
    # chest patch, as scenarios/paper/ keeps)
    law: outline_foam
    # the soft tissue between the chin and the sternum is about 25 mm thick; beyond it the jaw
    # bears on the sternum (bottoming), so the head cannot sink into the torso
    foam_deflection: {value: [0 mm, 25 mm, 35 mm], source: "Table 7 (k = 10 kN/m) to 25 mm; assumed: then bottoming, the soft tissue over the menton (about 10 mm) and over the manubrium (about 15 mm) compressed"}
    foam_force: {value: [0 N, 250 N, 2250 N], source: "Table 7 (k = 10 kN/m) to 25 mm; assumed: then 200 kN/m (bone on bone through compressed tissue, as the headrest foam's bottoming slope)"}
    foam_damping: {value: 0.5 s/m, source: "assumed: Hunt-Crossley alpha = 3 (1 - e) / (2 v) for restitution e = 0.3 at the 2.3 m/s chin closing speed of the 35 km/h frontal case (README)"}
  head_dashboard: {stiffness: {value: 100000 N/m, source: "Table 7"}, damping: {value: 1000 N*s/m, source: "Table 7"}}
  upper_body_dashboard: {stiffness: {value: 100000 N/m, source: "Table 7"}, damping: {value: 1000 N*s/m, source: "Table 7"}}
  lower_body_lower_seat: {stiffness: {value: 10000 N/m, source: "Table 7"}, damping: {value: 1000 N*s/m, source: "Table 7"}}
  # the back on the seat back: outline (its bearing circles, occupant.back_radius) or eq14 (its points)
  upper_body_backrest: {stiffness: {value: 50000 N/m, source: "assumed: not in Table 7 (Table 1 item 4 has no value); stiff enough to hold the torso within a few cm under the pulse"}, damping: {value: 1000 N*s/m, source: "assumed: as the other occupant contacts of Table 7"}, law: outline}
  lower_body_backrest: {stiffness: {value: 50000 N/m, source: "assumed: not in Table 7; the pelvis against the lower seat back, as upper body-backrest"}, damping: {value: 1000 N*s/m, source: "assumed: as the other occupant contacts of Table 7"}, law: outline}
  smoothing: smoothstep
  smoothing_width: {value: 5 mm, source: "assumed: short transition that removes the damping jump at touch-down"}

thigh_cushion:
  # Not in the paper (its occupant has no legs): the underside of the thigh on the seat
  # cushion, one point on the lower body ahead of the H-point. Off, as in the paper's model.
  enabled: {value: false, source: "documented choice: opt-in; the paper's model has no thigh contact (README, model decisions)"}
  forward: {value: 250 mm, source: "documented choice: under the thigh, 50 mm behind the cushion's front edge (0.30 m ahead of the H-point in crashlab's seat); a 50th-percentile thigh (hip to knee about 0.43 m, 0.245 of 1.75 m stature, Winter 2009 Table 4.1) lies on the cushion to its edge"}
  stiffness: {value: 10000 N/m, source: "documented choice: the cushion's Table 7 lower body-lower seat stiffness (the same foam)"}
  damping: {value: 1000 N*s/m, source: "documented choice: the cushion's Table 7 lower body-lower seat damping"}

headrest:
  mode: passive                   # passive (fixed to the backrest) | active (Section 3.4)
  # guided: the headrest on a guide, pushed by the actuator (Eqs. 10-12, a real actuator);
  # head_force: F_max on the head itself while Eq. 13 holds (Section 3.4: "the force F_act(t)
  # that the actuator applies to the head"), reaction on vehicle 1: the paper's idealisation,
  # an actuator with no mass and no stroke; locking: the pad driven over its stroke, then held
  # by a ratchet (a position, not a force), as real active head restraints are
  # (crashlab/model/ratchet.py has the mechanism and its sources). The default set's (issue
  # 20): the guided actuator pushes the pad with F_max for the whole hold time, so on the
  # rebound it drives the head into -78 to -84 deg of flexion at 31-40 km/h (-54 to -64 with
  # the ratchet, crush-law pulse); scenarios/paper keeps the paper's head_force.
  actuator: {value: locking, source: "documented choice: a real active head restraint deploys, locks and holds position (BMW crash-active head restraint; US 2004/0155496; crashlab/model/ratchet.py); guided keeps F_max on the pad for the whole hold time (issue 20)"}
  sensor_x: {value: -2.40 m, source: "assumed: near the rear bumper (Section 5), 0.25 m inside it"}
  sensor_z: {value: 0.0 m, source: "assumed: at body CG height"}
  sensor_filter_cutoff: {value: 0 Hz, source: "assumed: 0 means no filter, as Eq. 13 compares the raw signal"}
  sensor_noise: {value: 0 m/s^2, source: "assumed: an ideal sensor (RMS of added white noise, one value per solver step)"}
  sensor_noise_seed: 1            # seed of the noise generator: runs are reproducible
  threshold: {value: 50 m/s^2, source: "Eq. 13 (a_thresh)"}
  trigger_min_duration: {value: 3 ms, source: "calibrated: Eq. 13 fires on the first sample above the threshold, which a 2 ms 20 g door-slam spike also passes; 3 ms above it rejects that spike and delays the crash trigger by 3 ms (tests/integration/test_robustness.py, README)"}
  force: {value: 800 N, source: "calibrated: F_max is not given; best mean Section 5 peak reduction over a 400-1200 N x 40-80 mm stroke grid (README)"}
  force_profile: step             # step | ramp
  ramp_time: {value: 10 ms, source: "assumed: used only with force_profile: ramp"}
  activation_delay: {value: 0 ms, source: "assumed: Eq. 13 applies the force as soon as the threshold is crossed"}
  latch: true
  hold_time: {value: 1.0 s, source: "assumed: once fired it holds for the whole event (guided: the force stays on; locking: the ratchet holds the pad until released, by hand after the crash in BMW's crash-active head restraint, crashlab/model/ratchet.py)"}
  guide_stiffness: {value: 8000 N/m, source: "Eqs. 10-12 (k_hr, the paper reuses the Table 7 head-headrest value)"}
  guide_damping: {value: 100 N*s/m, source: "Eqs. 10-12 (d_hr, the paper reuses the Table 7 head-headrest value)"}
  stroke: {value: 60 mm, source: "assumed: stroke of production active head restraints (40-60 mm)"}
  stop_stiffness: {value: 1.0e6 N/m, source: "assumed: stiff end stop at the stroke limit"}
  # actuator: locking only (crashlab/model/ratchet.py): the drive moves the pad over the stroke
  # in this time, force-limited to headrest.force; the ratchet then holds it until start +
  # hold_time. BMW's spring-driven restraint does 60 mm within 20 ms; 800 N on the 3 kg pad
  # against its 8 kN/m guide needs about 40 ms on the quintic path (peak 5.8 s/T^2 = 217 m/s^2)
  deploy_time: {value: 40 ms, source: "assumed: the quintic stroke of 60 mm within the 800 N limit (BMW crash-active head restraint: 60 mm within 20 ms, spring-driven; crashlab/model/ratchet.py)"}

# Whiplash criteria (crashlab/criteria.py has the formulas and their sources).
criteria:
  nkm_shear_intercept: {value: 845 N, source: "Schmitt et al. 2002 (Nkm intercept, shear; field-facts: unconfirmed, kept as a parameter)"}
  nkm_flexion_intercept: {value: 88.1 N*m, source: "Schmitt et al. 2002 (Nkm intercept, flexion)"}
  nkm_extension_intercept: {value: 47.5 N*m, source: "Schmitt et al. 2002 (Nkm intercept, extension)"}
  head_restraint_contact_threshold: {value: 1 N, source: "assumed: far below a real head-restraint contact's hundreds of N, above a penalty contact's numerical noise (crash tests use a contact switch or film; crashlab/criteria.py)"}
  nic_filter_class: 60            # CFC of the NIC inputs (Euro NCAP whiplash protocol; SAE J211)

solver:
  method: generalized_alpha       # generalized_alpha | trapezoidal | ode23 | rk33 | rk44 | dopri5
  step: {value: 2 ms, source: "calibrated: peak head acceleration within 1% of the 1 ms run (benchmarks/bench_run.py)"}
  spectral_radius: 0.8            # generalized-alpha numerical damping (1 = none)
  relative_tolerance: 1.0e-6      # for the adaptive explicit methods (ode23, dopri5)
  absolute_tolerance: 1.0e-8

settle:
  method: static                  # static | dynamic | none

output:
  sample_rate: {value: 10 kHz, source: "ISO/TS 18571 validation sampling"}
  spreadsheet_sample_rate: {value: 2 kHz, source: "Section 3.1 (the paper's DAQ sampled at 2 kHz)"}
  plots: true
  isomme: true                    # also write the results as an ISO-MME test (isomme/)
  animation: true                 # animation.mp4 of the run (README: "Animation and report page")
  animation_frame_step: {value: 5 ms, source: "assumed: 200 frames a simulated second, played at 25 frames/s (8x slow motion); finer than the head's contact phase of about 100 ms"}
  report: true                    # report.html: one self-contained page of the run
  plot_dpi: 150                   # raster figures; print quality needs 150 or more
  vector_plots: none              # none | svg | pdf: also write each figure as a vector file
  kinematics_times: [0.0, 0.05, 0.10, 0.15, 0.20, 0.30]
