# Frontal validation case: the occupant's car is struck frontally at 35 km/h, airbag deployed
# (paper Section 4.1).
extends: base.yaml
name: frontal_35kmh
description: Frontal impact at 35 km/h with airbag (Section 4.1 validation case).

collision:
  type: frontal
  striker_speed: {value: 35 km/h, source: "Section 4.1 (frontal validation case)"}
interior:
  airbag_enabled: {value: true, source: "Section 4.1 (airbag in the frontal case)"}
