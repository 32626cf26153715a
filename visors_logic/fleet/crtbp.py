"""The circular restricted three-body problem about the Sun-Earth/Moon L2 point (seed 002, Eq. 1).

[AFF] McLoughlin & Campbell, "Precision Formation Keeping at L2 Using the Autonomous Formation
Flying Sensor", Section II.B "L2 Propagator": with the Sun and the Earth/Moon barycentre on
circular orbits and a massless spacecraft, the motion near L2 in the rotating frame where the
libration points are fixed is (Eq. 1, Richardson's Legendre form)::

    rho'' = 2 K rho' - K^2 rho + sum_{n>=2} n c_n P_n(rho_x/|rho|) |rho|^(n-2) rho
                               + sum_{n>=2} c_n P_n'(rho_x/|rho|) |rho|^(n-2) (|rho| e1 - rho_x/|rho| rho)
    c_n = (-1)^n mu/|r1|^3 + (-1)^n (1-mu) |r1|^(n-2) / |r2|^(n+1)

with rho in units of the L2-Earth distance gamma = |r1| (AU) and time in units of 1/n (the
Earth's mean motion); x = |r1| rho * 149597870 km, v = |r1| rho' * 29.784735 km/s. The x axis
points from the Earth away from the Sun, z along the orbital angular momentum.

Order of the expansion (measured, ``tests/fleet/test_crtbp.py`` and :func:`truncation_error`):
the series is compared with the exact CRTBP gravity (:func:`accel_exact`) at points of the
reference Lissajous orbit. With |rho| = r / (gamma AU) about 0.1 (1.5e5 km from L2; the default
:class:`Lissajous` amplitudes are 1e5 km in y and z), the n-th term is about n c_n |rho|^(n-1)
with c_n ~ 3 (the Earth term dominates), so each order gains about a factor 10. Measured at
1.5e5 km (``truncation_error``, max over 200 directions): order 2 (the linear problem) errs by
6.0e-6 m/s^2 in absolute acceleration, order 4 by 9.6e-8, order 6 by 1.3e-9, order 8 by
1.6e-11 m/s^2. The formation is sensitive only to the *difference* of the error between
members 100 m apart: 7.8e-12 (order 2), 2.0e-13 (4), 3.6e-15 (6), 5.6e-17 m/s^2 (8). Order 6
is six orders of magnitude below the paper's 1 uN process noise on a 50 kg spacecraft
(2e-8 m/s^2), and moves the formation as a whole by 0.5 * 1.3e-9 * 3600^2 = 8 mm per simulated
hour. :data:`DEFAULT_ORDER` = 6.

Integrator: fixed-step classical RK4 (:func:`rk4_step`), vectorised over the N bodies. The
dynamics' time scale is the orbit (~180 days) and the thrust is piecewise constant over a
control tick (1 s), so a fixed step equal to the tick is both exact for the thrust (no switch
inside a step) and ~1e7 steps per period: the RK4 local error (~(n dt)^5) is ~1e-33 of the
state. An adaptive integrator would take the same step here (the tick bounds it) and add cost.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Sun / (Earth + Moon) system: mass ratio of the Earth/Moon (Szebehely; 3.040357e-6 in some texts).
MU_SUN_EARTH_MOON = 3.040423398444176e-6
#: 1 AU in metres, and the Earth's mean orbital speed (m/s), as in [AFF] Section II.B.
AU_M = 149597870.0e3
V_UNIT_M_S = 29.784735e3
#: The mean motion n = V/AU (rad/s): the time unit of the normalised CRTBP is 1/n.
N_RAD_S = V_UNIT_M_S / AU_M
DEFAULT_ORDER = 6


def l2_gamma(mu: float = MU_SUN_EARTH_MOON) -> float:
    """gamma: distance L2-Earth over the Sun-Earth distance (root of Euler's quintic, by Newton)."""
    g = (mu / 3.0) ** (1.0 / 3.0)
    for _ in range(50):
        f = g**5 + (3 - mu) * g**4 + (3 - 2 * mu) * g**3 - mu * g**2 - 2 * mu * g - mu
        df = 5 * g**4 + 4 * (3 - mu) * g**3 + 3 * (3 - 2 * mu) * g**2 - 2 * mu * g - 2 * mu
        step = f / df
        g -= step
        if abs(step) < 1e-16:
            break
    return g


def legendre_coefficients(order: int, mu: float = MU_SUN_EARTH_MOON) -> np.ndarray:
    """c_n for n = 0..order ([AFF] Eq. 1; entries 0 and 1 unused)."""
    g = l2_gamma(mu)
    r1, r2 = g, 1.0 + g
    c = np.zeros(order + 1)
    for n in range(2, order + 1):
        c[n] = (-1) ** n * mu / r1**3 + (-1) ** n * (1 - mu) * r1 ** (n - 2) / r2 ** (n + 1)
    return c


@dataclass(frozen=True)
class L2Frame:
    """Units of [AFF] Eq. 1: length gamma AU (m), time 1/n (s)."""

    mu: float = MU_SUN_EARTH_MOON

    @property
    def gamma(self) -> float:
        return l2_gamma(self.mu)

    @property
    def length_m(self) -> float:
        return self.gamma * AU_M

    @property
    def n(self) -> float:
        return N_RAD_S


def _legendre_series(rho: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The two sums of [AFF] Eq. 1 for rho of shape (..., 3) (normalised units)."""
    r = np.linalg.norm(rho, axis=-1, keepdims=True)
    r_safe = np.where(r > 0, r, 1.0)
    u = rho[..., :1] / r_safe  # cos of the angle to the x axis
    e1 = np.zeros_like(rho)
    e1[..., 0] = 1.0
    # P_n(u) and P_n'(u) by the three-term recurrences
    p_prev, p = np.ones_like(u), u
    dp_prev, dp = np.zeros_like(u), np.ones_like(u)
    out = np.zeros_like(rho)
    rn2 = np.ones_like(r)  # |rho|^(n-2)
    for n in range(2, len(c)):
        p_next = ((2 * n - 1) * u * p - (n - 1) * p_prev) / n
        dp_next = dp_prev + (2 * n - 1) * p  # P_n' = P_{n-2}' + (2n-1) P_{n-1}
        p_prev, p = p, p_next
        dp_prev, dp = dp, dp_next
        out += n * c[n] * p * rn2 * rho + c[n] * dp * rn2 * (r * e1 - u * rho)
        rn2 = rn2 * r
    return out


def accel_series(r_m: np.ndarray, v_m_s: np.ndarray, order: int = DEFAULT_ORDER,
                 frame: L2Frame = L2Frame(), _c: np.ndarray | None = None) -> np.ndarray:
    """Acceleration (m/s^2) in the L2 rotating frame by [AFF] Eq. 1 truncated at ``order``;
    positions and velocities in metres and m/s relative to L2, shape (..., 3)."""
    L, n = frame.length_m, frame.n
    c = legendre_coefficients(order, frame.mu) if _c is None else _c
    rho = r_m / L
    a = np.empty_like(r_m)
    a[..., 0] = 2 * n * v_m_s[..., 1] + n * n * r_m[..., 0]
    a[..., 1] = -2 * n * v_m_s[..., 0] + n * n * r_m[..., 1]
    a[..., 2] = 0.0
    return a + L * n * n * _legendre_series(rho, c)


def accel_exact(r_m: np.ndarray, v_m_s: np.ndarray, frame: L2Frame = L2Frame()) -> np.ndarray:
    """The exact CRTBP acceleration (no expansion), same frame and units: the reference the
    truncation error is measured against."""
    mu, L, n = frame.mu, frame.length_m, frame.n
    g = frame.gamma
    # barycentric normalised position (AU units): L2 at 1 - mu + gamma
    p = r_m / AU_M
    x = p[..., 0] + 1 - mu + g
    y, z = p[..., 1], p[..., 2]
    d1 = np.sqrt((x + mu) ** 2 + y**2 + z**2)  # to the Sun
    d2 = np.sqrt((x - 1 + mu) ** 2 + y**2 + z**2)  # to the Earth/Moon
    ax = x - (1 - mu) * (x + mu) / d1**3 - mu * (x - 1 + mu) / d2**3
    ay = y - (1 - mu) * y / d1**3 - mu * y / d2**3
    az = -(1 - mu) * z / d1**3 - mu * z / d2**3
    # convert: position terms in AU n^2, Coriolis in n
    a = np.stack([ax, ay, az], axis=-1) * AU_M * n * n
    a[..., 0] += 2 * n * v_m_s[..., 1]
    a[..., 1] += -2 * n * v_m_s[..., 0]
    del L
    return a


def truncation_error(order: int, radius_m: float = 1.5e8, samples: int = 200,
                     separation_m: float = 100.0, seed: int = 0) -> tuple[float, float]:
    """(max absolute, max differential) acceleration error of the order-``order`` series against
    the exact CRTBP, over random points at ``radius_m`` from L2 (differential: between two points
    ``separation_m`` apart, the error a formation feels)."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(samples, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    r = d * radius_m
    off = rng.normal(size=(samples, 3))
    off *= separation_m / np.linalg.norm(off, axis=1, keepdims=True)
    v = np.zeros_like(r)
    e0 = accel_series(r, v, order) - accel_exact(r, v)
    e1 = accel_series(r + off, v, order) - accel_exact(r + off, v)
    return float(np.abs(e0).max()), float(np.abs(e1 - e0).max())


class Propagator:
    """Truth: N bodies in the L2 rotating frame, fixed-step RK4 of [AFF] Eq. 1 (order ``order``)
    plus a per-body acceleration held constant over the step (thrust, bias, noise)."""

    def __init__(self, order: int = DEFAULT_ORDER, frame: L2Frame = L2Frame()):
        self.order = order
        self.frame = frame
        self._c = legendre_coefficients(order, frame.mu)

    def accel(self, r: np.ndarray, v: np.ndarray) -> np.ndarray:
        return accel_series(r, v, self.order, self.frame, self._c)

    def step(self, r: np.ndarray, v: np.ndarray, dt: float, extra: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
        """One RK4 step of (r, v), shape (N, 3); ``extra`` (N, 3) m/s^2 constant over the step."""
        f = self.accel
        ex = 0.0 if extra is None else extra
        k1r, k1v = v, f(r, v) + ex
        k2r = v + 0.5 * dt * k1v
        k2v = f(r + 0.5 * dt * k1r, k2r) + ex
        k3r = v + 0.5 * dt * k2v
        k3v = f(r + 0.5 * dt * k2r, k3r) + ex
        k4r = v + dt * k3v
        k4v = f(r + dt * k3r, k4r) + ex
        return (r + dt / 6 * (k1r + 2 * k2r + 2 * k3r + k4r),
                v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))


@dataclass(frozen=True)
class Lissajous:
    """The linearised (order-2) quasi-periodic orbit about L2 (Richardson 1980, the linear part
    of Ref. 11 of [AFF]): in-plane x = -Ax cos(l t + phi), y = k Ax sin(l t + phi) and
    out-of-plane z = Az sin(w t + psi), normalised frequencies l, w from c2. Used as the
    formation's reference about L2 (its initial state; over hours the nonlinear truth stays
    on it to metres, the unstable mode being unexcited to first order)."""

    ay_m: float = 1.0e8
    az_m: float = 1.0e8
    phase: float = 0.0
    frame: L2Frame = L2Frame()

    def _freqs(self) -> tuple[float, float, float]:
        c2 = float(legendre_coefficients(2, self.frame.mu)[2])
        b = c2 - 2
        lam = math.sqrt((-b + math.sqrt(b * b + 4 * (c2 - 1) * (1 + 2 * c2))) / 2)
        k = (lam * lam + 1 + 2 * c2) / (2 * lam)
        return lam, k, math.sqrt(c2)

    def state(self, t_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(r, v) in metres and m/s at time ``t_s``."""
        lam, k, w = self._freqs()
        n = self.frame.n
        ax = self.ay_m / k
        tau = n * t_s
        th = lam * tau + self.phase
        ps = w * tau + self.phase
        r = np.array([-ax * math.cos(th), k * ax * math.sin(th), self.az_m * math.sin(ps)])
        v = n * np.array([ax * lam * math.sin(th), k * ax * lam * math.cos(th),
                          self.az_m * w * math.cos(ps)])
        return r, v
