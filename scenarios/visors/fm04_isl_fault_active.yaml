kind: scenario
name: fm04_isl_fault_active
fmeca: "[FM] Figure 5 scenario 4"
cite: "[FM] FMECA Matrix and Analysis: scenarios #4 and #5, ISL fault, lack of communication between both spacecraft"
description: >
  Sudden ISL hardware fault on the ACTIVE member (osc) during Science. Which member's ISL fails in
  scenario 4 and which in 5 is not stated in the paper: ASSUMPTION 4 = active's ISL, 5 = passive's.
outcome: >
  The osc diagnoses ISL HW Error (overcurrent) and L1 turns its radio off (off-nominal regime).
  After 120 s of silence both members read the ISL disconnected: L2 row 10----- on both: no role
  switch (principle 4), mode response Revert to Standby: both go to Transfer towards Standby and
  the still-active osc starts increasing the separation on its degrading navigation. No CAM.
duration_s: 10800
seed: 4
formation: {relative_orbit: science}
spacecraft:
  dsc: {role: passive, mode: science, regime: autonomous_nominal}
  osc: {role: active, mode: science, regime: autonomous_nominal}
gnc: {transfer_orbits: 5, science_orbits: 10}
faults:
  - {what: isl_hw, spacecraft: active, at_s: 600}
expect:
  final:
    dsc: {role: passive, mode: transfer, regime: autonomous_offnominal}
    osc: {role: active, mode: transfer, regime: autonomous_offnominal}
  min_rn_separation_m: 15.0
  final_min_rn_m: 40.0
  never_both_active: true
  never_both_maneuvering: true
  role_switches: 0
  cam_count: 0
  delta_v_budget: {transfer: 1, science_keeping_orbits: 2}
  events: ["FR L1", "mode: science -> transfer (fr_revert_to_standby)"]
