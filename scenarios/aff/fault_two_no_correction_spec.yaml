# fault_two_no_correction_excluded with the response taken from the spec (issue 12 item 5):
# every member hosts the runtime Agent of spec/aff5 (spec/visors's FD, FR and role logic for five
# members). Each observer's correction monitor fills, per remote, the channel spec/visors reads
# for the remote's maneuver execution; the spec's FD (persistence 0: the monitor applied its
# own) diagnoses maneuver_execution_remote for that pair, FR answers with L2 row 8, and the
# spec's roles.yaml `exclusion` takes the remote out of the observer's virtual centre. The
# same members are excluded at the same times as with the built-in `response: exclude`
# (tests/fleet/test_spec_logic.py), and the formation the healthy members keep holds.
kind: fleet
name: fault_two_no_correction_spec
cite: "[AFF] Section III.C (two faults), with the spec's exclusion response"
seed: 11
duration_s: 43200
tick_s: 4
spacecraft: 5
dim: 2
architecture: {kind: switched, weighting: identity, schedule: round_robin}
faults:
  - {member: 1, at_s: 600, what: no_correction}
  - {member: 3, at_s: 600, what: no_correction}
spec: ../../spec/aff5
response: spec
expect:
  faults_detected_within_s: 18000
  no_false_alarms: true
  no_false_exclusions: true
  formation_breaks: false
  max_rms_healthy_error_m: 1.0
