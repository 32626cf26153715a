"""Time-constrained periodic AFF sensor scheduling {T, N} (seed 002, Eqs. 21-24).

[AFF] Section III.B: a member with one AFF sensor measures one remote per time step; the
measurement control law mu picks which. Over a horizon the utility is (Eq. 21)
J_K = 1/K sum_k f(Y(k)), Y evolving by the information Riccati equation (Eq. 22)::

    Y(k+1) = (A Y(k)^-1 A^T + Q)^-1 + C(k)^T R(k)^-1 C(k)

For a periodic sequence mu_T of period T (Eq. 23) the utility is the mean of f over the
steady-state periodic solution (Eq. 24), with f(Y) = trace Y_ci (Eq. 20, ``weighting =
information``) or trace Y (``identity``, the unweighted case of Section III.C). The C_j are
the Jacobians of Eq. 7 at the *reference* relative positions (the paper: "the Jacobian of the
measurement function is evaluated at the formation reference states").

The switching constraint: the sensor stays on a target for at least ``dwell`` = N steps, T/N
an integer. A sequence is a cyclic list of runs, each of length >= N. The search
(:func:`optimise`) is an integer steepest ascent (Ref. 7's "integer gradient search"): from a
start sequence, evaluate every neighbour - one run retargeted, or one boundary between runs
moved by one step (both runs staying >= N long) - and move to the best while J improves;
restarts from the round-robin sequence and from seeded random ones.

The periodic steady state (:func:`steady_state`) is computed in covariance form (the Kalman
dual of Eq. 22) by Hewer's iteration with Smith's doubling (see there), warm-started from the
last solution (neighbouring sequences have nearby steady states); the information matrices
are formed once, at the end.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import aff
from .centre import lam_sum


@dataclass
class Problem:
    """One member's scheduling problem: dynamics, noise and the N-1 measurement matrices."""

    a: np.ndarray
    q: np.ndarray
    c: list[np.ndarray]
    r: np.ndarray
    dim: int
    weighting: str = "information"
    q_weight: float = 1.0

    @classmethod
    def from_geometry(cls, rel_positions: np.ndarray, a: np.ndarray, q: np.ndarray, r: np.ndarray,
                      weighting: str = "information", q_weight: float = 1.0) -> Problem:
        """``rel_positions`` (N-1, dim): reference positions of the remotes relative to i."""
        n_remote, dim = rel_positions.shape
        x = np.zeros(n_remote * 2 * dim)
        for j, p in enumerate(rel_positions):
            x[j * 2 * dim:j * 2 * dim + dim] = p
        cs = [aff.stack_jacobian(x, j, dim) for j in range(n_remote)]
        return cls(a, q, cs, r, dim, weighting, q_weight)

    @property
    def n_remote(self) -> int:
        return len(self.c)


def _period(prob: Problem, seq: Sequence[int], p: np.ndarray
            ) -> tuple[list[np.ndarray], np.ndarray, np.ndarray]:
    """One period of the Riccati recursion from ``p``: the updated covariances, and the
    closed-loop transition Phi and accumulated noise W of the period with those gains
    (Joseph form: P_end = Phi P Phi^T + W for the frozen gains)."""
    a, q, r = prob.a, prob.q, prob.r
    n = a.shape[0]
    phi = np.eye(n)
    w = np.zeros((n, n))
    out: list[np.ndarray] = []
    for j in seq:
        p = a @ p @ a.T + q
        c = prob.c[j]
        pc = p @ c.T
        k = np.linalg.solve(c @ pc + r, pc.T).T
        p = p - k @ pc.T
        p = 0.5 * (p + p.T)
        out.append(p)
        ikc = np.eye(n) - k @ c
        f = ikc @ a
        phi = f @ phi
        w = f @ w @ f.T + ikc @ q @ ikc.T + k @ r @ k.T
    return out, phi, w


def _stein(phi: np.ndarray, w: np.ndarray, max_doublings: int = 64) -> np.ndarray:
    """X = Phi X Phi^T + W for a stable Phi, by Smith's doubling."""
    x, f = w.copy(), phi.copy()
    for _ in range(max_doublings):
        x = x + f @ x @ f.T
        f = f @ f
        if np.abs(f).max() < 1e-18:
            break
    return 0.5 * (x + x.T)


def steady_state(prob: Problem, seq: Sequence[int], p_start: np.ndarray | None = None,
                 tol: float = 1e-10, max_iter: int = 60) -> tuple[list[np.ndarray], np.ndarray]:
    """The periodic steady-state updated covariances P(k) (k = 0..T-1) of Eq. 22 for the
    periodic sequence ``seq``; returns (covariances, covariance at the period's start).

    Plain iteration of Eq. 22 converges at the rate of the slowest filter mode (thousands of
    periods here: 2 cm, 1 arcsec against 1 uN on 50 kg); instead, Hewer's iteration: freeze the
    period's gains, solve the period's Stein equation P = Phi P Phi^T + W exactly (Smith's
    doubling), recompute the gains from that P, until P changes by < ``tol`` relatively
    (quadratic convergence; the plain recursion's fixed point is the same)."""
    n = prob.a.shape[0]
    p = np.eye(n) * 1e2 if p_start is None else p_start.copy()
    for _ in range(3 if p_start is None else 0):  # a few plain periods: gains that stabilise
        _, _, _ = out_phi_w = _period(prob, seq, p)
        p = out_phi_w[0][-1]
    out, phi, w = _period(prob, seq, p)
    for _ in range(max_iter):
        p_new = _stein(phi, w)
        done = np.abs(p_new - p).max() <= tol * np.abs(p_new).max()
        p = p_new
        out, phi, w = _period(prob, seq, p)
        if done:
            break
    return out, out[-1]


def utility(prob: Problem, covs: list[np.ndarray]) -> float:
    """J_infinity of Eq. 24: mean over the period of trace Y_ci (Eq. 20) or trace Y."""
    s = 2 * prob.dim
    n_remote = prob.n_remote
    vals = []
    for p in covs:
        y = np.linalg.inv(p)
        if prob.weighting.startswith("information"):
            vals.append((1 + prob.q_weight / n_remote) ** 2 * float(np.trace(lam_sum(y, n_remote, s))))
        else:
            vals.append(float(np.trace(y)))
    return float(np.mean(vals))


def runs(seq: Sequence[int]) -> list[tuple[int, int]]:
    """Cyclic runs (target, length) of a sequence (rotated so a run starts at index 0)."""
    seq = list(seq)
    t = len(seq)
    if all(x == seq[0] for x in seq):
        return [(seq[0], t)]
    start = next(k for k in range(t) if seq[k] != seq[k - 1])
    rot = seq[start:] + seq[:start]
    out: list[tuple[int, int]] = []
    for x in rot:
        if out and out[-1][0] == x:
            out[-1] = (x, out[-1][1] + 1)
        else:
            out.append((x, 1))
    return out


def valid(seq: Sequence[int], dwell: int) -> bool:
    return all(length >= dwell for _, length in runs(seq)) or len(set(seq)) == 1


def _from_runs(rs: list[tuple[int, int]]) -> list[int]:
    return [x for x, length in rs for _ in range(length)]


def neighbours(seq: Sequence[int], dwell: int, n_remote: int) -> list[list[int]]:
    """Sequences one move away: a run retargeted, or a run boundary moved by one step."""
    rs = runs(seq)
    out: list[list[int]] = []
    for k, (x, length) in enumerate(rs):
        for y in range(n_remote):
            if y != x:
                cand = list(rs)
                cand[k] = (y, length)
                out.append(_from_runs(cand))
    if len(rs) > 1:
        for k in range(len(rs)):
            nxt = (k + 1) % len(rs)
            (x, lx), (y, ly) = rs[k], rs[nxt]
            for d in (1, -1):
                if lx + d >= dwell and ly - d >= dwell:
                    cand = list(rs)
                    cand[k], cand[nxt] = (x, lx + d), (y, ly - d)
                    out.append(_from_runs(cand))
    return [c for c in out if valid(c, dwell)]


@dataclass
class Result:
    sequence: list[int]
    utility: float
    evaluations: int


def optimise(prob: Problem, period: int, dwell: int = 1, restarts: int = 2, seed: int = 0,
             start: Sequence[int] | None = None, max_iter: int = 200) -> Result:
    """The best periodic sequence of length ``period`` with minimum dwell ``dwell``
    (``period`` / ``dwell`` an integer) by integer steepest ascent with restarts."""
    if period % dwell:
        raise ValueError(f"T = {period} is not a multiple of N = {dwell}")
    blocks = period // dwell
    rng = np.random.default_rng(seed)
    starts: list[list[int]] = []
    if start is not None:
        starts.append(list(start))
    starts.append([k % prob.n_remote for k in range(blocks) for _ in range(dwell)])
    for _ in range(restarts):
        starts.append([int(b) for b in rng.integers(prob.n_remote, size=blocks) for _ in range(dwell)])
    best: Result | None = None
    evals = 0
    p_warm: np.ndarray | None = None
    for seq in starts:
        covs, p_warm = steady_state(prob, seq, p_warm)
        cur = utility(prob, covs)
        evals += 1
        for _ in range(max_iter):
            top, top_seq, top_p = cur, None, None
            for cand in neighbours(seq, dwell, prob.n_remote):
                covs, pc = steady_state(prob, cand, p_warm)
                u = utility(prob, covs)
                evals += 1
                if u > top * (1 + 1e-12):
                    top, top_seq, top_p = u, cand, pc
            if top_seq is None:
                break
            seq, cur, p_warm = top_seq, top, top_p
        if best is None or cur > best.utility:
            best = Result(list(seq), cur, 0)
    assert best is not None
    best.evaluations = evals
    return best


def repeat_each(seq: Sequence[int], times: int) -> list[int]:
    """{T/N, 1} -> {T, N}: each measurement repeated N times."""
    return [x for x in seq for _ in range(times)]


def shares(seq: Sequence[int], n_remote: int) -> np.ndarray:
    """Fraction of the period spent on each remote."""
    return np.bincount(np.asarray(seq), minlength=n_remote) / len(seq)
