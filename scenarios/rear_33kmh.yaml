# Rear-end validation case: vehicle 2 strikes the stationary vehicle 1 at 33 km/h, passive
# headrest (paper Section 4.2, Table 4). The base file already is this case; the values are
# restated here so the file documents itself.
extends: base.yaml
name: rear_33kmh
description: Rear-end impact at 33 km/h, passive headrest (Section 4.2 validation case).

collision:
  type: rear
  striker_speed: {value: 33 km/h, source: "Section 4.2, Table 4 (rear validation case)"}
headrest:
  mode: passive
