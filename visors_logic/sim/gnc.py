"""GNC stand-ins: relative navigation, maneuver planning and execution, GNC-046 and GNC-047.

Simple, but each piece does what its flight counterpart is specified to do:

* :class:`Navigation` -- a Kalman filter on the mean ROE fed by differential-GNSS relative
  measurements while the ISL brings the remote's GNSS data (see the class); its covariance is
  what GNC-046 and GNC-047 use. Without measurements it grows through the process noise.
* :class:`Guidance` -- impulsive ROE control through the Gauss variational equations (roe.py
  gve_matrix) composed with the J2/drag STM: in each control cycle of one orbit it places a
  tangential/radial pair at the argument of latitude of the wanted relative-eccentricity change
  and half an orbit later, and a normal burn at the argument of latitude of the wanted
  relative-inclination change (the fuel-optimal locations for e and i), and solves the
  resulting linear system for the burns by least squares. Standby and science keeping correct
  the full error when it exceeds a deadband; a transfer spreads the change over
  ``transfer_orbits`` cycles (closed loop: every cycle re-plans from the latest estimate).
* :class:`CollisionRiskService` (GNC-046) -- next time within 24 h at which the RN separation
  (da included) minus 3 sigma falls below 5 m, on a vectorised grid using
  :func:`.safety.rn_margin` (STM propagation of the estimate and its covariance) plus the
  process-noise growth over the look-ahead. Evaluated every ``period_s``, cached, and re-evaluated after any
  maneuver or when sigma grew by more than ``regrow_factor`` since the last evaluation.
* :func:`plan_cam` (GNC-047) -- one impulse, its time within the next orbit, direction and
  magnitude searched so that the RN separation including da minus 3 sigma reaches ``safe_m``
  within an orbit and holds for 24 h, with the smallest delta-v up to the ConOps Table 4 escape
  allocation (150 mm/s); see the function for what changed from the ConOps' single burn.
* :func:`execute` -- applies a proportional (1-sigma ``scale``) and absolute per-axis
  (``abs_m_s``) execution error.

Relative orbits of ConOps Table 3 (:func:`standby_roe`, :func:`science_roe`): parallel e/i
vectors. Standby: 200 m minimum cross-track (RN) separation. Science: 20 m minimum
cross-track separation, and an along-track offset chosen so that the separation is 40 m at the
alignment point (u - phi = -90 deg, where the radial offset is zero): |(a dl - 40, -20)| = 40 m.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from . import kalman_jit
from .roe import RelativeOrbitModel, gve_matrix, rtn_to_roe_matrix
from .safety import GNC046_HORIZON_S, GNC046_THRESHOLD_M, min_rn_separation, rn_margin, rn_margin_clear

STANDBY_MIN_RN_M = 200.0    # [CONOPS] Table 3
SCIENCE_MIN_RN_M = 20.0     # [CONOPS] Table 3
SCIENCE_SEPARATION_M = 40.0  # [CONOPS] 40 m focal length at alignment
ESCAPE_BUDGET_M_S = 0.150   # [CONOPS] Table 4 collision avoidance (escape) 150 mm/s

#: Default GNC-047 target [m]: the 24 h minimum RN separation (with da) minus 3 sigma to establish.
CAM_TARGET_M = 15.0

NO_RISK_S = 1.0e9  # the gnc_time_to_risk_s channel's "none within 24 h" value (monitors.yaml)


def ei_roe(sep_e_m: float, sep_i_m: float, angle_rad: float, a_m: float, dlambda_m: float = 0.0) -> np.ndarray:
    return np.array([0.0, dlambda_m, sep_e_m * math.cos(angle_rad), sep_e_m * math.sin(angle_rad),
                     sep_i_m * math.cos(angle_rad), sep_i_m * math.sin(angle_rad)]) / a_m


def standby_roe(a_m: float, angle_rad: float = math.radians(90.0)) -> np.ndarray:
    return ei_roe(STANDBY_MIN_RN_M, STANDBY_MIN_RN_M, angle_rad, a_m)


def science_roe(a_m: float, angle_rad: float = math.radians(90.0)) -> np.ndarray:
    along = SCIENCE_SEPARATION_M - math.sqrt(SCIENCE_SEPARATION_M ** 2 - SCIENCE_MIN_RN_M ** 2)
    return ei_roe(SCIENCE_MIN_RN_M, SCIENCE_MIN_RN_M, angle_rad, a_m, dlambda_m=along)


def closed_form_min_rn(roe: np.ndarray, a_m: float) -> np.ndarray:
    x = np.asarray(roe, float)
    return min_rn_separation(x[..., 2:4], x[..., 4:6], a_m)


# ------------------------------------------------------------------ navigation

@dataclass
class NavConfig:
    """Relative navigation filter settings.

    The papers give no relative-navigation accuracy figure (the ConOps says only that GNSS data
    are shared over the XLINK for a "flight-proven relative navigation algorithm"); the defaults
    are typical of carrier-phase differential GNSS between small satellites: 2 cm per RTN axis in
    relative position and 0.2 mm/s in relative velocity, one measurement a minute, and a white
    unmodelled differential acceleration of 1e-6 m/s^1.5 per axis (differential drag / SRP
    uncertainty of CubeSats; ~0.1 m of radial error after an hour without measurements).
    """
    meas_sigma_m: float = 0.02
    meas_sigma_m_s: float = 2.0e-4
    meas_period_s: float = 60.0
    accel_noise: float = 1.0e-6
    init_sigma_m: float = 0.05


_RN5 = np.array([0, 2, 3, 4, 5])  # the ROE that enter the RN position (all but dlambda)

try:
    # the gufunc behind np.linalg.inv without its per-call checks and error-state set-up (most of
    # the cost of a 6x6 inverse): the filter inverts only S = P + R, positive definite (R is)
    from numpy.linalg import _umath_linalg

    def _inv(a: np.ndarray) -> np.ndarray:
        return _umath_linalg.inv(a, signature="d->d")

    def _eigvalsh(a: np.ndarray) -> np.ndarray:
        # np.linalg.eigvalsh's gufunc (the same bits, ascending), without its checks (the RN
        # block's sigma: ~3 us instead of ~8 per 5x5)
        return _umath_linalg.eigvalsh_lo(a, signature="d->d")
except (ImportError, AttributeError):  # pragma: no cover - another numpy's layout
    _inv = np.linalg.inv
    _eigvalsh = np.linalg.eigvalsh
_IX5 = np.ix_(_RN5, _RN5)
#: Whether _kalman_update may use the compiled update (kalman_jit.py) when numba is there.
_JIT = True


def _process_noise(a_m: float, accel_noise: float) -> np.ndarray:
    """Q [1/s] of the dimensionless ROE: white acceleration noise (m/s^1.5, each RTN axis) mapped
    by the GVE and averaged over the argument of latitude."""
    u = np.linspace(0.0, 2 * math.pi, 36, endpoint=False)
    g = gve_matrix(a_m, u)
    return accel_noise ** 2 * np.mean(g @ np.swapaxes(g, -1, -2), axis=0)


class Navigation:
    """Kalman filter on the mean ROE (6 states) of one member (the OSC relative to the DSC).

    Time update: the GNC's J2 + differential-drag STM (Koenig et al. 2017) for the state and
    P <- Phi P Phi^T + Q dt. Measurement update, every ``meas_period_s`` while the remote's GNSS
    data arrive over the ISL and navigation is healthy: the differential-GNSS relative state
    (RTN position and velocity with the noise above) turned into a mean-ROE pseudo-measurement
    (the plant maps the measured osculating states to mean elements, meanosc.py; the noise is
    mapped by the inverse linear ROE -> RTN map), z = x + v, R = M R_rtn M^T. Manoeuvres: the
    member's own burns and the remote's (announced over the ISL) shift the state by the GVE and
    add the execution-error covariance; a burn it does not hear about is found by the next
    measurements. Without measurements the covariance grows through Q and the STM (the da
    uncertainty feeds dlambda).
    """

    #: The last measurement's (model, (meas sigmas), ROE <- RTN map, R in ROE) of any filter.
    _meas_memo: tuple | None = None

    def __init__(self, config: NavConfig, a_m: float, rng: np.random.Generator,
                 x0: np.ndarray | None = None, model: RelativeOrbitModel | None = None, t0: float = 0.0):
        self.c, self.a, self.rng = config, a_m, rng
        s0 = config.init_sigma_m / a_m
        self.P = np.diag([s0 ** 2, (4 * s0) ** 2, s0 ** 2, s0 ** 2, s0 ** 2, s0 ** 2])
        x_true = np.zeros(6) if x0 is None else np.asarray(x0, float)
        self.x = x_true + np.linalg.cholesky(self.P) @ rng.standard_normal(6)
        self.model = model
        self.t = t0
        self.t_meas = -math.inf
        self.degraded = False
        self.Q = _process_noise(a_m, config.accel_noise)
        self._q_rn: float | None = None
        self._qdt: tuple[float, np.ndarray] = (0.0, 0.0 * self.Q)  # the last (dt, Q dt)
        self.updates = 0
        self._sigma_of: np.ndarray | None = None
        self._sigma = 0.0
        self._bound_of: np.ndarray | None = None  # the covariance whose squared Frobenius norm of
        self._bound = 0.0                         # the RN block (sigma_exceeds) is _bound
        self._r_sd = np.array([config.meas_sigma_m] * 3 + [config.meas_sigma_m_s] * 3)  # RTN noise sd
        # the generator's next measurement draws, taken by a compiled skip and not used there
        # (events.EventStepper._fly_batch): the next measurements use them first (noise_draw)
        self.ahead: np.ndarray | None = None

    def noise_draw(self) -> np.ndarray:
        """The next measurement's six standard normal draws from the filter's own stream."""
        ahead = self.ahead
        if ahead is None:
            return self.rng.standard_normal(6)
        self.ahead = ahead[1:] if ahead.shape[0] > 1 else None
        return ahead[0]

    # -- time update
    def _propagate(self, dt: float) -> None:
        m = self.model
        assert m is not None  # both callers check for a model first
        jit = kalman_jit.predictor() if _JIT else None
        if jit is not None:  # the same time update compiled (kalman_jit.py)
            self.x, self.P = jit(m.kernel_params, self.P, self.x, self.Q, dt)
            return
        phi = m.stm1(dt)
        x = phi.dot(self.x)  # (2-D dot: a cheaper call than @)
        if m.da_rate_per_s != 0.0:
            x += m.da_rate_per_s * m.drag_response1(dt)
        self.x = x
        qdt = self._qdt
        if qdt[0] != dt:
            qdt = self._qdt = (dt, self.Q * dt)
        self.P = phi.dot(self.P).dot(phi.T) + qdt[1]

    def predict(self, t: float) -> None:
        dt = t - self.t
        if dt <= 0.0 or self.model is None:
            return
        self._propagate(dt)
        self.model = self.model.at(dt)
        self.t = t

    # -- measurement update
    def measurement_due(self, t: float, degraded: bool) -> bool:
        self.degraded = degraded
        return not degraded and t - self.t_meas >= self.c.meas_period_s

    def update(self, t: float, true_mean_roe: np.ndarray, model: RelativeOrbitModel) -> None:
        """Process one differential-GNSS measurement of the true (mean) relative state at t."""
        _kalman_update([self], t, true_mean_roe, model)

    def _measurement_map(self, model: RelativeOrbitModel) -> tuple[np.ndarray, np.ndarray]:
        """The measurement noise's map and covariance in ROE at the model's epoch: (M diag(sd),
        M R_rtn M^T) with M the ROE <- RTN map (the members measure at one t on one model:
        computed once for all)."""
        key = (self.c.meas_sigma_m, self.c.meas_sigma_m_s)
        memo = Navigation._meas_memo
        if memo is not None and memo[0] is model and memo[1] == key:
            return memo[2], memo[3]
        m_sd = rtn_to_roe_matrix(model.chief.a_m, model.chief.u_rad) * self._r_sd
        r = m_sd.dot(m_sd.T)  # M R_rtn M^T, R_rtn = diag(sd)^2
        Navigation._meas_memo = (model, key, m_sd, r)
        return m_sd, r

    def impulse(self, t: float, dv_rtn: np.ndarray, sign: float, exec_sigma_m_s: np.ndarray) -> None:
        """A known manoeuvre (own, or the remote's announced over the ISL) at t."""
        self.predict(t)
        if self.model is None:
            return
        c = self.model.chief
        g = gve_matrix(c.a_m, c.u_rad) * sign
        self.x = self.x + g @ np.asarray(dv_rtn, float)
        self.P = self.P + g @ np.diag(np.asarray(exec_sigma_m_s, float) ** 2) @ g.T

    # -- outputs
    @property
    def meas_period_s(self) -> float:
        return self.c.meas_period_s

    def estimate(self, t: float) -> np.ndarray:
        self.predict(t)
        return self.x.copy()

    def covariance(self) -> np.ndarray:
        return self.P.copy()

    @property
    def sigma(self) -> float:
        """Conservative RN-plane 1-sigma [m] (any argument of latitude): the RN rows of the ROE ->
        RTN map have norm <= sqrt(2) a on (da, de, di). Cached until P changes."""
        if self._sigma_of is not self.P:
            self._sigma = float(math.sqrt(2.0 * max(float(_eigvalsh(self.P[_IX5])[-1]), 0.0)) * self.a)
            self._sigma_of = self.P
        return self._sigma

    def sigma_exceeds(self, limit: float) -> bool:
        """``sigma > limit``, mostly without the eigenvalue: lambda_max of the (PSD) RN block is
        at most its Frobenius norm, which decides when it is below the limit (GNC-046's
        re-evaluation test, where sigma is typically < 0.9 of the limit)."""
        if self._sigma_of is not self.P:
            if self._bound_of is not self.P:
                f = self.P[_IX5].ravel()
                self._bound, self._bound_of = float(f @ f), self.P
            upper = math.sqrt(2.0 * math.sqrt(max(self._bound, 0.0))) * self.a
            if upper * (1.0 + 1e-9) <= limit:
                return False
        return self.sigma > limit

    def sigma_token(self) -> float | np.ndarray:
        """What the current sigma can be computed from later (:meth:`sigmas`): the covariance
        itself (never modified in place: every update makes a new one), or sigma if known."""
        return self._sigma if self._sigma_of is self.P else self.P

    def sigmas(self, tokens: list) -> np.ndarray:
        """The sigma of each :meth:`sigma_token` (floats pass through), the eigenvalues of all the
        covariances in one batched call (the same figures as the ``sigma`` property's)."""
        out = np.zeros(len(tokens))
        where: dict[int, int] = {}
        mats: list[np.ndarray] = []
        rows: list[int] = []
        cols: list[int] = []
        for i, tk in enumerate(tokens):
            if type(tk) is np.ndarray:
                j = where.get(id(tk))
                if j is None:
                    j = where[id(tk)] = len(mats)
                    mats.append(tk)
                rows.append(i)
                cols.append(j)
            else:
                out[i] = tk
        if mats:
            lam = _eigvalsh(np.stack(mats)[:, _RN5][:, :, _RN5])[:, -1]
            out[rows] = (np.sqrt(2.0 * np.maximum(lam, 0.0)) * self.a)[cols]
        return out

    @property
    def q_rn(self) -> float:
        """Growth rate [m^2/s] of the RN variance from the process noise (GNC-046 look-ahead).
        (Q and a are constants of the filter: computed once.)"""
        if self._q_rn is None:
            q5 = self.Q[np.ix_([0, 2, 3, 4, 5], [0, 2, 3, 4, 5])]
            self._q_rn = float(2.0 * np.linalg.eigvalsh(q5)[-1] * self.a ** 2)
        return self._q_rn


def measure(navs: list, t: float, true_mean_roe: np.ndarray, model: RelativeOrbitModel) -> None:
    """``nav.update(t, true_mean_roe, model)`` for each filter of ``navs`` (the members due at one
    navigation slot), the built-in filters of one configuration together (_kalman_update: their
    common covariance work done once)."""
    if not navs:
        return
    first: Navigation = navs[0]
    if any(type(n) is not Navigation or (n.c is not first.c and n.c != first.c) or n.a != first.a for n in navs):
        for n in navs:
            n.update(t, true_mean_roe, model)
        return
    _kalman_update(navs, t, true_mean_roe, model)


def _same_matrix(p: np.ndarray, q: np.ndarray) -> bool:
    """Whether two covariances are the same bits (the members' filters usually are: same start,
    same measurement times and models, the same burns heard)."""
    return p is q or p.tobytes() == q.tobytes()


def _kalman_update(navs: list, t: float, true_mean_roe: np.ndarray, model: RelativeOrbitModel) -> None:
    """The Kalman update of the filters ``navs`` (Navigation, one configuration) by one
    measurement at t each. Numpy on 6x6 matrices is all call overhead, so: 2-D ``dot`` products
    (cheaper calls than ``@``'s ufunc), and the covariance work (time update, gain, update) done
    once for the filters whose covariance, model and epoch are the same (the members' filters
    measured at the same slots usually are): it does not depend on the measurements. Every
    filter gets the same operations on its own vectors as alone, so the same bits alone or with
    others (tests/sim/test_navigation.py), and draws its measurement noise from its own random
    stream, in order.

    The measurement observes the whole state (H = I): with S = P + R and the gain K = P S^-1,
    I - K = R S^-1, so the Joseph form (I - K) P (I - K)^T + K R K^T and the short forms
    (I - K) P and K R are the same matrix, P - P S^-1 P, in exact arithmetic; the update is
    x <- x + K (z - x), P <- K R (one product; tests/sim/test_navigation.py checks the filter
    against the textbook Joseph form)."""
    first: Navigation = navs[0]
    true = np.asarray(true_mean_roe, float)
    jit = kalman_jit.kernel() if _JIT else None
    if jit is not None:  # the same update compiled (kalman_jit.py), one call per filter
        m1, r_sd = model.kernel_params, first._r_sd
        for n in navs:
            m0, t0 = n.model, n.t
            step = m0 is not None and t > t0
            n.x, p1, n._bound = jit(m0.kernel_params if step else m1, m1, n.P, n.x, n.Q,
                                    t - t0 if step else 0.0, r_sd, true, n.noise_draw())
            n.model, n.t, n.t_meas = model, t, t
            n.P = n._bound_of = p1
            n.updates += 1
        return
    m_sd, r = first._measurement_map(model)  # (the chief re-anchored from the member's own GNSS)
    done: list[tuple] = []  # (P before, its model, epoch, P after, K, bound) per covariance
    for n in navs:
        m0, t0, p0 = n.model, n.t, n.P
        step = m0 is not None and t > t0
        hit = next((d for d in done if d[1] is m0 and d[2] == t0 and _same_matrix(d[0], p0)), None)
        if hit is None:
            pp = p0
            if step:
                assert m0 is not None
                dt = t - t0
                phi = m0.stm1(dt)
                qdt = n._qdt
                if qdt[0] != dt:
                    qdt = n._qdt = (dt, n.Q * dt)
                pp = phi.dot(p0).dot(phi.T) + qdt[1]
            k = pp.dot(_inv(pp + r))  # P S^-1
            p1 = k.dot(r)
            f = p1[_IX5].ravel()
            hit = (p0, m0, t0, p1, k, float(f.dot(f)))  # (sigma_exceeds' squared Frobenius norm)
            done.append(hit)
        p1, k, bound = hit[3:]
        x = n.x
        if step:
            assert m0 is not None
            dt = t - t0
            x = m0.stm1(dt).dot(x)
            if m0.da_rate_per_s != 0.0:
                x += m0.da_rate_per_s * m0.drag_response1(dt)
        z = true + m_sd.dot(n.noise_draw())
        n.x = x + k.dot(z - x)
        n.model, n.t, n.t_meas = model, t, t
        n.P = n._bound_of = p1
        n._bound = bound
        n.updates += 1


# ------------------------------------------------------------------ GNC-046

@dataclass
class RiskConfig:
    period_s: float = 600.0
    grid_s: float = 30.0
    regrow_factor: float = 1.2
    n_sigma: float = 3.0
    threshold_m: float = GNC046_THRESHOLD_M
    horizon_s: float = GNC046_HORIZON_S


def time_to_risk(model: RelativeOrbitModel, roe: np.ndarray, cov: np.ndarray, growth_m_per_s: float,
                 c: RiskConfig, q_rn_m2_s: float = 0.0) -> float | None:
    """First time [s from the model epoch] within the horizon at which RN separation (including
    da and its drift: safety.rn_margin maps the full ROE) minus n sigma is below the threshold.
    sigma: the propagated covariance, grown by the process noise over the look-ahead
    (sqrt(sigma^2 + q_rn tau): no measurement is assumed in the future) plus an optional linear
    growth. Most evaluations are settled without the grid: when safety.rn_margin_clear proves the
    margin above the threshold over the horizon (the closed-form e/i ellipse minimum at one node
    an hour, bounds of the drift between nodes and of sigma) the answer is None, as the grid's
    would be; otherwise the grid is evaluated as before."""
    tau = _look_ahead(c.horizon_s, c.grid_s)
    if rn_margin_clear(model, roe, cov, tau, c.threshold_m, c.n_sigma, q_rn_m2_s, growth_m_per_s):
        return None  # a lower bound of the margin clears the threshold on the whole grid
    return grid_time_to_risk(model, roe, cov, growth_m_per_s, c, q_rn_m2_s)


@functools.lru_cache(maxsize=8)
def _look_ahead(horizon_s: float, grid_s: float) -> np.ndarray:
    """GNC-046's look-ahead times (every grid_s to the horizon), made once per configuration
    (read-only: shared by every evaluation)."""
    tau = np.arange(0.0, horizon_s + grid_s, grid_s)
    tau.flags.writeable = False
    return tau


def grid_time_to_risk(model: RelativeOrbitModel, roe: np.ndarray, cov: np.ndarray, growth_m_per_s: float,
                      c: RiskConfig, q_rn_m2_s: float = 0.0) -> float | None:
    """:func:`time_to_risk` by the grid alone (every ``grid_s`` over the horizon, the crossing
    interpolated linearly): what the clearance shortcut must agree with."""
    tau = _look_ahead(c.horizon_s, c.grid_s)
    sep, sigma = rn_margin(model, roe, cov, tau)
    if q_rn_m2_s:
        sigma = np.sqrt(sigma * sigma + q_rn_m2_s * tau)
    margin = sep - c.n_sigma * (sigma + growth_m_per_s * tau)
    below = np.flatnonzero(margin < c.threshold_m)
    if below.size == 0:
        return None
    k = int(below[0])
    if k == 0:
        return 0.0
    m0, m1 = margin[k - 1], margin[k]  # linear interpolation of the crossing
    return float(tau[k - 1] + (m0 - c.threshold_m) / (m0 - m1) * c.grid_s)


class CollisionRiskService:
    def __init__(self, config: RiskConfig):
        self.c = config
        self.t_eval = -math.inf
        self.sigma_eval = 0.0
        self.result: float | None = None
        self.evaluations = 0
        self.stale = True

    def invalidate(self) -> None:
        """A maneuver changed the orbit: re-evaluate at the next opportunity (the cached value is
        reported until then)."""
        self.stale = True

    def due(self, t: float, sigma: float) -> bool:
        return (self.stale or t - self.t_eval >= self.c.period_s
                or sigma > self.c.regrow_factor * self.sigma_eval)

    def due_for(self, t: float, nav) -> bool:
        """``due(t, nav.sigma)``, asking the filter for sigma only when the clock does not decide
        (and through its sigma_exceeds when it has one)."""
        return self.stale or t - self.t_eval >= self.c.period_s or self.regrown(nav)

    def regrown(self, nav) -> bool:
        """Whether the filter's sigma grew past regrow_factor times that of the last evaluation."""
        limit = self.c.regrow_factor * self.sigma_eval
        exceeds = getattr(nav, "sigma_exceeds", None)
        return exceeds(limit) if exceeds is not None else nav.sigma > limit

    def evaluate(self, t: float, model: RelativeOrbitModel, roe: np.ndarray, cov: np.ndarray,
                 sigma: float, growth: float, q_rn: float = 0.0) -> None:
        self.result = time_to_risk(model, roe, cov, growth, self.c, q_rn)
        self.t_eval, self.sigma_eval, self.stale = t, sigma, False
        self.evaluations += 1

    def value(self, t: float) -> float:
        """The gnc_time_to_risk_s channel: cached prediction aged to ``t``."""
        if self.result is None:
            return NO_RISK_S
        return max(0.0, self.result - (t - self.t_eval))


# ------------------------------------------------------------------ guidance

@dataclass
class Burn:
    t: float
    dv: np.ndarray  # RTN, m/s, of the maneuvering spacecraft
    purpose: str


@dataclass
class GuidanceConfig:
    transfer_orbits: int = 5
    science_orbits: int = 10
    lead_s: float = 120.0
    standby_deadband_m: float = 10.0
    science_deadband_m: float = 0.5
    standby_tolerance_m: float = 10.0
    science_tolerance_m: float = 2.0
    min_burn_m_s: float = 5.0e-5
    cam_lead_s: float = 60.0
    cam_safe_m: float = CAM_TARGET_M
    exec_scale: float = 0.01
    exec_abs_m_s: float = 1.0e-4


def _next_time_at(u_target: float, t0: float, u0: float, u_rate: float) -> float:
    du = (u_target - u0) % (2 * math.pi)
    return t0 + du / u_rate


RADIAL_WEIGHT = 0.25  # radial burns are ~2x less efficient for e and cost drift: penalise them
QUADRATURE_WEIGHT = 0.5
CLOSE_RN_M = 60.0


def plan_to(model: RelativeOrbitModel, t_now: float, x_est: np.ndarray, target: np.ndarray, t_end: float,
            lead_s: float, sign: float, purpose: str,
            anchors: tuple[float, float] | None = None) -> tuple[list[Burn], tuple[float, float]]:
    """Burns that bring the ROE from the estimate ``x_est`` (at ``t_now``, the epoch of
    ``model``) to ``target`` at ``t_end``. ``sign`` is +1 for the OSC (the ROE's deputy) and -1
    for the DSC (a chief burn changes the ROE by minus its GVE effect).

    Nodes every half orbit: tangential (and penalised radial) burns starting at the argument of
    latitude of the wanted relative e-vector change, normal burns starting at that of the wanted
    relative i-vector change (the fuel-optimal locations). Over at least three in-plane nodes
    the tangential pattern meets da, the e-vector and dlambda at the cost of the two-burn
    e-vector change. The weighted minimum-norm least-squares solution of the linear system (GVE
    composed with the STM to ``t_end``) spreads the change evenly over the nodes, so a long
    transfer shrinks or grows the e/i vectors progressively (passive safety all along).
    ``anchors`` (t_e, t_i) pin the node grids (t_e + k T/2, t_i + k T/2) so that a closed-loop
    re-plan keeps the alternating pattern instead of skipping half-orbit nodes. Returns (burns,
    anchors).
    """
    f = model.factors
    u_rate = f.arg_latitude_rate if model.j2 else f.n
    period = 2 * math.pi / u_rate
    a = model.chief.a_m
    t_start = t_now + lead_s
    coast0 = model.propagate(x_est, max(t_end, t_start + 2 * period) - t_now)[0]
    want0 = np.asarray(target, float) - coast0
    u_start = model.chief.u_rad + u_rate * lead_s
    ue = math.atan2(want0[3], want0[2]) if math.hypot(want0[2], want0[3]) * a > 1e-3 else u_start
    ui = math.atan2(want0[5], want0[4]) if math.hypot(want0[4], want0[5]) * a > 1e-3 else u_start
    if anchors is None:
        anchors = (_next_time_at(ue, t_start, u_start, u_rate), _next_time_at(ui, t_start, u_start, u_rate))
    half = 0.5 * period
    t1 = anchors[0] + max(0, math.ceil((t_start - anchors[0]) / half)) * half
    t3 = anchors[1] + max(0, math.ceil((t_start - anchors[1]) / half)) * half
    t_end = max(t_end, t1 + period + 60.0, t3 + 0.5 * period + 60.0)
    want = np.asarray(target, float) - model.propagate(x_est, t_end - t_now)[0]
    if np.max(np.abs(want)) * a < 1e-3:
        return [], anchors
    # Near the science orbit a tangential burn's da would shift the RN ellipse radially by as much
    # as it changes the e-vector, eating the passive-safety margin: there the e-vector is changed
    # with radial burns (no da, twice the delta-v), elsewhere with tangential ones.
    close = float(closed_form_min_rn(x_est, a)) < CLOSE_RN_M
    w_t, w_r = (RADIAL_WEIGHT, 1.0) if close else (1.0, RADIAL_WEIGHT)
    nodes = []
    tk = t1
    while tk <= t_end - 30.0:
        nodes += [(tk, 1, w_t), (tk, 0, w_r)]
        tk += 0.5 * period
    tk = t3
    while tk <= t_end - 30.0:
        # normal burns at the i-change node, and (penalised) a quarter orbit later: the only way
        # to correct an i-vector error perpendicular to the planned change
        nodes += [(tk, 2, 1.0), (tk + 0.25 * period, 2, QUADRATURE_WEIGHT)]
        tk += 0.5 * period
    times = np.array([n[0] for n in nodes])
    chief = model.chief_at(times - t_now)
    g = gve_matrix(chief[:, 0], chief[:, 5])            # (K, 6, 3)
    phi = model.stm(t_end - times)                      # (K, 6, 6)
    axes = np.array([n[1] for n in nodes])
    weights = np.array([n[2] for n in nodes])
    cols = np.einsum("kij,kj->ki", phi, g[np.arange(len(nodes)), :, axes]) * (sign * weights)[:, None]
    y, *_ = np.linalg.lstsq(cols.T, want, rcond=1e-6)
    burns: dict[float, np.ndarray] = {}
    for (tk, ax, w), value in zip(nodes, y):
        burns.setdefault(float(round(tk)), np.zeros(3))[ax] += w * value
    return [Burn(tk, dv, purpose) for tk, dv in sorted(burns.items()) if np.linalg.norm(dv) > 0], anchors


def _sphere_directions(n: int) -> np.ndarray:
    """n unit vectors (R, T, N) spread evenly on the sphere (Fibonacci lattice)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    r = np.sqrt(1.0 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


CAM_DIRECTIONS = 96
CAM_MAGNITUDES = 30
CAM_BURN_TIMES = 12
CAM_HORIZON_S = GNC046_HORIZON_S
#: Allowance [m] of the CAM's 24 h check for what the mean linear model leaves out (short-period
#: J2, curvature of the along-track drift; tests/sim/test_safety.py: < ~1 m at 20-200 m).
CAM_MODEL_ALLOWANCE_M = 2.0


def plan_cam(model: RelativeOrbitModel, t_now: float, x_est: np.ndarray, sigma_m: float, sign: float,
             lead_s: float = 60.0, safe_m: float = CAM_TARGET_M, budget_m_s: float = ESCAPE_BUDGET_M_S,
             covariance: np.ndarray | None = None, horizon_s: float = CAM_HORIZON_S,
             deadline_s: float | None = None) -> Burn:
    """GNC-047: one impulse that establishes a safe RN separation within one orbit, for 24 h.

    Judged by the honest metrics of safety.py (da and its along-track drift included), not by
    the da-blind e/i closed form of this module's first version. Two consequences, which change
    the ConOps design of a single T/N burn at a fixed time:

    * A tangential burn's da shifts the RN ellipse radially by exactly as much as it grows the
      e-vector (a da = a |de| = 2 a dv_T / v), so it cannot open the RN separation; at any one
      argument of latitude the radial burn's e-change is perpendicular to the normal burn's
      i-change, so no single burn grows parallel e/i vectors together. From the 20 m science
      orbit a single burn reaches little more than ~20 m; a 50 m target is unreachable.
    * The ConOps lets GNC "compute the time and magnitude of this maneuver": the burn time is
      searched too, over CAM_BURN_TIMES instants within one orbit after ``lead_s`` (and before
      the predicted risk ``deadline_s`` - lead_s, if given).

    Search: CAM_DIRECTIONS directions on the R/T/N sphere x CAM_MAGNITUDES magnitudes up to the
    escape allocation (Table 4, 150 mm/s) x burn times. Screen: the one-orbit minimum RN
    separation including da (min_rn_separation_orbit) minus 3 sigma. Verify, in increasing
    delta-v among the candidates whose screen reaches ``safe_m``: the minimum over the next 24 h
    (GNC-046's horizon, J2 STM + differential drag, safety.min_separation) minus the propagated
    3 sigma and CAM_MODEL_ALLOWANCE_M must reach 0.8 ``safe_m``. The first that passes is flown;
    if none does, the candidate with the largest verified 24 h margin (the safest single burn).
    """
    from .safety import min_rn_separation_orbit, min_separation

    f = model.factors
    period = 2 * math.pi / (f.arg_latitude_rate if model.j2 else f.n)
    last = period
    if deadline_s is not None:
        last = min(last, max(0.0, deadline_s - lead_s))
    offsets = lead_s + np.linspace(0.0, last, CAM_BURN_TIMES, endpoint=False) if last > 0 else np.array([lead_s])
    dirs = _sphere_directions(CAM_DIRECTIONS)
    mags = np.linspace(budget_m_s / CAM_MAGNITUDES, budget_m_s, CAM_MAGNITUDES)
    dv1 = (mags[:, None, None] * dirs[None, :, :]).reshape(-1, 3)
    chiefs = model.chief_at(offsets)
    xb = model.propagate(x_est, offsets)
    g = gve_matrix(chiefs[:, 0], chiefs[:, 5]) * sign                   # (B, 6, 3)
    x = xb[:, None, :] + np.einsum("bij,kj->bki", g, dv1)              # (B, K, 6)
    a = model.chief.a_m
    screen = min_rn_separation_orbit(x, a, n_samples=36, zoom_levels=3) - 3.0 * sigma_m  # (B, K)
    cov0 = np.eye(6) * (sigma_m / a) ** 2 if covariance is None else np.asarray(covariance, float)
    norms = np.broadcast_to(np.linalg.norm(dv1, axis=1), screen.shape)
    flat_screen, flat_norm = screen.ravel(), norms.ravel()

    def verified(idx: int) -> float:
        b, k = divmod(idx, dv1.shape[0])
        post = RelativeOrbitModel(type(model.chief).from_array(chiefs[b]), j2=model.j2,
                                  da_rate_per_s=model.da_rate_per_s, chief_a_rate_m_s=model.chief_a_rate_m_s)
        phi = model.stm(offsets[b])[0]
        _, m = min_separation(post, x[b, k], horizon_s, "rn", phi @ cov0 @ phi.T, 3.0)
        return m - CAM_MODEL_ALLOWANCE_M

    best, best_margin = None, -math.inf
    ok = np.flatnonzero(flat_screen >= safe_m)
    when = np.repeat(np.arange(len(offsets)), dv1.shape[0])           # earliest first among equals
    for idx in ok[np.lexsort((-flat_screen[ok], when[ok], flat_norm[ok]))][:40]:
        m = verified(int(idx))
        if m > best_margin:
            best, best_margin = int(idx), m
        if m >= 0.8 * safe_m:
            best = int(idx)
            break
    else:
        # target out of reach: the safest single burn, and the cheapest within 0.5 m of it
        tried = [(float(flat_norm[i]), verified(int(i)), int(i)) for i in np.argsort(-flat_screen)[:40]]
        if best is not None:
            tried.append((float(flat_norm[best]), best_margin, best))
        top = max(m for _, m, _ in tried)
        best = min((n, i) for n, m, i in tried if m >= top - 0.5)[1]
    b, k = divmod(best, dv1.shape[0])
    return Burn(t_now + float(offsets[b]), dv1[k].copy(), "cam")


def execute(dv: np.ndarray, cfg: GuidanceConfig, rng: np.random.Generator) -> np.ndarray:
    dv = np.asarray(dv, float)
    return dv * (1.0 + cfg.exec_scale * rng.standard_normal()) + cfg.exec_abs_m_s * rng.standard_normal(3)


#: The along-track (dlambda) part of a transfer's arrival tolerance is this many times the rest.
#: dlambda drifts at -3/2 n a da: the 0.1 mm/s absolute execution error of a small correction
#: leaves ~0.2 m of a da and so ~2 m of drift per orbit, which science/standby keeping removes;
#: holding dlambda to the 2 m science tolerance made the arrival time a matter of luck.
ALONG_TRACK_TOLERANCE_FACTOR = 5.0


def transfer_error_m(x: np.ndarray, target: np.ndarray, a_m: float) -> float:
    """Largest ROE error [m] of x from a target, the along-track one scaled down (see above)."""
    return transfer_error(np.asarray(x, float).tolist(), np.asarray(target, float).tolist(), a_m,
                          ALONG_TRACK_TOLERANCE_FACTOR)


def transfer_error(x, target, a_m: float, along_factor: float) -> float:
    """transfer_error_m on six-element sequences (lists here; arrays where kalman_jit compiles it
    for the skip's Transfer checks): scalar math, the same operations as numpy's, bit for bit."""
    worst = 0.0
    for i in range(6):
        e = abs(x[i] - target[i]) * a_m
        if i == 1:
            e /= along_factor
        if e > worst:
            worst = e
    return worst


class Guidance:
    """The maneuver planner of one spacecraft; used only while its agent may maneuver.

    Closed loop: every orbit the remaining burns are re-planned from the latest estimate. A
    transfer has a deadline of ``transfer_orbits`` orbits after it starts; keeping corrects the
    error over one orbit when it exceeds the deadband; after a transfer's deadline a residual
    error beyond tolerance gets one-orbit corrections."""

    def __init__(self, cfg: GuidanceConfig, sign: float):
        self.cfg, self.sign = cfg, sign
        self.plan: list[Burn] = []
        self.context: tuple = ()
        self.next_cycle = -math.inf
        self.t_end = -math.inf
        self.anchors: tuple[float, float] | None = None
        self.cam_flown = False

    def reset(self) -> None:
        self.plan, self.context, self.next_cycle, self.t_end = [], (), -math.inf, -math.inf

    def due(self, t: float) -> Burn | None:
        if self.plan and self.plan[0].t <= t:
            return self.plan.pop(0)
        return None

    def tolerance(self, name: str) -> float:
        return self.cfg.science_tolerance_m if name == "science" else self.cfg.standby_tolerance_m

    def replan(self, t: float, mode: str, target_name: str, model: RelativeOrbitModel, x_est: np.ndarray,
               sigma: float, targets: dict, covariance: np.ndarray | None = None,
               risk_in_s: float | None = None) -> None:
        """Called when the context changed or a cycle is due."""
        c = self.cfg
        period = 2 * math.pi / (model.factors.arg_latitude_rate if model.j2 else model.factors.n)
        a = model.chief.a_m
        context = (mode, target_name if mode == "transfer" else "")
        if context != self.context:
            self.plan, self.context = [], context
            self.t_end = t + c.lead_s + c.transfer_orbits * period if mode == "transfer" else -math.inf
            self.anchors = None
            if mode == "escape":
                self.cam_flown = False
        if mode == "escape":
            if not self.cam_flown:
                self.plan = [plan_cam(model, t, x_est, sigma, self.sign, c.cam_lead_s, c.cam_safe_m,
                                      covariance=covariance, deadline_s=risk_in_s)]
                self.cam_flown = True
            self.next_cycle = math.inf
            return
        final_phase = t >= self.t_end - period - c.lead_s
        if self.plan and (mode != "transfer" or final_phase):
            # finish a pattern that is under way: a partial tangential pattern leaves a drift
            self.next_cycle = self.plan[-1].t + 1.0
            return
        burns: list[Burn] = []
        if mode == "transfer":
            target = targets[target_name]
            if not final_phase:
                burns, self.anchors = plan_to(model, t, x_est, target, self.t_end, c.lead_s, self.sign, "transfer",
                                              self.anchors)
            elif transfer_error_m(x_est, target, a) > self.tolerance(target_name):
                burns, _ = plan_to(model, t, x_est, target, t + c.lead_s + 1.5 * period, c.lead_s, self.sign,
                                   "transfer_correction")
        elif mode in ("standby", "science"):
            target = targets[mode]
            deadband = c.standby_deadband_m if mode == "standby" else c.science_deadband_m
            coast = model.propagate(x_est, period)[0]
            if np.max(np.abs(coast - target)) * a > deadband:
                burns, _ = plan_to(model, t, x_est, target, t + c.lead_s + 1.5 * period, c.lead_s, self.sign,
                                   f"{mode}_keeping")
        self.plan = [b for b in burns if np.linalg.norm(b.dv) >= c.min_burn_m_s]
        if mode == "transfer" and not final_phase:
            # closed loop: after each burn, re-plan the rest from a fresh estimate
            self.next_cycle = self._after_first_cluster(t + period)
        elif self.plan:
            self.next_cycle = self.plan[-1].t + 1.0
        else:
            self.next_cycle = t + (60.0 if mode == "transfer" else period)

    def _after_first_cluster(self, default: float) -> float:
        """Just after the first group of burns closer than the lead time to each other (a
        re-plan may not move burns that are already inside the lead time)."""
        if not self.plan:
            return default
        end = self.plan[0].t
        for b in self.plan[1:]:
            if b.t - end > self.cfg.lead_s:
                break
            end = b.t
        return end + 1.0

    def transfer_done(self, x_est: np.ndarray, target: np.ndarray, a_m: float, target_name: str) -> bool:
        return transfer_error_m(x_est, target, a_m) <= self.tolerance(target_name) and not self.plan
