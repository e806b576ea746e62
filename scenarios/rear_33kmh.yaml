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
vehicle_2:
  # The paper's model braked the striker after the impact: its speed falls from about 15 to
  # 5 km/h over the next 0.8 s (Section 4.2, Fig. 16), while the test car rolled on.
  brake:
    enabled: {value: true, source: "Section 4.2, Fig. 16 (the model's striker braked)"}
    start_time: {value: 0.2 s, source: "Section 4.2, Fig. 16 (end of the 0.1-0.2 s impact phase)"}
    deceleration: {value: 0.34 g, source: "calibrated: brings the striker from 14.5 km/h after the impact to 5 km/h at 1.0 s (Fig. 16: 5 km/h within 0.8 s of the impact)"}
