# A variant of the undetectable fault: the member still plans and broadcasts its maneuvers but
# its thrusters do not fire. The others' filters predict the broadcast motion, which does not
# happen: the innovation monitor (mean NIS of the last 10 measurements of the member above the
# chi-square 1e-9 quantile) flags it minutes after its first (ineffective) maneuver, which comes
# only when its error reaches the ellipsoid (up to hours after the fault).
kind: fleet
name: fault_stuck_thrusters
cite: "[AFF] Section III.C (fault), issue 12 item 5"
seed: 11
duration_s: 21600
tick_s: 4
spacecraft: 5
dim: 2
architecture: {kind: switched, weighting: identity, schedule: round_robin}
faults:
  - {member: 2, at_s: 600, what: stuck_thrusters}
expect:
  faults_detected_within_s: 18000
  no_false_alarms: true
