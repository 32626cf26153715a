"""The ellipsoid-triggered, thrust-limited minimum-time controller."""
from __future__ import annotations

import numpy as np
import pytest

from visors_logic.fleet.centre import own_authority
from visors_logic.fleet.control import EllipsoidController, min_time_profile


def test_profile_reaches_the_origin_in_the_minimum_time():
    a = 2e-5
    rng = np.random.default_rng(0)
    s = rng.normal(size=50) * 2.0
    v = rng.normal(size=50) * 5e-3
    sign, t1, t2 = min_time_profile(s, v, a)
    u1 = sign * a
    s1, v1 = s + v * t1 + 0.5 * u1 * t1**2, v + u1 * t1
    s2, v2 = s1 + v1 * t2 - 0.5 * u1 * t2**2, v1 - u1 * t2
    assert np.abs(s2).max() < 1e-9 and np.abs(v2).max() < 1e-12
    # rest to rest over d: the textbook minimum time 2 sqrt(d / a)
    sign, t1, t2 = min_time_profile(np.array([1.0]), np.array([0.0]), a)
    assert abs(t1[0] + t2[0] - 2 * np.sqrt(1.0 / a)) < 1e-9


def test_duty_cycled_ticks_fly_the_profile_exactly():
    ctrl = EllipsoidController(1, 2, 2e-5, np.array([1.0, 1.0]))
    e = np.array([1.2, -0.4])
    assert ctrl.check(0, 0.0, e, np.zeros(2))
    pos, vel = np.zeros(2), np.zeros(2)
    dt = 1.0
    for k in range(int(ctrl.end[0]) + 2):
        u = ctrl.accel(k * dt, dt)[0]
        pos, vel = pos + vel * dt + 0.5 * u * dt * dt, vel + u * dt
    assert np.allclose(pos, e, atol=2e-5) and np.allclose(vel, 0.0, atol=1e-12)
    assert not ctrl.check(0, 1.0, np.array([0.5, 0.5]), np.zeros(2))  # inside: no firing


@pytest.mark.parametrize("n_used, q", [(7, 1.0), (2, 1.0), (1, 0.0), (5, 3.0)])
def test_the_plan_nulls_the_local_error_although_the_centre_follows_the_member(n_used, q):
    # Eq. 17 with W_i = I: member i's centre is the mean of its own offset (weight q) and the
    # offsets of the n_used remotes it uses, so moving i by delta moves e_ii = x_ci + r_ic by
    # -n/(n + q) delta. Fly the plan against that centre (remotes still) and check e_ii ends at 0.
    dt = 1.0
    g = own_authority("identity", np.array([q]), np.array([n_used]), 7)[0]
    assert np.isclose(g, n_used / (n_used + q))
    rng = np.random.default_rng(n_used)
    remotes = rng.normal(size=(n_used, 2)) * 0.5  # remote offsets x_j - r_jc (still)
    pos, vel = np.array([1.0, -0.6]), np.array([2e-4, -1e-4])  # member i's offset x_i - r_ic and its rate

    def err(p, v):  # (e_ii, e_ii') from the centre of Eq. 17, W_i = I
        c = (q * p + remotes.sum(axis=0)) / (q + n_used)
        return c - p, (q * v) / (q + n_used) - v

    for authority, v0, expect_zero in ((g, vel, True), (1.0, 0 * vel, g == 1.0)):
        ctrl = EllipsoidController(1, 2, 2e-5, np.array([0.3, 0.3]), np.array([authority]))
        p, v = pos.copy(), v0.copy()
        e0, _ = err(p, v)
        assert ctrl.check(0, 0.0, *err(p, v))
        for k in range(int(ctrl.end[0]) + 2):
            u = ctrl.accel(k * dt, dt)[0]
            p, v = p + v * dt + 0.5 * u * dt * dt, v + u * dt
        e, edot = err(p, v)
        if expect_zero:
            assert np.abs(e).max() < 1e-4 and np.abs(edot).max() < 1e-8
        else:  # planned as if the centre stood still (from rest): stops short by 1 - g of the way
            assert np.allclose(e, (1 - g) * e0, rtol=1e-3, atol=1e-5)
