kind: campaign
name: conops2022_blackout_cola
description: >
  The 2022 ConOps collision-avoidance logic (spec/visors_conops2022) during Science: one ISL
  blackout between two healthy radios (neither member judges itself responsible) and a collision
  risk seen by both members, at random times. When the risk covers the link loss for longer than
  the chief's buffer, the chief auto-switches to deputy while the deputy keeps its role: two
  deputies (verification/README.md, "From the ConOps logic itself"; tests/fidelity
  test_neither_responsible_both_fly_a_cam). The blackouts are short (60 to 430 s): the buffer
  (300 s) can only run out in the longest ones (the link reads lost 120 s after the silence
  starts), and only when the risk covers them, so uniform sampling rarely meets the flaw
  (about 0.6 % of runs: brute force over the timing condition) and a search must find it.
cite: >
  [CONOPS] Fault Tolerant Collision Avoidance Logic ("the chief waits for a predefined buffer
  period ... and then independently switches its role to become the new deputy")
base: ../visors/conops2_xlink_fault.yaml
spec: ../../spec/visors_conops2022
runs: 400
seed: 7
set:
  duration_s: 4200
  dynamics: roe
  faults: []
  timers: {hold_s: 60, buffer_s: 300}
expect:
  never_both_active: true
  never_both_maneuvering: true
  min_rn_separation_m: 5.0
vary:
  link_outages:
    slots: 1
    at_s: {uniform: [0, 3600]}
    duration_s: {uniform: [60, 430]}
  faults:
    - what: collision_risk_forced
      spacecraft: both
      at_s: {uniform: [0, 3600]}
      duration_s: {uniform: [600, 1800]}
