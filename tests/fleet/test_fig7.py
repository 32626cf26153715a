"""[AFF] Section III.C, Fig. 7: the 8-spacecraft 2D study, switched AFF against leader-follower.

Setup as the paper: free-body 2D dynamics, constant biases 20-25 uN, 1 uN white noise, 1 mN
thrusters, 0.25 Hz AFF, e_max = 1 m (mass, not in the paper: 50 kg; a pseudo-random sparse
aperture of radius 100 m). Runs of 12 h (tick 4 s), RMS formation error (against the true
centralised centre) / mean delta-v per spacecraft, seeds 3, 4, 5:

=====================  ==========================================================
switched unweighted    0.57, 0.56, 0.56 m / 83, 66, 97 mm/s  (ring, seed 3: 0.56 m / 77 mm/s)
leader-follower        0.35, 0.36, 0.39 m / 82, 62, 88 mm/s  (ring, seed 3: 0.35 m / 82 mm/s)
switched, W_i = Y_i    diverges (100 m+ after 4 h; km after 12 h on the ring)
switched, decoupled    8.1, 3.7 m / 53, 75 mm/s (seeds 3, 4)
=====================  ==========================================================

Reproduced: the switched architecture keeps the formation inside the 1 m ellipse with a single
sensor per spacecraft, with about the fuel of leader-follower (switched / LF = 1.01, 1.06, 1.09;
0.94 on a ring). Not reproduced: switched beating leader-follower in RMS position error (our
centroid-based error favours leader-follower: its followers' drifts relative to the leader
share the leader's bias, which the centroid removes), a robust fuel saving of switched over
leader-follower (with this min-time controller the fuel per firing is fixed and the firing rate
goes as the square root of the differential bias, nearly equal in the two), and the weighted
case's fuel ordering (more than LF for seed 4, less for seed 3). The tests pin what holds and
record the paper's RMS claim as a strict expected failure.
"""
from __future__ import annotations

import pytest

from visors_logic.fleet.sim import FleetConfig, run

HOURS = 3.0


def _run(**kw):
    cfg = FleetConfig(n=8, dim=2, duration_s=HOURS * 3600, tick_s=4.0, seed=3, schedule="round_robin", **kw)
    return run(cfg)


@pytest.fixture(scope="module")
def runs():
    return {
        "switched_unweighted": _run(architecture="switched", weighting="identity"),
        "leader_follower": _run(architecture="leader_follower", weighting="identity"),
        "switched_weighted": _run(architecture="switched", weighting="information"),
    }


@pytest.mark.slow
def test_single_sensor_switching_and_leader_follower_keep_the_formation(runs):
    for name in ("switched_unweighted", "leader_follower"):
        res = runs[name]
        assert res.formation_err.max() < 1.3, name  # 1 m ellipse plus estimation and maneuver time
        assert res.firings.sum() > 0
    # unweighted local centres agree to centimetres (the precondition of the monitor)
    assert runs["switched_unweighted"].centre_spread.max() < 0.2
    # fuel within 15% of each other (12 h runs: 83 vs 82 mm/s; ring: 77 vs 82)
    su, lf = runs["switched_unweighted"].fuel_m_s.mean(), runs["leader_follower"].fuel_m_s.mean()
    assert abs(su - lf) < 0.15 * max(su, lf)


@pytest.mark.slow
def test_literal_information_weighting_lets_the_local_centres_drift_apart(runs):
    # Finding (visors_logic/fleet/centre.py): with W_i = Y_i the local centres drift apart.
    assert runs["switched_weighted"].centre_spread.max() > 5 * runs["switched_unweighted"].centre_spread.max()


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="[AFF] Fig. 7: switched beats LF in RMS position error - not reproduced "
                                       "with the centroid-based error (see the module docstring)")
def test_fig7_switched_beats_leader_follower_in_rms_error(runs):
    assert runs["switched_unweighted"].rms_formation_error() < runs["leader_follower"].rms_formation_error()
