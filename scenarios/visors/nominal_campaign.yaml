kind: scenario
name: nominal_campaign
description: >
  Nominal science campaign: Standby -> (ground: start campaign) -> Transfer over 5 orbits ->
  Science for the commanded number of orbits -> Transfer -> Standby, all autonomous.
cite: "[CONOPS] Science Campaign, Figure 15; Table 3 relative orbits; Table 4 delta-v"
outcome: >
  Both members follow the nominal flow with roles fixed (osc active, dsc passive) in the
  autonomous nominal regime; only the active maneuvers; the separation never drops below the
  20 m science minimum cross-track separation (minus navigation/execution errors); delta-v stays
  within two transfers plus science keeping of ConOps Table 4. Two science orbits are commanded
  (the ConOps allows the number to be changed) to keep the run short.
duration_s: 80000
seed: 3
formation: {relative_orbit: standby}
spacecraft:
  dsc: {role: passive, mode: standby, regime: autonomous_nominal}
  osc: {role: active, mode: standby, regime: autonomous_nominal}
gnc: {transfer_orbits: 5, science_orbits: 2}
ground:
  - {at_s: 60, spacecraft: both, kind: mode, name: cmd_start_campaign}
expect:
  final:
    dsc: {mode: standby, role: passive, regime: autonomous_nominal}
    osc: {mode: standby, role: active, regime: autonomous_nominal}
  min_rn_separation_m: 18.0
  never_both_active: true
  never_both_maneuvering: true
  cam_count: 0
  role_switches: 0
  delta_v_budget: {transfer: 2, science_keeping_orbits: 2}
  events: ["GNC: orbit_reached (science)", "GNC: campaign_complete", "GNC: orbit_reached (standby)"]
