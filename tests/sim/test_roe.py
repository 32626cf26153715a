"""Fast ROE model checked against the truth model and against analytic secular rates."""

from __future__ import annotations

import math

import numpy as np
import pytest

from visors_logic.sim.constants import J2_EARTH, MU_EARTH_M3_S2, R_EARTH_M
from visors_logic.sim.elements import kepler_to_state, mean_motion, roe_from_states, state_to_nonsingular
from visors_logic.sim.roe import (
    ChiefOrbit,
    RelativeOrbitModel,
    decay_rate,
    differential_drag_rate,
    gve_matrix,
    mean_radius,
    mean_state_from_truth,
    nodal_period,
    roe_to_rtn,
    rtn_to_roe,
)
from visors_logic.sim.truth import ForceModel, Impulse, apply_impulse_rtn, eci_to_rtn, propagate

from .scenarios import A_600_M, B_CHIEF, B_DEPUTY, INC_SSO_RAD, chief_state, ei_roe, formation, standby_roe

DAY_S = 86400.0
BALLISTIC = (B_CHIEF, B_DEPUTY)


def _rn(err: np.ndarray) -> np.ndarray:
    return np.hypot(err[..., 0], err[..., 2])


@pytest.fixture(scope="module")
def standby_day():
    """One day of truth (J2 + drag, differential ballistic coefficients) of a standby formation
    (parallel 200 m e/i vectors at 30 deg), with the fast model initialised from orbit-averaged
    mean elements of the first nodal period."""
    states = formation(chief_state(), standby_roe())
    traj = propagate(states, BALLISTIC, DAY_S, step_s=5.0, output_step_s=30.0)
    t_mid, chief, roe0 = mean_state_from_truth(states[0], states[1], BALLISTIC)
    model = RelativeOrbitModel(
        chief,
        da_rate_per_s=differential_drag_rate(chief.a_m, chief.i_rad, B_CHIEF, B_DEPUTY,
                                             chief.eccentricity),
        chief_a_rate_m_s=decay_rate(chief.a_m, chief.i_rad, B_CHIEF, chief.eccentricity))
    t_end, chief_end, roe_end = mean_state_from_truth(traj.final_states[0], traj.final_states[1],
                                                      BALLISTIC)
    return {
        "traj": traj, "rel": eci_to_rtn(traj.states[:, 0], traj.states[:, 1]),
        "model": model, "t_mid": t_mid, "roe0": roe0,
        "t_end": DAY_S + t_end, "roe_end": roe_end, "chief_end": chief_end,
    }


# ------------------------------------------------------------------ ROE <-> RTN map

@pytest.mark.parametrize("roe", [standby_roe(), standby_roe(math.radians(110.0)),
                                 ei_roe(20.0, 20.0, 0.5, 0.5, dlambda_m=40.0),     # science-like
                                 ei_roe(150.0, 80.0, 2.0, -1.0, dlambda_m=-300.0, da_m=15.0)])
@pytest.mark.parametrize("u", [0.0, 1.3, 3.0, 5.2])
def test_linear_map_matches_truth_relative_state_at_epoch(roe, u):
    # Osculating ROE of an exact ECI pair, mapped linearly, vs the exact RTN relative state.
    # Residuals are second order: e_c |x| a + |x|^2 a (e_c = 1e-3, |x| a <= 300 m).
    chief = chief_state(mean_anomaly_rad=u - math.pi / 2)
    states = formation(chief, roe)
    exact = eci_to_rtn(states[0], states[1])
    osc = state_to_nonsingular(chief)
    mapped = roe_to_rtn(roe_from_states(states[0], states[1]), osc[0], osc[5])
    assert np.max(np.abs(mapped[:3] - exact[:3])) < 1.0     # metres
    assert np.max(np.abs(mapped[3:] - exact[3:])) < 1e-3    # m/s
    assert np.allclose(rtn_to_roe(mapped, osc[0], osc[5]), roe_from_states(states[0], states[1]),
                       rtol=0, atol=1e-14)


def test_map_of_pure_along_track_offset():
    # dlambda alone is a fixed along-track offset with no relative velocity.
    rel = roe_to_rtn(np.array([0, 40.0 / A_600_M, 0, 0, 0, 0]), A_600_M, np.linspace(0, 6, 7))
    assert np.allclose(rel, [[0.0, 40.0, 0.0, 0.0, 0.0, 0.0]] * 7)


# ------------------------------------------------------------------ Gauss variational equations

@pytest.mark.parametrize("e", [0.0, 1e-3])
@pytest.mark.parametrize("u", [0.0, 0.9, 2.5, 4.4])
@pytest.mark.parametrize("dv", [(0.01, 0.0, 0.0), (0.0, 0.01, 0.0), (0.0, 0.0, 0.01),
                                (-0.004, 0.007, 0.012)])
def test_gve_matches_truth_impulse(e, u, dv):
    # Apply dv to a copy of the chief in the truth model and convert back to osculating ROE.
    # The near-circular GVE neglect O(e) and O(dv/v) terms.
    chief = kepler_to_state(A_600_M, e, INC_SSO_RAD, 0.3, 0.0, u)
    deputy = apply_impulse_rtn(chief, dv)
    measured = roe_from_states(chief, deputy)
    predicted = gve_matrix(A_600_M, u) @ np.array(dv)
    scale = np.linalg.norm(dv) / math.sqrt(MU_EARTH_M3_S2 / A_600_M)
    assert np.max(np.abs(measured - predicted)) < (5e-5 + 3.0 * e) * scale


def test_gve_impulse_then_propagation_tracks_truth():
    # A deputy burn in the middle of a truth run; the fast model applies the GVE at the chief's
    # mean argument of latitude and keeps propagating. 1 cm/s along-track gives 18.5 m of da,
    # i.e. a 170 m/orbit along-track drift, so the check exercises the impulse and the drift.
    states = formation(chief_state(), standby_roe())
    dv = (0.005, 0.01, -0.008)
    t_imp = 4000.0
    traj = propagate(states, BALLISTIC, t_imp + 3 * 5800.0, step_s=5.0, output_step_s=20.0,
                     impulses=[Impulse(t_imp, 1, dv)])
    t_mid, chief, roe0 = mean_state_from_truth(states[0], states[1], BALLISTIC)
    model = RelativeOrbitModel(chief)
    chief_at_imp = model.chief_at(t_imp - t_mid)[0]
    roe_imp = model.propagate(roe0, t_imp - t_mid)[0] + gve_matrix(chief_at_imp[0], chief_at_imp[5]) @ dv
    after = RelativeOrbitModel(ChiefOrbit.from_array(chief_at_imp))
    sel = traj.times_s >= t_imp
    fast = after.relative_rtn(roe_imp, traj.times_s[sel] - t_imp)
    err = fast - eci_to_rtn(traj.states[sel, 0], traj.states[sel, 1])
    assert np.max(_rn(err)) < 2.0
    assert np.max(np.abs(err[:, 1])) < 6.0
    drift = eci_to_rtn(traj.states[-1, 0], traj.states[-1, 1])[1] - eci_to_rtn(
        traj.states[sel][0, 0], traj.states[sel][0, 1])[1]
    assert drift < -400.0  # a positive along-track burn raises the orbit: the deputy falls behind


# ------------------------------------------------------------------ secular rates from truth

def test_secular_roe_rates_match_analytic_j2_and_drag(standby_day):
    # Mean ROE at the start and end of a day of truth vs analytic first-order rates, written out
    # here independently of the STM code:
    #   e-vector rotation:  w' = 3/4 n J2 (R/a)^2 (5 cos^2 i - 1)
    #   diy drift:          diy' = sin i dRAAN'/di dix = 3/2 n J2 (R/a)^2 sin^2 i dix
    # and the differential-drag decay of da against the drag model (checked on its own below).
    d = standby_day
    dt = d["t_end"] - d["t_mid"]
    chief = d["model"].chief
    a, inc = chief.a_m, chief.i_rad
    n = mean_motion(a)
    gamma = J2_EARTH * (R_EARTH_M / a) ** 2
    x0, x1 = d["roe0"], d["roe_end"]
    rotation = math.atan2(x1[3], x1[2]) - math.atan2(x0[3], x0[2])
    assert rotation == pytest.approx(0.75 * n * gamma * (5 * math.cos(inc) ** 2 - 1) * dt, rel=0.02)
    assert rotation < 0.0  # clockwise for a sun-synchronous orbit (~3.3 deg/day)
    diy_rate = 1.5 * n * gamma * math.sin(inc) ** 2 * x0[4]
    assert (x1[5] - x0[5]) == pytest.approx(diy_rate * dt, rel=0.03)
    assert (x1[5] - x0[5]) * a == pytest.approx(21.5, abs=1.0)  # metres per day for dix = 173 m
    assert (x1[0] - x0[0]) == pytest.approx(d["model"].da_rate_per_s * dt, rel=0.02)


def test_drag_decay_and_mean_radius_with_j2():
    # Orbit-averaged truth vs the fast model's drag: mean a decay over a day, and the J2 mean
    # radius offset (r_mean - a = -3/4 J2 R^2/a (3 cos^2 i - 1)) that sets the mean density.
    state = chief_state()
    for b in (B_CHIEF, B_DEPUTY):
        traj = propagate(state[None], [b], DAY_S, step_s=5.0, output_step_s=DAY_S)
        t0, c0, _ = mean_state_from_truth(state, state, (b, b))
        t1, c1, _ = mean_state_from_truth(traj.final_states[0], traj.final_states[0], (b, b))
        measured = (c1.a_m - c0.a_m) / (DAY_S + t1 - t0)
        assert measured == pytest.approx(decay_rate(c0.a_m, c0.i_rad, b, c0.eccentricity), rel=0.02)
    for inc_deg in (30.0, 63.4, 97.8):
        state = kepler_to_state(A_600_M, 0.0, math.radians(inc_deg), 0.3, 0.0, 0.0)
        _, chief, _ = mean_state_from_truth(state, state, force=ForceModel(drag=False))
        period = nodal_period(chief.a_m, chief.eccentricity, chief.i_rad)
        traj = propagate(state[None], [0.0], period, step_s=5.0, force=ForceModel(drag=False),
                         output_step_s=period / 600)
        r = np.linalg.norm(traj.states[:600, 0, :3], axis=-1).mean()
        offset = mean_radius(chief.a_m, chief.i_rad) - chief.a_m
        assert r - chief.a_m == pytest.approx(offset, abs=0.03 * abs(offset) + 30.0)


# ------------------------------------------------------------------ fast model vs truth, one day

def test_fast_model_tracks_truth_over_one_day(standby_day):
    # Measured (1 s or 5 s truth step, identical to 1 cm): max RN error 1.16 m, max along-track
    # error 1.47 m, max velocity error 2.5 mm/s over 24 h; the orbit-averaged (mean) ROE of the
    # truth at the end of the day differ from the model's by < 0.11 m. So the error is almost
    # entirely orbit-periodic, as expected from what the model leaves out: the near-circular
    # map drops e_c |x| a terms (mean e_c = 2.6e-3, |x| a = 280 m: ~0.7 m) and the
    # differential J2 short-period motion (~J2 (R/a)^2 |x| a ~ 0.3 m). The bounds leave ~70 % /
    # 100 % margin; the ablations below show that a model missing J2 or drag, or a naive
    # osculating initialisation, misses them by more than an order of magnitude.
    d = standby_day
    fast = d["model"].relative_rtn(d["roe0"], d["traj"].times_s - d["t_mid"])
    err = fast - d["rel"]
    assert np.max(_rn(err)) < 2.0
    assert np.max(np.abs(err[:, 1])) < 3.0
    assert np.max(np.abs(err[:, 3:])) < 5e-3


def test_model_ablations_fail_the_one_day_bound(standby_day):
    d = standby_day
    model, t = d["model"], d["traj"].times_s
    variants = {
        "no J2": RelativeOrbitModel(model.chief, j2=False, da_rate_per_s=model.da_rate_per_s,
                                    chief_a_rate_m_s=model.chief_a_rate_m_s),
        "no differential drag": RelativeOrbitModel(model.chief),
    }
    for name, variant in variants.items():
        err = variant.relative_rtn(d["roe0"], t - d["t_mid"]) - d["rel"]
        assert max(np.max(_rn(err)), np.max(np.abs(err[:, 1]))) > 20.0, name
    # Osculating elements as if they were mean: the chief's osculating a is ~9 km off its mean,
    # which de-phases u by ~0.17 rad/day.
    states0 = d["traj"].states[0]
    osc_chief = ChiefOrbit.from_array(state_to_nonsingular(states0[0]))
    naive = RelativeOrbitModel(osc_chief, da_rate_per_s=model.da_rate_per_s)
    err = naive.relative_rtn(roe_from_states(states0[0], states0[1]), t) - d["rel"]
    assert np.max(_rn(err)) > 20.0


def test_differential_drag_sign_and_size():
    rate = differential_drag_rate(A_600_M, INC_SSO_RAD, B_CHIEF, B_DEPUTY)
    assert rate < 0.0  # the draggier deputy sinks below the chief
    assert rate * A_600_M * DAY_S == pytest.approx(-0.74, abs=0.05)  # metres of a*da per day
    assert differential_drag_rate(A_600_M, INC_SSO_RAD, B_CHIEF, B_CHIEF) == 0.0


def test_stm_composes_and_reduces_to_keplerian():
    chief = ChiefOrbit(A_600_M, 2e-4, 1e-3, INC_SSO_RAD, 0.3, 1.0)
    model = RelativeOrbitModel(chief)
    x0 = standby_roe()
    # Secular J2 terms are linear in time apart from the e-vector rotation, so Phi(t) x0 and
    # the Keplerian STM (J2 off) differ by O(kappa t).
    kep = RelativeOrbitModel(chief, j2=False).stm(5800.0)[0]
    assert kep[1, 0] == pytest.approx(-1.5 * mean_motion(A_600_M) * 5800.0)
    assert np.allclose(kep - np.diag(np.diag(kep)) - np.outer(np.eye(6)[1], kep[1, 0] * np.eye(6)[0]), 0.0)
    phi = model.stm(np.array([0.0, 1000.0]))
    assert np.allclose(phi[0], np.eye(6))
    # The e-vector block is a rotation for a circular chief (magnitude preserved).
    circ = RelativeOrbitModel(ChiefOrbit(A_600_M, 0.0, 0.0, INC_SSO_RAD, 0.3, 1.0))
    x = circ.propagate(x0, np.linspace(0, 5 * DAY_S, 11))
    assert np.allclose(np.hypot(x[:, 2], x[:, 3]), math.hypot(x0[2], x0[3]), rtol=1e-12)


def test_propagate1_is_the_stm_and_drag_response_at_one_time():
    # the scalar path (the plants' per-measurement truth) against the batched STM and drag
    # response, J2 on and off, with differential drag and a non-circular chief
    from visors_logic.sim.plant import chief_from_config
    rng = np.random.default_rng(3)
    for inc in (None, 45.0):
        chief = chief_from_config(600e3, inc, 2e-3)
        for j2 in (True, False):
            model = RelativeOrbitModel(chief, j2=j2, da_rate_per_s=-3e-12)
            for tau in (0.0, 60.0, 5400.0, 86400.0):
                x = rng.normal(size=6) * 1e-5
                want = model.stm(tau)[0] @ x + model.da_rate_per_s * model.drag_response(tau)[0]
                got = model.propagate1(x, tau)
                assert np.allclose(got, want, rtol=1e-13, atol=1e-13 * np.max(np.abs(want)))
                assert np.allclose(model.propagate1(list(x), tau), got, rtol=0, atol=0)


def test_a_re_epoched_model_is_the_one_its_constructor_makes():
    # RelativeOrbitModel.at fills the frozen dataclasses directly (no __init__): the same fields
    import dataclasses

    from visors_logic.sim.plant import chief_from_config
    from visors_logic.sim.roe import _CHIEF_FIELDS
    assert tuple(f.name for f in dataclasses.fields(ChiefOrbit)) == _CHIEF_FIELDS
    model = RelativeOrbitModel(chief_from_config(600e3, None, 2e-3), da_rate_per_s=-3e-12, chief_a_rate_m_s=-1e-4)
    for dt in (60.0, 5400.0):
        got = model.at(dt)
        want = RelativeOrbitModel(ChiefOrbit(*model.chief_at1(dt)), j2=model.j2, da_rate_per_s=model.da_rate_per_s,
                                  chief_a_rate_m_s=model.chief_a_rate_m_s)
        assert got == want and hash(got) == hash(want) and got.factors == want.factors
        assert np.array_equal(got.stm1(60.0), want.stm1(60.0))
