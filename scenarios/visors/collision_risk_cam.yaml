kind: scenario
name: collision_risk_cam
cite: "[FM] L3 Escape Decision Logic; [CONOPS] GNC-046/GNC-047"
description: The GNC-046 service of both members reports a risk in 1 h (forced) during Science.
outcome: >
  L3 on both: the active osc goes to Escape and flies one CAM (GNC-047) that opens the minimum
  RN separation to >= 50 m within an orbit, then Safe (cam_complete); the passive dsc goes to
  Safe and never maneuvers. One CAM only; delta-v within the 150 mm/s escape allocation.
duration_s: 7200
seed: 9
formation: {relative_orbit: science}
spacecraft:
  dsc: {role: passive, mode: science, regime: autonomous_nominal}
  osc: {role: active, mode: science, regime: autonomous_nominal}
gnc: {transfer_orbits: 5, science_orbits: 10}
faults:
  - {what: collision_risk_forced, spacecraft: both, at_s: 600, duration_s: 600, value: 3600}
expect:
  final:
    dsc: {role: passive, mode: safe, regime: autonomous_offnominal}
    osc: {role: active, mode: safe, regime: autonomous_offnominal}
  final_min_rn_m: 50.0
  min_rn_separation_m: 15.0
  never_both_maneuvering: true
  cam_count: 1
  delta_v_budget: {escape: 1, science_keeping_orbits: 1}
  events: ["mode: escape -> safe (cam_complete)"]
