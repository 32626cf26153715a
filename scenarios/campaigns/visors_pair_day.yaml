kind: campaign
name: visors_pair_day
description: >
  One day of the formation (a "pair-day": two agents, logic in the loop, 24 h): the nominal
  science campaign commanded from Standby (Standby -> Transfer -> Science -> Transfer -> Standby)
  with a random fault of the FMECA at a random time on either member, ISL blackouts and bus-exit
  warnings. The benchmark's unit of work (benchmarks/bench_campaign.py).
cite: "[CONOPS] Science Campaign, Figure 15; [FM] FMECA Matrix and Analysis"
base: ../visors/nominal_campaign.yaml
spec: ../../spec/visors
runs: 1000
seed: 11
set:
  duration_s: 86400
  dynamics: roe
expect:
  never_both_active: true
  never_both_maneuvering: true
  min_rn_separation_m: 5.0
vary:
  faults:
    - what: {choice: [isl_hw, prop_hw, prop_sw, nav_diverged, planner_fail, adcs_pointing]}
      spacecraft: {choice: [active, passive]}
      at_s: {uniform: [600, 80000]}
      duration_s: {loguniform: [60, 20000]}
      probability: 0.7
  link_outages:
    slots: 1
    probability: 0.3
    at_s: {uniform: [0, 80000]}
    duration_s: {loguniform: [30, 3600]}
  navigation:
    nav_sigma_m: {uniform: [0.05, 0.3]}
  bus_exit_warnings:
    probability: 0.05
    spacecraft: {choice: [dsc, osc]}
    at_s: {uniform: [600, 80000]}
    warning_s: {uniform: [120, 600]}
