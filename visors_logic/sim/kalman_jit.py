"""The navigation filter's measurement update compiled with numba (optional: the ``fast`` extra).

Why: a pair-day run makes ~1,200 measurement updates of two 6-state filters (gnc.Navigation,
one a minute each), and in numpy every 6x6 product, sum and inverse is a call costing more than
its arithmetic: ~25 calls per filter and update, about a third of a pair-day's CPU time, the
rest being spread thin over the engine (issue #11: 1,000 pair-days in <= 120 s on two cores).
One compiled call per filter does the same update. Without numba (or with the environment
variable VISORS_LOGIC_NO_JIT=1) gnc._kalman_update runs its numpy form: the same algebra, the
same results to rounding (tests/sim/test_navigation.py compares both on the same inputs), the
same random draws; a campaign's discrete outcomes do not depend on which ran.

The kernel (``cache=True``: compiled once per machine, into this package's __pycache__):
time update x <- Phi x + rate d, P <- Phi P Phi^T + Q dt (if ``step``); S = P + R factored by
Cholesky (S is positive definite: R is); K = P S^-1 by two triangular solves; x <- x + K (z - x)
with z = truth + M_sd v; P <- K R (H = I: the Joseph form's value, see gnc._kalman_update); and
the squared Frobenius norm of P's RN block (gnc.Navigation.sigma_exceeds).
"""
from __future__ import annotations

import os
from typing import Any

_KERNEL: Any = None
_TRIED = False


def kernel() -> Any:
    """The compiled update, or None (numba missing, or VISORS_LOGIC_NO_JIT=1). Imported and
    compiled (or loaded from the cache) on the first call only."""
    global _KERNEL, _TRIED
    if not _TRIED:
        _TRIED = True
        if os.environ.get("VISORS_LOGIC_NO_JIT", "") not in ("", "0"):
            return None
        try:
            _KERNEL = _compile()
        except ImportError:
            _KERNEL = None
    return _KERNEL


def _compile() -> Any:
    import numba
    import numpy as np

    @numba.njit(cache=True, nogil=True)
    def update(phi, p0, x0, qdt, rate, drag, r, m_sd, truth, noise, step):  # pragma: no cover - compiled
        n = 6
        pp = np.empty((n, n))
        x = np.empty(n)
        if step:
            tmp = np.empty((n, n))
            for i in range(n):
                for j in range(n):
                    acc = 0.0
                    for k in range(n):
                        acc += phi[i, k] * p0[k, j]
                    tmp[i, j] = acc
            for i in range(n):
                for j in range(n):
                    acc = 0.0
                    for k in range(n):
                        acc += tmp[i, k] * phi[j, k]
                    pp[i, j] = acc + qdt[i, j]
            for i in range(n):
                acc = 0.0
                for k in range(n):
                    acc += phi[i, k] * x0[k]
                x[i] = acc + rate * drag[i]
        else:
            for i in range(n):
                x[i] = x0[i]
                for j in range(n):
                    pp[i, j] = p0[i, j]
        # S = P + R = L L^T
        low = np.zeros((n, n))
        for j in range(n):
            d = pp[j, j] + r[j, j]
            for k in range(j):
                d -= low[j, k] * low[j, k]
            d = np.sqrt(d)
            low[j, j] = d
            for i in range(j + 1, n):
                acc = pp[i, j] + r[i, j]
                for k in range(j):
                    acc -= low[i, k] * low[j, k]
                low[i, j] = acc / d
        # K^T = S^-1 P^T, column by column: L y = P^T[:, c], L^T K^T[:, c] = y
        gain = np.empty((n, n))
        y = np.empty(n)
        for c in range(n):
            for i in range(n):
                acc = pp[c, i]
                for k in range(i):
                    acc -= low[i, k] * y[k]
                y[i] = acc / low[i, i]
            for i in range(n - 1, -1, -1):
                acc = y[i]
                for k in range(i + 1, n):
                    acc -= low[k, i] * gain[c, k]
                gain[c, i] = acc / low[i, i]
        # innovation z - x, z = truth + M_sd v
        dz = np.empty(n)
        for i in range(n):
            acc = 0.0
            for k in range(n):
                acc += m_sd[i, k] * noise[k]
            dz[i] = truth[i] + acc - x[i]
        x1 = np.empty(n)
        for i in range(n):
            acc = 0.0
            for k in range(n):
                acc += gain[i, k] * dz[k]
            x1[i] = x[i] + acc
        p1 = np.empty((n, n))
        for i in range(n):
            for j in range(n):
                acc = 0.0
                for k in range(n):
                    acc += gain[i, k] * r[k, j]
                p1[i, j] = acc
        bound = 0.0
        for i in range(n):
            if i == 1:
                continue
            for j in range(n):
                if j != 1:
                    bound += p1[i, j] * p1[i, j]
        return x1, p1, bound

    return update
