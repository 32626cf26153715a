kind: campaign
name: aff_sixteen
description: >
  Issue 12 item 6: the paper's testbed size. Sixteen spacecraft in 3D about Sun-Earth/Moon L2
  (CRTBP truth, Eq. 1), each member's AFF, filter, centre, controller and monitor in the loop,
  one simulated hour per run; the seed (biases, noise, the sparse aperture) and the AFF noise
  vary, and in half the runs one member's thrusters stick at a random time in the first 20
  minutes. One hour is short for the monitor (the single-fault latency is 1-5 h in
  aff_correction_monitor), so a stuck member is often fault_missed here: the campaign measures
  the formation keeping and the false alarms at this size, and the cost of a run
  (benchmarks/bench_fleet_campaign.py).
cite: "[AFF] Section II (16-spacecraft testbed)"
base: ../aff/sixteen_l2_hour.yaml
runs: 8
seed: 16
expect:
  max_rms_formation_error_m: 1.0
  no_false_alarms: true
vary:
  faults:
    - what: stuck_thrusters
      at_s: {uniform: [300, 1200]}
      probability: 0.5
  aff:
    range_sigma_m: {uniform: [0.01, 0.03]}
