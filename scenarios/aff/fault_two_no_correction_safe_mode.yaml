# fault_two_no_correction with every member hosting spec/aff5's Agent and no exclusion: the
# formation-cost safe mode of [AFF] Section III.C. "If two or more spacecraft experience a
# similar fault, the formation will break. In this case, such a fault is detectable by
# evaluating the center state cost in Eq. 13 ... Although the system is not able to detect which
# spacecraft have failed, once the cost rises above a certain threshold, the formation can be set
# to a safe mode." Each member's Eq. 13 cost fills spec/aff5's formation_cost_m2; above 10 m^2
# for 60 s its FD loses formation_intact and FR (L2 row 11) switches it to Safe, where it makes
# no correction. Every member gets there before the cost reaches the fleet's break mark (seed
# 11: Safe at 10848-10860 s, break at 12704 s); with Safe's corrections held the formation
# then breaks (tests/fleet/test_formation_cost.py).
kind: fleet
name: fault_two_no_correction_safe_mode
cite: "[AFF] Section III.C (two faults; the centre-cost safe mode)"
seed: 11
duration_s: 18000
tick_s: 4
spacecraft: 5
dim: 2
architecture: {kind: switched, weighting: identity, schedule: round_robin}
faults:
  - {member: 1, at_s: 600, what: no_correction}
  - {member: 3, at_s: 600, what: no_correction}
spec: ../../spec/aff5
response: none
expect:
  safe_mode_before_break: true
  formation_breaks: true
