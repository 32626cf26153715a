"""Relative navigation filter (Kalman filter on mean ROE) on the truth plant."""
from __future__ import annotations

import numpy as np
import pytest

from visors_logic.sim import gnc as G
from visors_logic.sim.plant import TruthPlant, chief_from_config

CHIEF = chief_from_config(600e3, None)
A = CHIEF.a_m


def test_filter_tracks_the_truth_plant_and_grows_without_measurements():
    # Truth: ECI J2 + drag; measurements: mean ROE of the truth states (osculating -> mean,
    # meanosc.py) plus differential-GNSS noise. The filter's model is the GNC's mean STM.
    plant = TruthPlant(CHIEF, G.science_roe(A), (0.0088, 0.0099))
    nav = G.Navigation(G.NavConfig(), A, np.random.default_rng(4), plant.mean_roe(0.0), plant.model_at(0.0))
    errors, sigmas = [], []
    for t in np.arange(0.0, 4 * 3600.0 + 1, 60.0):
        nav.update(float(t), plant.mean_roe(float(t)), plant.model_at(float(t)))
        if t >= 3600.0:
            err = (nav.estimate(float(t)) - plant.mean_roe(float(t)))[[0, 2, 3, 4, 5]] * A
            errors.append(err)
            sigmas.append(np.sqrt(np.diag(nav.P))[[0, 2, 3, 4, 5]] * A)
    errors, sigmas = np.array(errors), np.array(sigmas)
    # converged: cm-level, and consistent (normalised errors mostly within 3 sigma)
    assert nav.sigma < 0.15
    assert np.mean(np.abs(errors) <= 3 * sigmas) > 0.95
    assert np.sqrt(np.mean(errors ** 2)) < 0.1
    # two hours without measurements (ISL lost): the covariance grows, the error stays inside it
    t_end = 4 * 3600.0 + 2 * 3600.0
    before = nav.sigma
    x = nav.estimate(t_end)
    assert nav.sigma > 1.5 * before
    err = (x - plant.mean_roe(t_end))[[0, 2, 3, 4, 5]] * A
    assert np.all(np.abs(err) <= 3 * np.sqrt(np.diag(nav.P))[[0, 2, 3, 4, 5]] * A + 0.05)


def _pair(plant, seeds=(4, 5)):
    return [G.Navigation(G.NavConfig(), A, np.random.default_rng(s), plant.mean_roe(0.0), plant.model_at(0.0))
            for s in seeds]


@pytest.fixture(params=["compiled", "numpy"])
def kalman_path(request, monkeypatch):
    """Each filter test runs on both forms of the update: the compiled one (kalman_jit.py; the
    numpy one again when numba is not installed) and the numpy one."""
    if request.param == "numpy":
        monkeypatch.setattr(G, "_JIT", False)
    return request.param


def test_filters_updated_together_equal_filters_updated_one_by_one(kalman_path):
    # gnc.measure stacks the members' filters into one numpy call per step; each matrix must see
    # the operations of Navigation.update in the same order: the same bits, through shared and
    # separate time updates (one filter predicted in between), a burn and a one-filter slot
    from visors_logic.sim.plant import RoePlant
    plant = RoePlant(CHIEF, G.science_roe(A), (0.0088, 0.0099))
    together, alone = _pair(plant), _pair(plant)
    for t in np.arange(60.0, 3 * 3600.0 + 1, 60.0):
        t = float(t)
        if t % 1800.0 == 600.0:  # a GNC query of the first filter only: the epochs part
            together[0].estimate(t - 25.0)
            alone[0].estimate(t - 25.0)
        if t == 4800.0:
            for navs in (together, alone):
                for n in navs:
                    n.impulse(t - 7.0, np.array([0.0, 1e-3, 2e-4]), 1.0, np.array([1e-4, 1e-4, 1e-4]))
        due = together if t % 600.0 else together[1:]  # some slots: the second filter alone
        G.measure(due, t, plant.mean_roe(t), plant.model_at(t))
        for n in (alone if t % 600.0 else alone[1:]):
            n.update(t, plant.mean_roe(t), plant.model_at(t))
        for a, b in zip(together, alone):
            assert np.array_equal(a.x, b.x) and np.array_equal(a.P, b.P)
            assert a.t == b.t and a.t_meas == b.t_meas and a.updates == b.updates
    assert together[0].sigma == alone[0].sigma and together[0].sigmas([together[0].P]) == [alone[0].sigma]


def test_the_sigma_bound_decides_as_the_eigenvalue_does():
    from visors_logic.sim.plant import RoePlant
    plant = RoePlant(CHIEF, G.science_roe(A), (0.0088, 0.0099))
    nav = _pair(plant)[0]
    for t in np.arange(60.0, 7200.0, 60.0):
        nav.update(float(t), plant.mean_roe(float(t)), plant.model_at(float(t)))
        for f in (0.5, 0.9, 0.99, 1.0, 1.01, 1.1, 2.0):
            limit = f * G.Navigation.sigma.fget(nav)  # the eigenvalue, computed aside
            fresh = G.Navigation(G.NavConfig(), A, np.random.default_rng(0))
            fresh.P = nav.P.copy()  # (no cached sigma)
            assert fresh.sigma_exceeds(limit) == (fresh.sigma > limit)


def test_the_filter_update_is_the_textbook_kalman_filter(kalman_path):
    # An independent Kalman filter written from the textbook: the time update with the model's
    # batched STM and drag response (roe.stm / drag_response, not the scalar stm1 path), the
    # measurement noise mapped by the numerical inverse of the ROE -> RTN map, the gain by a
    # linear solve and the covariance by the Joseph form. The filter's short form (P <- K R,
    # gufunc inverse, noise map folded into one matrix) must give the same x and P to rounding,
    # through measurement gaps (longer time updates) and a known manoeuvre.
    from visors_logic.sim.plant import RoePlant
    from visors_logic.sim.roe import gve_matrix, roe_to_rtn_matrix
    plant = RoePlant(CHIEF, G.science_roe(A), (0.0088, 0.0099))
    cfg = G.NavConfig(meas_sigma_m=0.07)
    nav = G.Navigation(cfg, A, np.random.default_rng(9), plant.mean_roe(0.0), plant.model_at(0.0))
    draws = np.random.default_rng(9)
    draws.standard_normal(6)  # the filter's initial-state draw
    x, p, model, t_ref = nav.x.copy(), nav.P.copy(), plant.model_at(0.0), 0.0
    q = nav.Q
    r_rtn = np.diag([cfg.meas_sigma_m ** 2] * 3 + [cfg.meas_sigma_m_s ** 2] * 3)
    times = [float(t) for t in np.arange(60.0, 4 * 3600.0 + 1, 60.0) if not 5000.0 < t < 7000.0]
    worst_x = worst_p = 0.0
    for t in times:
        if t == 3000.0:  # a known burn at 2990 s: the filter's impulse, and the textbook's
            burn = np.array([2e-4, -1e-3, 5e-4])
            sd = np.array([3e-5, 4e-5, 5e-5])
            nav.impulse(2990.0, burn, 1.0, sd)
            dt = 2990.0 - t_ref
            phi = model.stm(dt)[0]
            x = phi @ x + model.da_rate_per_s * model.drag_response(dt)[0]
            p = phi @ p @ phi.T + q * dt
            model, t_ref = model.at(dt), 2990.0
            g = gve_matrix(model.chief.a_m, model.chief.u_rad)
            x, p = x + g @ burn, p + g @ np.diag(sd ** 2) @ g.T
        truth, now = plant.mean_roe(t), plant.model_at(t)
        nav.update(t, truth, now)
        # textbook: predict, then z = x_true + M v with v ~ N(0, R_rtn), H = I
        dt = t - t_ref
        phi = model.stm(dt)[0]
        x = phi @ x + model.da_rate_per_s * model.drag_response(dt)[0]
        p = phi @ p @ phi.T + q * dt
        p_pred = p
        m = np.linalg.inv(roe_to_rtn_matrix(now.chief.a_m, now.chief.u_rad))
        z = truth + m @ (np.sqrt(np.diag(r_rtn)) * draws.standard_normal(6))
        r = m @ r_rtn @ m.T
        k = np.linalg.solve((p + r).T, p.T).T  # P H^T (H P H^T + R)^-1
        x = x + k @ (z - x)
        ik = np.eye(6) - k
        p = ik @ p @ ik.T + k @ r @ k.T
        model, t_ref = now, t
        worst_x = max(worst_x, float(np.max(np.abs(nav.x - x)) * A))
        worst_p = max(worst_p, float(np.max(np.abs(nav.P - p)) / np.max(np.abs(p))))
    assert nav.updates == len(times)
    assert worst_x < 1e-9  # metres
    assert worst_p < 1e-9
    # and the updates did something: the last one shrank the predicted covariance
    assert np.trace(nav.P) < 0.97 * np.trace(p_pred)


def test_the_compiled_update_is_the_numpy_update(monkeypatch):
    # kalman_jit's kernel and gnc's numpy form on the same filters, measurements and draws:
    # the same figures to rounding, over measurement gaps and a known burn
    pytest.importorskip("numba")
    import os

    from visors_logic.sim import kalman_jit
    from visors_logic.sim.plant import RoePlant
    if os.environ.get("VISORS_LOGIC_NO_JIT", "") not in ("", "0"):
        pytest.skip("VISORS_LOGIC_NO_JIT is set")
    assert kalman_jit.kernel() is not None
    plant = RoePlant(CHIEF, G.science_roe(A), (0.0088, 0.0099))
    compiled, plain = _pair(plant), _pair(plant)
    for t in np.arange(60.0, 4 * 3600.0 + 1, 60.0):
        t = float(t)
        if 6000.0 < t < 7500.0:
            if t % 600.0 == 0.0:  # the time update alone (Navigation.predict), in the gap
                for n in compiled:
                    n.estimate(t)
                with monkeypatch.context() as m:
                    m.setattr(G, "_JIT", False)
                    for n in plain:
                        n.estimate(t)
            continue
        if t == 4800.0:
            for n in compiled:
                n.impulse(t - 7.0, np.array([0.0, 1e-3, 2e-4]), 1.0, np.array([1e-4, 1e-4, 1e-4]))
            with monkeypatch.context() as m:
                m.setattr(G, "_JIT", False)
                for n in plain:
                    n.impulse(t - 7.0, np.array([0.0, 1e-3, 2e-4]), 1.0, np.array([1e-4, 1e-4, 1e-4]))
        G.measure(compiled, t, plant.mean_roe(t), plant.model_at(t))
        with monkeypatch.context() as m:
            m.setattr(G, "_JIT", False)
            G.measure(plain, t, plant.mean_roe(t), plant.model_at(t))
        for a, b in zip(compiled, plain):
            assert np.allclose(a.x, b.x, rtol=0, atol=1e-12 * np.max(np.abs(b.x)))
            assert np.allclose(a.P, b.P, rtol=0, atol=1e-10 * np.max(np.abs(b.P)))
            assert abs(a._bound - b._bound) <= 1e-9 * b._bound
            assert a.t == b.t and a.t_meas == b.t_meas and a.updates == b.updates
            assert a.rng.bit_generator.state == b.rng.bit_generator.state  # the same draws
