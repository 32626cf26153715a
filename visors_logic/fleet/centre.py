"""The information-weighted virtual centre of each member (seed 002, Eqs. 13-20).

[AFF] Section III.A: the virtual centre is the state that minimises a weighted squared error
of the formation (Ref. 13, Tillerson et al.); relative to member i::

    x_ci* = argmin e_i^T W_i e_i,  e_ii = x_ci + r_ic,  e_ji = x_ci - (x_ji - r_jc)   (Eqs. 13-15)
    W_i = diag(Q_i, Y_i)                                                             (Eq. 16)

e_ii is "where i should be minus where it is", seen from i: with x_ci = x_c - x_i and r_ic
the reference of i in the centre frame. Setting the gradient to zero gives, with
S = Lambda^T Y_i Lambda = sum_jk [Y_i]_jk (Lambda stacks N-1 identities)::

    x_ci = (Q_i + S)^-1 (Lambda^T Y_i (x_i - r_ri) - Q_i r_ic)                       (Eq. 17)
    Y_ci = (Q_i + S) S^-1 (Q_i + S)                                                   (Eq. 18)
    Q_i  = q_i / (N-1) S   =>   Y_ci = (1 + q_i/(N-1))^2 S                           (Eqs. 19-20)

Sign: Eq. 17 as printed has "+ Q_i r_ic"; the minimiser of Eq. 13 with e_ii = x_ci + r_ic
(Eq. 15) has "- Q_i r_ic" (``tests/fleet/test_centre.py`` checks :func:`local_centre` against
a brute-force weighted least-squares solve of Eq. 13). With q_i -> infinity member i is a
leader (x_ci = -r_ic, its local error is always zero: it never maneuvers); q_i = 0 makes it a
pure follower of the remote estimates.

``weighting``: ``information`` (W_i = Y_i, the "weighted" cases of Fig. 7) or ``identity``
(W_i = I with Q_i = q_i I, the "unweighted" cases; q_i = 1 makes W_i = I exactly, and the
local centre is then the plain mean of the N members' offsets from their references).
``information_decoupled`` (batched :func:`local_centres` only): W_i = Y_i without the entries
that couple a position with a velocity. Finding (``tests/fleet/test_fig7.py``): with the full
Y_i of Eq. 16 the closed loop of Section III.C diverges (8 spacecraft, 12 h: errors of km),
because Y_i's position-velocity cross-information turns the spread of the remotes' *position*
offsets (metres) into a centre *velocity* (cm/s) that every controller then matches; without
the cross terms the formation holds, with a larger error than W_i = I (the paper's
"trade off between the robustness of the information weighted virtual center versus the
performance of the unweighted").

``mask`` restricts the remote terms to some members (zero weight on the others: the simple
leader-follower case, where a follower uses the leader only; the fixed n-sensor case, where a
member uses the remotes it senses).

For noiseless relative states every member's local centre, taken to inertial coordinates
(x_i + x_ci), is the same point, the centralised centre of Ref. 13 (:func:`central_centre`),
when all members use the same weights ([AFF] Section III.A, first observation of Ref. 7).
"""
from __future__ import annotations

import math

import numpy as np


def lam_sum(m: np.ndarray, n_remote: int, s: int) -> np.ndarray:
    """Lambda^T M Lambda = the sum of the s x s blocks of M."""
    return m.reshape(n_remote, s, n_remote, s).sum(axis=(0, 2))


def local_centre(x_stack: np.ndarray, info: np.ndarray | None, r_local: np.ndarray, r_remote: np.ndarray,
                 weighting: str = "information", q: float = 1.0, mask: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(x_ci, Y_ci) of Eqs. 17-18 for member i.

    ``x_stack``: the stacked relative estimate (N-1 blocks of size s = 2 dim); ``info``: Y_i
    (needed for ``information``); ``r_local`` (s,), ``r_remote`` (N-1, s): reference states in
    the centre frame; ``mask`` (N-1,) bool: remotes that count.
    """
    s = len(r_local)
    n_remote = len(r_remote)
    dev = x_stack - r_remote.reshape(-1)  # x_ji - r_jc
    if weighting == "information":
        if info is None:
            raise ValueError("information weighting needs Y_i")
        w = info
        if mask is not None:
            keep = np.repeat(mask, s).astype(float)
            w = w * np.outer(keep, keep)
        big_s = lam_sum(w, n_remote, s)
        rhs = (w @ dev).reshape(n_remote, s).sum(axis=0)  # Lambda^T W (x_i - r_ri)
    elif weighting == "identity":
        blocks = dev.reshape(n_remote, s)
        if mask is not None:
            blocks = blocks[mask]
        big_s = len(blocks) * np.eye(s)
        rhs = blocks.sum(axis=0)
    else:
        raise ValueError(f"unknown weighting {weighting!r}")
    if math.isinf(q):
        return -r_local.copy(), np.full((s, s), np.inf)
    if weighting == "information":
        qm = q / n_remote * big_s
    else:
        qm = q * np.eye(s)
    tot = qm + big_s
    xc = np.linalg.solve(tot, rhs - qm @ r_local)
    try:
        yc = tot @ np.linalg.solve(big_s, tot)
    except np.linalg.LinAlgError:
        yc = np.full((s, s), np.nan)
    return xc, 0.5 * (yc + yc.T)


def local_error(xc: np.ndarray, r_local: np.ndarray) -> np.ndarray:
    """e_ii = x_ci + r_ic (Eq. 15): where member i should move, from its own centre."""
    return xc + r_local


def remote_errors(xc: np.ndarray, x_stack: np.ndarray, r_remote: np.ndarray) -> np.ndarray:
    """e_ji = x_ci - (x_ji - r_jc) (Eq. 15) for every remote: (N-1, s)."""
    return xc[None, :] - (x_stack.reshape(len(r_remote), -1) - r_remote)


def centre_cost(xc: np.ndarray, x_stack: np.ndarray, r_local: np.ndarray, r_remote: np.ndarray,
                positions_only: bool = True) -> float:
    """The unweighted centre cost e_i^T e_i of Eq. 13 (positions only by default): the paper's
    formation-break signal ("if this cost gets large, the formation can be considered to have
    failed", Section III.C)."""
    e = np.vstack([local_error(xc, r_local)[None, :], remote_errors(xc, x_stack, r_remote)])
    if positions_only:
        e = e[:, : e.shape[1] // 2]
    return float((e * e).sum())


def central_centre(states: np.ndarray, refs: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """The centralised virtual centre of Ref. 13 in inertial coordinates: the (weighted) mean of
    x_j - r_jc over all members; ``states``, ``refs`` (N, s), ``weights`` (N,)."""
    dev = states - refs
    if weights is None:
        return dev.mean(axis=0)
    return (weights[:, None] * dev).sum(axis=0) / weights.sum()


def own_authority(weighting: str, q: np.ndarray, n_used: np.ndarray, n_remote: int) -> np.ndarray:
    """g_i = (Q_i + S)^-1 S (a scalar here): how much of member i's own displacement shows in
    its local error e_ii, the centre of Eq. 17 moving with it by the rest (see
    :mod:`.control`). ``q`` (N,) (inf = leader: g = 1, it never maneuvers), ``n_used`` (N,):
    the remotes each member's centre uses (``mask``). W_i = I: Q_i = q_i I, S = n I, so
    g = n / (n + q); W_i = Y_i with Q_i of Eq. 19: Q_i = q_i/(N-1) S, so g = (N-1)/(N-1+q_i)."""
    q = np.asarray(q, dtype=float)
    finite = np.where(np.isinf(q), 0.0, q)
    if weighting == "identity":
        g = np.asarray(n_used, dtype=float) / np.maximum(n_used + finite, 1e-300)  # leader: 0/0
    else:
        g = np.full(len(q), float(n_remote)) / (n_remote + finite)
    return np.where(np.isinf(q), 1.0, g)


def _decouple_mask(n_remote: int, s: int) -> np.ndarray:
    """1 where an entry of Y couples two positions or two velocities, 0 where it couples a
    position with a velocity."""
    kind = np.tile(np.arange(s) >= s // 2, n_remote)
    return (kind[:, None] == kind[None, :]).astype(float)


def local_centres(x: np.ndarray, info: np.ndarray, r_local: np.ndarray, r_remote: np.ndarray,
                  weighting: str, q: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """:func:`local_centre` for every member at once: ``x`` (N, n), ``info`` (N, n, n),
    ``r_local`` (N, s), ``r_remote`` (N, N-1, s), ``q`` (N,) (inf = leader), ``mask``
    (N, N-1) bool or None. Returns x_ci (N, s)."""
    m, n_remote, s = r_remote.shape
    dev = x.reshape(m, n_remote, s) - r_remote
    keep = np.ones((m, n_remote)) if mask is None else mask.astype(float)
    eye = np.eye(s)
    if weighting in ("information", "information_decoupled"):
        kk = np.repeat(keep, s, axis=1)
        w = info * kk[:, :, None] * kk[:, None, :]
        if weighting == "information_decoupled":
            w = w * _decouple_mask(n_remote, s)
        big_s = w.reshape(m, n_remote, s, n_remote, s).sum(axis=(1, 3))
        rhs = np.einsum("mij,mj->mi", w, dev.reshape(m, -1)).reshape(m, n_remote, s).sum(axis=1)
        finite_q = np.where(np.isinf(q), 0.0, q)
        qm = (finite_q / n_remote)[:, None, None] * big_s
    elif weighting == "identity":
        big_s = keep.sum(axis=1)[:, None, None] * eye
        rhs = (keep[:, :, None] * dev).sum(axis=1)
        qm = np.where(np.isinf(q), 0.0, q)[:, None, None] * eye
    else:
        raise ValueError(f"unknown weighting {weighting!r}")
    leaders = np.isinf(q)
    tot = qm + big_s
    tot[leaders] = eye  # overridden below; keeps the batched solve regular
    xc = np.linalg.solve(tot, (rhs - np.einsum("mij,mj->mi", qm, r_local))[:, :, None])[:, :, 0]
    xc[leaders] = -r_local[leaders]
    return xc
