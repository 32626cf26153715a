"""Thrust-limited formation keeping: fire when the local error leaves its ellipsoid (seed 002).

[AFF] Section III: "an optimal controller (minimum time or minimum fuel) based on thrust
limited (u in {-U_max, 0, U_max}) propulsion is activated when the local error state e_ii
reaches the boundary of an error ellipsoid, with switch times for the control defined as a
function of starting and end points of the state error." Section III.C (Fig. 7): 1 mN
thrusters on each axis, e_max = 1 m on each axis and edot_max = 0 (the ellipsoid bounds the
position error only; the maneuver ends at zero error and zero error rate).

Here: the minimum-time bang-bang maneuver of each axis's double integrator s'' = u, |u| <= a,
from s = -e (the member's offset from its slot), s' = -e' to the origin, computed once when
sum_k (e_k / e_max_k)^2 > 1 and flown open loop to its end (the plan is broadcast, assumption 4
of Section III). Switch times (:func:`min_time_profile`): with sigma = s + s'|s'|/(2a) > 0,
u = -a for t1 = (s' + sqrt(s'^2/2 + a s))/a then +a for t2 = sqrt(s'^2/2 + a s)/a (mirrored
for sigma < 0).

Authority on the local error: member i's own thrust moves its local centre too. With the
centre of Eq. 17, shifting member i by delta shifts every relative state x_ji by -delta, so
x_ci moves by -(Q_i + S)^-1 S delta and e_ii = x_ci + r_ic (Eq. 15) by the same: the error
obeys e_ii'' = -g_i u_i + (biases, other members' thrust), g_i = (Q_i + S)^-1 S. With
W_i = I (Q_i = q_i I, S = n I over the n remotes it uses) g_i = n / (n + q_i), 7/8 for the
unweighted 8-spacecraft fleet of Fig. 7; with Eq. 19 (Q_i = q_i/(N-1) S) g_i = (N-1)/(N-1+q_i);
a follower that uses the leader alone (q_i = 0) has g_i = 1. The maneuver is the minimum-time
profile *of the error* ("switch times ... defined as a function of starting and end points of
the state error", Section III), i.e. of s'' = g_i u with |u| <= a (``authority`` = g_i); planned
with g_i = 1 it would stop 1 - g_i of the way short (1/N in Fig. 7: the centre follows the member)
and leave 1 - g_i of the drift rate it nulled.

Within a control tick the thrust is applied as its exact mean over the tick
(:meth:`EllipsoidController.accel`), so the delta-v of a switch inside a tick is exact.
"""
from __future__ import annotations

import numpy as np


def min_time_profile(s: np.ndarray, v: np.ndarray, a: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per axis: (sign of the first arc, t1, t2) of the minimum-time bang-bang to the origin."""
    sigma = s + v * np.abs(v) / (2 * a)
    first = np.where(sigma > 0, -1.0, 1.0)
    # mirror to the sigma > 0 case: (s, v) -> (-first s, -first v) ... written out:
    sm, vm = -first * s, -first * v  # now sigma(sm, vm) >= 0
    root = np.sqrt(np.maximum(vm * vm / 2 + a * sm, 0.0))
    t1 = np.maximum((vm + root) / a, 0.0)
    t2 = root / a
    return first, t1, t2


class EllipsoidController:
    """The N members' controllers (vectorised): plans, broadcast commands, fuel."""

    def __init__(self, n: int, dim: int, accel_max: float, e_max: np.ndarray,
                 authority: np.ndarray | None = None):
        self.n, self.dim = n, dim
        self.a = accel_max
        self.authority = np.ones(n) if authority is None else np.asarray(authority, dtype=float)
        self.e_max = np.asarray(e_max, dtype=float)
        self.t0 = np.zeros(n)
        self.sign = np.zeros((n, dim))
        self.t1 = np.zeros((n, dim))
        self.t2 = np.zeros((n, dim))
        self.end = np.full(n, -np.inf)
        self.enabled = np.ones(n, dtype=bool)
        self.firings = np.zeros(n, dtype=int)

    def outside(self, e: np.ndarray) -> bool:
        """Is the position error ``e`` (dim,) outside the ellipsoid?"""
        return float(((e / self.e_max) ** 2).sum()) > 1.0

    def busy(self, i: int, t: float) -> bool:
        return t < self.end[i]

    def check(self, i: int, t: float, e: np.ndarray, edot: np.ndarray) -> bool:
        """Member i's trigger at time t with local error (e, e'): plan a maneuver if the error
        left the ellipsoid and none is in progress. Returns whether it fired."""
        if not self.enabled[i] or self.busy(i, t) or not self.outside(e):
            return False
        sign, t1, t2 = min_time_profile(-e, -edot, self.a * self.authority[i])
        self.t0[i], self.sign[i], self.t1[i], self.t2[i] = t, sign, t1, t2
        self.end[i] = t + float((t1 + t2).max())
        self.firings[i] += 1
        return True

    def accel(self, t: float, dt: float) -> np.ndarray:
        """Commanded accelerations (N, dim), each the exact mean over [t, t + dt)."""
        lo = t - self.t0[:, None]
        hi = lo + dt
        ov1 = np.clip(np.minimum(hi, self.t1) - np.maximum(lo, 0.0), 0.0, None)
        ov2 = np.clip(np.minimum(hi, self.t1 + self.t2) - np.maximum(lo, self.t1), 0.0, None)
        return self.a * self.sign * (ov1 - ov2) / dt
