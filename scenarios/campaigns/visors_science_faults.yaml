kind: campaign
name: visors_science_faults
description: >
  Faults of the FMECA during Science (40 m, 20 m minimum cross-track), on either member, at any
  time and for any length, with ISL blackouts, navigation noise, the formation's phase angle and
  bus-exit warnings varied. The question a mission team signs off on: how often does the
  formation keep its separation, with one active member, and at what delta-v and CAM count.
cite: >
  [FM] FMECA Matrix and Analysis (Figure 5 scenarios), principles 1-5; [CONOPS] Science mode,
  Table 3 relative orbits, bus exits with a ~5 min warning
base: ../visors/fm04_isl_fault_active.yaml
spec: ../../spec/visors
runs: 200
seed: 2026
set:
  duration_s: 10800
  dynamics: roe
  faults: []
expect:
  never_both_active: true
  never_both_maneuvering: true
  min_rn_separation_m: 5.0
vary:
  faults:
    - what: {choice: [isl_hw, prop_hw, prop_sw, nav_diverged, planner_fail, adcs_pointing, fsw_assert]}
      spacecraft: {choice: [active, passive]}
      at_s: {uniform: [300, 9000]}
      duration_s: {loguniform: [60, 7200]}
      probability: 0.9
    - what: {choice: [isl_hw, prop_hw, nav_diverged, collision_risk_forced]}
      spacecraft: {choice: [active, passive]}
      at_s: {uniform: [300, 9000]}
      duration_s: {loguniform: [60, 3600]}
      probability: 0.3
  link_outages:
    slots: 2
    probability: 0.3
    at_s: {uniform: [0, 9000]}
    duration_s: {loguniform: [30, 1800]}
  navigation:
    nav_sigma_m: {uniform: [0.05, 0.3]}
  initial_orbit:
    angle_deg: {uniform: [60, 120]}
  bus_exit_warnings:
    probability: 0.1
    spacecraft: {choice: [dsc, osc]}
    at_s: {uniform: [600, 9000]}
    warning_s: {uniform: [120, 600]}
    bus_event: {choice: [bus_fault, low_battery]}
