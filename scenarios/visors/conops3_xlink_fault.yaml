kind: scenario
name: conops3_xlink_fault
fmeca: "[CONOPS] Figure 21 scenario 3"
cite: "[CONOPS] FMECA Matrix and Analysis: 'temporarily experiencing a fault in the XLINK FFF on either spacecraft (Scenarios 1-3)'"
description: >
  Temporary (30 min) silent XLINK fault on both spacecraft during Science, no telemetry signature.
  ASSUMPTION: scenario 1 = deputy's XLINK, 2 = chief's XLINK, 3 = both (the matrix's shading is
  not in the text; deputy = active, chief = passive).
outcome: >
  After 120 s of silence both members read the ISL disconnected: L2 row 10----- on both, no role
  switch (principle 4: both assume responsibility for an ISL blackout), Revert to Standby. When the
  XLINK returns, the link reads connected again, but in the off-nominal regime the all-working
  diagnosis (priority 0) gets no response: the Transfer to Standby goes on, roles unchanged.
duration_s: 9000
seed: 23
formation: {relative_orbit: science}
spacecraft:
  dsc: {role: passive, mode: science, regime: autonomous_nominal}
  osc: {role: active, mode: science, regime: autonomous_nominal}
gnc: {transfer_orbits: 5, science_orbits: 10}
faults:
  - {what: isl_hw, signature: none, spacecraft: both, at_s: 600, duration_s: 1800}
expect:
  final:
    dsc: {role: passive, mode: transfer, regime: autonomous_offnominal}
    osc: {role: active, mode: transfer, regime: autonomous_offnominal}
  min_rn_separation_m: 15.0
  final_min_rn_m: 35.0
  never_both_active: true
  never_both_maneuvering: true
  role_switches: 0
  cam_count: 0
  delta_v_budget: {transfer: 1, science_keeping_orbits: 2}
  events: ["mode: science -> transfer (fr_revert_to_standby)"]
