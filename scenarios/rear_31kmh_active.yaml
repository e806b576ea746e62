# Rear-end impact at 31 km/h, active headrest: one of the six runs of the paper's parametric
# study (Section 5, passive vs. active headrest at 20, 31 and 40 km/h).
extends: base.yaml
name: rear_31kmh_active
description: Rear-end impact at 31 km/h, active headrest (Section 5).

collision:
  type: rear
  striker_speed: {value: 31 km/h, source: "Section 5 (parametric study)"}
headrest:
  mode: {value: active, source: "Section 5 (active headrest)"}
solver:
  # Section 5 compares active with passive peaks. crashlab refines the step around the active
  # headrest's events (threshold crossing, trigger, end stop: crashlab/solve.py), so 1 ms keeps
  # every head peak, in both modes, within 0.5% of the 0.5 ms run (tests/integration/
  # test_convergence.py); at 2 ms the 40 km/h active peak was 2.8% off. The passive twin uses
  # the same step.
  step: {value: 1 ms, source: "calibrated: peak head acceleration within 1% of the half-step run, both headrest modes (tests/integration/test_convergence.py)"}
