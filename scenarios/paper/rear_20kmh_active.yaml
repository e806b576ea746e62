# Rear-end impact at 20 km/h, active headrest: one of the six runs of the paper's parametric
# study (Section 5, passive vs. active headrest at 20, 31 and 40 km/h).
extends: base.yaml
name: paper_rear_20kmh_active
description: Rear-end impact at 20 km/h, active headrest (Section 5). Reproduction set (scenarios/paper).

collision:
  type: rear
  striker_speed: {value: 20 km/h, source: "Section 5 (parametric study)"}
headrest:
  mode: {value: active, source: "Section 5 (active headrest)"}
solver:
  # the 0.25 ms of the default set is for the guided actuator's trigger; here every Section 5
  # head peak is within 0.4% of the 0.25 ms run at 0.5 ms (measured on the 0.3 s impact
  # phase, README); the peak refinement keeps the head_force switch-off jump as sampled
  step: {value: 0.5 ms, source: "calibrated: peak head acceleration within 1% of the half-step run (tests/integration/test_paper_set.py)"}
