kind: campaign
name: fleet_small
description: >
  A small fleet campaign for the tests: 5 spacecraft (2D, 4 s ticks) for 1.5 h, one member that
  stops correcting in most runs, the sensor noise and the response varied.
base: ../../../scenarios/aff/fault_one_no_correction.yaml
runs: 6
seed: 7
set:
  duration_s: 5400
  faults: []
expect:
  no_false_alarms: true
vary:
  faults:
    - what: {choice: [no_correction, stuck_thrusters]}
      at_s: {uniform: [300, 1800]}
      probability: 0.7
  aff:
    range_sigma_m: {uniform: [0.01, 0.04]}
  monitor:
    window: {integer: [8, 12]}
  response: {choice: [none, exclude]}
