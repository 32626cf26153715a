kind: scenario
name: isl_duplicate_reorder_handover
cite: >
  [FM] Figure 6 (temporary ISL outages "are almost certain to occur on orbit"; no link-layer
  guarantees), spec/visors/assumptions.yaml link (may drop, delay, duplicate and reorder, at most 2
  role messages in flight); [FM] Figure 13 L2 rows 5 and 6 (11110-- / 11101--)
description: >
  The planner_fail_active handover over a misbehaving ISL: 30 % of the messages are delivered a
  second time 1-5 s later, 30 % are held back 1-5 s beyond the latency so later ones overtake them
  (seeded, within what the spec's link allows; no loss here: a lost command is the drop case,
  where the demoted osc leaves both passive, principle 5).
outcome: >
  The same decisions as on a clean link: the osc's planner fails at 600 s, after 60 s FD reads local
  maneuver planning not working, L2 row 6 (11101--): as active it sends SendSwitch; the dsc reads the
  remote's planning status (row 5, 11110--) and becomes active. A duplicated role-switch command
  arrives after the switch with an epoch no longer fresh and is ignored (epochs, roles.yaml); an
  overtaken state of health is older than what the telemetry database holds and changes nothing
  (sequence numbers). One handover (2 role changes), never both active or maneuvering.
duration_s: 3600
seed: 6  # with this seed the role-switch command itself is held back 3 s and duplicated (tests/sim/test_link.py)
formation: {relative_orbit: science}
link: {latency_s: 1, duplicate_probability: 0.3, duplicate_lag_s: 5,
       reorder_probability: 0.3, reorder_lag_s: 5}
spacecraft:
  dsc: {role: passive, mode: science, regime: autonomous_nominal}
  osc: {role: active, mode: science, regime: autonomous_nominal}
faults:
- {what: planner_fail, spacecraft: active, at_s: 600}
expect:
  final:
    dsc: {mode: science, role: active, regime: autonomous_offnominal}
    osc: {mode: science, role: passive, regime: autonomous_offnominal}
  role_switches: 2
  cam_count: 0
  never_both_active: true
  never_both_maneuvering: true
  min_rn_separation_m: 15.0
  events: ['FR L2: L2 row 6 (11101--)', 'FR L2: L2 row 5 (11110--)']
