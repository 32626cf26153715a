"""The extended information filter (seed 002, Eqs. 8-12) against an independent EKF."""
from __future__ import annotations

import numpy as np
import pytest

from visors_logic.fleet import aff, relative
from visors_logic.fleet.filter import FilterBank, InformationFilter


def _ekf_step(x, p, a, q, r, dim, slot, z, ctrl, linearisation=False):
    """A textbook covariance-form EKF step (predict, then update), written independently. With
    ``linearisation``: the azimuth's second-order term l = 1/2 (P_xx + P_yy) / rho^2 of the
    prediction is added to the azimuth variance where l exceeds a tenth of the angle sigma."""
    x = a @ x + ctrl
    p = a @ p @ a.T + q
    s = 2 * dim
    if linearisation:
        i = slot * s
        lin = 0.5 * (p[i, i] + p[i + 1, i + 1]) / (x[i] ** 2 + x[i + 1] ** 2)
        if lin > 0.1 * np.sqrt(r[1, 1]):
            r = r + np.diag([0.0] + [lin ** 2] * (dim - 1))
    c = np.zeros((dim, len(x)))
    pos = x[slot * s:slot * s + dim]
    r_ = np.linalg.norm(pos)
    c[0, slot * s:slot * s + dim] = pos / r_
    c[1, slot * s], c[1, slot * s + 1] = -pos[1] / (pos[0] ** 2 + pos[1] ** 2), pos[0] / (pos[0] ** 2 + pos[1] ** 2)
    hx = np.array([r_, np.arctan2(pos[1], pos[0])])
    k = p @ c.T @ np.linalg.inv(c @ p @ c.T + r)
    x = x + k @ (z - hx)
    p = (np.eye(len(x)) - k @ c) @ p
    return x, p


@pytest.mark.parametrize("linearisation", [False, True], ids=["eqs_11_12", "angle_linearisation"])
def test_eif_equals_the_ekf_and_the_bank_equals_single_filters(linearisation):
    """False: Eqs. 8-12 exactly as printed. True: the filter as the fleet runs it, where the
    first updates from the 5 cm prior widen the angle noise (checked to happen)."""
    rng = np.random.default_rng(1)
    dim, n_remote = 2, 3
    a, _ = relative.stacked(n_remote, dim, 4.0)
    q = relative.process_cov(n_remote, dim, 4.0, 1.0, 4e-7)
    r = aff.noise_cov(dim)
    truth = np.concatenate([[40.0, 10.0, 0, 0], [-30.0, 60.0, 0, 0], [5.0, -80.0, 0, 0]])
    p0 = np.kron(np.eye(n_remote), np.diag([0.05**2] * dim + [1e-4**2] * dim))
    x0 = truth + rng.normal(size=len(truth)) * np.sqrt(np.diag(p0))
    eif = InformationFilter(a, q, r, dim, x0, p0, linearisation=linearisation)
    bank = FilterBank(a, q, r, dim, x0[None, :], p0, linearisation=linearisation)
    lin0 = 0.5 * (2 * 0.05**2) / (40.0**2 + 10.0**2)
    assert lin0 > 0.1 * np.sqrt(r[1, 1])  # the case is one where widening applies
    x_ekf, p_ekf = x0.copy(), p0.copy()
    for k in range(60):
        ctrl = np.zeros(len(truth))
        ctrl[2 + 4 * (k % 3)] = 1e-3 * 8.0 if k == 10 else 0.0
        truth = a @ truth + ctrl
        slot = k % n_remote
        z = aff.h(truth[slot * 4:slot * 4 + 2]) + rng.normal(size=2) * np.sqrt(np.diag(r))
        eif.predict(ctrl)
        eif.update(slot, z)
        bank.predict(ctrl[None, :])
        bank.update(np.array([slot]), z[None, :])
        x_ekf, p_ekf = _ekf_step(x_ekf, p_ekf, a, q, r, dim, slot, z, ctrl, linearisation)
    assert np.allclose(eif.x, x_ekf, atol=1e-9)
    assert np.allclose(np.linalg.inv(eif.Y), p_ekf, rtol=1e-6, atol=1e-14)
    assert np.allclose(bank.x[0], eif.x, atol=1e-9)
    assert np.allclose(bank.Y[0], eif.Y, rtol=1e-8)
    # the information form is the filter's state: y = Y x (Eq. 8)
    assert np.allclose(np.linalg.solve(eif.Y, eif.y), eif.x, atol=1e-6)


def test_relative_noise_covariance_is_the_difference_of_two_members_noises():
    # Monte Carlo of two independent white accelerations, differenced, against process_cov.
    rng = np.random.default_rng(2)
    dim, sig = 2, 1e-3
    q = relative.process_cov(2, dim, 4.0, 1.0, sig, correlated=True)
    a1, b1 = relative.block(dim, 1.0)
    draws = []
    for _ in range(4000):
        w = rng.normal(size=(4, 3, dim)) * sig  # 4 ticks, members i, j, k
        xs = np.zeros((2, 2 * dim))
        for t in range(4):
            for m, j in enumerate((1, 2)):
                xs[m] = a1 @ xs[m] + b1 @ (w[t, j] - w[t, 0])
        draws.append(xs.reshape(-1))
    emp = np.cov(np.array(draws).T)
    assert np.allclose(emp, q, atol=0.1 * np.abs(q).max())
