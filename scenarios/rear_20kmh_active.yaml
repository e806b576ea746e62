# Rear-end impact at 20 km/h, active headrest: one of the six runs of the paper's parametric
# study (Section 5, passive vs. active headrest at 20, 31 and 40 km/h).
extends: base.yaml
name: rear_20kmh_active
description: Rear-end impact at 20 km/h, active headrest (Section 5).

collision:
  type: rear
  striker_speed: {value: 20 km/h, source: "Section 5 (parametric study)"}
headrest:
  mode: {value: active, source: "Section 5 (active headrest)"}
