"""The virtual centre (seed 002, Eqs. 13-20) against a brute-force solve of Eq. 13."""
from __future__ import annotations

import math

import numpy as np
import pytest

from visors_logic.fleet.centre import central_centre, local_centre, local_centres


def _random_spd(rng, n):
    m = rng.normal(size=(n, n))
    return m @ m.T + n * np.eye(n)


def _brute_force(x_stack, w_remote, w_local, r_local, r_remote):
    """argmin of e^T W e (Eq. 13) with e from Eq. 15, by stacking sqrt(W) e = 0 as least squares."""
    s = len(r_local)
    n_remote = len(r_remote)
    big = np.zeros(((n_remote + 1) * s, (n_remote + 1) * s))
    big[:s, :s] = w_local
    big[s:, s:] = w_remote
    lmat = np.linalg.cholesky(big)  # W = L L^T; minimise |L^T (M xc - b)|^2
    m = np.vstack([np.eye(s)] * (n_remote + 1))
    b = np.concatenate([-r_local, (x_stack.reshape(n_remote, s) - r_remote).reshape(-1)])
    xc, *_ = np.linalg.lstsq(lmat.T @ m, lmat.T @ b, rcond=None)
    return xc


@pytest.mark.parametrize("q", [0.3, 1.0, 4.0])
def test_information_weighted_centre_minimises_eq13(q):
    rng = np.random.default_rng(int(q * 10))
    n_remote, s = 4, 4
    y = _random_spd(rng, n_remote * s)
    x = rng.normal(size=n_remote * s) * 10
    r_local = rng.normal(size=s)
    r_remote = rng.normal(size=(n_remote, s)) * 10
    xc, yc = local_centre(x, y, r_local, r_remote, "information", q)
    big_s = y.reshape(n_remote, s, n_remote, s).sum(axis=(0, 2))
    q_i = q / n_remote * big_s  # Eq. 19
    assert np.allclose(xc, _brute_force(x, y, q_i, r_local, r_remote), atol=1e-8)
    # Eq. 20: Y_ci = (1 + q/(N-1))^2 sum_jk [Y]_jk
    assert np.allclose(yc, (1 + q / n_remote) ** 2 * big_s, rtol=1e-9)
    # batched version
    xb = local_centres(x[None], y[None], r_local[None], r_remote[None], "information", np.array([q]))
    assert np.allclose(xb[0], xc)


def test_identity_weights_give_the_mean_and_a_leader_never_moves():
    rng = np.random.default_rng(5)
    n_remote, s = 3, 4
    x = rng.normal(size=n_remote * s)
    r_local, r_remote = rng.normal(size=s), rng.normal(size=(n_remote, s))
    xc, _ = local_centre(x, None, r_local, r_remote, "identity", 1.0)
    devs = np.vstack([-r_local, x.reshape(n_remote, s) - r_remote])
    assert np.allclose(xc, devs.mean(axis=0))
    lead, _ = local_centre(x, None, r_local, r_remote, "identity", math.inf)
    assert np.allclose(lead + r_local, 0.0)  # e_ii = 0: the leader's error is always zero


def test_noiseless_local_centres_are_identical_and_centralised():
    # [AFF] Section III.A: "for noiseless sensors, each local virtual center calculation reduces
    # to an identical state that is equivalent to the centralized solution" (Ref. 13).
    rng = np.random.default_rng(9)
    n, s = 6, 6
    refs = rng.normal(size=(n, s)) * 50
    states = refs + rng.normal(size=(n, s)) * 0.7 + np.array([1e3, -2e3, 5e2, 0.1, 0.2, 0.0])
    central = central_centre(states, refs)
    for i in range(n):
        oth = [j for j in range(n) if j != i]
        x_stack = (states[oth] - states[i]).reshape(-1)  # exact relative states
        xc, _ = local_centre(x_stack, None, refs[i], refs[oth], "identity", 1.0)
        assert np.allclose(states[i] + xc, central, atol=1e-9)
