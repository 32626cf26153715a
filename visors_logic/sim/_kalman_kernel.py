"""The compiled navigation update's source (imported by kalman_jit only when numba is there).

roe's scalar maps are compiled from their own Python source (one definition). numba's on-disk
cache keys a function by its file's time stamp alone, not by the files of the functions it
calls, so the kernel's cache name carries a hash of the maps' source: an edit of roe.py
recompiles the kernel instead of loading one with the old maps inlined.
"""
from __future__ import annotations

import hashlib
import inspect

import numba
import numpy as np

from .constants import MU_EARTH_M3_S2
from .roe import drag1_entries, rtn_to_roe_entries, stm1_entries

_MAPS = (stm1_entries, drag1_entries, rtn_to_roe_entries)
MAPS_HASH = hashlib.sha256("".join(inspect.getsource(f) for f in _MAPS).encode()).hexdigest()[:12]

stm1 = numba.njit(cache=True, nogil=True)(stm1_entries)
drag1 = numba.njit(cache=True, nogil=True)(drag1_entries)
rtn_to_roe = numba.njit(cache=True, nogil=True)(rtn_to_roe_entries)
mu = MU_EARTH_M3_S2


def _update(m0, m1, p0, x0, q, dt, r_sd, truth, noise):  # pragma: no cover - compiled
    # m0, m1: RelativeOrbitModel.kernel_params of the filter's model (time update over dt >
    # 0 from its epoch; dt = 0: none) and of the measurement epoch's (the measurement map)
    n = 6
    pp = np.empty((n, n))
    x = np.empty(n)
    if dt > 0.0:
        e = stm1(dt, m0[0], m0[1], m0[2], m0[3], m0[4], m0[5], m0[6], m0[7], m0[8], m0[9], m0[10])
        phi = np.empty((n, n))
        for i in range(n):
            for j in range(n):
                phi[i, j] = e[6 * i + j]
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
                pp[i, j] = acc + q[i, j] * dt
        rate = m0[11]
        if rate != 0.0:
            d = drag1(dt, m0[0], m0[1], m0[2], m0[3], m0[4], m0[5], m0[6], m0[7], m0[8], m0[9], m0[10])
            for i in range(n):
                acc = 0.0
                for k in range(n):
                    acc += phi[i, k] * x0[k]
                x[i] = acc + rate * d[i]
        else:
            for i in range(n):
                acc = 0.0
                for k in range(n):
                    acc += phi[i, k] * x0[k]
                x[i] = acc
    else:
        for i in range(n):
            x[i] = x0[i]
            for j in range(n):
                pp[i, j] = p0[i, j]
    # the measurement noise in ROE at the measurement epoch: M diag(sd) and R = M diag(sd)^2 M^T
    em = rtn_to_roe(m1[12], m1[13], mu)
    m_sd = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            m_sd[i, j] = em[6 * i + j] * r_sd[j]
    r = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += m_sd[i, k] * m_sd[j, k]
            r[i, j] = acc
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


_update.__qualname__ = f"update_{MAPS_HASH}"  # the cache's file name (see the module docstring)
update = numba.njit(cache=True, nogil=True)(_update)


def _predict(m0, p0, x0, q, dt):  # pragma: no cover - compiled
    # the time update alone (gnc.Navigation._propagate): x <- Phi x + rate d, P <- Phi P Phi^T + Q dt
    n = 6
    e = stm1(dt, m0[0], m0[1], m0[2], m0[3], m0[4], m0[5], m0[6], m0[7], m0[8], m0[9], m0[10])
    phi = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            phi[i, j] = e[6 * i + j]
    tmp = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += phi[i, k] * p0[k, j]
            tmp[i, j] = acc
    pp = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += tmp[i, k] * phi[j, k]
            pp[i, j] = acc + q[i, j] * dt
    x = np.empty(n)
    rate = m0[11]
    d = drag1(dt, m0[0], m0[1], m0[2], m0[3], m0[4], m0[5], m0[6], m0[7], m0[8], m0[9], m0[10])
    for i in range(n):
        acc = 0.0
        for k in range(n):
            acc += phi[i, k] * x0[k]
        x[i] = acc + rate * d[i] if rate != 0.0 else acc
    return x, pp


_predict.__qualname__ = f"predict_{MAPS_HASH}"
predict = numba.njit(cache=True, nogil=True)(_predict)
