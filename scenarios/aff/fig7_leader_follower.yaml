# [AFF] Section III.C, Fig. 7: the 2D study of the 8-spacecraft sparse aperture (Fig. 1 right),
# "LF": spacecraft 1 (member 0) leads, 2-8 follow it, each sensing the leader only
# (q = infinity on the leader). Free-body dynamics, 20-25 uN constant biases, 1 uN white noise,
# 1 mN thrusters, 0.25 Hz AFF, e_max = 1 m. The spacecraft mass is not in the paper: 50 kg.
kind: fleet
name: fig7_leader_follower
description: Eight spacecraft in 2D, simple leader-follower.
cite: "[AFF] Section III.C, Fig. 7 (LF)"
seed: 3
duration_s: 14400
spacecraft: 8
dim: 2
dynamics: free
mass_kg: 50
thrust_n: 1.0e-3
bias_n: [20.0e-6, 25.0e-6]
noise_n: 1.0e-6
aff: {period_s: 4}
controller: {e_max_m: 1.0}
architecture: {kind: leader_follower, leader: 0}
formation: {radius_m: 100}
expect:
  max_rms_formation_error_m: 0.75
