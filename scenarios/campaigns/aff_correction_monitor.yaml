kind: campaign
name: aff_correction_monitor
description: >
  Issue 12 item 5: the correction monitor over a campaign. Five spacecraft (2D, the paper's
  forces and AFF sensors, 4 s ticks) for 6 h; in most runs one member, chosen at random, stops
  correcting (the fault [AFF] Section III.C calls undetectable) at a random time in the first
  two hours; the other runs are clean. The sensor noise varies. What the summary answers: how
  soon the monitor flags the faulty member (detection latency), how often it misses one within
  the run, and how often it flags a healthy member (false alarms per healthy member-hour).
cite: "[AFF] Section III.C (single fault); visors_logic/fleet/monitor.py"
base: ../aff/fault_one_no_correction.yaml
runs: 40
seed: 12
set:
  duration_s: 21600
  faults: []
expect:                            # what a replayed run checks (the outcome classes say the same)
  faults_detected_within_s: 21600
  no_false_alarms: true
  formation_breaks: false
vary:
  faults:
    - what: no_correction
      at_s: {uniform: [600, 7200]}
      probability: 0.75
  aff:
    range_sigma_m: {uniform: [0.01, 0.04]}
    angle_sigma_arcsec: {uniform: [0.5, 2.0]}
