"""Passive-safety closed forms and the GNC-046 collision-risk look-ahead."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from visors_logic.sim.elements import orbital_period
from visors_logic.sim.roe import ChiefOrbit, RelativeOrbitModel, mean_state_from_truth
from visors_logic.sim.safety import (
    min_rn_separation,
    min_rn_separation_roe,
    min_rn_separation_sampled,
    next_time_below,
    rn_margin,
)
from visors_logic.sim.truth import eci_to_rtn, propagate

from .scenarios import A_600_M, B_CHIEF, B_DEPUTY, INC_SSO_RAD, chief_state, ei_roe, formation, standby_roe

DAY_S = 86400.0
CHIEF = ChiefOrbit(A_600_M, 0.0, 1e-3, INC_SSO_RAD, 0.3, 0.0)
MODEL = RelativeOrbitModel(CHIEF)
#: 1 m (along-track 5 m) 1-sigma navigation uncertainty per ROE component, as a*ROE.
COV = np.diag([1.0, 5.0, 1.0, 1.0, 1.0, 1.0]) ** 2 / A_600_M ** 2

# Dimensionless ROE components: zero or 1e-15..1e-4 in magnitude (7 nm .. 700 m at 600 km);
# smaller magnitudes would only probe floating-point underflow.
_component = st.one_of(st.just(0.0), st.floats(1e-15, 1e-4), st.floats(-1e-4, -1e-15))
vec = st.tuples(_component, _component)


# ------------------------------------------------------------------ closed form

@settings(max_examples=300, deadline=None)
@given(de=vec, di=vec)
def test_closed_form_matches_brute_force(de, di):
    scale = max(np.hypot(*de), np.hypot(*di))
    assume(scale > 1e-9)
    roe = np.array([0.0, 0.0, de[0], de[1], di[0], di[1]])
    closed = min_rn_separation(np.array(de), np.array(di), A_600_M)
    brute = min_rn_separation_sampled(roe, A_600_M)
    # Relative 1e-6, with an absolute floor at the round-off of the sampled RN components.
    assert closed == pytest.approx(brute, rel=1e-6, abs=1e-12 * scale * A_600_M)


@settings(max_examples=100, deadline=None)
@given(de=vec, di=vec)
def test_closed_form_bounds(de, di):
    de, di = np.array(de), np.array(di)
    d = min_rn_separation(de, di)
    # The ellipse passes r_N = 0 at |r_R| <= |de| and r_R = 0 at |r_N| <= |di|.
    assert d <= min(np.linalg.norm(de), np.linalg.norm(di)) * (1 + 1e-12)
    assert d >= 0.0


def test_closed_form_special_alignments():
    d = 200.0 / A_600_M
    for angle in (0.0, 1.0, 2.5):
        u = np.array([math.cos(angle), math.sin(angle)])
        perp = np.array([-u[1], u[0]])
        # Parallel and anti-parallel: the RN ellipse's semi-minor axis is the smaller vector.
        assert min_rn_separation(d * u, 0.5 * d * u, A_600_M) == pytest.approx(100.0)
        assert min_rn_separation(d * u, -d * u, A_600_M) == pytest.approx(200.0)
        # Perpendicular: the ellipse degenerates to a line through the origin.
        assert min_rn_separation(d * u, d * perp, A_600_M) == pytest.approx(0.0, abs=1e-9)
    # Equal magnitudes at angle phi: d_min = d sqrt(1 - sin phi).
    phi = math.radians(40.0)
    de, di = d * np.array([1.0, 0.0]), d * np.array([math.cos(phi), math.sin(phi)])
    assert min_rn_separation(de, di, A_600_M) == pytest.approx(200.0 * math.sqrt(1 - math.sin(phi)))
    # Vectorised over leading dimensions; zero vectors give zero.
    batch = np.stack([standby_roe(), np.zeros(6)])
    assert np.allclose(min_rn_separation_roe(batch, A_600_M), [200.0, 0.0])


def test_standby_truth_never_comes_closer_than_closed_form():
    # Two orbits of truth (J2 + drag): the RN separation stays above the closed-form minimum of
    # the mean ROE minus the ~1 m model error, and comes within ~1 m of it.
    states = formation(chief_state(), standby_roe())
    t_mid, chief, roe = mean_state_from_truth(states[0], states[1], (B_CHIEF, B_DEPUTY))
    traj = propagate(states, [B_CHIEF, B_DEPUTY], 2 * 5800.0, step_s=2.0)
    rel = eci_to_rtn(traj.states[:, 0], traj.states[:, 1])
    sep = np.hypot(rel[:, 0], rel[:, 2])
    closed = float(min_rn_separation_roe(roe, chief.a_m))
    assert closed == pytest.approx(200.0, abs=1.0)
    assert sep.min() > closed - 1.5
    assert sep.min() < closed + 1.5


# ------------------------------------------------------------------ GNC-046 look-ahead

def test_standby_has_no_risk_within_a_day_or_five():
    # Standby: several days of passive safety (ConOps Table 3).
    assert next_time_below(MODEL, standby_roe(), COV) is None
    assert next_time_below(MODEL, standby_roe(), COV, horizon_s=5 * DAY_S) is None


def test_science_orbit_is_passively_safe_for_two_orbits():
    # Science: 20 m minimum cross-track separation, >= 2 orbits of passive safety.
    science = ei_roe(20.0, 20.0, 0.4, 0.4, dlambda_m=40.0)
    tight = np.diag([0.5, 2.0, 0.5, 0.5, 0.5, 0.5]) ** 2 / A_600_M ** 2
    assert next_time_below(MODEL, science, tight, horizon_s=2 * orbital_period(A_600_M)) is None


def _rotating_into_perpendicular() -> np.ndarray:
    # de at 96 deg from di; J2 turns de clockwise by 3.3 deg/day towards 90 deg (perpendicular,
    # d_min = 0). Parallel or anti-parallel vectors would be safe; perpendicular ones are not.
    return ei_roe(200.0, 200.0, math.radians(96.0), 0.0)


def test_risk_detected_when_e_vector_rotates_towards_perpendicular():
    roe = _rotating_into_perpendicular()
    found = next_time_below(MODEL, roe, COV)
    assert found is not None and 0.0 < found < DAY_S
    # Brute force: the same margin sampled every 0.5 s over the whole day.
    t = np.arange(0.0, DAY_S + 0.25, 0.5)
    sep, sigma = rn_margin(MODEL, roe, COV, t)
    below = np.flatnonzero(sep - 3 * sigma < 5.0)
    assert below.size > 0
    assert found == pytest.approx(t[below[0]], abs=0.5)
    # At the returned time the margin is below 5 m, tol_s earlier it is not.
    s, g = rn_margin(MODEL, roe, COV, np.array([found, found - 1e-3]))
    assert s[0] - 3 * g[0] < 5.0 <= s[1] - 3 * g[1]
    # The closed-form orbit minimum at that time is down to ~5 m plus the 3-sigma allowance.
    x = MODEL.propagate(roe, found)[0]
    assert float(min_rn_separation_roe(x, A_600_M)) < 5.0 + 3 * 1.5


@pytest.mark.parametrize("grid_step_s", [1.0, 60.0, 600.0, 3000.0])
def test_risk_time_does_not_depend_on_grid_step(grid_step_s):
    # The RN separation dips for ~1 min per half orbit; coarse grids would step over the dips
    # without the Lipschitz guard.
    roe = _rotating_into_perpendicular()
    reference = next_time_below(MODEL, roe, COV, grid_step_s=10.0)
    assert next_time_below(MODEL, roe, COV, grid_step_s=grid_step_s) == pytest.approx(reference, abs=2e-3)


def test_risk_time_orders_with_threshold_and_uncertainty():
    roe = _rotating_into_perpendicular()
    base = next_time_below(MODEL, roe, COV)
    assert next_time_below(MODEL, roe, COV, threshold_m=10.0) < base
    assert next_time_below(MODEL, roe, 4.0 * COV) < base          # 2x sigma: earlier
    assert next_time_below(MODEL, roe, np.zeros((6, 6))) > base   # perfect knowledge: later
    assert next_time_below(MODEL, roe, COV, horizon_s=base - 1.0) is None


def test_immediate_risks():
    # Co-located: below the threshold now.
    assert next_time_below(MODEL, np.zeros(6), COV) == 0.0
    # Perpendicular e/i vectors: the RN ellipse is a line through the origin, crossed twice
    # per orbit, so the first crossing is within half an orbit.
    crossing = ei_roe(200.0, 200.0, 1.0 + math.pi / 2, 1.0)  # crossing at u = 1 rad
    assert 0.0 < next_time_below(MODEL, crossing, COV) < 0.5 * orbital_period(A_600_M)


# ------------------------------------------------------------------ honest metrics (with da)

from visors_logic.sim.meanosc import mean_roe_of_states  # noqa: E402
from visors_logic.sim.roe import differential_drag_rate  # noqa: E402
from visors_logic.sim.safety import min_rn_separation_orbit, min_separation, separation_track  # noqa: E402

#: (label, ROE in metres: da, dlambda, |de|, |di|, e angle, i angle)
HONEST_CASES = [
    ("science_da30", (30.0, 5.4, 20.0, 20.0, 1.2, 1.2)),
    ("skewed_da_minus12", (-12.0, 0.0, 25.0, 18.0, 0.4, 1.0)),
    ("standby_da8", (8.0, 0.0, 200.0, 200.0, 2.0, 2.0)),
    ("near_perpendicular", (2.0, 40.0, 30.0, 30.0, 0.0, 1.45)),
]


def _truth_and_mean(roe_m, hours):
    da, dl, se, si, ae, ai = roe_m
    roe = ei_roe(se, si, ae, ai, dlambda_m=dl, da_m=da)
    states = formation(chief_state(), roe)
    chief_mean, mean_roe = mean_roe_of_states(states[0], states[1])
    chief = ChiefOrbit.from_array(chief_mean)
    traj = propagate(states, [B_CHIEF, B_DEPUTY], hours * 3600.0, step_s=10.0, output_step_s=1.0)
    rel = eci_to_rtn(traj.states[:, 0], traj.states[:, 1])
    model = RelativeOrbitModel(chief, da_rate_per_s=differential_drag_rate(
        chief.a_m, chief.i_rad, B_CHIEF, B_DEPUTY, chief.eccentricity))
    return model, mean_roe, traj.times_s, rel


@pytest.mark.parametrize("label,roe_m", HONEST_CASES, ids=[c[0] for c in HONEST_CASES])
def test_honest_separation_matches_truth_brute_force(label, roe_m):
    # Brute force on the truth trajectory (ECI RK4 with J2 + drag, 1 s samples, exact RTN frame),
    # independent of the ROE model, against min_separation on the Brouwer-mean ROE over 24 h: RN
    # and 3D, both including da and its along-track drift. The osculating variant (mean ->
    # osculating map, exact RTN) agrees to a few cm; the linear one to ~1 m + 1.2 % of the orbit
    # size (short-period J2 and the curvature of a km-scale along-track drift).
    model, mean_roe, t, rel = _truth_and_mean(roe_m, 24.0)
    a = model.chief.a_m
    tol_linear = 1.0 + 0.012 * float(np.linalg.norm(mean_roe[[0, 2, 3, 4, 5]])) * a
    got = {}
    for metric, brute in (("rn", np.hypot(rel[:, 0], rel[:, 2])), ("3d", np.linalg.norm(rel[:, :3], axis=1))):
        brute_min = float(np.min(brute))
        _, lin = min_separation(model, mean_roe, 86400.0, metric=metric)
        t_osc, osc = min_separation(model, mean_roe, 86400.0, metric=metric, osculating=True)
        assert lin == pytest.approx(brute_min, abs=tol_linear)
        assert osc == pytest.approx(brute_min, abs=0.1)
        assert t_osc == pytest.approx(float(t[np.argmin(brute)]), abs=120.0) or osc - brute_min < 0.1
        got[metric] = (lin, osc, brute_min)
    # The da-blind closed form overstates the separation whenever da shifts the ellipse.
    if abs(roe_m[0]) >= 8.0:
        assert float(min_rn_separation_roe(mean_roe, a)) > got["rn"][2] + 0.25 * abs(roe_m[0])
    print(f"{label}: " + ", ".join(f"{k} linear {v[0]:.3f} osculating {v[1]:.3f} truth {v[2]:.3f} m"
                                   for k, v in got.items()))


@settings(max_examples=30, deadline=None)
@given(da=st.floats(-60.0, 60.0), dl=st.floats(-100.0, 100.0), se=st.floats(0.0, 250.0),
       si=st.floats(0.0, 250.0), ae=st.floats(0.0, 2 * math.pi), ai=st.floats(0.0, 2 * math.pi),
       metric=st.sampled_from(["rn", "3d"]))
def test_min_separation_matches_dense_sampling_of_the_model(da, dl, se, si, ae, ai, metric):
    roe = ei_roe(se, si, ae, ai, dlambda_m=dl, da_m=da)
    horizon = 6 * 3600.0
    t, d = min_separation(MODEL, roe, horizon, metric=metric)
    dense = separation_track(MODEL, roe, np.arange(0.0, horizon + 0.1, 0.2), metric)
    assert d <= dense.min() + 1e-6
    assert d >= dense.min() - 0.02  # 0.2 s sampling can miss a V-shaped dip by |v| 0.1 s
    assert separation_track(MODEL, roe, np.array([t]), metric)[0] == pytest.approx(d, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(da=st.floats(-60.0, 60.0), de=vec, di=vec)
def test_orbit_minimum_with_da_is_the_closed_form_at_da_zero_and_never_above_it(da, de, di):
    x = np.array([0.0, 0.0, de[0], de[1], di[0], di[1]])
    assume(np.linalg.norm(x) * A_600_M > 1e-3)
    closed = float(min_rn_separation_roe(x, A_600_M))
    # Where the ellipse passes through the origin the distance has a V-shaped minimum at 0, which
    # the zoomed grid finds to its last step times the slope: micrometres (1.1e-6 m was seen).
    assert float(min_rn_separation_orbit(x, A_600_M)) == pytest.approx(closed, rel=1e-6, abs=1e-5)
    x[0] = da / A_600_M
    # the shifted ellipse: sampled minimum matches brute force on a fine u grid
    u = np.linspace(0.0, 2 * math.pi, 200001)
    from visors_logic.sim.safety import rn_position
    brute = float(np.min(np.linalg.norm(rn_position(x, np.array(A_600_M), u), axis=-1)))
    got = float(min_rn_separation_orbit(x, A_600_M))
    assert got <= brute + 1e-9
    assert got >= brute - 2.0 * np.linalg.norm(x) * A_600_M * (u[1] - u[0])  # grid step allowance
