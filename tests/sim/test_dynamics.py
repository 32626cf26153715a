"""Truth model, atmosphere and element conversions, checked against independent physics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visors_logic.sim.constants import (
    J2_EARTH,
    MU_EARTH_M3_S2,
    OMEGA_EARTH_RAD_S,
    R_EARTH_M,
    SUN_SYNCHRONOUS_RATE_RAD_S,
    VALLADO_ATMOSPHERE,
)
from visors_logic.sim.elements import (
    KeplerianElements,
    kepler_to_state,
    mean_motion,
    nonsingular_from_roe,
    roe_from_nonsingular,
    state_to_nonsingular,
    sun_synchronous_inclination,
    wrap_pi,
)
from visors_logic.sim.roe import decay_rate
from visors_logic.sim.truth import (
    ForceModel,
    Impulse,
    acceleration,
    apply_impulse_rtn,
    eci_to_rtn,
    propagate,
    rtn_basis,
    rtn_to_eci,
    specific_energy,
)

from .scenarios import A_600_M, B_CHIEF, B_DEPUTY, INC_SSO_RAD, chief_state, formation, standby_roe

DAY_S = 86400.0


# ------------------------------------------------------------------ constants and atmosphere

def test_vallado_density_values_and_continuity():
    atm = VALLADO_ATMOSPHERE
    assert atm.density(600e3) == pytest.approx(1.454e-13)
    assert atm.density(500e3) == pytest.approx(6.967e-13)
    # Exponential within a band: halfway 600-700 km with H = 71.835 km.
    assert atm.density(650e3) == pytest.approx(1.454e-13 * math.exp(-50.0 / 71.835))
    # Each tabulated base density continues the band below it (to the table's 4 digits).
    for k in range(1, len(atm.base_altitudes_m)):
        edge = atm.base_altitudes_m[k]
        assert atm.density(edge - 1e-6) == pytest.approx(atm.density(edge), rel=2e-3)
    # Monotone decreasing with altitude over LEO.
    h = np.linspace(150e3, 1200e3, 500)
    assert np.all(np.diff(atm.density(h)) < 0.0)


def test_sun_synchronous_inclination_at_600_km():
    # VISORS papers: ~97.8 deg for the 600 km sun-synchronous orbit.
    assert math.degrees(sun_synchronous_inclination(A_600_M)) == pytest.approx(97.8, abs=0.05)
    # Higher orbits need more retrograde inclinations (weaker J2 precession).
    assert sun_synchronous_inclination(R_EARTH_M + 800e3) > sun_synchronous_inclination(A_600_M)
    with pytest.raises(ValueError):
        sun_synchronous_inclination(R_EARTH_M + 8000e3)


# ------------------------------------------------------------------ element conversions

@settings(max_examples=200, deadline=None)
@given(a=st.floats(6.7e6, 4.2e7), e=st.floats(0.0, 0.8), i=st.floats(0.01, math.pi - 0.01),
       raan=st.floats(0.0, 2 * math.pi), argp=st.floats(0.0, 2 * math.pi),
       m=st.floats(-math.pi, math.pi))
def test_kepler_state_roundtrip_and_integrals(a, e, i, raan, argp, m):
    state = kepler_to_state(a, e, i, raan, argp, m)
    r = np.linalg.norm(state[:3])
    v = np.linalg.norm(state[3:])
    h = np.cross(state[:3], state[3:])
    # Vis-viva, angular momentum magnitude and direction (independent two-body integrals).
    assert v * v == pytest.approx(MU_EARTH_M3_S2 * (2.0 / r - 1.0 / a), rel=1e-10)
    assert np.linalg.norm(h) == pytest.approx(math.sqrt(MU_EARTH_M3_S2 * a * (1 - e * e)), rel=1e-10)
    assert math.acos(h[2] / np.linalg.norm(h)) == pytest.approx(i, abs=1e-9)
    back = KeplerianElements.from_state(state)
    assert back.a_m == pytest.approx(a, rel=1e-9)
    assert back.e == pytest.approx(e, abs=1e-9)
    assert back.i_rad == pytest.approx(i, abs=1e-9)
    assert abs(wrap_pi(back.raan_rad - raan)) < 1e-8
    # u = w + M is well defined even for e -> 0, where w and M separately are not.
    assert abs(wrap_pi(back.mean_argument_of_latitude_rad - (argp + m))) < 1e-7
    if e > 1e-4:
        assert abs(wrap_pi(back.argp_rad - argp)) < 1e-6
    assert np.allclose(back.to_state(), state, rtol=0, atol=1e-6 * a)


def test_circular_orbit_state_facts():
    state = kepler_to_state(A_600_M, 0.0, INC_SSO_RAD, 0.0, 0.0, 0.0)
    assert np.linalg.norm(state[:3]) == pytest.approx(A_600_M)
    assert np.linalg.norm(state[3:]) == pytest.approx(math.sqrt(MU_EARTH_M3_S2 / A_600_M))
    # At u = 0 the spacecraft is at the ascending node (on the x axis for RAAN = 0), moving north.
    assert state[0] == pytest.approx(A_600_M) and state[5] > 0.0


@settings(max_examples=200, deadline=None)
@given(roe=st.lists(st.floats(-1e-3, 1e-3), min_size=6, max_size=6),
       u=st.floats(0.0, 2 * math.pi), raan=st.floats(0.0, 2 * math.pi))
def test_roe_inverse_is_exact(roe, u, raan):
    chief = np.array([A_600_M, 1e-4, 1e-3, INC_SSO_RAD, raan, u])
    deputy = nonsingular_from_roe(chief, np.array(roe))
    assert np.allclose(roe_from_nonsingular(chief, deputy), roe, rtol=0, atol=1e-13)


# ------------------------------------------------------------------ conservation laws

def test_two_body_energy_and_momentum_conserved_over_a_day():
    force = ForceModel(j2=False, drag=False)
    traj = propagate(chief_state(e=0.01)[None], [B_CHIEF], DAY_S, step_s=1.0, force=force)
    energy = specific_energy(traj.states[:, 0], force)
    assert np.ptp(energy) / abs(energy[0]) < 1e-11
    h = np.cross(traj.states[:, 0, :3], traj.states[:, 0, 3:])
    assert np.max(np.linalg.norm(h - h[0], axis=-1)) / np.linalg.norm(h[0]) < 1e-11


def test_j2_energy_and_polar_momentum_conserved_over_a_day():
    # The zonal J2 field is static and axisymmetric: energy (with the J2 potential) and the
    # z component of angular momentum are integrals of motion; the other components are not.
    force = ForceModel(j2=True, drag=False)
    traj = propagate(chief_state()[None], [B_CHIEF], DAY_S, step_s=1.0, force=force)
    s = traj.states[:, 0]
    energy = specific_energy(s, force)
    assert np.ptp(energy) / abs(energy[0]) < 1e-11
    h = np.cross(s[:, :3], s[:, 3:])
    assert np.ptp(h[:, 2]) / np.linalg.norm(h[0]) < 1e-11
    assert np.ptp(h[:, 0]) / np.linalg.norm(h[0]) > 1e-3  # the node does regress


def test_j2_acceleration_is_gradient_of_potential():
    force = ForceModel(drag=False)
    state = chief_state(e=0.05, mean_anomaly_rad=1.0)
    acc = acceleration(state, 0.0, force)
    step = 1.0
    grad = np.zeros(3)
    for k in range(3):
        plus, minus = state.copy(), state.copy()
        plus[k] += step
        minus[k] -= step
        # E = v^2/2 - U  =>  a = grad U = -grad E (velocity held fixed).
        grad[k] = -(specific_energy(plus, force) - specific_energy(minus, force)) / (2 * step)
    assert np.allclose(acc, grad, rtol=1e-7)


# ------------------------------------------------------------------ perturbation rates

def _node_rate(traj) -> float:
    raan = np.unwrap(state_to_nonsingular(traj.states[:, 0])[:, 4])
    return float(np.polyfit(traj.times_s, raan, 1)[0])


def test_j2_nodal_regression_matches_analytic_rate():
    state = chief_state(i_rad=math.radians(60.0))
    traj = propagate(state[None], [0.0], DAY_S, step_s=5.0, force=ForceModel(drag=False),
                     output_step_s=30.0)
    osc = KeplerianElements.from_state(state)
    p = osc.a_m * (1 - osc.e ** 2)
    analytic = -1.5 * mean_motion(osc.a_m) * J2_EARTH * (R_EARTH_M / p) ** 2 * math.cos(osc.i_rad)
    assert _node_rate(traj) == pytest.approx(analytic, rel=0.01)


def test_sun_synchronous_orbit_precesses_with_the_sun():
    traj = propagate(chief_state()[None], [0.0], DAY_S, step_s=5.0, force=ForceModel(drag=False),
                     output_step_s=30.0)
    # 360 deg per tropical year = 0.9856 deg/day, eastward.
    assert math.degrees(_node_rate(traj)) * DAY_S == pytest.approx(0.9856, rel=0.01)
    assert SUN_SYNCHRONOUS_RATE_RAD_S == pytest.approx(math.radians(0.9856) / DAY_S, rel=1e-4)


def test_drag_decay_matches_circular_orbit_analytic_rate():
    force = ForceModel(j2=False, drag=True)
    state = kepler_to_state(A_600_M, 0.0, INC_SSO_RAD, 0.3, 0.0, 0.0)
    traj = propagate(state[None], [B_CHIEF], DAY_S, step_s=5.0, force=force, output_step_s=DAY_S)
    a = state_to_nonsingular(traj.states[:, 0])[:, 0]
    measured = (a[-1] - a[0]) / DAY_S
    rho = VALLADO_ATMOSPHERE.density(A_600_M - R_EARTH_M)
    # da/dt = -B rho sqrt(mu a) for a circular orbit in a static atmosphere (from dE/dt = v.a_D).
    simple = -B_CHIEF * rho * math.sqrt(MU_EARTH_M3_S2 * A_600_M)
    assert measured == pytest.approx(simple, rel=0.2)
    # The co-rotating atmosphere raises the relative speed of a retrograde orbit by ~0.9 %.
    v = math.sqrt(MU_EARTH_M3_S2 / A_600_M)
    wind = (1 - OMEGA_EARTH_RAD_S * A_600_M * math.cos(INC_SSO_RAD) / v) ** 2
    assert measured == pytest.approx(simple * wind, rel=0.003)
    assert decay_rate(A_600_M, INC_SSO_RAD, B_CHIEF, j2=False) == pytest.approx(measured, rel=0.003)
    assert measured * DAY_S == pytest.approx(-5.9, abs=0.2)  # metres per day, B = 0.0088 m^2/kg


# ------------------------------------------------------------------ integrator mechanics

def test_scalar_and_numpy_kernels_agree():
    states = np.array([chief_state(), chief_state(e=0.02, mean_anomaly_rad=2.0),
                       chief_state(a_m=R_EARTH_M + 180e3, e=0.0)])  # crosses density bands
    b = [B_CHIEF, B_DEPUTY, 0.02]
    scalar = propagate(states, b, 900.0, step_s=2.0, kernel="scalar")
    vector = propagate(states, b, 900.0, step_s=2.0, kernel="numpy")
    assert np.allclose(scalar.states, vector.states, rtol=0, atol=1e-6)
    with pytest.raises(ValueError):
        propagate(states, b, 10.0, kernel="fortran")


def test_rk4_converges_at_fourth_order():
    states = formation(chief_state(), standby_roe())
    ref = propagate(states, [B_CHIEF, B_DEPUTY], 6000.0, step_s=2.5, output_step_s=600.0)
    err = []
    for h in (20.0, 40.0):
        traj = propagate(states, [B_CHIEF, B_DEPUTY], 6000.0, step_s=h, output_step_s=600.0)
        err.append(np.max(np.abs(traj.states[..., :3] - ref.states[..., :3])))
    assert err[1] / err[0] == pytest.approx(16.0, rel=0.25)


def test_dense_output_matches_one_second_integration():
    states = formation(chief_state(), standby_roe())
    fine = propagate(states, [B_CHIEF, B_DEPUTY], 3000.0, step_s=1.0)
    dense = propagate(states, [B_CHIEF, B_DEPUTY], 3000.0, step_s=10.0, output_step_s=1.0)
    assert np.array_equal(fine.times_s, dense.times_s)
    rel_fine = eci_to_rtn(fine.states[:, 0], fine.states[:, 1])
    rel_dense = eci_to_rtn(dense.states[:, 0], dense.states[:, 1])
    assert np.max(np.abs(rel_fine[:, :3] - rel_dense[:, :3])) < 1e-5      # metres
    assert np.max(np.abs(rel_fine[:, 3:] - rel_dense[:, 3:])) < 1e-7      # m/s
    # Absolute positions differ by the RK4 truncation error at h = 10 s (common to both
    # spacecraft, so it cancels in the relative state above).
    assert np.max(np.abs(fine.states[..., :3] - dense.states[..., :3])) < 2e-2


def test_impulse_splits_the_propagation():
    states = formation(chief_state(), standby_roe())
    dv = (0.003, -0.002, 0.01)
    t_imp = 1234.5
    traj = propagate(states, [B_CHIEF, B_DEPUTY], 3000.0, step_s=1.0,
                     impulses=[Impulse(t_imp, 1, dv)], output_step_s=0.5)
    first = propagate(states, [B_CHIEF, B_DEPUTY], t_imp, step_s=1.0)
    kicked = first.final_states.copy()
    kicked[1] = apply_impulse_rtn(kicked[1], dv)
    second = propagate(kicked, [B_CHIEF, B_DEPUTY], 3000.0 - t_imp, step_s=1.0)
    at_imp = np.flatnonzero(traj.times_s == t_imp)[0]
    assert np.allclose(traj.states[at_imp], kicked, rtol=0, atol=1e-9)  # post-impulse sample
    assert np.allclose(traj.final_states, second.final_states, rtol=0, atol=1e-6)
    assert np.allclose(traj.states[:, 0], propagate(states[:1], [B_CHIEF], 3000.0, 1.0,
                                                    output_step_s=0.5).states[:, 0], atol=1e-6)
    # The same with dense output from a coarser step: the impulse splits the interpolation too.
    dense = propagate(states, [B_CHIEF, B_DEPUTY], 3000.0, step_s=10.0,
                      impulses=[Impulse(t_imp, 1, dv)], output_step_s=0.5)
    assert np.allclose(dense.states[at_imp], kicked, rtol=0, atol=1e-2)  # RK4 error at h = 10 s
    rel = eci_to_rtn(traj.states[:, 0], traj.states[:, 1])
    rel_dense = eci_to_rtn(dense.states[:, 0], dense.states[:, 1])
    assert np.max(np.abs(rel - rel_dense)) < 1e-5
    # Impulses at both ends are applied before / after integrating.
    ends = propagate(states, [B_CHIEF, B_DEPUTY], 100.0, step_s=1.0, output_step_s=10.0,
                     impulses=[Impulse(0.0, 0, dv), Impulse(100.0, 0, dv)])
    assert np.allclose(ends.states[0, 0], apply_impulse_rtn(states[0], dv))
    plain = propagate(ends.states[:1, 0], [B_CHIEF], 100.0, step_s=1.0)
    assert np.allclose(ends.final_states[0], apply_impulse_rtn(plain.final_states[0], dv), atol=1e-6)
    at_90 = propagate(ends.states[:1, 0], [B_CHIEF], 90.0, 1.0).final_states[0]
    assert np.allclose(ends.states[-2, 0], at_90, atol=1e-6)
    with pytest.raises(ValueError):
        propagate(states, [B_CHIEF, B_DEPUTY], 100.0, impulses=[Impulse(200.0, 0, dv)])


def test_rtn_impulse_directions():
    state = kepler_to_state(A_600_M, 0.0, INC_SSO_RAD, 0.3, 0.0, 1.0)
    v = state[3:]
    radial = apply_impulse_rtn(state, (0.1, 0.0, 0.0))[3:] - v
    along = apply_impulse_rtn(state, (0.0, 0.1, 0.0))[3:] - v
    normal = apply_impulse_rtn(state, (0.0, 0.0, 0.1))[3:] - v
    assert np.allclose(radial, 0.1 * state[:3] / np.linalg.norm(state[:3]))
    assert np.allclose(along, 0.1 * v / np.linalg.norm(v))  # circular: T is along velocity
    assert np.allclose(normal, 0.1 * np.cross(state[:3], v) / np.linalg.norm(np.cross(state[:3], v)))


# ------------------------------------------------------------------ relative motion frame

def test_rtn_basis_is_orthonormal_right_handed():
    basis = rtn_basis(chief_state(e=0.1, mean_anomaly_rad=2.0))
    assert np.allclose(basis @ basis.T, np.eye(3))
    assert np.linalg.det(basis) == pytest.approx(1.0)


def test_relative_velocity_is_the_rotating_frame_derivative():
    states = formation(chief_state(), standby_roe())
    traj = propagate(states, [B_CHIEF, B_DEPUTY], 200.0, step_s=0.5)
    chief, deputy = traj.states[:, 0], traj.states[:, 1]
    acc = acceleration(chief, B_CHIEF)
    rel = eci_to_rtn(chief, deputy, chief_acceleration=acc)
    fd = (rel[2:, :3] - rel[:-2, :3]) / (traj.times_s[2:] - traj.times_s[:-2])[:, None]
    assert np.max(np.abs(fd - rel[1:-1, 3:])) < 2e-6
    # Without the J2-driven roll of the orbit plane the error is ~ w_R * 200 m ~ 3e-4 m/s.
    rel_kepler_frame = eci_to_rtn(chief, deputy)
    assert np.max(np.abs(fd - rel_kepler_frame[1:-1, 3:])) > 5e-5
    # rtn_to_eci inverts eci_to_rtn.
    assert np.allclose(rtn_to_eci(chief, rel, chief_acceleration=acc), deputy, rtol=0, atol=1e-6)
