"""Periodic AFF sensor scheduling {T, N} (seed 002, Eqs. 21-24) and the Fig. 6 claims."""
from __future__ import annotations

import numpy as np
import pytest

from visors_logic.fleet import aff, relative, schedule

# Fig. 6 of [AFF]: a five-spacecraft system, spacecraft 5 measuring spacecraft 1-4, T/N = 8.
# The paper does not give the geometry; four remotes at distinct ranges (32, 72, 122, 219 m).
REL = np.array([[30.0, 10.0], [-60.0, 40.0], [20.0, -120.0], [-150.0, -160.0]])


def _problem(weighting="information"):
    dim, n_remote, dt = 2, 4, 4.0  # 0.25 Hz AFF
    a, _ = relative.stacked(n_remote, dim, dt)
    q = relative.process_cov(n_remote, dim, dt, 1.0, 1e-6 / 50.0)  # 1 uN on 50 kg
    return schedule.Problem.from_geometry(REL, a, q, aff.noise_cov(dim), weighting, 1.0)


def test_hewer_steady_state_equals_the_plain_riccati_recursion():
    prob = _problem()
    seq = [0, 1, 0, 2, 0, 3, 1, 2]
    fast, _ = schedule.steady_state(prob, seq)
    p = np.eye(prob.a.shape[0]) * 1e2  # brute force: iterate Eq. 22 period after period
    for _ in range(1200):
        covs = []
        for j in seq:
            p = prob.a @ p @ prob.a.T + prob.q
            c = prob.c[j]
            p = np.linalg.inv(np.linalg.inv(p) + c.T @ np.linalg.inv(prob.r) @ c)
            covs.append(p)
    assert schedule.utility(prob, fast) == pytest.approx(schedule.utility(prob, covs), rel=1e-6)


def test_neighbours_respect_the_minimum_dwell():
    seq = schedule.repeat_each([0, 1, 2, 0], 3)
    for cand in schedule.neighbours(seq, 3, 4):
        assert schedule.valid(cand, 3) and len(cand) == len(seq)


@pytest.fixture(scope="module")
def fig6():
    prob = _problem()
    base = schedule.optimise(prob, 8, 1, restarts=1, seed=0)
    dwell2 = schedule.optimise(prob, 16, 2, restarts=1, seed=1)
    return prob, base, dwell2


def test_fig6_closer_spacecraft_are_sensed_more_often(fig6):
    _, base, dwell2 = fig6
    ranges = np.linalg.norm(REL, axis=1)
    order = np.argsort(ranges)
    for res in (base, dwell2):
        share = schedule.shares(res.sequence, 4)[order]
        assert all(share[k] >= share[k + 1] for k in range(3)), (res.sequence, share)
        assert share[0] > share[-1]


def test_fig6_optimal_T_N_sequence_is_the_T_over_N_sequence_repeated(fig6):
    prob, base, dwell2 = fig6
    # the {16, 2} optimum spends the same share of time on each remote as the {8, 1} optimum
    assert np.allclose(schedule.shares(dwell2.sequence, 4), schedule.shares(base.sequence, 4), atol=1 / 8 + 1e-9)
    # and the {8, 1} optimum with each measurement repeated twice is (nearly) as good
    covs, _ = schedule.steady_state(prob, schedule.repeat_each(base.sequence, 2))
    assert schedule.utility(prob, covs) >= dwell2.utility * (1 - 1e-3)
    # the constraint costs little: the utility does not fall much with N (Fig. 6 right)
    assert dwell2.utility >= base.utility * 0.99


@pytest.mark.slow
def test_fig6_dwell_4():
    prob = _problem()
    base = schedule.optimise(prob, 8, 1, restarts=0)
    dwell4 = schedule.optimise(prob, 32, 4, restarts=0, seed=2)
    assert np.allclose(schedule.shares(dwell4.sequence, 4), schedule.shares(base.sequence, 4), atol=1 / 8 + 1e-9)
    ranges = np.linalg.norm(REL, axis=1)
    share = schedule.shares(dwell4.sequence, 4)[np.argsort(ranges)]
    assert share[0] >= share[-1]
