# sixteen_l2_hour with every member's logic in the loop (issue 12 item 6): sixteen spacecraft
# in 3D about Sun-Earth/Moon L2 (CRTBP truth, Eq. 1, order 6), each with its AFF, EIF, centre
# and controller, and each hosting the runtime Agent of spec/aff16 (spec/visors's FD, FR and
# role protocol; one telemetry database and FD history per remote: 16 x 15 pairs), ticked at
# the spec's 1 Hz FD rate for one simulated hour on one machine. A healthy fleet: the Agents
# come up to the autonomous nominal regime, diagnose nothing and exclude no one.
kind: fleet
name: sixteen_l2_hour_spec
cite: "[AFF] Section II (16-spacecraft testbed); [FM] Figure 6 (every member keeps every remote's diagnosis)"
seed: 16
duration_s: 3600
spacecraft: 16
dim: 3
dynamics: crtbp
crtbp: {order: 6, lissajous_m: [1.0e8, 1.0e8]}
architecture: {kind: switched, weighting: identity, schedule: round_robin}
formation: {radius_m: 150}
spec: ../../spec/aff16
response: spec
expect:
  max_rms_formation_error_m: 1.0
  no_false_alarms: true
  no_false_exclusions: true
