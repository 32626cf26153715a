# [AFF] Section III.A (first observation of Ref. 7): "for noiseless sensors, each local virtual
# center calculation reduces to an identical state that is equivalent to the centralized
# solution". Perfect AFF measurements, no process noise: every member's local centre, taken to
# inertial coordinates, must be the same point (the unweighted, W_i = I, case).
kind: fleet
name: noiseless_centres
cite: "[AFF] Section III.A"
seed: 5
duration_s: 1800
spacecraft: 6
dim: 2
noise_n: 0.0
aff: {noiseless: true}
architecture: {kind: fixed, sensors: 5, weighting: identity}
expect:
  max_centre_spread_m: 0.001
