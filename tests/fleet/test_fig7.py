"""[AFF] Section III.C, Fig. 7: the 8-spacecraft 2D study, switched AFF against leader-follower.

Setup as the paper: free-body 2D dynamics, constant biases 20-25 uN, 1 uN white noise, 1 mN
thrusters, 0.25 Hz AFF, e_max = 1 m (mass, not in the paper: 50 kg; a pseudo-random sparse
aperture of radius 100 m). Switched: one sensor, the schedule of Section III.B (for W_i = I and
period N - 1 the optimum is every remote once, i.e. round robin); LF: member 0 leads
(q = infinity, never maneuvers), the followers sense it alone and hold their slot from it.
Runs of 12 h (tick 4 s). Two readings of "RMS position error" (the paper does not define it):
*own* = |true e_ii| (Eq. 15 on the true states: each member's error from the centre its
architecture tells it to hold; for LF the followers' error from the leader and 0 for the
leader) and *centroid* = the error from the true centralised centre of Ref. 13 (the best-fit
translation of the whole formation; the same as *own* for W_i = I). Mean delta-v per member.

====  ==========================  =======================  ===============================
seed  switched W_i = I: own/fuel   (before the fix)          LF: own, centroid / fuel
====  ==========================  =======================  ===============================
3     0.518 m / 78.4 mm/s          0.568 m / 83.0 mm/s       0.444, 0.346 m / 81.9 mm/s
4     0.526 / 64.7                 0.555 / 65.9              0.450, 0.364 / 62.3
5     0.547 / 96.7                 0.559 / 96.6              0.450, 0.392 / 88.3
6     0.497 / 79.1                 0.561 / 93.1              0.444, 0.424 / 75.8
7     0.545 / 87.6                 0.560 / 90.3              0.456, 0.375 / 80.6
8     0.542 / 82.1                 0.570 / 85.0              0.462, 0.321 / 96.0
====  ==========================  =======================  ===============================

"before": the controller planned its maneuver as if its local centre stood still; with Eq. 17
the centre moves with the member by q/(n + q) of its displacement (1/8 here), so it stopped
1/8 of the way short with 1/8 of its drift rate left (:mod:`visors_logic.fleet.control`).
W_i = Y_i (switched weighted) diverges: 4-5 km RMS, 1.2-1.3 m/s after 12 h, seeds 3-8.

Reproduced: the single-sensor switched fleet holds the 1 m ellipse; W_i = Y_i costs more fuel
than both (the paper's "increased fuel usage for the weighted case", here because its loop
diverges); noiseless sensors make the eight local centres one point, the centralised one.
Not reproduced: switched beating LF in RMS error, under either reading (own: 0.50-0.55 against
0.44-0.46 m in every seed). Why, in this model: an LF follower's reference, the leader, never
maneuvers, so between firings the follower's error is a clean parabola from 0 to e_max
(RMS sqrt(1/5) e_max = 0.45 m over a cycle); with W_i = I every member's centre is the fleet
mean, which jumps by 1/8 of every other member's ~1 m maneuver, so each member's error
random-walks in steps of ~0.12 m (7 per cycle) on top of its parabola, toward the uniform
ramp's sqrt(1/3) e_max = 0.58 m. Nor a fuel saving of switched over LF: with the minimum-time
controller each firing costs about 2 sqrt(a e_max) = 9 mm/s whatever the bias, so fuel goes as
the firing count, and switched / LF = 0.96, 1.04, 1.10, 1.04, 1.09, 0.86 (mean 1.01; before
the fix 1.01, 1.06, 1.09, 1.23, 1.12, 0.89) over the seeds: no systematic difference, so no
test pins the direction (the test bounds it at 15%).

Further hypotheses tried (12 h, seeds 3-8, switched W_i = I against LF; RMS over the whole run;
measured with patched copies of the loop kept out of the code, since none reproduces the claim):

* Random bias directions: switched 0.624 against LF 0.55 m.
* A minimum-fuel controller (the abstract: "minimum fuel maneuvers based on free-body
  dynamics"; edot_max = 0 read as the end point: at rest on the ellipse boundary). On leaving
  the ellipse a member burns (about impulsively, 1 mN) to the velocity -b T that the bias b of its
  error (a least-squares parabola fitted over the last coast) turns to rest on the far boundary:
  a dead-band bounce across the whole ellipse, mean thrust ~ |b| (fuel falls 3 to 37 times). A
  clean bounce has RMS sqrt(7/15) e_max = 0.68 m (a parabola spends its time near its apex, at the
  boundary), worse than the minimum-time cycle's 0.45 m. (a) Fit per coast, minimum time to the
  origin when the fit finds no outward drift: own RMS switched 0.592, 0.570, 0.652, 0.625, 0.614,
  0.603 against LF 0.594, 0.603, 0.593, 0.576, 0.593, 0.665 m (switched lower in 3 of 6); fuel
  26.1, 26.9, 28.2, 28.5, 28.1, 22.9 against 8.2, 19.2, 10.3, 13.4, 14.6, 3.1 mm/s. (b) The fit
  averaged over coasts, a reflection of the outward velocity when it finds no outward drift:
  switched 0.668, 0.655, 0.657, 0.653, 0.632, 0.681 against LF 0.620, 0.678, 0.634, 0.622, 0.714,
  0.666 m (switched lower in 2 of 6); fuel 6.1, 3.8, 4.5, 4.6, 3.3, 3.4 against 2.8, 1.7, 3.4,
  2.6, 2.8, 3.2 mm/s (LF lower in 6 of 6). Same mechanism: the LF reference is quiet, while each
  bounce of another member changes a W_i = I centre's velocity by 1/8 of its ~0.6 mm/s, which
  breaks the others' parabolas (more firings, more fuel, no lower RMS).
* Other readings of "RMS position error", on the minimum-time runs of the table. All pairs'
  shape error |(x_j - x_i) - (r_j - r_i)|: identically sqrt(2N/(N-1)) times the centroid reading
  (sum over pairs of |d_i - d_j|^2 = N sum_i |d_i - mean d|^2), so switched 0.78-0.83 against LF
  0.49-0.64 m. Navigation error of the relative positions a member uses (all remotes; LF: the
  leader, sensed at every epoch): switched 7.0-8.1 against LF 3.0-3.6 mm. Error of the local
  centre estimate: switched 3.5, 2.7, 3.3, 3.5, 2.9, 3.0 against LF 3.4, 2.8, 3.3, 3.1, 3.2,
  3.4 mm (lower in 3 of 6: no direction).
* A leader that holds its own inertial slot (the same controller against its full 20-25 uN
  bias; "traditional" leader-follower) instead of never maneuvering: switched wins the own
  reading by far (LF 1.31-1.40 m: the followers chase each leader maneuver) and the fuel (LF
  1170-1219 against 65-97 mm/s), but not the centroid one (LF 0.514, 0.508, 0.479, 0.507, 0.494,
  0.507 against 0.518, 0.526, 0.547, 0.497, 0.545, 0.542 m). Not adopted: the paper defines its
  leader-follower by Q_1 -> infinity (Section III.A, the leader never maneuvers) and lets "the
  formation ... drift in the inertial frame" (Section III); nothing in Section III.C says the
  2D study's leader keeps station.

So the claim stays a strict xfail: no reading or controller the text supports makes switched
beat LF in RMS position error robustly over the seeds in this model.
"""
from __future__ import annotations

import numpy as np
import pytest

from visors_logic.fleet.sim import FleetConfig, run

HOURS = 12.0
SEEDS = (3, 4)


def _run(seed=3, hours=HOURS, **kw):
    cfg = FleetConfig(n=8, dim=2, duration_s=hours * 3600, tick_s=4.0, seed=seed, schedule="round_robin", **kw)
    return run(cfg)


@pytest.fixture(scope="module")
def runs():
    out = {}
    for seed in SEEDS:
        out["switched", seed] = _run(seed, architecture="switched", weighting="identity")
        out["lf", seed] = _run(seed, architecture="leader_follower", weighting="identity")
    out["weighted", 3] = _run(3, architecture="switched", weighting="information")
    return out


@pytest.mark.slow
def test_single_sensor_switching_and_leader_follower_keep_the_formation(runs):
    for arch in ("switched", "lf"):
        for seed in SEEDS:
            res = runs[arch, seed]
            assert res.formation_err.max() < 1.3, (arch, seed)  # 1 m ellipse + estimation and maneuver time
            assert res.local_err.max() < 1.3, (arch, seed)
            assert res.firings.sum() > 0
        # the leader never maneuvers and its own error is zero by definition
    for seed in SEEDS:
        assert runs["lf", seed].firings[0] == 0 and runs["lf", seed].local_err[:, 0].max() == 0.0
        # W_i = I: a member's own error is its error from the fleet mean
        sw = runs["switched", seed]
        assert np.allclose(sw.local_err, sw.formation_err, atol=1e-9)
        # unweighted local centres agree to centimetres (the precondition of the monitor)
        assert sw.centre_spread.max() < 0.2


@pytest.mark.slow
def test_fuel_weighted_costs_more_and_switched_matches_leader_follower(runs):
    # [AFF] Fig. 7: "... with decreased fuel usage for the unweighted case and increased fuel
    # usage for the weighted case". The weighted part holds (its loop diverges: see the
    # module docstring); switched against LF is within 15% (fuel ~ firing count here).
    wt = runs["weighted", 3].fuel_m_s.mean()
    for seed in SEEDS:
        su, lf = runs["switched", seed].fuel_m_s.mean(), runs["lf", seed].fuel_m_s.mean()
        assert abs(su - lf) < 0.15 * max(su, lf), seed
    assert wt > runs["switched", 3].fuel_m_s.mean() and wt > runs["lf", 3].fuel_m_s.mean()


@pytest.mark.slow
def test_literal_information_weighting_lets_the_local_centres_drift_apart(runs):
    # Finding (visors_logic/fleet/centre.py): with W_i = Y_i the local centres drift apart.
    assert runs["weighted", 3].centre_spread.max() > 5 * runs["switched", 3].centre_spread.max()


@pytest.mark.slow
def test_noiseless_sensors_give_one_local_centre_the_centralised_one():
    # [AFF] Section III.A: "for noiseless sensors, each local virtual center calculation reduces
    # to an identical state that is equivalent to the centralized solution" - here in the Fig. 7
    # closed loop (single switched sensor, biases, 1 uN noise), after the first schedule
    # cycles (the filters start 5 cm off). With the 2 cm / 1 arcsec sensor they differ by cm.
    quiet = _run(3, hours=1.0, architecture="switched", weighting="identity", noiseless=True)
    noisy = _run(3, hours=1.0, architecture="switched", weighting="identity")
    after = quiet.t >= 120.0
    assert quiet.centre_spread[after].max() < 1e-4
    assert quiet.centre_err[after].max() < 1e-4
    assert noisy.centre_spread[after].max() > 100 * quiet.centre_spread[after].max()
    assert quiet.firings.sum() > 0  # the loop is closed: members maneuver meanwhile


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="[AFF] Fig. 7: switched beats LF in RMS position error - not reproduced: "
                                       "the W_i = I centre jumps by 1/N of every maneuver, the LF leader never "
                                       "maneuvers (own error 0.50-0.55 vs 0.44-0.46 m, seeds 3-8; see the docstring)")
def test_fig7_switched_beats_leader_follower_in_rms_error(runs):
    # the reading most favourable to switched: each member's error from the centre it holds
    su = np.mean([runs["switched", s].rms_local_error() for s in SEEDS])
    lf = np.mean([runs["lf", s].rms_local_error() for s in SEEDS])
    assert su < lf
