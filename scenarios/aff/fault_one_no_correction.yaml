# Issue 12 item 5: the fault [AFF] Section III.C says the architecture cannot detect - a
# spacecraft "performing no correction maneuvers while still transmitting the GPS-type AFF
# signal". The formation stays stable (the faulty member acts as a leader), and the correction
# monitor (visors_logic/fleet/monitor.py) flags it once its remote error, seen by the others,
# leaves its ellipsoid by 10% with no maneuver broadcast.
kind: fleet
name: fault_one_no_correction
cite: "[AFF] Section III.C (single fault)"
seed: 11
duration_s: 21600
tick_s: 4
spacecraft: 5
dim: 2
architecture: {kind: switched, weighting: identity, schedule: round_robin}
faults:
  - {member: 2, at_s: 600, what: no_correction}
expect:
  faults_detected_within_s: 18000
  no_false_alarms: true
  formation_breaks: false
