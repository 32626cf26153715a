"""CRTBP about L2 (seed 002, Eq. 1): the Legendre series against the exact three-body gravity."""
from __future__ import annotations

import numpy as np

from visors_logic.fleet import crtbp


def test_l2_distance_and_c2_match_the_literature():
    # Sun-Earth/Moon L2 is 1.5 million km beyond the Earth; Richardson (1980) gives
    # c2 = 3.940522 for the Sun-Earth/Moon L2 point.
    g = crtbp.l2_gamma()
    assert abs(g * crtbp.AU_M / 1e9 - 1.5077) < 1e-3
    c = crtbp.legendre_coefficients(2)
    assert abs(c[2] - 3.9405) < 5e-4


def test_l2_is_an_equilibrium_of_the_exact_problem():
    a = crtbp.accel_exact(np.zeros(3), np.zeros(3))
    assert np.abs(a).max() < 1e-15


def test_series_converges_to_the_exact_gravity():
    errs = [crtbp.truncation_error(order, samples=60) for order in (2, 4, 6, 8)]
    absolute = [e[0] for e in errs]
    assert all(a > 10 * b for a, b in zip(absolute, absolute[1:]))  # about 1/|rho|^2 = 100x per two orders
    # the default order's error, as the module docstring states it
    err6, diff6 = crtbp.truncation_error(crtbp.DEFAULT_ORDER, samples=60)
    assert err6 < 2e-9 and diff6 < 1e-14


def test_series_matches_exact_at_random_states():
    rng = np.random.default_rng(3)
    r = rng.normal(size=(20, 3)) * 5e7
    v = rng.normal(size=(20, 3)) * 30.0
    a_ex = crtbp.accel_exact(r, v)
    a_se = crtbp.accel_series(r, v, 14)
    assert np.abs(a_se - a_ex).max() < 1e-12 * np.abs(a_ex).max() + 1e-16


def test_linear_lissajous_is_a_solution_of_the_order_2_problem():
    # The analytic Lissajous (bounded part of the linear problem) and an RK4 run of Eq. 1 at
    # order 2 from its initial state agree over a day (the unstable mode is unexcited).
    liss = crtbp.Lissajous(ay_m=1e7, az_m=1e7)
    r, v = liss.state(0.0)
    prop = crtbp.Propagator(order=2)
    r, v = r[None, :], v[None, :]
    for _ in range(864):
        r, v = prop.step(r, v, 100.0)
    r_true, _ = liss.state(86400.0)
    assert np.linalg.norm(r[0] - r_true) < 1.0  # metres, after 1e7 m of motion amplitude


def test_rk4_step_size_converges():
    liss = crtbp.Lissajous()
    r0, v0 = liss.state(0.0)
    prop = crtbp.Propagator()
    out = []
    for dt, steps in ((1.0, 600), (10.0, 60)):
        r, v = r0[None, :].copy(), v0[None, :].copy()
        extra = np.array([[2e-5, -1e-5, 5e-6]])
        for _ in range(steps):
            r, v = prop.step(r, v, dt, extra)
        out.append(r[0])
    assert np.linalg.norm(out[0] - out[1]) < 1e-6
