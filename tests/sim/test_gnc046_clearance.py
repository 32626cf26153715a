"""GNC-046's shortcut (safety.rn_margin_clear): a proof that the look-ahead margin stays above the
threshold on the whole grid, from the closed-form e/i ellipse minimum at a few nodes and bounds.

The shortcut may only answer "clear" when the full grid has nothing below the threshold, so
time_to_risk must give exactly what the grid search alone gives (checked against a copy of the
grid search on random states, many of them near the threshold), and the bounds it rests on must
hold on dense samples of the model (roe.py's STM, independent of the bounds' derivation)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visors_logic.sim import gnc as G
from visors_logic.sim.roe import ChiefOrbit, RelativeOrbitModel
from visors_logic.sim.safety import CLEAR_TOL_M, rn_margin, rn_margin_clear, secular_bounds

from .scenarios import A_600_M, INC_SSO_RAD

RN5 = [0, 2, 3, 4, 5]
RATE = -1.2e-12  # differential-drag rate of da [1/s]: B 0.0088 vs 0.0099 m^2/kg at 600 km (0.7 m/day)


def _model(j2: bool = True, rate: float = RATE, e: float = 1e-3, argp: float = 1.2, u0: float = 0.7,
           inc: float = INC_SSO_RAD) -> RelativeOrbitModel:
    chief = ChiefOrbit(A_600_M, e * math.cos(argp), e * math.sin(argp), inc, 0.3, u0)
    return RelativeOrbitModel(chief, j2=j2, da_rate_per_s=rate)


def _state(sep_e, sep_i, ang_e, ang_i, da_m, dl_m):
    return np.array([da_m, dl_m, sep_e * math.cos(ang_e), sep_e * math.sin(ang_e),
                     sep_i * math.cos(ang_i), sep_i * math.sin(ang_i)]) / A_600_M


def _cov(sig_m, corr_seed):
    rng = np.random.default_rng(corr_seed)
    a = rng.standard_normal((6, 6))
    return (sig_m / A_600_M) ** 2 * (a @ a.T / 6.0 + 0.1 * np.eye(6))


states = st.tuples(st.floats(0.0, 250.0), st.floats(0.0, 250.0), st.floats(0.0, 2 * math.pi),
                   st.floats(0.0, 2 * math.pi), st.floats(-3.0, 3.0), st.floats(-200.0, 200.0))


@settings(max_examples=150, deadline=None)
@given(state=states, sig=st.floats(0.001, 3.0), seed=st.integers(0, 1000), q=st.sampled_from([0.0, 3e-6, 1e-4]),
       growth=st.sampled_from([0.0, 1e-4, 1e-3]), j2=st.booleans(), u0=st.floats(0.0, 2 * math.pi))
def test_time_to_risk_is_the_grid_search_answer(state, sig, seed, q, growth, j2, u0):
    model = _model(j2=j2, u0=u0)
    roe, cov = _state(*state), _cov(sig, seed)
    c = G.RiskConfig()
    expect = G.grid_time_to_risk(model, roe, cov, growth, c, q)
    assert G.time_to_risk(model, roe, cov, growth, c, q) == expect
    if rn_margin_clear(model, roe, cov, np.arange(0.0, c.horizon_s + c.grid_s, c.grid_s), c.threshold_m,
                       c.n_sigma, q, growth):
        assert expect is None


@settings(max_examples=150, deadline=None)
@given(state=states, sig=st.floats(0.001, 3.0), seed=st.integers(0, 1000), q=st.sampled_from([0.0, 3e-6]),
       chunk=st.sampled_from([600.0, 3600.0, 21600.0, 86400.0]))
def test_the_highest_threshold_shown_clear_is_below_the_grid_minimum(state, sig, seed, q, chunk):
    # "clear" is monotonic in the threshold: bisect for the highest threshold it still shows clear
    # and compare with the true minimum margin on the grid
    model = _model()
    roe, cov = _state(*state), _cov(sig, seed)
    tau = np.arange(0.0, 86400.0 + 30.0, 30.0)
    sep, sigma = rn_margin(model, roe, cov, tau)
    worst = float(np.min(sep - 3.0 * np.sqrt(sigma * sigma + q * tau)))
    lo, hi = worst - 2000.0, worst + 10.0
    assert not rn_margin_clear(model, roe, cov, tau, hi, 3.0, q, 0.0, chunk)
    if not rn_margin_clear(model, roe, cov, tau, lo, 3.0, q, 0.0, chunk):
        return
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if rn_margin_clear(model, roe, cov, tau, mid, 3.0, q, 0.0, chunk) else (lo, mid)
    assert lo + CLEAR_TOL_M <= worst


def test_the_shortcut_settles_the_nominal_orbits_and_not_a_real_risk():
    model = _model()
    science, standby = G.science_roe(A_600_M), G.standby_roe(A_600_M)
    nav = np.diag((np.array([0.1, 2, 1, 1, 1, 1]) * 0.05 / A_600_M) ** 2)
    tau = np.arange(0.0, 86400.0 + 30.0, 30.0)
    for roe in (science, standby):
        assert rn_margin_clear(model, roe, nav, tau, 5.0, 3.0, 3e-6)
    # 20 m - 3 (0.05 + 1e-3 t) reaches 5 m near t = 5000 s (test_sim_loop): not clear
    assert not rn_margin_clear(model, science, nav, tau, 5.0, 3.0, 0.0, 1e-3)
    # perpendicular e/i vectors pass through the origin every half orbit
    assert not rn_margin_clear(model, _state(20.0, 20.0, 0.0, math.pi / 2, 0.0, 0.0), nav, tau, 5.0)


@pytest.mark.parametrize("j2", [True, False])
@pytest.mark.parametrize("decay", [0.0, -3e-5])
def test_rn_track_is_rn_rows_times_the_state(j2, decay):
    base = _model(j2=j2)
    model = RelativeOrbitModel(base.chief, j2=j2, da_rate_per_s=RATE, chief_a_rate_m_s=decay)
    tau = np.linspace(0.0, 86400.0, 577)
    for roe in (G.science_roe(A_600_M), _state(150.0, 40.0, 0.3, 2.0, 2.5, -60.0)):
        r, n, drag = model.rn_rows(tau)
        want_r, want_n = r @ roe + drag[0], n @ roe + drag[1]
        got_r, got_n = model.rn_track(roe, tau)
        scale = A_600_M * float(np.linalg.norm(roe))
        assert np.max(np.abs(got_r - want_r)) < 1e-12 * scale + 1e-12
        assert np.max(np.abs(got_n - want_n)) < 1e-12 * scale + 1e-12


@pytest.mark.parametrize("j2", [True, False])
def test_rn_elements_are_the_propagated_state(j2):
    model = _model(j2=j2)
    tau = np.linspace(0.0, 86400.0, 97)
    for roe in (G.science_roe(A_600_M), _state(150.0, 40.0, 0.3, 2.0, 2.5, -60.0)):
        want = model.propagate(roe, tau)[:, RN5]
        got = np.stack(model.rn_elements(roe, tau), axis=1)
        one = np.array([model.rn_elements1(roe, t) for t in tau])
        scale = float(np.linalg.norm(roe))
        assert np.max(np.abs(got - want)) < 1e-13 * scale
        assert np.max(np.abs(one - want)) < 1e-13 * scale


@settings(max_examples=60, deadline=None)
@given(state=states, e=st.floats(0.0, 0.02), argp=st.floats(0.0, 2 * math.pi), inc=st.floats(0.1, 3.0),
       rate=st.sampled_from([0.0, RATE, 50 * RATE]), j2=st.booleans())
def test_secular_bounds_hold_on_dense_samples(state, e, argp, inc, rate, j2):
    model = _model(j2=j2, rate=rate, e=e, argp=argp, inc=inc)
    roe = _state(*state)
    horizon = 86400.0
    x_max, v_max, eps = secular_bounds(model, roe, horizon)
    tau = np.linspace(0.0, horizon, 2001)
    x = model.propagate(roe, tau)[:, RN5]
    assert np.max(np.linalg.norm(x, axis=1)) <= x_max * (1 + 1e-12) + 1e-300
    phi = model.stm(tau)[:, RN5][:, :, RN5]
    assert np.max(np.linalg.norm(phi, ord=2, axis=(1, 2))) <= (1.0 + eps) * (1 + 1e-12)
    h = 1e-3 * (tau[1] - tau[0])  # the derivative by central differences, well inside the bound's slack
    mid = 0.5 * (tau[1:] + tau[:-1])
    dx = (model.propagate(roe, mid + h)[:, RN5] - model.propagate(roe, mid - h)[:, RN5]) / (2 * h)
    assert np.max(np.linalg.norm(dx, axis=1)) <= v_max * (1 + 1e-6) + 1e-20


def test_a_crossing_between_two_nodes_is_not_cleared():
    # 600 m e/i vectors turning (J2: perigee rotation of de, nodal drift of di) through
    # perpendicular half a day later: the ellipse passes through the origin between the nodes of
    # a one-day chunk whose ends are > 10 m clear. Only the drift bound between the nodes (V) keeps
    # the shortcut from calling this clear.
    model = _model()
    ang_i = 0.4

    def s_min_at_noon(ang_e):  # the closed-form ellipse minimum [m] half a day later
        e = model.rn_elements1(_state(600.0, 600.0, ang_e, ang_i, 0.0, 0.0), 43200.0)
        return A_600_M * float(G.closed_form_min_rn(np.array([e[0], 0.0, *e[1:]]), 1.0))

    offsets = ang_i - math.pi / 2 + np.linspace(-0.1, 0.1, 4001)
    ang_e = float(offsets[np.argmin([s_min_at_noon(x) for x in offsets])])
    roe = _state(600.0, 600.0, ang_e, ang_i, 0.0, 0.0)
    nav = np.diag((np.array([0.1, 2, 1, 1, 1, 1]) * 0.01 / A_600_M) ** 2)
    tau = np.arange(0.0, 86400.0 + 30.0, 30.0)
    sep, sigma = rn_margin(model, roe, nav, tau)
    worst = float(np.min(sep - 3 * sigma))  # (the 30 s grid misses the exact crossing by metres)
    ends = [model.rn_elements1(roe, t) for t in (0.0, 86400.0)]
    clear_ends = min(A_600_M * float(G.closed_form_min_rn(np.array([e[0], 0.0, *e[1:]]), 1.0)) for e in ends)
    assert clear_ends > worst + 4.0
    # a threshold the grid crosses (so "clear" would be false) but both nodes clear by metres
    for chunk in (86400.0, 21600.0):
        assert not rn_margin_clear(model, roe, nav, tau, worst + 0.5, chunk_s=chunk)


@settings(max_examples=150, deadline=None)
@given(state=states, sig=st.floats(0.001, 3.0), seed=st.integers(0, 1000), q=st.sampled_from([0.0, 3e-6, 1e-4]),
       growth=st.sampled_from([0.0, 1e-4, -1e-4]), j2=st.booleans(), rate=st.sampled_from([0.0, RATE]),
       threshold=st.floats(0.0, 150.0))
def test_the_compiled_clearance_is_the_python_one(state, sig, seed, q, growth, j2, rate, threshold):
    # safety.rn_margin_clear_core compiled (kalman_jit.clearance: the same source, its callees
    # bound to their compiled twins) and run as Python give the same verdict
    pytest.importorskip("numba")
    import os

    from visors_logic.sim import kalman_jit, safety
    if os.environ.get("VISORS_LOGIC_NO_JIT", "") not in ("", "0"):
        pytest.skip("VISORS_LOGIC_NO_JIT is set")
    compiled = kalman_jit.clearance()
    assert compiled is not None
    model = _model(j2=j2, rate=rate)
    roe, cov = _state(*state), _cov(sig, seed)
    x = roe.tolist()
    lam = max(float(cov.trace()) - float(cov[1, 1]), 0.0)
    args = (x[0], x[2], x[3], x[4], x[5], lam, A_600_M, 86400.0, threshold, 3.0, q, growth, 21600.0, rate,
            *model._entry_args)
    assert compiled(*args) == safety.rn_margin_clear_core(*args)
    # and its compiled callees are the Python ones, figure for figure
    from visors_logic.sim import _kalman_kernel as K
    from visors_logic.sim.roe import rn_elements1_entries
    bounds = (x[0], x[2], x[3], x[4], x[5], 86400.0, rate, *model._entry_args)
    assert np.allclose(K._secular_bounds(*bounds), safety.secular_bounds_entries(*bounds), rtol=1e-14, atol=0)
    for tk in (0.0, 21600.0, 86400.0):
        node = (tk, x[0], x[2], x[3], x[4], x[5], rate, *model._entry_args)
        assert np.allclose(K._rn_elements1(*node), rn_elements1_entries(*node), rtol=1e-14, atol=1e-300)
