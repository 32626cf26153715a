# fault_two_no_correction with the exclusion response (issue 12 item 5, after detection): when
# an observer's correction monitor flags a member that stopped correcting, the observer drops
# it from its virtual centre (Eqs. 13-20 over the remaining members, sticky for the run) and
# keeps measuring it. The two faulty members drift away on their own biases; the three healthy
# ones stop chasing their midpoint and keep their own formation: the centre cost over the
# members each observer still uses stays below the break threshold, where without the response
# ("[AFF] Section III.C: the formation will break") it grows past it.
kind: fleet
name: fault_two_no_correction_excluded
cite: "[AFF] Section III.C (two faults), with an exclusion response"
seed: 11
duration_s: 43200
tick_s: 4
spacecraft: 5
dim: 2
architecture: {kind: switched, weighting: identity, schedule: round_robin}
faults:
  - {member: 1, at_s: 600, what: no_correction}
  - {member: 3, at_s: 600, what: no_correction}
response: exclude
expect:
  faults_detected_within_s: 18000
  no_false_alarms: true
  no_false_exclusions: true
  formation_breaks: false
  max_rms_healthy_error_m: 1.0
