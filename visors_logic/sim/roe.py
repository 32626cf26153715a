"""Fast relative-motion model on quasi-nonsingular relative orbital elements (ROE).

State: x = (da, dlambda, dex, dey, dix, diy), dimensionless (see elements.py); a_c * x in metres.
The chief is described by *mean* nonsingular elements (a, e_x, e_y, i, RAAN, u) at an epoch.

Models (all first order in the ROE, for near-circular chiefs):

* Secular propagation: the J2 state transition matrix of Koenig, Guffanti & D'Amico, "New State
  Transition Matrices for Spacecraft Relative Motion in Perturbed Orbits", JGCD 40(7), 2017,
  Appendix A, eq. (A6) (quasi-nonsingular ROE, arbitrary chief eccentricity, mean elements).
  It contains the Keplerian drift dlambda' = -3/2 n da, the rotation of the relative
  e-vector at the perigee rate w' = kappa (5 cos^2 i - 1), the drift diy' = 2 kappa sin^2 i dix
  from differential nodal regression, and the J2 couplings of da and dix into dlambda.
  kappa = 3/4 J2 R_E^2 sqrt(mu) / (a^(7/2) eta^4) = 3/4 n J2 (R_E/a)^2 / eta^4.
* Differential drag: a constant rate of da, d(da)/dt = -(B_d - B_c) rho v F (F: atmosphere
  co-rotation factor, rho: orbit-averaged density, see decay_rate), entering like Koenig et
  al.'s augmented drag state: it integrates into da and, through the same couplings as da,
  quadratically into dlambda (and e/i-vector terms).
* ROE -> RTN: the linear near-circular map (D'Amico, PhD thesis, TU Delft 2010, ch. 2)
      r_R/a = da - dex cos u - dey sin u          v_R/(a n) = dex sin u - dey cos u
      r_T/a = dlambda + 2 dex sin u - 2 dey cos u v_T/(a n) = -3/2 da + 2 dex cos u + 2 dey sin u
      r_N/a = dix sin u - diy cos u               v_N/(a n) = dix cos u + diy sin u
  with u the chief's mean argument of latitude (the -3/2 n da t along-track drift lives in
  dlambda(t)). Neglects terms of order e_c * |x| and |x|^2.
* Impulses: Gauss variational equations for near-circular orbits (D'Amico 2010, ch. 2),
  dv = (dv_R, dv_T, dv_N) applied by the deputy at argument of latitude u, v = n a:
      da = 2 dv_T / v            dlambda = -2 dv_R / v
      dex = (sin u dv_R + 2 cos u dv_T) / v     dey = (-cos u dv_R + 2 sin u dv_T) / v
      dix = cos u dv_N / v       diy = sin u dv_N / v
  These signs were checked against the truth model (tests/sim/test_roe.py).

Mean ROE from a truth trajectory: mean_state_by_averaging() averages osculating elements over
one nodal period, which removes the first-order J2 short-period terms (their orbit average is
zero) without needing an analytical osculating-to-mean theory.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .constants import J2_EARTH, MU_EARTH_M3_S2, OMEGA_EARTH_RAD_S, R_EARTH_M, VALLADO_ATMOSPHERE, ExponentialAtmosphere
from .elements import EX, EY, INC, RAAN, TWO_PI, A, U, mean_motion, roe_from_nonsingular, state_to_nonsingular
from .truth import ForceModel, propagate


@dataclass(frozen=True)
class ChiefOrbit:
    """Mean nonsingular elements of the chief at the model epoch (SI units, radians)."""

    a_m: float
    e_x: float
    e_y: float
    i_rad: float
    raan_rad: float
    u_rad: float

    @classmethod
    def from_array(cls, elements: np.ndarray) -> ChiefOrbit:
        """From (a, e_x, e_y, i, RAAN, u)."""
        oe = np.asarray(elements, dtype=float).reshape(6)
        return cls(*(float(v) for v in oe))

    def as_array(self) -> np.ndarray:
        """(a, e_x, e_y, i, RAAN, u)."""
        return np.array([self.a_m, self.e_x, self.e_y, self.i_rad, self.raan_rad, self.u_rad])

    @property
    def eccentricity(self) -> float:
        return math.hypot(self.e_x, self.e_y)

    @property
    def mean_motion_rad_s(self) -> float:
        return float(mean_motion(self.a_m))


_CHIEF_FIELDS = ("a_m", "e_x", "e_y", "i_rad", "raan_rad", "u_rad")


@dataclass(frozen=True)
class J2Factors:
    """Orbit factors of Koenig et al. (2017) eqs. (14)-(16) for a chief (a, e, i)."""

    n: float      # Keplerian mean motion [rad/s]
    kappa: float  # 3/4 J2 R^2 sqrt(mu) / (a^(7/2) eta^4) [rad/s]
    eta: float    # sqrt(1 - e^2)
    cos_i: float
    sin_i: float

    @classmethod
    def of(cls, a_m: float, e: float, i_rad: float, mu: float = MU_EARTH_M3_S2,
           r_earth_m: float = R_EARTH_M, j2: float = J2_EARTH) -> J2Factors:
        eta = math.sqrt(1.0 - e * e)
        kappa = 0.75 * j2 * r_earth_m ** 2 * math.sqrt(mu) / (a_m ** 3.5 * eta ** 4)
        return cls(math.sqrt(mu / a_m ** 3), kappa, eta, math.cos(i_rad), math.sin(i_rad))

    @functools.cached_property
    def P(self) -> float:
        return 3.0 * self.cos_i ** 2 - 1.0

    @functools.cached_property
    def Q(self) -> float:
        return 5.0 * self.cos_i ** 2 - 1.0

    @functools.cached_property
    def S(self) -> float:
        return 2.0 * self.sin_i * self.cos_i

    @functools.cached_property
    def T(self) -> float:
        return self.sin_i ** 2

    @functools.cached_property
    def raan_rate(self) -> float:
        """Secular nodal rate dRAAN/dt = -2 kappa cos i = -3/2 n J2 (R/p)^2 cos i [rad/s]."""
        return -2.0 * self.kappa * self.cos_i

    @functools.cached_property
    def argp_rate(self) -> float:
        """Secular perigee rate d(omega)/dt = kappa (5 cos^2 i - 1) [rad/s]."""
        return self.kappa * self.Q

    @functools.cached_property
    def mean_anomaly_rate(self) -> float:
        """Secular dM/dt = n + kappa eta (3 cos^2 i - 1) [rad/s]."""
        return self.n + self.kappa * self.eta * self.P

    @functools.cached_property
    def arg_latitude_rate(self) -> float:
        """Secular du/dt = dM/dt + d(omega)/dt [rad/s]."""
        return self.mean_anomaly_rate + self.argp_rate


def nodal_period(a_m: float, e: float, i_rad: float) -> float:
    """Draconitic period 2 pi / (du/dt) [s] under first-order secular J2 (mean elements)."""
    return TWO_PI / J2Factors.of(a_m, e, i_rad).arg_latitude_rate


def mean_radius(a_m: float, i_rad: float, r_earth_m: float = R_EARTH_M, j2: float = J2_EARTH) -> float:
    """Orbit-averaged radius [m] of a near-circular orbit of mean semi-major axis a under J2.

    r_mean = a [1 - 3/4 J2 (R_E/a)^2 (3 cos^2 i - 1)], the constant part of the first-order
    (Kozai/Brouwer) short-period radial correction: 3.9 km above a for a 600 km
    sun-synchronous orbit, which is ~5 % in density (checked against the truth model in
    tests/sim/test_roe.py).
    """
    return a_m * (1.0 - 0.75 * j2 * (r_earth_m / a_m) ** 2 * (3.0 * math.cos(i_rad) ** 2 - 1.0))


def decay_rate(a_m: float, i_rad: float, ballistic_m2_kg: float, e: float = 0.0,
               atmosphere: ExponentialAtmosphere = VALLADO_ATMOSPHERE,
               mu: float = MU_EARTH_M3_S2, r_earth_m: float = R_EARTH_M,
               earth_rotation_rad_s: float = OMEGA_EARTH_RAD_S, j2: bool = True) -> float:
    """Orbit-averaged semi-major-axis decay da/dt [m/s] of a near-circular orbit under drag.

    From dE/dt = v . a_drag with a_drag = -1/2 B rho |v_rel| v_rel, a circular orbit decays at
    da/dt = -B rho sqrt(mu a) F, where F = (1 - w_E a cos i / v)^2 accounts (to first order in
    w_E a / v ~ 0.07) for the co-rotating atmosphere (about 1.018 for a sun-synchronous orbit).
    rho is the density at the mean radius (mean_radius, if j2) times I0(a e / H), the orbit
    average of exp(a e cos E / H) for a small eccentricity (King-Hele, "Satellite Orbits in an
    Atmosphere", 1987, leading term; +1.6 % for e = 2.6e-3 at 600 km).
    """
    v = math.sqrt(mu / a_m)
    wind = (1.0 - earth_rotation_rad_s * a_m * math.cos(i_rad) / v) ** 2
    r_mean = mean_radius(a_m, i_rad, r_earth_m) if j2 else a_m
    altitude = r_mean - r_earth_m
    rho = float(atmosphere.density(altitude)) * float(np.i0(a_m * e / atmosphere.scale_height(altitude)))
    return -ballistic_m2_kg * rho * math.sqrt(mu * a_m) * wind


def differential_drag_rate(a_m: float, i_rad: float, ballistic_chief_m2_kg: float,
                           ballistic_deputy_m2_kg: float, e: float = 0.0,
                           atmosphere: ExponentialAtmosphere = VALLADO_ATMOSPHERE,
                           j2: bool = True) -> float:
    """d(da)/dt [1/s] of the dimensionless relative semi-major axis from differential drag.

    da = (a_d - a_c)/a_c, so to first order d(da)/dt = (a_d' - a_c')/a_c
    = -(B_d - B_c) rho v F (see decay_rate for rho and F).
    """
    return (decay_rate(a_m, i_rad, ballistic_deputy_m2_kg, e, atmosphere, j2=j2)
            - decay_rate(a_m, i_rad, ballistic_chief_m2_kg, e, atmosphere, j2=j2)) / a_m


def stm1_entries(tau: float, j2: float, n: float, kap: float, eta: float, P: float, Q: float, S: float,
                 T: float, argp_rate: float, exi: float, eyi: float) -> tuple:
    """The 36 entries (row by row) of the secular STM (Koenig et al. 2017, eq. A6) over tau for
    a chief with J2 factors (n, kappa, eta, P, Q, S, T, perigee rate) and e-vector (e_x, e_y) at
    its epoch; j2 = 0: the Keplerian drift alone. Scalar arithmetic only: the one definition,
    run as Python by RelativeOrbitModel.stm1 and compiled by kalman_jit for the filter's update."""
    if j2 == 0.0:
        return (1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                -1.5 * n * tau, 1.0, 0.0, 0.0, 0.0, 0.0,
                0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
                0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
                0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
                0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    big_f, big_g = 4.0 + 3.0 * eta, 1.0 / eta ** 2
    rot = argp_rate * tau
    cos_r, sin_r = math.cos(rot), math.sin(rot)
    exf = exi * cos_r - eyi * sin_r
    eyf = exi * sin_r + eyi * cos_r
    kt = kap * tau
    return (1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            -(1.5 * n + 3.5 * kap * (1.0 + eta) * P) * tau, 1.0, kt * exi * big_f * big_g * P,
            kt * eyi * big_f * big_g * P, -kt * big_f * S, 0.0,
            3.5 * kt * eyf * Q, 0.0, cos_r - 4.0 * kt * exi * eyf * big_g * Q,
            -sin_r - 4.0 * kt * eyi * eyf * big_g * Q, 5.0 * kt * eyf * S, 0.0,
            -3.5 * kt * exf * Q, 0.0, sin_r + 4.0 * kt * exi * exf * big_g * Q,
            cos_r + 4.0 * kt * eyi * exf * big_g * Q, -5.0 * kt * exf * S, 0.0,
            0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
            3.5 * kt * S, 0.0, -4.0 * kt * exi * big_g * S, -4.0 * kt * eyi * big_g * S, 2.0 * kt * T, 1.0)


def drag1_entries(tau: float, j2: float, n: float, kap: float, eta: float, P: float, Q: float, S: float,
                  T: float, argp_rate: float, exi: float, eyi: float) -> tuple:
    """The response of the ROE over tau to a unit constant rate of da (the augmented drag state:
    RelativeOrbitModel.drag_response), same arguments and the same one definition as
    stm1_entries."""
    h = 0.5 * tau * tau
    if j2 == 0.0:
        return (tau, -1.5 * n * h, 0.0, 0.0, 0.0, 0.0)
    rot = argp_rate * tau
    cos_r, sin_r = math.cos(rot), math.sin(rot)
    exf = exi * cos_r - eyi * sin_r
    eyf = exi * sin_r + eyi * cos_r
    k = 3.5 * kap * h
    return (tau, -(1.5 * n + 3.5 * kap * (1.0 + eta) * P) * h, k * eyf * Q, -k * exf * Q, 0.0, k * S)


def propagate1_entries(tau: float, da: float, dl: float, ex: float, ey: float, ix: float, iy: float,
                       rate: float, j2: float, n: float, kap: float, eta: float, P: float, Q: float,
                       S: float, T: float, argp_rate: float, exi: float, eyi: float) -> tuple:
    """The ROE (da, dlambda, dex, dey, dix, diy) propagated over tau (RelativeOrbitModel.propagate1:
    the STM rows and the drag response at da rate ``rate`` contracted with them), the model
    arguments as stm1_entries'; scalar arithmetic only (also compiled by kalman_jit)."""
    h = 0.5 * tau * tau
    if j2 == 0.0:
        return (da + rate * tau, dl - 1.5 * n * (tau * da + rate * h), ex, ey, ix, iy)
    big_fg, big_g = (4.0 + 3.0 * eta) / eta ** 2, 1.0 / eta ** 2
    rot = argp_rate * tau
    cos_r, sin_r = math.cos(rot), math.sin(rot)
    exf = exi * cos_r - eyi * sin_r
    eyf = exi * sin_r + eyi * cos_r
    kt = kap * tau
    proj = exi * ex + eyi * ey
    drift = 1.5 * n + 3.5 * kap * (1.0 + eta) * P
    # the e-vector's and i-vector's secular J2 terms, drag's included (rows 2, 3 and 5)
    w_e = kt * (3.5 * Q * da - 4.0 * big_g * Q * proj + 5.0 * S * ix) + 3.5 * kap * h * Q * rate
    return (da + rate * tau,
            dl - drift * (tau * da + rate * h) + kt * (big_fg * P * proj - (4.0 + 3.0 * eta) * S * ix),
            cos_r * ex - sin_r * ey + eyf * w_e,
            sin_r * ex + cos_r * ey - exf * w_e,
            ix,
            iy + kt * (3.5 * S * da - 4.0 * big_g * S * proj + 2.0 * T * ix) + 3.5 * kap * h * S * rate)


def chief_at1_entries(tau: float, a: float, ex: float, ey: float, i: float, raan: float, u: float, j2: float,
                      argp_rate: float, raan_rate: float, u_rate_j2: float, n: float,
                      a_rate: float) -> tuple[float, float, float, float, float, float]:
    """The chief's mean (a, e_x, e_y, i, RAAN, u) tau after its epoch (RelativeOrbitModel.chief_at1):
    the secular J2 rates (j2 = 0: Keplerian) and a decay a_rate [m/s]; scalar arithmetic only
    (also compiled by kalman_jit)."""
    rot = (argp_rate if j2 != 0.0 else 0.0) * tau
    cos_r, sin_r = math.cos(rot), math.sin(rot)
    a_dot_rel = a_rate / a
    u_rate = u_rate_j2 if j2 != 0.0 else n
    return (a + a_rate * tau, ex * cos_r - ey * sin_r, ex * sin_r + ey * cos_r,
            i, (raan + (raan_rate if j2 != 0.0 else 0.0) * tau) % TWO_PI,
            (u + u_rate * tau - 0.75 * n * a_dot_rel * tau * tau) % TWO_PI)


def rn_elements1_entries(tau: float, da: float, ex: float, ey: float, ix: float, iy: float, rate: float,
                         j2: float, n: float, kap: float, eta: float, P: float, Q: float, S: float, T: float,
                         argp_rate: float, exi: float, eyi: float) -> tuple[float, float, float, float, float]:
    """(da, dex, dey, dix, diy) propagated over tau (RelativeOrbitModel.rn_elements1: the ROE that
    enter the RN position), the model arguments as stm1_entries'; scalar arithmetic only (also
    compiled by kalman_jit, for GNC-046's clearance)."""
    x_da = da + rate * tau
    if j2 == 0.0:
        return x_da, ex, ey, ix, iy
    big_g = 1.0 / eta ** 2
    rot = argp_rate * tau
    cr, sr = math.cos(rot), math.sin(rot)
    exf, eyf = exi * cr - eyi * sr, exi * sr + eyi * cr
    proj = exi * ex + eyi * ey
    kt = kap * tau
    w = kt * (3.5 * Q * da - 4.0 * big_g * Q * proj + 5.0 * S * ix) + (1.75 * kap * Q * rate) * tau * tau
    return (x_da, cr * ex - sr * ey + eyf * w, sr * ex + cr * ey - exf * w, ix,
            iy + kt * (3.5 * S * da - 4.0 * big_g * S * proj + 2.0 * T * ix) + (1.75 * kap * S * rate) * tau * tau)


@dataclass(frozen=True)
class RelativeOrbitModel:
    """Secular ROE dynamics about a given mean chief orbit (see module docstring).

    da_rate_per_s: differential-drag rate of da (differential_drag_rate); chief_a_rate_m_s: the
    chief's own decay (decay_rate), which only slows the chief's phase u(t) (quadratic term) and
    shrinks a(t) for the metric map.
    """

    chief: ChiefOrbit
    j2: bool = True
    da_rate_per_s: float = 0.0
    chief_a_rate_m_s: float = 0.0

    @functools.cached_property
    def factors(self) -> J2Factors:
        """(Cached: the model is immutable.)"""
        c = self.chief
        return J2Factors.of(c.a_m, c.eccentricity, c.i_rad)

    def stm1(self, dt_s: float) -> np.ndarray:
        """The STM (6, 6) over one scalar dt_s: stm(dt_s)[0] computed with scalar math (the
        per-measurement and per-query path of the navigation filter and the plants). The last
        one is kept per model (both members' filters, anchored on one model, step the same dt):
        callers must not modify it."""
        tau = float(dt_s)
        memo = self.__dict__.get("_memo_stm1")
        if memo is not None and memo[0] == tau:
            return memo[1]
        phi = self._stm1(tau)
        self.__dict__["_memo_stm1"] = (tau, phi)  # (a frozen dataclass: memo beside its fields)
        return phi

    def _stm1(self, tau: float) -> np.ndarray:
        return np.array(stm1_entries(tau, *self._entry_args)).reshape(6, 6)

    @functools.cached_property
    def _entry_args(self) -> tuple[float, ...]:
        """The model's arguments of stm1_entries and drag1_entries after tau: (j2, n, kappa,
        eta, P, Q, S, T, argp_rate, e_x, e_y) (cached: the model is immutable)."""
        f, c = self.factors, self.chief
        return (1.0 if self.j2 else 0.0, f.n, f.kappa, f.eta, f.P, f.Q, f.S, f.T, f.argp_rate,
                float(c.e_x), float(c.e_y))

    @functools.cached_property
    def fly_params(self) -> np.ndarray:
        """_entry_args, da rate, _chief_args as one float64 vector: a plant segment's model as
        the compiled skip (kalman_jit.flyer) reads it (cached)."""
        return np.array(self._entry_args + (self.da_rate_per_s,) + self._chief_args, dtype=float)

    @functools.cached_property
    def kernel_params(self) -> np.ndarray:
        """What the scalar maps (stm1_entries, drag1_entries, rtn_to_roe_entries) read of this
        model as one float64 vector, _entry_args then (da_rate, a, u): the navigation filter's
        compiled update (kalman_jit) takes it as it is (cached)."""
        c = self.chief
        return np.array(self._entry_args + (self.da_rate_per_s, c.a_m, c.u_rad), dtype=float)

    def drag_response1(self, dt_s: float) -> np.ndarray:
        """drag_response(dt_s)[0] for one scalar dt_s (scalar math; the last one kept per model,
        like stm1's: callers must not modify it)."""
        tau = float(dt_s)
        memo = self.__dict__.get("_memo_drag1")
        if memo is not None and memo[0] == tau:
            return memo[1]
        out = np.array(drag1_entries(tau, *self._entry_args))
        self.__dict__["_memo_drag1"] = (tau, out)
        return out

    def propagate1(self, roe0: np.ndarray, dt_s: float) -> np.ndarray:
        """propagate(roe0, dt_s)[0] for one scalar dt_s: the STM rows (stm1) and the drag
        response contracted with roe0 in scalar math (propagate1_entries: the plants'
        per-measurement truth; the same figures as stm1(dt_s) @ roe0 + da_rate drag_response1(dt_s)
        up to round-off, tests/sim/test_roe.py)."""
        da, dl, ex, ey, ix, iy = np.asarray(roe0, dtype=float).tolist()
        return np.array(propagate1_entries(float(dt_s), da, dl, ex, ey, ix, iy, self.da_rate_per_s,
                                           *self._entry_args))

    def chief_at1(self, dt_s: float) -> tuple[float, float, float, float, float, float]:
        """chief_at(dt_s)[0] for one scalar dt_s, as a tuple (a, e_x, e_y, i, RAAN, u)."""
        return chief_at1_entries(float(dt_s), *self._chief_args)

    @functools.cached_property
    def _chief_args(self) -> tuple[float, ...]:
        """chief_at1_entries' arguments after tau (cached)."""
        c, f = self.chief, self.factors
        return (c.a_m, c.e_x, c.e_y, c.i_rad, c.raan_rad, c.u_rad, 1.0 if self.j2 else 0.0, f.argp_rate,
                f.raan_rate, f.arg_latitude_rate, f.n, self.chief_a_rate_m_s)

    def at(self, dt_s: float) -> RelativeOrbitModel:
        """The same model re-epoched dt_s later (the chief's mean elements carried forward)."""
        if dt_s == 0.0:
            return self
        # (the frozen dataclasses filled directly: what their __init__ does, without a
        # frozen-setattr call per field; the navigation re-epochs a model a few thousand times a day)
        chief = object.__new__(ChiefOrbit)
        chief.__dict__.update(zip(_CHIEF_FIELDS, self.chief_at1(dt_s)))
        new = object.__new__(RelativeOrbitModel)
        new.__dict__.update(chief=chief, j2=self.j2, da_rate_per_s=self.da_rate_per_s,
                            chief_a_rate_m_s=self.chief_a_rate_m_s)
        if not self.chief_a_rate_m_s:
            # a, |e| and i are the same (the e-vector only rotates): so are the J2 factors
            new.__dict__["factors"] = self.factors
        return new

    def chief_at(self, dt_s: np.ndarray | float) -> np.ndarray:
        """Mean chief nonsingular elements [K, 6] at epoch + dt_s."""
        tau = np.atleast_1d(np.asarray(dt_s, dtype=float))
        c, f = self.chief, self.factors
        argp_rate = f.argp_rate if self.j2 else 0.0
        raan_rate = f.raan_rate if self.j2 else 0.0
        u_rate = f.arg_latitude_rate if self.j2 else f.n
        rot = argp_rate * tau
        cos_r, sin_r = np.cos(rot), np.sin(rot)
        a_dot_rel = self.chief_a_rate_m_s / c.a_m
        out = np.empty(tau.shape + (6,))
        out[..., A] = c.a_m + self.chief_a_rate_m_s * tau
        out[..., EX] = c.e_x * cos_r - c.e_y * sin_r
        out[..., EY] = c.e_x * sin_r + c.e_y * cos_r
        out[..., INC] = c.i_rad
        out[..., RAAN] = (c.raan_rad + raan_rate * tau) % TWO_PI
        out[..., U] = (c.u_rad + u_rate * tau - 0.75 * f.n * a_dot_rel * tau * tau) % TWO_PI
        return out

    def stm(self, dt_s: np.ndarray | float) -> np.ndarray:
        """State transition matrices [K, 6, 6] of the ROE over dt_s (Koenig et al. eq. A6)."""
        tau = np.atleast_1d(np.asarray(dt_s, dtype=float))
        f = self.factors
        phi = np.zeros(tau.shape + (6, 6))
        for k in range(6):
            phi[..., k, k] = 1.0
        if not self.j2:
            phi[..., 1, 0] = -1.5 * f.n * tau
            return phi
        for (i, j), v in self._stm_entries(tau).items():
            phi[..., i, j] = v
        return phi

    def _stm_entries(self, tau: np.ndarray) -> dict[tuple[int, int], np.ndarray]:
        """The J2 STM's entries that differ from the identity (Koenig et al. eq. A6), as arrays."""
        f = self.factors
        c = self.chief
        kap, eta = f.kappa, f.eta
        big_e, big_f, big_g = 1.0 + eta, 4.0 + 3.0 * eta, 1.0 / eta ** 2
        P, Q, S, T = f.P, f.Q, f.S, f.T
        rot = f.argp_rate * tau
        cos_r, sin_r = np.cos(rot), np.sin(rot)
        exi, eyi = c.e_x, c.e_y
        exf = exi * cos_r - eyi * sin_r
        eyf = exi * sin_r + eyi * cos_r
        kt = kap * tau
        return {
            (1, 0): -(1.5 * f.n + 3.5 * kap * big_e * P) * tau,
            (1, 2): kt * (exi * big_f * big_g * P), (1, 3): kt * (eyi * big_f * big_g * P), (1, 4): -kt * (big_f * S),
            (2, 0): 3.5 * kt * eyf * Q, (2, 2): cos_r - 4.0 * kt * exi * eyf * big_g * Q,
            (2, 3): -sin_r - 4.0 * kt * eyi * eyf * big_g * Q, (2, 4): 5.0 * kt * eyf * S,
            (3, 0): -3.5 * kt * exf * Q, (3, 2): sin_r + 4.0 * kt * exi * exf * big_g * Q,
            (3, 3): cos_r + 4.0 * kt * eyi * exf * big_g * Q, (3, 4): -5.0 * kt * exf * S,
            (5, 0): 3.5 * kt * S, (5, 2): -4.0 * kt * exi * big_g * S, (5, 3): -4.0 * kt * eyi * big_g * S,
            (5, 4): 2.0 * kt * T,
        }

    def phases(self, dt_s: np.ndarray) -> tuple[np.ndarray, ...]:
        """(cos, sin) of (du/dt) dt_s and of (domega/dt) dt_s (the argument of latitude's and the
        e-vector's turn since the epoch): they depend on the J2 factors and dt_s only, not on the
        epoch, so a caller evaluating many models of one orbit on one grid computes them once
        (rn_track's ``phases``)."""
        tau = np.atleast_1d(np.asarray(dt_s, dtype=float)).ravel()
        f = self.factors
        nu = (f.arg_latitude_rate if self.j2 else f.n) * tau
        rot = (f.argp_rate if self.j2 else 0.0) * tau
        return np.cos(nu), np.sin(nu), np.cos(rot), np.sin(rot)

    def rn_track(self, roe0: np.ndarray, dt_s: np.ndarray,
                 phases: tuple[np.ndarray, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The RN position (r_R, r_N) [m] (K,) each at epoch + dt_s of ROE roe0 at epoch: the same
        figure as ``rn_rows`` times roe0 plus its drag term (up to round-off), with the STM rows
        2, 3, 5 (Koenig et al. eq. A6) and the drag response contracted with roe0 first, so it
        costs a few 1-D operations and no (K, 6) arrays (GNC-046's clearance test, safety.py).
        ``phases``: self.phases(dt_s) (of this model's factors), when the caller has them."""
        tau = np.atleast_1d(np.asarray(dt_s, dtype=float)).ravel()
        x = np.asarray(roe0, dtype=float).reshape(6)
        c, f = self.chief, self.factors
        a: np.ndarray | float = c.a_m
        if self.chief_a_rate_m_s:  # the chief's decay slows u quadratically: no shared phases
            u = (c.u_rad + (f.arg_latitude_rate if self.j2 else f.n) * tau
                 - (0.75 * f.n * self.chief_a_rate_m_s / c.a_m) * tau * tau)
            a = c.a_m + self.chief_a_rate_m_s * tau
            cu, su = np.cos(u), np.sin(u)
            _, _, cr, sr = self.phases(tau)
        else:
            cn, sn, cr, sr = phases if phases is not None else self.phases(tau)
            c0, s0 = math.cos(c.u_rad), math.sin(c.u_rad)
            cu, su = c0 * cn - s0 * sn, s0 * cn + c0 * sn
        x_da, x_ex, x_ey, x_ix, x_iy = self._rn_elements(x, tau, cr, sr)
        return a * (x_da - x_ex * cu - x_ey * su), a * (x_ix * su - x_iy * cu)

    def rn_elements(self, roe0: np.ndarray, dt_s: np.ndarray) -> tuple[np.ndarray, ...]:
        """The propagated (da, dex, dey, dix, diy) (K,) each at epoch + dt_s of ROE roe0 at epoch
        (propagate's columns but dlambda, from the STM rows contracted with roe0 first: 1-D
        operations only; GNC-046's clearance test, safety.py)."""
        tau = np.atleast_1d(np.asarray(dt_s, dtype=float)).ravel()
        _, _, cr, sr = self.phases(tau)
        return self._rn_elements(np.asarray(roe0, dtype=float).reshape(6), tau, cr, sr)

    def rn_elements1(self, roe0: np.ndarray | list, dt_s: float) -> tuple[float, float, float, float, float]:
        """rn_elements at one scalar dt_s, with scalar math (a handful of nodes: cheaper than numpy;
        rn_elements1_entries)."""
        x = [float(v) for v in roe0]
        return rn_elements1_entries(float(dt_s), x[0], x[2], x[3], x[4], x[5], self.da_rate_per_s, *self._entry_args)

    def _rn_elements(self, x: np.ndarray, tau: np.ndarray, cr: np.ndarray, sr: np.ndarray) -> tuple[np.ndarray, ...]:
        da, ex, ey, ix, iy = float(x[0]), float(x[2]), float(x[3]), float(x[4]), float(x[5])
        rate = self.da_rate_per_s
        x_da = da + rate * tau
        ones = np.ones_like(tau)
        if not self.j2:  # Keplerian: the RN-plane ROE are constant but for da's drag drift
            return x_da, ex * ones, ey * ones, ix * ones, iy * ones
        c, f = self.chief, self.factors
        kap, big_g = f.kappa, 1.0 / f.eta ** 2
        Q, S, T = f.Q, f.S, f.T
        exi, eyi = c.e_x, c.e_y
        exf, eyf = exi * cr - eyi * sr, exi * sr + eyi * cr
        proj = exi * ex + eyi * ey
        # rows 2 and 3: the rotated e-vector plus kappa t (e_f x) (3.5 Q da - 4 G Q e_i.de + 5 S dix)
        # and the drag response 1.75 kappa Q t^2 (e_f x) per unit rate
        kt = kap * tau
        w = kt * (3.5 * Q * da - 4.0 * big_g * Q * proj + 5.0 * S * ix) + (1.75 * kap * Q * rate) * tau * tau
        x_ex = cr * ex - sr * ey + eyf * w
        x_ey = sr * ex + cr * ey - exf * w
        x_iy = iy + kt * (3.5 * S * da - 4.0 * big_g * S * proj + 2.0 * T * ix) + (1.75 * kap * S * rate) * tau * tau
        return x_da, x_ex, x_ey, ix * ones, x_iy

    def rn_rows(self, dt_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """The radial and normal rows (K, 6) each of J(a(t), u(t)) Phi(t) at epoch + dt_s: the
        linear map from the epoch ROE to the RN position [m] (roe_to_rtn_matrix rows 0 and 2
        times stm), built entry by entry from 1-D arrays (GNC-046's look-ahead, safety.py); and
        the RN position (2, K) [m] that the differential-drag rate adds (None without drag)."""
        tau = np.atleast_1d(np.asarray(dt_s, dtype=float)).ravel()
        c, f = self.chief, self.factors
        u_rate = f.arg_latitude_rate if self.j2 else f.n
        u = c.u_rad + u_rate * tau
        if self.chief_a_rate_m_s:
            u = u - (0.75 * f.n * self.chief_a_rate_m_s / c.a_m) * tau * tau
            a: np.ndarray | float = c.a_m + self.chief_a_rate_m_s * tau
        else:
            a = c.a_m
        cu, su = np.cos(u), np.sin(u)
        acu, asu = a * cu, a * su
        k = tau.size
        r = np.zeros((k, 6))
        n = np.zeros((k, 6))
        n[:, 5] = -acu
        if not self.j2:  # Keplerian: only dlambda drifts, which the RN rows do not see
            r[:, 0] = a
            r[:, 2] = -acu
            r[:, 3] = -asu
            n[:, 4] = asu
        else:
            # the STM rows 2, 3, 5 (Koenig et al. eq. A6; _stm_entries) with shared products
            kap, big_g = f.kappa, 1.0 / f.eta ** 2
            Q, S, T = f.Q, f.S, f.T
            exi, eyi = c.e_x, c.e_y
            rot = f.argp_rate * tau
            cr, sr = np.cos(rot), np.sin(rot)
            kt = kap * tau
            kte = kt * (exi * sr + eyi * cr)            # kappa t eyf
            ktx = kt * (exi * cr - eyi * sr)            # kappa t exf
            c2, c3 = 4.0 * exi * big_g * Q, 4.0 * eyi * big_g * Q
            # R row: a (e0 - cos u Phi_2 - sin u Phi_3)
            r[:, 0] = a - 3.5 * Q * (acu * kte - asu * ktx)
            r[:, 2] = -(acu * (cr - c2 * kte) + asu * (sr + c2 * ktx))
            r[:, 3] = -(acu * (-sr - c3 * kte) + asu * (cr + c3 * ktx))
            r[:, 4] = -5.0 * S * (acu * kte - asu * ktx)
            # N row: a (sin u e4 - cos u Phi_5)
            n[:, 0] = -(3.5 * S) * acu * kt
            n[:, 2] = (4.0 * exi * big_g * S) * acu * kt
            n[:, 3] = (4.0 * eyi * big_g * S) * acu * kt
            n[:, 4] = asu - (2.0 * T) * acu * kt
        if self.da_rate_per_s == 0.0:
            return r, n, None
        # the RN position of the drag response (drag_response), per second of its rate
        rate = self.da_rate_per_s
        d_r = (a * rate) * tau
        if not self.j2:
            return r, n, np.stack([d_r, np.zeros_like(tau)])
        h = (3.5 * f.kappa * rate * 0.5) * tau * tau
        d_r = d_r - Q * h * (acu * (exi * sr + eyi * cr) - asu * (exi * cr - eyi * sr))
        d_n = -S * h * acu
        return r, n, np.stack([d_r, d_n])

    def drag_response(self, dt_s: np.ndarray | float) -> np.ndarray:
        """ROE change [K, 6] per unit constant d(da)/dt after dt_s (column of the augmented STM).

        It is the time integral of the da column of the STM with da(t) = t: tau in da and
        tau^2 / 2 times the da couplings elsewhere (Koenig et al. 2017, drag-augmented STM).
        """
        tau = np.atleast_1d(np.asarray(dt_s, dtype=float))
        f = self.factors
        out = np.zeros(tau.shape + (6,))
        out[..., 0] = tau
        half_t2 = 0.5 * tau * tau
        if not self.j2:
            out[..., 1] = -1.5 * f.n * half_t2
            return out
        c = self.chief
        rot = f.argp_rate * tau
        exf = c.e_x * np.cos(rot) - c.e_y * np.sin(rot)
        eyf = c.e_x * np.sin(rot) + c.e_y * np.cos(rot)
        out[..., 1] = -(1.5 * f.n + 3.5 * f.kappa * (1.0 + f.eta) * f.P) * half_t2
        out[..., 2] = 3.5 * f.kappa * eyf * f.Q * half_t2
        out[..., 3] = -3.5 * f.kappa * exf * f.Q * half_t2
        out[..., 5] = 3.5 * f.kappa * f.S * half_t2
        return out

    def propagate(self, roe0: np.ndarray, dt_s: np.ndarray | float) -> np.ndarray:
        """ROE [K, 6] at epoch + dt_s from ROE roe0 (6,) at epoch."""
        x0 = np.asarray(roe0, dtype=float).reshape(6)
        roe = np.einsum("...ij,j->...i", self.stm(dt_s), x0)
        if self.da_rate_per_s != 0.0:
            roe = roe + self.da_rate_per_s * self.drag_response(dt_s)
        return roe

    def relative_rtn(self, roe0: np.ndarray, dt_s: np.ndarray | float) -> np.ndarray:
        """Deputy RTN position/velocity [K, 6] relative to the chief at epoch + dt_s."""
        chief = self.chief_at(dt_s)
        return roe_to_rtn(self.propagate(roe0, dt_s), chief[..., A], chief[..., U])


def roe_to_rtn_matrix(a_m: np.ndarray | float, u_rad: np.ndarray | float,
                      mu: float = MU_EARTH_M3_S2) -> np.ndarray:
    """Linear map [..., 6, 6] from ROE to RTN position/velocity (module docstring)."""
    a = np.asarray(a_m, dtype=float)
    u = np.asarray(u_rad, dtype=float)
    a, u = np.broadcast_arrays(a, u)
    an = a * np.sqrt(mu / a ** 3)
    cu, su = np.cos(u), np.sin(u)
    m = np.zeros(u.shape + (6, 6))
    m[..., 0, 0] = a
    m[..., 0, 2] = -a * cu
    m[..., 0, 3] = -a * su
    m[..., 1, 1] = a
    m[..., 1, 2] = 2.0 * a * su
    m[..., 1, 3] = -2.0 * a * cu
    m[..., 2, 4] = a * su
    m[..., 2, 5] = -a * cu
    m[..., 3, 2] = an * su
    m[..., 3, 3] = -an * cu
    m[..., 4, 0] = -1.5 * an
    m[..., 4, 2] = 2.0 * an * cu
    m[..., 4, 3] = 2.0 * an * su
    m[..., 5, 4] = an * cu
    m[..., 5, 5] = an * su
    return m


def rtn_to_roe_matrix(a_m: float, u_rad: float, mu: float = MU_EARTH_M3_S2) -> np.ndarray:
    """The inverse (6, 6) of roe_to_rtn_matrix at one (a, u), in closed form (scalar math).

    From the map of the module docstring with p = r/a, w = v/(a n): da = 4 p_R + 2 w_T,
    dlambda = p_T - 2 w_R, dex = 3 c p_R + s w_R + 2 c w_T, dey = 3 s p_R - c w_R + 2 s w_T,
    dix = s p_N + c w_N, diy = -c p_N + s w_N (c, s = cos u, sin u)."""
    return np.array(rtn_to_roe_entries(float(a_m), float(u_rad), mu)).reshape(6, 6)


def rtn_to_roe_entries(a: float, u_rad: float, mu: float) -> tuple:
    """rtn_to_roe_matrix's 36 entries row by row (scalar arithmetic only: also compiled by
    kalman_jit for the filter's measurement map)."""
    an = a * math.sqrt(mu / a ** 3)
    c, s = math.cos(u_rad), math.sin(u_rad)
    ia, iv = 1.0 / a, 1.0 / an
    return (4.0 * ia, 0.0, 0.0, 0.0, 2.0 * iv, 0.0,
            0.0, ia, 0.0, -2.0 * iv, 0.0, 0.0,
            3.0 * c * ia, 0.0, 0.0, s * iv, 2.0 * c * iv, 0.0,
            3.0 * s * ia, 0.0, 0.0, -c * iv, 2.0 * s * iv, 0.0,
            0.0, 0.0, s * ia, 0.0, 0.0, c * iv,
            0.0, 0.0, -c * ia, 0.0, 0.0, s * iv)


def roe_to_rtn(roe: np.ndarray, a_m: np.ndarray | float, u_rad: np.ndarray | float) -> np.ndarray:
    """RTN relative position/velocity [..., 6] of ROE [..., 6] at chief (a, mean u)."""
    return np.einsum("...ij,...j->...i", roe_to_rtn_matrix(a_m, u_rad), np.asarray(roe, dtype=float))


def rtn_to_roe(rtn: np.ndarray, a_m: np.ndarray | float, u_rad: np.ndarray | float) -> np.ndarray:
    """Inverse of roe_to_rtn (the 6x6 map is invertible for a > 0)."""
    m = roe_to_rtn_matrix(a_m, u_rad)
    rel = np.asarray(rtn, dtype=float)
    m, rel = np.broadcast_arrays(m, rel[..., None])
    return np.linalg.solve(m, rel)[..., 0]


def gve_matrix(a_m: np.ndarray | float, u_rad: np.ndarray | float,
               mu: float = MU_EARTH_M3_S2) -> np.ndarray:
    """Near-circular Gauss variational equations [..., 6, 3]: ROE change per RTN delta-v [m/s].

    For a deputy manoeuvre; a chief manoeuvre changes the ROE by minus this (to first order).
    """
    a = np.asarray(a_m, dtype=float)
    u = np.asarray(u_rad, dtype=float)
    a, u = np.broadcast_arrays(a, u)
    inv_v = 1.0 / np.sqrt(mu / a)
    cu, su = np.cos(u), np.sin(u)
    g = np.zeros(u.shape + (6, 3))
    g[..., 0, 1] = 2.0 * inv_v
    g[..., 1, 0] = -2.0 * inv_v
    g[..., 2, 0] = su * inv_v
    g[..., 2, 1] = 2.0 * cu * inv_v
    g[..., 3, 0] = -cu * inv_v
    g[..., 3, 1] = 2.0 * su * inv_v
    g[..., 4, 2] = cu * inv_v
    g[..., 5, 2] = su * inv_v
    return g


def apply_impulse(roe: np.ndarray, a_m: float, u_rad: float, dv_rtn_m_s: np.ndarray) -> np.ndarray:
    """ROE after a deputy impulse dv (RTN, m/s) at chief argument of latitude u (first order)."""
    return np.asarray(roe, dtype=float) + gve_matrix(a_m, u_rad) @ np.asarray(dv_rtn_m_s, dtype=float)


def mean_state_by_averaging(times_s: np.ndarray, chief_states: np.ndarray,
                            deputy_states: np.ndarray,
                            mu: float = MU_EARTH_M3_S2) -> tuple[float, ChiefOrbit, np.ndarray]:
    """Mean chief elements and mean ROE from truth samples covering one nodal period.

    times_s (K,) must be uniformly spaced over one nodal period with the end point excluded
    (t_k = t0 + k T / K), chief_states / deputy_states (K, 6) ECI. Returns (t_mid, chief, roe)
    at t_mid = the average sample time. First-order J2 short-period terms are harmonics of u and
    average out; secular drifts are linear over the window so their average is the midpoint
    value. Residual: O(J2^2) and the ~1e-4 relative rotation of the e-vector in the window.
    """
    t = np.asarray(times_s, dtype=float)
    chief = state_to_nonsingular(chief_states, mu)
    deputy = state_to_nonsingular(deputy_states, mu)
    roe = roe_from_nonsingular(chief, deputy)
    mean = chief.mean(axis=0)
    mean[RAAN] = np.unwrap(chief[:, RAAN]).mean() % TWO_PI
    mean[U] = np.unwrap(chief[:, U]).mean() % TWO_PI
    return float(t.mean()), ChiefOrbit.from_array(mean), roe.mean(axis=0)


def mean_state_from_truth(chief_state: np.ndarray, deputy_state: np.ndarray,
                          ballistic_m2_kg: tuple[float, float] = (0.0, 0.0),
                          force: ForceModel = ForceModel(), samples_per_orbit: int = 600,
                          step_s: float = 5.0) -> tuple[float, ChiefOrbit, np.ndarray]:
    """Mean chief elements and mean ROE of a truth formation, for initialising the fast model.

    Propagates the pair over one nodal period with the truth model and applies
    mean_state_by_averaging. The period is first estimated from the osculating elements (whose
    semi-major axis differs from the mean one by up to ~10 km at 600 km because of J2), then
    recomputed from the first-pass mean elements and the averaging redone. Returns
    (t_mid, chief, roe) with t_mid in seconds after the epoch of the given states.
    """
    states = np.array([chief_state, deputy_state], dtype=float)
    osc = state_to_nonsingular(states[0])
    period = nodal_period(osc[A], math.hypot(osc[EX], osc[EY]), osc[INC])
    for _ in range(2):
        traj = propagate(states, ballistic_m2_kg, period, step_s=step_s, force=force,
                         output_step_s=period / samples_per_orbit)
        k = samples_per_orbit
        t_mid, chief, roe = mean_state_by_averaging(traj.times_s[:k], traj.states[:k, 0],
                                                    traj.states[:k, 1])
        period = nodal_period(chief.a_m, chief.eccentricity, chief.i_rad)
    return t_mid, chief, roe
