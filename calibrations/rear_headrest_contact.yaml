# Example calibration: the head-headrest contact (Table 7 gives 8 kN/m and 100 N*s/m) against
# the paper's passive rear-impact head peaks. Two objectives, because the paper contradicts
# itself (Section 5's 240 m/s^2 at 31 km/h against Section 4.2's 200 m/s^2 at 33 km/h): the
# Pareto front shows what fitting one costs the other.
#   crashlab calibrate calibrations/rear_headrest_contact.yaml [--workers 2] [--resume]
# Outputs in results/rear_headrest_contact/: calibration.xlsx, convergence.png, pareto.png,
# calibrated/<case>.yaml (each extends its scenario with the calibrated values and their source).
name: rear_headrest_contact
description: Head-headrest contact stiffness and damping against the passive rear head peaks (Sections 4.2 and 5).
cases:                                    # name (as the targets name it) -> scenario file
  rear_33kmh: ../scenarios/rear_33kmh.yaml
  rear_20kmh_passive: ../scenarios/rear_20kmh_passive.yaml
  rear_31kmh_passive: ../scenarios/rear_31kmh_passive.yaml
  rear_40kmh_passive: ../scenarios/rear_40kmh_passive.yaml
targets_file: ../validation_data/paper_targets.yaml
fixed:
  # 0.3 s covers the head-restraint contact and every head peak (0.1-0.2 s); a 1 ms step keeps a
  # run near 0.3 s (the shipped steps are 0.25-2 ms: check the calibrated point at the
  # scenario's own step with crashlab reproduce before shipping it)
  - collision.duration=0.3 s
  - solver.step=1 ms
parameters:
  contacts.head_headrest.stiffness: {range: [4 kN/m, 80 kN/m], scale: log}
  contacts.head_headrest.damping: {range: [50 N*s/m, 1000 N*s/m], scale: log}
objectives:
  section5_passive:                       # Section 5, Figs. 19-21
    targets: [s5_20_passive_peak, s5_31_passive_peak, s5_40_passive_peak]
  crash_test_33kmh:                       # Section 4.2, Fig. 14: the validation crash test
    targets: {rear_head_peak: 2, rear_head_peak_time: 1}
optimizer:
  method: tpe                             # tpe | nsga2 | cmaes (one objective) | random
  evaluations: 60
  batch: 4                                # points asked per round (part of a resume's replay)
  seed: 1
