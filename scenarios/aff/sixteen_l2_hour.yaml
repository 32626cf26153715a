# Issue 12 item 6: the paper's testbed size ([AFF] Section II: "16-spacecraft simulations", the
# Stellar Imager). Sixteen spacecraft in 3D about Sun-Earth/Moon L2 (CRTBP truth, Eq. 1, order
# 6, on a 1e5 km Lissajous), each with its AFF, EIF, centre and controller in the loop, for one
# simulated hour. Round-robin schedules (the optimal search for 16 members x 15 remotes costs
# minutes per member; see benchmarks/bench_fleet.py).
kind: fleet
name: sixteen_l2_hour
cite: "[AFF] Section II (16-spacecraft testbed)"
seed: 16
duration_s: 3600
spacecraft: 16
dim: 3
dynamics: crtbp
crtbp: {order: 6, lissajous_m: [1.0e8, 1.0e8]}
architecture: {kind: switched, weighting: identity, schedule: round_robin}
formation: {radius_m: 150}
expect:
  max_rms_formation_error_m: 1.0
  no_false_alarms: true
