"""The compiled GNC kernels' source (imported by kalman_jit only when numba is there): the
navigation update, the time update, a skip's measurement-only slots, GNC-046's clearance.

Every piece of model arithmetic in them is a Python function of another module (roe's scalar
maps, gnc.transfer_error, safety's clearance) compiled from its own source: one definition. A
function that calls others (safety.rn_margin_clear_core) is compiled as a twin with its callees
bound to their compiled versions. numba's on-disk cache keys a function by its own file's time
stamp alone, not by the files of the functions it calls, so every compiled function's cache name
carries MAPS_HASH, a hash of all those sources and of this file: an edit anywhere recompiles
instead of loading code with the old arithmetic inlined.
"""
from __future__ import annotations

import hashlib
import inspect
import types
from pathlib import Path

import numba
import numpy as np

from .constants import MU_EARTH_M3_S2
from .gnc import _RN5, transfer_error
from .roe import (
    chief_at1_entries,
    drag1_entries,
    propagate1_entries,
    rn_elements1_entries,
    rtn_to_roe_entries,
    stm1_entries,
)
from .safety import rn_margin_clear_core, secular_bounds_entries

_MAPS = (stm1_entries, drag1_entries, rtn_to_roe_entries, propagate1_entries, chief_at1_entries, transfer_error,
         rn_elements1_entries, secular_bounds_entries, rn_margin_clear_core)
#: The ROE that enter the RN position (gnc._RN5: sigma_exceeds' Frobenius bound), a constant of
#: the compiled code, hence in the hash too.
RN5 = tuple(int(i) for i in _RN5)
#: (this module's own source too: the compiled twins' callees are bound here, and a twin's cache
#: is keyed by its source file's time stamp, not this one's)
_SOURCES = "".join(inspect.getsource(f) for f in _MAPS) + repr(RN5) + Path(__file__).read_text(encoding="utf-8")
MAPS_HASH = hashlib.sha256(_SOURCES.encode()).hexdigest()[:12]

stm1 = numba.njit(cache=True, nogil=True)(stm1_entries)
drag1 = numba.njit(cache=True, nogil=True)(drag1_entries)
rtn_to_roe = numba.njit(cache=True, nogil=True)(rtn_to_roe_entries)
mu = MU_EARTH_M3_S2


# 6x6 products as loops summing k ascending (the kernels' one way of multiplying)
@numba.njit(cache=True, nogil=True)
def _mat(e):  # pragma: no cover - compiled
    out = np.empty((6, 6))
    for i in range(6):
        for j in range(6):
            out[i, j] = e[6 * i + j]
    return out


@numba.njit(cache=True, nogil=True)
def _mul(a, b):  # pragma: no cover - compiled
    out = np.empty((6, 6))
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for k in range(6):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc
    return out


@numba.njit(cache=True, nogil=True)
def _mul_t(a, b):  # pragma: no cover - compiled
    return _mul(a, b.T)  # a b^T


@numba.njit(cache=True, nogil=True)
def _mul_v(a, v):  # pragma: no cover - compiled
    out = np.empty(6)
    for i in range(6):
        acc = 0.0
        for k in range(6):
            acc += a[i, k] * v[k]
        out[i] = acc
    return out


def _predict(m0, p0, x0, q, dt):  # pragma: no cover - compiled
    # the time update alone (gnc.Navigation._propagate): x <- Phi x + rate d, P <- Phi P Phi^T + Q dt
    phi = _mat(stm1(dt, m0[0], m0[1], m0[2], m0[3], m0[4], m0[5], m0[6], m0[7], m0[8], m0[9], m0[10]))
    pp = _mul_t(_mul(phi, p0), phi)
    for i in range(6):
        for j in range(6):
            pp[i, j] += q[i, j] * dt
    x = _mul_v(phi, x0)
    rate = m0[11]
    if rate != 0.0:
        d = drag1(dt, m0[0], m0[1], m0[2], m0[3], m0[4], m0[5], m0[6], m0[7], m0[8], m0[9], m0[10])
        for i in range(6):
            x[i] += rate * d[i]
    return x, pp


_predict.__qualname__ = f"predict_{MAPS_HASH}"
predict = numba.njit(cache=True, nogil=True)(_predict)


def _update(m0, m1, p0, x0, q, dt, r_sd, truth, noise):  # pragma: no cover - compiled
    # m0, m1: RelativeOrbitModel.kernel_params of the filter's model (time update over dt >
    # 0 from its epoch; dt = 0: none) and of the measurement epoch's (the measurement map)
    n = 6
    pp = np.empty((n, n))
    x = np.empty(n)
    if dt > 0.0:
        x, pp = predict(m0, p0, x0, q, dt)  # the time update
    else:
        for i in range(n):
            x[i] = x0[i]
            for j in range(n):
                pp[i, j] = p0[i, j]
    # the measurement noise in ROE at the measurement epoch: M diag(sd) and R = M diag(sd)^2 M^T
    m_sd = _mat(rtn_to_roe(m1[12], m1[13], mu))
    for i in range(n):
        for j in range(n):
            m_sd[i, j] *= r_sd[j]
    r = _mul_t(m_sd, m_sd)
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
    dz = _mul_v(m_sd, noise)
    for i in range(n):
        dz[i] = truth[i] + dz[i] - x[i]
    x1 = _mul_v(gain, dz)
    for i in range(n):
        x1[i] = x[i] + x1[i]
    p1 = _mul(gain, r)
    bound = 0.0
    for i in RN5:
        for j in RN5:
            bound += p1[i, j] * p1[i, j]
    return x1, p1, bound


_update.__qualname__ = f"update_{MAPS_HASH}"  # the cache's file name (see the module docstring)
update = numba.njit(cache=True, nogil=True)(_update)




propagate1 = numba.njit(cache=True, nogil=True)(propagate1_entries)
chief_at1 = numba.njit(cache=True, nogil=True)(chief_at1_entries)
transfer_err = numba.njit(cache=True, nogil=True)(transfer_error)


def _fly(pp, seg_x0, sc, m0, tf, tm, p, x, q, r_sd, limits, bnd, noise, avail, used, out_s, out_p, out_upd,
         chk, targets, tol):  # pragma: no cover - compiled
    # events.EventStepper._fly_slots' measurement-only slots, compiled: from slot s on, every
    # slot at which a filter's measurement is due (s - t_meas >= period; every member receives,
    # none degraded), before ``bound`` (the first GNC-046 evaluation due by the clock) and up to
    # t_end: the truth and the epoch's model from the plant's segment (pp = its _entry_args,
    # da rate, _chief_args; seg_t0, seg_x0), each due filter's update (as _update, drawing its
    # noise from noise[f] in order, used[f] of avail[f] counting: the filter's own generator's
    # next draws, drawn by the caller), then the regrown test of GNC-046
    # (CollisionRiskService.regrown through Navigation.sigma_exceeds' Frobenius bound): a slot
    # where the bound does not clear ``limits`` is measured and handed back ("pending") for the
    # Python duties of the slot. Filters' m0 (model params), tf, tm, p, x, bnd are updated in
    # place; out_s, out_p, out_upd: per committed slot, its time, each filter's P, whether it
    # was updated. chk: the members checking orbit_reached of a Transfer (every 60 s; targets,
    # tol, a_m, along: gnc.transfer_error's): a check slot is flown only where the checking
    # filters are measured (no predict), and one whose check may succeed is left pending.
    # Returns (slots committed, pending, next slot).
    # sc: the scalars (segment epoch, first slot, t_end, bound, next_nav, slot length,
    # measurement period, sigma's scale a, transfer_error's a_m and along-track factor); every
    # argument an array, so the call's dispatch is cheap (a tuple of generators costs ~30 us)
    seg_t0, s, t_end, bound, next_nav, slot, period, sig_a, a_m, along = (
        sc[0], sc[1], sc[2], sc[3], sc[4], sc[5], sc[6], sc[7], sc[8], sc[9])
    nf = p.shape[0]
    kmax = out_s.shape[0]
    k = 0
    m1 = np.empty(14)
    for f in range(nf):
        if np.isnan(bnd[f]):  # the squared Frobenius norm of P's RN block, as _update's
            b = 0.0
            for i in RN5:
                for j in RN5:
                    b += p[f, i, j] * p[f, i, j]
            bnd[f] = b
    while k < kmax:
        soonest = np.inf
        for f in range(nf):
            d = tm[f] + period
            if d < soonest:
                soonest = d
        checks = False
        for f in range(nf):
            checks = checks or chk[f]
        if checks:
            c60 = 60.0 * np.ceil((s - 1e-9) / 60.0)
            if c60 < soonest:
                soonest = c60
        at = s
        if soonest > s:
            at = next_nav + slot * np.ceil((soonest - next_nav) / slot - 1e-12)
        if at > t_end or at >= bound:
            return k, False, s  # (s: no duty before ``at``; the caller's loop goes on from s)
        check_slot = checks and at % 60.0 == 0.0
        if check_slot:
            for f in range(nf):
                if chk[f] and not at - tm[f] >= period:
                    return k, False, s  # a check that predicts its filter: the caller's
        for f in range(nf):
            if at - tm[f] >= period and used[f] >= avail[f]:
                return k, False, s  # (no draws left: the caller's)
        s = at
        tau = s - seg_t0
        ch = chief_at1(tau, pp[12], pp[13], pp[14], pp[15], pp[16], pp[17], pp[18], pp[19], pp[20],
                       pp[21], pp[22], pp[23])
        tr = propagate1(tau, seg_x0[0], seg_x0[1], seg_x0[2], seg_x0[3], seg_x0[4], seg_x0[5], pp[11],
                        pp[0], pp[1], pp[2], pp[3], pp[4], pp[5], pp[6], pp[7], pp[8], pp[9], pp[10])
        truth = np.empty(6)
        for i in range(6):
            truth[i] = tr[i]
        for i in range(9):
            m1[i] = pp[i]
        m1[9] = ch[1]
        m1[10] = ch[2]
        m1[11] = pp[11]
        m1[12] = ch[0]
        m1[13] = ch[5]
        pending = False
        for f in range(nf):
            if s - tm[f] >= period:
                step = s > tf[f]
                x1, p1, b = _update_jit(m0[f] if step else m1, m1, p[f], x[f], q[f], s - tf[f] if step else 0.0,
                                        r_sd, truth, noise[f, used[f]])
                used[f] += 1
                for i in range(6):
                    x[f, i] = x1[i]
                    for j in range(6):
                        p[f, i, j] = p1[i, j]
                bnd[f] = b
                tf[f] = s
                tm[f] = s
                for i in range(14):
                    m0[f, i] = m1[i]
                out_upd[f, k] = True
            else:
                out_upd[f, k] = False
            for i in range(6):
                for j in range(6):
                    out_p[f, k, i, j] = p[f, i, j]
            upper = np.sqrt(2.0 * np.sqrt(max(bnd[f], 0.0))) * sig_a
            if not upper * (1.0 + 1e-9) <= limits[f]:
                pending = True
            if check_slot and chk[f] and transfer_err(x[f], targets[f], a_m, along) <= tol[f]:
                pending = True
        out_s[k] = s
        k += 1
        if pending:
            return k, True, s
        s += slot
    return k, False, s


_update_jit = update
_fly.__qualname__ = f"fly_{MAPS_HASH}"
fly = numba.njit(cache=True, nogil=True)(_fly)


def _with_compiled_callees(fn, name: str, **callees):
    """``fn``'s own code with the global functions it calls bound to their compiled twins
    (``callees``): one source, run as Python by its module and compiled here (its cache file
    named with MAPS_HASH, as the kernels above)."""
    scope = dict(fn.__globals__)
    scope.update(callees)
    twin = types.FunctionType(fn.__code__, scope, fn.__name__, fn.__defaults__, fn.__closure__)
    twin.__qualname__ = f"{name}_{MAPS_HASH}"
    twin.__module__ = fn.__module__
    return twin


_rn_elements1 = numba.njit(cache=True, nogil=True)(rn_elements1_entries)
_secular_bounds = numba.njit(cache=True, nogil=True)(secular_bounds_entries)
#: GNC-046's clearance (safety.rn_margin_clear_core) compiled
clearance = numba.njit(cache=True, nogil=True)(_with_compiled_callees(
    rn_margin_clear_core, "rn_margin_clear_core", rn_elements1_entries=_rn_elements1,
    secular_bounds_entries=_secular_bounds))
