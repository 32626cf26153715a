"""AFF measurements (seed 002, Eqs. 6-7): values, Jacobians against finite differences, noise."""
from __future__ import annotations

import math

import numpy as np
import pytest

from visors_logic.fleet import aff


@pytest.mark.parametrize("dim", [2, 3])
def test_jacobian_matches_finite_differences(dim):
    rng = np.random.default_rng(dim)
    for _ in range(20):
        p = rng.normal(size=dim) * 100.0
        jac = aff.jacobian(p)
        num = np.zeros((dim, 2 * dim))
        for k in range(dim):
            d = np.zeros(dim)
            d[k] = 1e-4
            num[:, k] = (aff.h(p + d) - aff.h(p - d)) / 2e-4
        assert np.allclose(jac, num, rtol=1e-6, atol=1e-10)
        assert np.allclose(aff.jacobian_batch(p[None, :])[0], jac)
        assert np.allclose(aff.h_batch(p[None, :])[0], aff.h(p))


def test_range_azimuth_elevation_of_known_geometry():
    z = aff.h(np.array([3.0, 4.0, 12.0]))
    assert z[0] == pytest.approx(13.0)
    assert z[1] == pytest.approx(math.atan2(4, 3))
    assert z[2] == pytest.approx(math.atan2(12, 5))


def test_noise_is_two_centimetres_and_one_arcsecond():
    rng = np.random.default_rng(0)
    r = aff.noise_cov(3)
    p = np.array([50.0, -20.0, 10.0])
    draws = np.array([aff.measure(p, rng, r) for _ in range(4000)]) - aff.h(p)
    sd = draws.std(axis=0)
    assert abs(sd[0] - 0.02) < 0.002
    arcsec = math.pi / 648000
    assert abs(sd[1] / arcsec - 1.0) < 0.1 and abs(sd[2] / arcsec - 1.0) < 0.1
