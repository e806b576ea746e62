# crashlab's reproduction set: the paper's model with the paper's idealisations.
#
# The default set (scenarios/*.yaml) is the physical reading of the paper: a real actuator
# that moves a 3 kg headrest on a guide, Eq. 14 with Table 7's head-headrest values. This
# set takes the paper's idealisations where it states them, and calibrated values where it
# leaves things open, so that crashlab reproduces the paper's published numbers
# (`crashlab reproduce --scenarios scenarios/paper`; README, "Reproduction"). Every value that
# differs from ../base.yaml is here, with its source; scenarios/paper/calibrate.py is the
# calibration that found the "calibrated:" ones.
extends: ../base.yaml
name: paper_base
description: Reproduction set - the paper's idealisations (head_force actuator, literal Eq. 13) and calibrated open values.

occupant:
  # the paper's neck: Table 5's spring at each joint (../base.yaml's neck_stiffness and
  # neck_damping), not the default set's validated neck (issue 19)
  neck_model: {value: table5, source: "Table 5 (head-neck spring and damper)"}
vehicle_contact:
  # the paper's Table 7 spring-damper (Eq. 14), not the default set's crush law (issue 20)
  law: {value: eq14, source: "Table 7, Eq. 14 (the paper's vehicle-vehicle contact)"}
  stiffness: {value: 500000 N/m, source: "Table 7 (vehicle 1-vehicle 2)"}
seatbelt:
  # the paper's belt, not the default set's anchored straps (issue 20)
  geometry: {value: x_only, source: "Table 5, Eq. 5 (the paper's belt: a spring along the car's x axis)"}
  tension_only: {value: false, source: "Table 5, Eq. 5 (a linear spring, two-sided)"}
headrest:
  # Section 3.4: "the force F_act(t) that the actuator applies to the head"; Eq. 13: F_max
  # while a_x,rear > a_thresh, 0 otherwise. No headrest mass, no guide, no stroke.
  actuator: {value: head_force, source: "Section 3.4, Eqs. 12-13 (F_act applied to the head): the paper's idealisation"}
  latch: {value: false, source: "Eq. 13 (the force is on only while the threshold is exceeded)"}
  trigger_min_duration: {value: 0 ms, source: "Eq. 13 (fires on the first sample above the threshold)"}
  force: {value: 540 N, source: "calibrated: scenarios/paper/calibrate.py stage 2 (Section 5 active peaks and reductions, minimax on their bands; 566 N with the stage-1 optimum pad, 540 N with the pad below: README)"}
contacts:
  # the paper's point contacts (Section 3, Eq. 14 at the head's centre and the back's points):
  # the default set puts them on the body's outline (issue 20); this set keeps the paper's
  head_upper_seat: {law: {value: eq14, source: "Eq. 14 at the head's centre of mass (the paper's point contact)"}}
  upper_body_backrest: {law: {value: eq14, source: "Eq. 14 at the torso's two back points (the paper's point contact)"}}
  lower_body_backrest: {law: {value: eq14, source: "Eq. 14 at the pelvis's back point (the paper's point contact)"}}
  # the paper's model has no chest-airbag contact (Table 7): the bag holds the head alone
  upper_body_airbag: {law: {value: none, source: "Table 7 (no torso-airbag pair)"}}
  head_upper_body:
    law: {value: foam, source: "the chin's point on the chest patch (crashlab's reading of Table 7's chin-chest pair)"}
    foam_deflection: {value: [0 mm, 100 mm], source: "Table 7 (linear, k = 10 kN/m)"}
    foam_force: {value: [0 N, 1000 N], source: "Table 7 (linear, k = 10 kN/m)"}
  head_headrest:
    bottoming_stiffness: {value: 0 N/m, source: "Table 7 (linear); this set's pad bottoms in its foam curve below"}
    law: {value: foam, source: "calibrated: Table 7's linear 8 kN/m meets the head after the pulse (passive peaks 45-55% low); a foam pad's curve with bottoming (scenarios/paper/calibrate.py)"}
    foam_deflection: {value: [0 mm, 8 mm, 40 mm, 50 mm], source: "calibrated: scenarios/paper/calibrate.py (knee, plateau end, bottoming of a 50 mm pad)"}
    foam_force: {value: [0 N, 350 N, 600 N, 3000 N], source: "calibrated: scenarios/paper/calibrate.py stage 1 (the four passive rear peaks, minimax on their bands: worst 0.77 of a band; its optimum, 356 N and 531 N, is 0.74 but bottoms the pad deeper at 40 km/h, 331 m/s^2 against 292: README)"}
    foam_damping: {value: 0.5 s/m, source: "assumed: as ../base.yaml (Hunt-Crossley alpha for restitution 0.3 at 2 m/s)"}
