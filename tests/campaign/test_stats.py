"""Wilson intervals against a brute-force inversion of the score test."""
from __future__ import annotations

import math

import numpy as np
import pytest

from visors_logic.campaign.stats import Z95, wilson


def brute_force(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson interval by definition: every p whose score statistic |k - n p| / sqrt(n p (1-p))
    is at most z, found on a fine grid."""
    p = np.linspace(0.0, 1.0, 2_000_001)
    with np.errstate(divide="ignore", invalid="ignore"):
        score = np.abs(k - n * p) / np.sqrt(n * p * (1 - p))
    inside = p[(score <= z) | ((p == 0) & (k == 0)) | ((p == 1) & (k == n))]
    return float(inside.min()), float(inside.max())


@pytest.mark.parametrize("k,n", [(0, 10), (1, 10), (5, 10), (10, 10), (3, 200), (0, 1000), (997, 1000), (1, 1)])
def test_wilson_is_the_score_interval(k, n):
    lo, hi = wilson(k, n)
    blo, bhi = brute_force(k, n)
    assert lo == pytest.approx(blo, abs=2e-6) and hi == pytest.approx(bhi, abs=2e-6)


def test_wilson_for_no_failures_is_close_to_the_rule_of_three():
    lo, hi = wilson(0, 1000)
    assert lo == 0.0 and hi == pytest.approx(Z95**2 / (1000 + Z95**2), rel=1e-9)
    assert 3 / 1000 < hi < 4 / 1000
    assert wilson(0, 0) == (0.0, 1.0)
    assert math.isclose(sum(wilson(5, 10)), 1.0)  # symmetric about 1/2 for k = n/2
