kind: campaign
name: small
description: A small campaign for the tests (1 h of Science, one random fault, an outage).
base: ../../../scenarios/visors/fm04_isl_fault_active.yaml
spec: ../../../spec/visors
runs: 24
seed: 5
set:
  duration_s: 3600
  dynamics: roe
  faults: []
expect:
  never_both_active: true
  never_both_maneuvering: true
  min_rn_separation_m: 5.0
vary:
  faults:
    - what: {choice: [isl_hw, prop_hw, nav_diverged, fsw_assert]}
      spacecraft: {choice: [active, passive]}
      at_s: {uniform: [60, 3000]}
      duration_s: {loguniform: [60, 2000]}
      probability: 0.8
  link_outages:
    probability: 0.3
    at_s: {uniform: [0, 3000]}
    duration_s: {uniform: [30, 600]}
  navigation:
    nav_sigma_m: {uniform: [0.05, 0.3]}
