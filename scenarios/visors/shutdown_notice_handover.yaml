kind: scenario
name: shutdown_notice_handover
cite: "[FM] Strategy for Responding to Faults (assert handler emergency message); Figure 13 rows 0------ and 110----"
description: An FSW assert on the active osc during Science; its assert handler sends the shutdown notice.
outcome: >
  Row 0------ on the dying osc: SendSwitch, carried by the shutdown notice (epoch 1). The dsc
  reads the remote app not running while the link is still connected (row 110----) and accepts
  the delegation (fresh epoch, healthy, autonomous regime): it becomes active, off-nominal, and
  reverts to Standby, flying the Transfer out itself. Never two actives, one role handover.
duration_s: 9000
seed: 7
formation: {relative_orbit: science}
spacecraft:
  dsc: {role: passive, mode: science, regime: autonomous_nominal}
  osc: {role: active, mode: science, regime: autonomous_nominal}
gnc: {transfer_orbits: 5, science_orbits: 10}
faults:
  - {what: fsw_assert, spacecraft: active, at_s: 600}
expect:
  final:
    dsc: {role: active, mode: transfer, regime: autonomous_offnominal, app_running: true}
    osc: {role: passive, app_running: false}
  min_rn_separation_m: 15.0
  final_min_rn_m: 35.0
  never_both_active: true
  never_both_maneuvering: true
  cam_count: 0
  delta_v_budget: {transfer: 1, science_keeping_orbits: 2}
  events: ["role switch accepted (epoch 1)", "mode: science -> transfer (fr_revert_to_standby)"]
