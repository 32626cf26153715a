kind: scenario
name: fm13_sudden_frp_exit_active
fmeca: "[FM] Figure 5 scenario 13"
cite: "[FM] FMECA Matrix and Analysis: 'a sudden transition out of BCT's FRP mode and subsequent turning off of the VISORS payload on the active spacecraft'"
description: Sudden bus exit from FRP (bus fault -> Sun Point, no warning) on the active osc during Science.
outcome: >
  The osc app stops without a shutdown notice. The passive dsc hears nothing; after 120 s it
  reads the ISL disconnected (L2 row 10-----): no role switch (it cannot tell a dead remote from
  a link failure), Revert to Standby: Transfer, but as a passive it never maneuvers. The
  formation is uncontrolled, and the science orbit's passive safety (20 m minimum cross-track
  separation) holds for the duration: no collision-risk detection within the 3 h shown.
duration_s: 10800
seed: 13
formation: {relative_orbit: science}
spacecraft:
  dsc: {role: passive, mode: science, regime: autonomous_nominal}
  osc: {role: active, mode: science, regime: autonomous_nominal}
gnc: {transfer_orbits: 5, science_orbits: 10}
faults:
  - {what: bus_exit_sudden, spacecraft: active, at_s: 600}
expect:
  final:
    dsc: {role: passive, mode: transfer, regime: autonomous_offnominal, app_running: true}
    osc: {app_running: false, bus: sun_point, role: passive}
  min_rn_separation_m: 15.0
  never_both_active: true
  never_both_maneuvering: true
  role_switches: 1
  cam_count: 0
  delta_v_max_mm_s: {dsc: 0.0, osc: 1.0}
  events: ["mode: science -> transfer (fr_revert_to_standby)"]
