# Rear-end impact at 40 km/h, passive headrest: one of the six runs of the paper's parametric
# study (Section 5, passive vs. active headrest at 20, 31 and 40 km/h).
extends: base.yaml
name: paper_rear_40kmh_passive
description: Rear-end impact at 40 km/h, passive headrest (Section 5). Reproduction set (scenarios/paper).

collision:
  type: rear
  striker_speed: {value: 40 km/h, source: "Section 5 (parametric study)"}
headrest:
  mode: {value: passive, source: "Section 5 (passive headrest)"}
solver:
  # Section 5 compares active with passive peaks: the trigger is sampled once per solver step,
  # so the active runs converge more slowly in the step; 0.25 ms keeps every head peak within
  # 0.5% of the 0.125 ms run (at 0.5 ms the 31 km/h active peak was 1.4% off), and the passive
  # twin uses the same step.
  step: {value: 0.25 ms, source: "calibrated: peak head acceleration within 0.5% of the half-step run (README, Performance)"}
