kind: campaign
name: aff_two_faults
description: >
  [AFF] Section III.C: "If two or more spacecraft experience a similar fault, the formation will
  break." Five spacecraft (2D, 4 s ticks) for 12 h; two distinct members, at random, stop
  correcting at random times in the first hour. Half the runs keep the paper's architecture
  (response: none: the break is the expected outcome, formation_break), half drop a flagged
  member from each observer's centre (response: exclude: the three healthy members keep their
  own formation). outcome_by_fault_class separates the two halves.
cite: "[AFF] Section III.C (two faults); visors_logic/fleet/sim.py (response: exclude)"
base: ../aff/fault_two_no_correction.yaml
runs: 20
seed: 22
set:
  faults: []
expect:                            # what a replayed run checks (the outcome classes say the same)
  faults_detected_within_s: 43200
  no_false_alarms: true
vary:
  faults:
    - what: no_correction
      at_s: {uniform: [600, 3600]}
      count: 2
  response: {choice: [none, exclude]}
