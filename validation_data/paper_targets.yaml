# The paper's quantitative statements, as targets for crashlab's shipped scenarios.
#
# Radu et al., Sensors 2025, 25, 4291. Values are read from the text (the figures' curves are
# not published). Each target names the scenario, the summary quantity of a run that it is
# compared with, the paper's value and unit, and the tolerance crashlab aims for (issue:
# +-20% on peaks, +-10% on velocity changes; times as stated ranges). A "reduction" target
# compares two runs: 100 * (1 - active / passive) in %.
#
# Where the paper contradicts itself the target says so in `note`.

targets:
  - id: frontal_struck_delta_v
    scenario: frontal_35kmh
    quantity: vehicle_1_delta_v
    value: 18
    unit: km/h
    tolerance: {relative: 0.10}
    source: "Section 4.1, Fig. 11 (0 -> 18 km/h between 0.05 and 0.3 s)"
  - id: frontal_head_flexion_peak
    scenario: frontal_35kmh
    quantity: head_acceleration_x_min
    value: -80
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 4.1, Fig. 10 (flexion phase 0.1-0.25 s, about 80 m/s^2)"
  - id: frontal_head_extension_peak
    scenario: frontal_35kmh
    quantity: head_acceleration_x_max
    value: 65
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 4.1, Fig. 10 (extension phase 0.25-0.45 s, about 65 m/s^2)"
  - id: rear_struck_delta_v
    scenario: rear_33kmh
    quantity: vehicle_1_delta_v
    value: 18
    unit: km/h
    tolerance: {relative: 0.10}
    source: "Section 4.2, Fig. 15 (0 -> 18 km/h within 0.1-0.2 s)"
  - id: rear_striker_final_speed
    scenario: rear_33kmh
    quantity: vehicle_2_final_speed
    value: 5
    unit: km/h
    tolerance: {absolute: 2.0}
    source: "Section 4.2, Fig. 16 (the model's striker braked to 5 km/h within 0.8 s after impact)"
  - id: rear_head_peak
    scenario: rear_33kmh
    quantity: head_acceleration_resultant_peak
    value: 200
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 4.2, Fig. 14 (maximum about 200 m/s^2 in the impact phase 0.1-0.2 s); Section 6 (about 200 m/s^2 at about 0.18 s)"
  - id: rear_head_peak_time
    scenario: rear_33kmh
    quantity: head_acceleration_resultant_peak_time
    value: 0.15
    unit: s
    tolerance: {range: [0.10, 0.20]}
    source: "Section 4.2 (impact phase 0.1-0.2 s)"
  - id: s5_20_passive_peak
    scenario: rear_20kmh_passive
    quantity: head_acceleration_resultant_peak
    value: 175
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 5, Fig. 19"
  - id: s5_20_active_peak
    scenario: rear_20kmh_active
    quantity: head_acceleration_resultant_peak
    value: 110
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 5, Fig. 19"
  - id: s5_20_reduction
    scenario: rear_20kmh_active
    reference: rear_20kmh_passive
    quantity: head_acceleration_resultant_peak
    kind: reduction
    value: 37
    unit: "%"
    tolerance: {relative: 0.20}
    source: "Section 5 (about 37%)"
  - id: s5_31_passive_peak
    scenario: rear_31kmh_passive
    quantity: head_acceleration_resultant_peak
    value: 240
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 5, Fig. 20"
    note: "Section 5 calls 31 km/h the validation speed and gives 240 m/s^2, while the 33 km/h validation test of Section 4.2 peaks at about 200 m/s^2: both cannot hold in one model"
  - id: s5_31_active_peak
    scenario: rear_31kmh_active
    quantity: head_acceleration_resultant_peak
    value: 105
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 5, Fig. 20"
  - id: s5_31_reduction
    scenario: rear_31kmh_active
    reference: rear_31kmh_passive
    quantity: head_acceleration_resultant_peak
    kind: reduction
    value: 56
    unit: "%"
    tolerance: {relative: 0.20}
    source: "Section 5 (about 56%)"
  - id: s5_40_passive_peak
    scenario: rear_40kmh_passive
    quantity: head_acceleration_resultant_peak
    value: 290
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 5, Fig. 21"
  - id: s5_40_active_peak
    scenario: rear_40kmh_active
    quantity: head_acceleration_resultant_peak
    value: 135
    unit: m/s^2
    tolerance: {relative: 0.20}
    source: "Section 5, Fig. 21"
  - id: s5_40_reduction
    scenario: rear_40kmh_active
    reference: rear_40kmh_passive
    quantity: head_acceleration_resultant_peak
    kind: reduction
    value: 53
    unit: "%"
    tolerance: {relative: 0.20}
    source: "Section 5 (about 53%)"
