"""The ellipsoid-triggered, thrust-limited minimum-time controller."""
from __future__ import annotations

import numpy as np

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
