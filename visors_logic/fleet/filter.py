"""The extended information filter of each member (seed 002, Eqs. 8-12).

[AFF] Section III: each spacecraft i keeps estimates of its N-1 relative states with an
extended information filter (Ref. 14, Mutambara), the dual of the EKF, whose state is the
information vector y = Y x and the information matrix Y = P^-1 (Eq. 8)::

    y(k|k-1) = Y(k|k-1) [A x(k-1|k-1) + B_u u_i(k)]                               (Eq. 9)
    Y(k|k-1) = (A Y(k-1|k-1)^-1 A^T + Q)^-1                                        (Eq. 10)
    y(k|k)   = y(k|k-1) + C_j^T R^-1 [z(k) - h(x(k|k-1), j) + C_j x(k|k-1)]       (Eq. 11)
    Y(k|k)   = Y(k|k-1) + C_j^T R^-1 C_j                                           (Eq. 12)

(Eq. 10 as printed has Y(k|k-1) on both sides; the prior is Y(k-1|k-1).) C_j is the Jacobian
of Eq. 7 at the prediction. The control term B_u u_i is the exact effect of the *broadcast*
thrust profiles of i and every remote over the filter period (assumption 4 of Section III:
"thrust maneuvers at each spacecraft are transmitted ... to all other spacecraft"), from
:func:`visors_logic.fleet.relative.control_effect`. Several sensors (n > 1, Section III.C)
are several updates (Eqs. 11-12) in one step.

Each update also records the normalised innovation squared NIS = nu^T S^-1 nu with
S = C P C^T + R, per remote: the input of the innovation monitor (:mod:`.monitor`). The NIS
is chi-square only where the linearised Eq. 7 holds over the prediction's spread. The azimuth
is singular on the pole of the frame (the remote straight above or below, elevation +-90 deg):
its second-order term is 1/2 sigma_xy^2 / rho^2 rad, with sigma_xy^2 the predicted horizontal
position variance and rho the horizontal distance. ``linear_ok`` marks each update where that
term is at most the sensor's angle sigma. Where the term exceeds a tenth of that sigma the
update adds its square to the angles' noise (R + diag(0, l^2, l^2)); everywhere else it is
Eqs. 11-12 with R as is. Why: a remote 1.3 m off the pole of a 106 m baseline (elevation
89.4 deg, in a 16-member layout) was updated overconfidently from a 7 cm prior, and its
next innovation's NIS was 140 (the azimuth 360 sigma off, its S ten times too small). That
single outlier held the window's mean over the alarm threshold: a false alarm on a healthy
member. The innovation monitor also takes only the linear updates (``linear_ok``).

Cost per update (predict + one measurement, 3D), ``benchmarks/bench_fleet.py`` on the shared
2-core machine (results/fleet.json): 0.12 ms (N = 2), 0.14 ms (4), 0.47 ms (8), 1.7 ms (16, a
90 x 90 information matrix) with single-threaded BLAS; 41 ms for N = 16 with numpy's default
BLAS threads (65 ms when the machine was busier), hence :func:`visors_logic.fleet.sim.run`
pins BLAS to one thread. The one inversion of Eq. 10 is O(N^3); the rest is O(N^2) per member.
"""
from __future__ import annotations

import numpy as np

from . import aff
from .aff import h_batch, jacobian_batch


def _sym_inv(m: np.ndarray) -> np.ndarray:
    out = np.linalg.inv(m)
    return 0.5 * (out + out.T)


#: The angles' second-order term is added to their noise where it exceeds this fraction of the
#: sensor's angle sigma (below it the update is Eqs. 11-12 with R as is; see the module docstring).
LINEARISATION_FLOOR = 0.1


def angle_linearisation(var_xy: np.ndarray, rho2: np.ndarray) -> np.ndarray:
    """Eq. 7's azimuth second-order term, rad: 1/2 sigma_xy^2 / rho^2 for the prediction's
    horizontal position variance ``var_xy`` at horizontal distance squared ``rho2``."""
    return 0.5 * var_xy / rho2


def angle_noise(r_cov: np.ndarray, lin: np.ndarray, angle_sigma: float, dim: int) -> np.ndarray | None:
    """R + diag(0, l^2, l^2) per update where ``lin`` (M,) exceeds the floor; None where no
    update needs it (then R as is)."""
    extra = np.where(lin > LINEARISATION_FLOOR * angle_sigma, lin, 0.0)
    if not extra.any():
        return None
    out = np.broadcast_to(r_cov, (len(lin),) + r_cov.shape).copy()
    out[:, np.arange(1, dim), np.arange(1, dim)] += (extra ** 2)[:, None]
    return out


class InformationFilter:
    """EIF over the stacked relative state of one member (Eqs. 8-12).

    ``Y`` and ``y`` are the filter's state, updated by Eqs. 9-12 as written. The covariance
    ``P`` = Y^-1 is carried along (updated by the Woodbury identity after Eq. 12, whose inverse
    is of the dim x dim innovation covariance only), so each step costs one inversion of the
    predicted covariance (Eq. 10) instead of two.
    """

    def __init__(self, a: np.ndarray, q: np.ndarray, r_cov: np.ndarray, dim: int,
                 x0: np.ndarray, p0: np.ndarray, linearisation: bool = True):
        self.a, self.q, self.dim = a, q, dim
        self.r_cov = r_cov
        self.r_inv = np.linalg.inv(r_cov) if r_cov.any() else None
        self.linearisation = linearisation  # False: Eqs. 11-12 with R as printed, always
        self.angle_sigma = float(np.sqrt(r_cov[1, 1]))
        self.linear_ok = True  # the last update's linearisation held (module docstring)
        self._p = 0.5 * (p0 + p0.T)
        self.Y = _sym_inv(p0)
        self.y = self.Y @ x0
        self._x: np.ndarray | None = x0.copy()
        self.n_remote = len(x0) // (2 * dim)
        self.nis = np.full(self.n_remote, np.nan)  # last NIS per remote slot
        self.updates = 0

    @property
    def x(self) -> np.ndarray:
        """The estimate x = Y^-1 y."""
        if self._x is None:
            self._x = self._p @ self.y
        return self._x

    @property
    def P(self) -> np.ndarray:
        """The covariance Y^-1."""
        return self._p

    def predict(self, control: np.ndarray | None = None) -> None:
        """Eqs. 9-10; ``control`` = B_u u_i (the stacked effect of the broadcast thrust)."""
        x = self.a @ self.x
        if control is not None:
            x = x + control
        p = self.a @ self._p @ self.a.T + self.q  # (A Y^-1 A^T + Q), inverted by Eq. 10
        self._p = 0.5 * (p + p.T)
        self.Y = _sym_inv(self._p)
        self.y = self.Y @ x  # Eq. 9
        self._x = x

    def update(self, slot: int, z: np.ndarray) -> float:
        """Eqs. 11-12 for a measurement ``z`` of the remote in ``slot``; returns its NIS
        (nu^T S^-1 nu, S = C P C^T + R, with the predicted P)."""
        if self.r_inv is None:
            raise ValueError("a noiseless sensor has no information form: give a small R")
        x = self.x
        s = 2 * self.dim
        blk = slice(slot * s, (slot + 1) * s)
        cj = aff.jacobian(x[slot * s:slot * s + self.dim])
        nu = aff.wrap_innovation(z - aff.h(x[slot * s:slot * s + self.dim]))
        i0 = slot * s
        lin = angle_linearisation(np.array([self._p[i0, i0] + self._p[i0 + 1, i0 + 1]]),
                                  np.array([x[i0] ** 2 + x[i0 + 1] ** 2]))
        self.linear_ok = bool(lin[0] <= self.angle_sigma)
        r_cov, r_inv = self.r_cov, self.r_inv
        wide = angle_noise(self.r_cov, lin, self.angle_sigma, self.dim) if self.linearisation else None
        if wide is not None:
            r_cov = wide[0]
            r_inv = np.linalg.inv(r_cov)
        # Eqs. 11-12: C_j touches one block of the stacked state
        ctr = cj.T @ r_inv  # (s, dim)
        self.y[blk] += ctr @ (nu + cj @ x[blk])
        self.Y[blk, blk] += ctr @ cj
        # the covariance and the NIS (Woodbury: P - P C^T S^-1 C P)
        pc = self._p[:, blk] @ cj.T  # (n, dim)
        s_mat = cj @ pc[blk, :] + r_cov
        s_inv = np.linalg.inv(s_mat)
        nis = float(nu @ s_inv @ nu)
        self._p = self._p - pc @ s_inv @ pc.T
        self._x = x + pc @ (s_inv @ nu)
        self.nis[slot] = nis
        self.updates += 1
        return nis


class FilterBank:
    """The N members' filters of one fleet, batched: the same Eqs. 9-12 as
    :class:`InformationFilter` (``tests/fleet/test_filter.py`` checks they agree to rounding),
    each numpy call acting on all members at once (arrays (N, n) and (N, n, n))."""

    def __init__(self, a: np.ndarray, q: np.ndarray, r_cov: np.ndarray, dim: int,
                 x0: np.ndarray, p0: np.ndarray, linearisation: bool = True):
        self.a, self.q, self.dim = a, q, dim
        self.r_cov = r_cov
        self.r_inv = np.linalg.inv(r_cov)
        self.linearisation = linearisation
        m = x0.shape[0]
        self.P = np.broadcast_to(0.5 * (p0 + p0.T), (m,) + p0.shape).copy()
        self.Y = np.linalg.inv(self.P)
        self.x = x0.copy()
        self.y = np.einsum("mij,mj->mi", self.Y, self.x)
        self.n = x0.shape[1]
        self.m = m
        self.updates = 0
        self.angle_sigma = float(np.sqrt(r_cov[1, 1]))  # rad (Eq. 7's azimuth)
        self.linear_ok = np.ones(m, dtype=bool)  # per member: the last update's linearisation held

    def predict(self, control: np.ndarray) -> None:
        """Eqs. 9-10 for every member; ``control`` (N, n)."""
        a = self.a
        self.x = self.x @ a.T + control
        p = a @ self.P @ a.T + self.q
        self.P = 0.5 * (p + np.swapaxes(p, 1, 2))
        self.Y = np.linalg.inv(self.P)
        self.y = np.einsum("mij,mj->mi", self.Y, self.x)

    def update(self, slots: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Eqs. 11-12: member k measures the remote in ``slots[k]`` (value ``z[k]``); slot -1 =
        no measurement. Returns the NIS per member (nan where none)."""
        s = 2 * self.dim
        take = np.flatnonzero(slots >= 0)
        nis = np.full(self.m, np.nan)
        if not len(take):
            return nis
        idx = slots[take, None] * s + np.arange(s)[None, :]  # (M, s) columns of each block
        rows = take[:, None]
        xb = self.x[rows, idx]  # (M, s)
        cj = jacobian_batch(xb[:, :self.dim])  # (M, dim, s)
        # the angles' second-order term over the prediction's horizontal spread (module docstring)
        var_xy = self.P[take, idx[:, 0], idx[:, 0]] + self.P[take, idx[:, 1], idx[:, 1]]
        rho2 = xb[:, 0] ** 2 + xb[:, 1] ** 2
        lin = angle_linearisation(var_xy, rho2)
        self.linear_ok[:] = True
        self.linear_ok[take] = lin <= self.angle_sigma
        nu = z[take] - h_batch(xb[:, :self.dim])
        nu[:, 1:] = (nu[:, 1:] + np.pi) % (2 * np.pi) - np.pi
        r_cov, r_inv = self.r_cov, self.r_inv
        wide = angle_noise(self.r_cov, lin, self.angle_sigma, self.dim) if self.linearisation else None
        if wide is not None:  # an overconfident update near the pole misleads the next ones
            r_cov, r_inv = wide, np.linalg.inv(wide)
        ctr = np.swapaxes(cj, 1, 2) @ r_inv  # (M, s, dim)
        self.y[rows, idx] += np.einsum("msd,md->ms", ctr, nu + np.einsum("mds,ms->md", cj, xb))
        self.Y[take[:, None, None], idx[:, :, None], idx[:, None, :]] += ctr @ cj
        pcols = self.P[take[:, None, None], np.arange(self.n)[None, :, None], idx[:, None, :]]  # (M, n, s)
        pc = pcols @ np.swapaxes(cj, 1, 2)  # (M, n, dim)
        pc_blk = pc[np.arange(len(take))[:, None], idx, :]  # (M, s, dim)
        s_inv = np.linalg.inv(cj @ pc_blk + r_cov)
        nis[take] = np.einsum("md,mde,me->m", nu, s_inv, nu)
        self.P[take] -= pc @ s_inv @ np.swapaxes(pc, 1, 2)
        self.x[take] += np.einsum("mnd,md->mn", pc, np.einsum("mde,me->md", s_inv, nu))
        self.updates += len(take)
        return nis
