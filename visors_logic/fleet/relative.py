"""The double-integrator relative model of each member (seed 002, Eqs. 2-4) and its forces.

[AFF] Section III: "over short time horizons, each spacecraft is approximately governed by
second order dynamics" (Ref. 12, Scharf et al., on the validity of the double integrator in
deep space). For member i the state is the stack of the N-1 relative states
x_ji = x_j - x_i (Eq. 3), each position and velocity in ``dim`` = 2 (the paper's 2D case,
Fig. 7, e in R^4) or 3 axes; the dynamics are block diagonal (Eq. 4)::

    x_i(k+1) = A x_i(k) + B_u u_i(k) + B_w w_i(k)                                  (Eq. 2)

Ordering: each block is [position (dim), velocity (dim)], not the paper's interleaved
[x1, x1', x2, x2', ...]; the matrices are the same up to that permutation.

Noise: w_ji = w_j - w_i, so with independent per-member white accelerations of variance s^2
the relative noises of member i are *correlated* through its own w_i:
cov(w_ji, w_ki) = s^2 (delta_jk + 1). :func:`process_cov` builds that full covariance (the
paper writes "Q" and a block-diagonal B_w; its Eq. 17 sums the off-diagonal blocks of Y_i,
which are non-zero exactly because of this coupling and of measurements through common
states).

Forces (:class:`Disturbances`, [AFF] Section III.C): a constant bias per member (each axis
uniform in 20-25 uN) and white noise of 1 uN per axis, redrawn every tick.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def block(dim: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of one double integrator over ``dt``: state [p, v], input an acceleration."""
    eye = np.eye(dim)
    a = np.block([[eye, dt * eye], [np.zeros((dim, dim)), eye]])
    b = np.vstack([0.5 * dt * dt * eye, dt * eye])
    return a, b


def stacked(n_remote: int, dim: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Block-diagonal (A, B_u) of Eq. 4 for ``n_remote`` = N-1 relative states."""
    a, b = block(dim, dt)
    eye = np.eye(n_remote)
    return np.kron(eye, a), np.kron(eye, b)


def process_cov(n_remote: int, dim: int, period_s: float, tick_s: float, sigma_acc: float,
                correlated: bool = True) -> np.ndarray:
    """Discrete process covariance of the stacked relative state over ``period_s``, the
    per-member acceleration noise (std ``sigma_acc`` m/s^2 per axis) being white and held over
    each tick of ``tick_s`` (as the truth draws it). ``correlated``: the common-w_i coupling
    (see the module docstring); False: the paper's block-diagonal reading."""
    steps = max(1, round(period_s / tick_s))
    a1, b1 = block(dim, tick_s)
    one = np.zeros((2 * dim, 2 * dim))
    phi = np.eye(2 * dim)
    for _ in range(steps):  # sum over ticks of Phi^k B B^T Phi^kT
        g = phi @ b1
        one += g @ g.T
        phi = a1 @ phi
    one *= sigma_acc**2
    # relative: each relative noise is w_j - w_i: variance 2 s^2, covariance s^2 across j
    mix = np.eye(n_remote) + (np.ones((n_remote, n_remote)) if correlated else np.eye(n_remote))
    return np.kron(mix, one)


def control_effect(u_ticks: np.ndarray, dim: int, tick_s: float) -> np.ndarray:
    """Exact effect [dp, dv] of accelerations held over consecutive ticks, ``u_ticks`` of shape
    (ticks, ..., dim), on a double integrator at the end of the ticks: (..., 2 dim)."""
    k = u_ticks.shape[0]
    w = ((k - 1 - np.arange(k)) + 0.5) * tick_s * tick_s  # remaining time * dt + dt^2/2
    dp = np.tensordot(w, u_ticks, axes=(0, 0))
    dv = u_ticks.sum(axis=0) * tick_s
    return np.concatenate([dp, dv], axis=-1)


def relative_stack(states: np.ndarray, i: int) -> np.ndarray:
    """x_i of Eq. 3 from absolute states (N, 2 dim): the N-1 rows x_j - x_i, j != i, flattened."""
    rel = np.delete(states, i, axis=0) - states[i]
    return rel.reshape(-1)


@dataclass
class Disturbances:
    """Per-member constant bias and white noise forces (N) of [AFF] Section III.C."""

    bias_n: np.ndarray  # (N, dim)
    noise_n: float
    mass_kg: float

    @classmethod
    def draw(cls, n: int, dim: int, rng: np.random.Generator, bias_range_n: tuple[float, float] = (20e-6, 25e-6),
             noise_n: float = 1e-6, mass_kg: float = 50.0) -> Disturbances:
        lo, hi = bias_range_n
        return cls(rng.uniform(lo, hi, size=(n, dim)), noise_n, mass_kg)

    def accel(self, rng: np.random.Generator) -> np.ndarray:
        """This tick's disturbance accelerations (N, dim), m/s^2."""
        noise = rng.normal(0.0, self.noise_n, size=self.bias_n.shape) if self.noise_n > 0 else 0.0
        return (self.bias_n + noise) / self.mass_kg
