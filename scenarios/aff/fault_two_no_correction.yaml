# [AFF] Section III.C: "If two or more spacecraft experience a similar fault, the formation will
# break. In this case, such a fault is detectable by evaluating the center state cost in
# Eq. 13." Two members stop correcting; both drift with their own biases, apart from each
# other, and the centre cost of the healthy members rises past its threshold.
kind: fleet
name: fault_two_no_correction
cite: "[AFF] Section III.C (two faults)"
seed: 11
duration_s: 43200
tick_s: 4
spacecraft: 5
dim: 2
architecture: {kind: switched, weighting: identity, schedule: round_robin}
faults:
  - {member: 1, at_s: 600, what: no_correction}
  - {member: 3, at_s: 600, what: no_correction}
expect:
  formation_breaks: true
