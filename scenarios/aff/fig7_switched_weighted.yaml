# [AFF] Section III.C, Fig. 7: the 2D study of the 8-spacecraft sparse aperture (Fig. 1 right),
# "Switched Weighted": one AFF sensor per spacecraft on the optimal periodic schedule
# (Section III.B), W_i = Y_i (Eq. 16), q_i = 1 (Eq. 19). Free-body dynamics, 20-25 uN constant biases, 1 uN white noise,
# 1 mN thrusters, 0.25 Hz AFF, e_max = 1 m. The spacecraft mass is not in the paper: 50 kg.
kind: fleet
name: fig7_switched_weighted
description: Eight spacecraft in 2D, switched single-sensor AFF, information-weighted virtual centre.
cite: "[AFF] Section III.C, Fig. 7 (Switched Weighted)"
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
architecture: {kind: switched, weighting: information, q: 1, schedule: optimal}
formation: {radius_m: 100}
expect: {}
