"""Passive safety of e/i-vector separated formations in the radial/normal (RN) plane.

With the linear ROE map (roe.py) the RN-plane position of the deputy over one orbit is

    r_R / a = da - dex cos u - dey sin u,        r_N / a = dix sin u - diy cos u,

an ellipse (centred at (a da, 0)). Along-track position does not enter: an along-track
uncertainty cannot make the spacecraft collide as long as they stay apart in R and N, which is
why e/i-vector separation gives passive safety (D'Amico & Montenbruck, "Proximity Operations of
Formation-Flying Spacecraft Using an Eccentricity/Inclination Vector Separation", JGCD 29(3),
2006).

For da = 0 the minimum RN distance over an orbit is the ellipse's semi-minor axis, i.e. the
smallest singular value of the 2x2 matrix [[-dex, -dey], [-diy, dix]], whose determinant is
-de.di and Frobenius norm^2 |de|^2 + |di|^2. Written in the cancellation-free form of D'Amico &
Montenbruck (2006):

    d_min = sqrt(2) a |de . di| / sqrt(|de|^2 + |di|^2 + |de + di| |de - di|).

(|de + di| |de - di| = sqrt((|de|^2 + |di|^2)^2 - 4 (de.di)^2), so this equals
sqrt((S - sqrt(S^2 - 4 D^2)) / 2) with S = |de|^2 + |di|^2, D = de.di.) It is largest for
parallel or anti-parallel vectors and zero for perpendicular ones.

The closed form assumes da = 0. A relative semi-major axis shifts the RN ellipse radially by a da
and makes dlambda drift at -3/2 n da, so every safety judgement of the simulation (GNC-046,
GNC-047's CAM design, the scenario checks) uses the honest metrics below instead, which keep da:

* min_rn_separation_orbit -- the minimum over one orbit of the RN distance of the ellipse centred
  at (a da, 0) (sampled in u and zoomed; it equals the closed form for da = 0);
* separation_track / min_separation -- the RN or 3D distance along the propagated ROE (J2 STM,
  differential drag, the along-track drift of da in dlambda) over a horizon, its minimum found
  on a grid and refined around every local minimum (optionally minus n sigma of the propagated
  covariance). tests/sim/test_safety.py compares them with brute force on the truth trajectory.

next_time_below implements the collision-risk detection service of VISORS requirement GNC-046
(Lightsey et al., VISORS ConOps, AAS 2022, Table 1): the next time, if any within the next 24 h,
at which the RN-plane separation including 3-sigma errors is below the 5 m minimum allowable
separation.
"""

from __future__ import annotations

import math

import numpy as np

from . import kalman_jit
from .elements import DA, DEX, DEY, DIX, DIY, TWO_PI
from .roe import RelativeOrbitModel, rn_elements1_entries, roe_to_rtn_matrix

#: Minimum allowable RN-plane separation of GNC-046 [m].
GNC046_THRESHOLD_M = 5.0
#: Look-ahead horizon of GNC-046 [s].
GNC046_HORIZON_S = 86400.0


def min_rn_separation(delta_e: np.ndarray, delta_i: np.ndarray, a_m: float | np.ndarray = 1.0
                      ) -> np.ndarray:
    """Closed-form minimum RN-plane separation [m] of relative e/i vectors [..., 2] (da = 0).

    D'Amico & Montenbruck (2006); with a_m = 1 the result is dimensionless.
    """
    de = np.asarray(delta_e, dtype=float)
    di = np.asarray(delta_i, dtype=float)
    dot = np.einsum("...i,...i->...", de, di)
    norm_sum = np.linalg.norm(de + di, axis=-1) * np.linalg.norm(de - di, axis=-1)
    denom = np.einsum("...i,...i->...", de, de) + np.einsum("...i,...i->...", di, di) + norm_sum
    with np.errstate(invalid="ignore", divide="ignore"):
        d = np.where(denom > 0.0, math.sqrt(2.0) * np.abs(dot) / np.sqrt(denom), 0.0)
    return np.asarray(a_m) * d


def min_rn_separation_roe(roe: np.ndarray, a_m: float | np.ndarray) -> np.ndarray:
    """Closed-form minimum RN separation [m] of ROE [..., 6] IGNORING da (see module doc; use
    min_rn_separation_orbit or min_separation for a safety judgement)."""
    x = np.asarray(roe, dtype=float)
    return min_rn_separation(x[..., [DEX, DEY]], x[..., [DIX, DIY]], a_m)


def rn_position(roe: np.ndarray, a_m: float | np.ndarray, u_rad: np.ndarray | float) -> np.ndarray:
    """RN-plane position [..., 2] = (r_R, r_N) [m] of ROE at chief mean argument of latitude u."""
    x = np.asarray(roe, dtype=float)
    cu, su = np.cos(u_rad), np.sin(u_rad)
    r_r = x[..., DA] - x[..., DEX] * cu - x[..., DEY] * su
    r_n = x[..., DIX] * su - x[..., DIY] * cu
    return np.asarray(a_m)[..., None] * np.stack([r_r, r_n], axis=-1)


def min_rn_separation_sampled(roe: np.ndarray, a_m: float | np.ndarray, n_samples: int = 720,
                              zoom_levels: int = 12) -> np.ndarray:
    """Brute-force minimum over one orbit of the RN separation [m] of ROE [..., 6].

    Samples u on a uniform grid, then repeatedly resamples around the best sample with a
    10x finer grid (zoom_levels times), so the result is accurate to ~1e-12 rad in u. Includes
    da (unlike the closed form). Vectorised over the leading dimensions of roe.
    """
    x = np.asarray(roe, dtype=float)[..., None, :]
    a = np.asarray(a_m, dtype=float)[..., None]
    u = np.linspace(0.0, TWO_PI, n_samples, endpoint=False)
    du = TWO_PI / n_samples
    sep = np.linalg.norm(rn_position(x, a, u), axis=-1)
    # The shifted ellipse (da != 0) can have two local minima: zoom around the two best grid
    # local minima (periodic neighbours), not just the best sample.
    local = (sep <= np.roll(sep, 1, axis=-1)) & (sep <= np.roll(sep, -1, axis=-1))
    ranked = np.argsort(np.where(local, sep, np.inf), axis=-1)[..., :2]
    best = u[ranked]                                          # (..., 2)
    offsets = np.linspace(-1.0, 1.0, 21)
    for _ in range(zoom_levels):
        cand = best[..., :, None] + du * offsets              # (..., 2, 21)
        sep = np.linalg.norm(rn_position(x[..., None, :], a[..., None], cand), axis=-1)
        best = np.take_along_axis(cand, np.argmin(sep, axis=-1)[..., None], axis=-1)[..., 0]
        du /= 10.0
    return np.min(np.linalg.norm(rn_position(x, a, best), axis=-1), axis=-1)


def _lambda_max_2x2(c: np.ndarray) -> np.ndarray:
    """Largest eigenvalue of symmetric 2x2 matrices [..., 2, 2]."""
    half_tr = 0.5 * (c[..., 0, 0] + c[..., 1, 1])
    half_diff = 0.5 * (c[..., 0, 0] - c[..., 1, 1])
    return half_tr + np.sqrt(half_diff ** 2 + c[..., 0, 1] ** 2)


def rn_margin(model: RelativeOrbitModel, roe0: np.ndarray, covariance0: np.ndarray,
              dt_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """RN separation and its 1-sigma uncertainty [m] at epoch + dt_s (arrays (K,)).

    The ROE and their covariance (6x6, dimensionless ROE) are propagated with the fast model
    (P(t) = Phi P0 Phi^T; the drag rate is treated as known). The uncertainty is the square root
    of the largest eigenvalue of the 2x2 RN position covariance J P J^T: the worst-direction
    sigma, conservative whatever the direction of the separation, and well defined at zero
    separation. The "separation including n-sigma errors" is sep - n_sigma * sigma.
    """
    tau = np.atleast_1d(np.asarray(dt_s, dtype=float)).ravel()
    x0 = np.asarray(roe0, dtype=float).reshape(6)
    p0 = np.asarray(covariance0, dtype=float).reshape(6, 6)
    # Only the two RN rows of J(u) Phi(tau) are needed (K, 6 each, RelativeOrbitModel.rn_rows):
    # every product below is a 2-D one, no batched 6x6 matrix products (~10x faster at K = 2881)
    jp_r, jp_n, drag = model.rn_rows(tau)
    r_r, r_n = jp_r @ x0, jp_n @ x0
    if drag is not None:
        r_r, r_n = r_r + drag[0], r_n + drag[1]
    sep = np.hypot(r_r, r_n)
    m_r, m_n = jp_r @ p0, jp_n @ p0
    cxx = np.einsum("ki,ki->k", m_r, jp_r)
    cyy = np.einsum("ki,ki->k", m_n, jp_n)
    cxy = np.einsum("ki,ki->k", m_r, jp_n)
    # the larger eigenvalue of [[cxx, cxy], [cxy, cyy]] (_lambda_max_2x2)
    lam = 0.5 * (cxx + cyy) + np.sqrt((0.5 * (cxx - cyy)) ** 2 + cxy * cxy)
    sigma = np.sqrt(np.maximum(lam, 0.0))
    return sep, sigma


#: Allowance [m] of rn_margin_clear for the round-off between its separation and rn_margin's
#: (both ~1e-13 m at a kilometre); a margin certified clear is at least this above the threshold.
CLEAR_TOL_M = 1.0e-6


_RN5 = np.array([DA, DEX, DEY, DIX, DIY])


def secular_bounds(model: RelativeOrbitModel, roe0: np.ndarray | list, horizon_s: float) -> tuple[float, float, float]:
    """(X, V, eps): bounds over 0 <= tau <= horizon_s of |x5(tau)|, |dx5/dtau| [1/s] and
    ||Phi55(tau)|| - 1, where x5 = (da, dex, dey, dix, diy) of the propagated ROE (J2 STM and the
    differential-drag response; dlambda does not enter the RN position, nor does it feed the
    other five) and Phi55 their 5x5 block of the STM.

    Phi55 = R + E with R = diag(1, rot(w tau), 1, 1) orthogonal (w the perigee rate) and E the
    kappa tau couplings (Koenig et al. eq. A6), so ||Phi55|| <= 1 + ||E||_F; E's rows 2 and 3 are
    (eyf, -exf) times one row, |(exf, eyf)| = |e| (the chief's e-vector only rotates), and the
    rotation's derivative is w times a rotation. Every bound is monotonic in tau: taken at the
    horizon."""
    x = [float(v) for v in np.asarray(roe0, dtype=float).reshape(6)]
    return secular_bounds_entries(x[DA], x[DEX], x[DEY], x[DIX], x[DIY], float(horizon_s), model.da_rate_per_s,
                                  *model._entry_args)


def secular_bounds_entries(da: float, ex: float, ey: float, ix: float, iy: float, h: float, rate: float,
                           j2: float, n: float, kappa: float, eta: float, P: float, Q: float, S: float,
                           T: float, argp_rate: float, exi: float, eyi: float) -> tuple[float, float, float]:
    """secular_bounds on scalars (x5 of the ROE, the horizon h, the da rate, the model arguments
    of roe.stm1_entries): scalar arithmetic only (also compiled by kalman_jit)."""
    n0 = math.sqrt(da ** 2 + ex ** 2 + ey ** 2 + ix ** 2 + iy ** 2)
    rate = abs(rate)
    if j2 == 0.0:
        eps = deps = w = 0.0
        d5, dd5 = h, 1.0
    else:
        kap, big_g = abs(kappa), 1.0 / eta ** 2
        q, s, tt = abs(Q), abs(S), abs(T)
        e = math.hypot(exi, eyi)
        w = abs(argp_rate)
        # squared Frobenius norms per kappa tau: rows 2-3 together (|e_f| = e), row 5
        rows23 = e * e * ((3.5 * q) ** 2 + (4.0 * exi * big_g * q) ** 2 + (4.0 * eyi * big_g * q) ** 2
                          + (5.0 * s) ** 2)
        row5 = (3.5 * s) ** 2 + (4.0 * exi * big_g * s) ** 2 + (4.0 * eyi * big_g * s) ** 2 + (2.0 * tt) ** 2
        eps = kap * h * math.sqrt(rows23 + row5)
        # d/dtau (kappa tau e_f) = kappa (e_f + tau w rot(e_f)): |.| = kappa e sqrt(1 + w^2 tau^2)
        deps = kap * math.sqrt(rows23 * (1.0 + (w * h) ** 2) + row5)
        # drag response (per unit rate): (tau, 1.75 kappa tau^2 (Q e_f x, S)) and its derivative
        k = 1.75 * kap
        d5 = math.sqrt(h * h + (k * h * h) ** 2 * ((e * q) ** 2 + s * s))
        dd5 = math.sqrt(1.0 + (k * q * e) ** 2 * (4.0 * h * h + (w * h * h) ** 2) + (2.0 * k * s * h) ** 2)
    return (1.0 + eps) * n0 + rate * d5, (w + deps) * n0 + rate * dd5, eps


def rn_margin_clear(model: RelativeOrbitModel, roe0: np.ndarray, covariance0: np.ndarray, dt_s: np.ndarray,
                    threshold_m: float, n_sigma: float = 3.0, q_rn_m2_s: float = 0.0,
                    growth_m_per_s: float = 0.0, chunk_s: float = 21600.0) -> bool:
    """Whether the GNC-046 margin sep - n_sigma (sqrt(sigma^2 + q_rn tau) + growth tau) of
    rn_margin is provably at least threshold_m + CLEAR_TOL_M at every time of the grid dt_s
    (ascending, >= 0) -- then a search of that grid finds nothing below the threshold -- from
    the relative orbit at one node every ``chunk_s`` (at most) only, no covariance propagation and no
    sampling of the orbit. False means "not shown", not "below".

    Over any argument of latitude the RN position is a (da, 0) + A (cos u, sin u) with
    A = [[-dex, -dey], [-diy, dix]], so sep >= a (s_min(A) - |da|), s_min(A) the closed-form
    minimum of the e/i ellipse (min_rn_separation, D'Amico & Montenbruck 2006). Between nodes
    (tau_a, tau_b, h apart) s_min moves by at most |d(de, di)/dtau| h <= V h (Weyl: singular
    values are 1-Lipschitz in the matrix; V from secular_bounds), da is linear in tau, sigma <=
    sqrt(2) a sqrt(lambda_max(P0_55)) (1 + eps) everywhere (the RN rows of J Phi are J5 Phi55;
    lambda_max bounded by the trace), and the q_rn and growth
    terms are largest at tau_b. Models whose chief decays (a varying) are not handled (False)."""
    tau = np.atleast_1d(np.asarray(dt_s, dtype=float)).ravel()
    if (tau.size < 1 or model.chief_a_rate_m_s or n_sigma < 0.0 or q_rn_m2_s < 0.0 or tau[0] < 0.0
            or not chunk_s > 0.0):
        return False
    x0 = np.asarray(roe0, dtype=float).reshape(6).tolist()
    p = np.asarray(covariance0, dtype=float).reshape(6, 6)
    # lambda_max of the RN block of a covariance is at most its trace (all but dlambda)
    lam = max(float(p.trace()) - float(p[1, 1]), 0.0)
    core = kalman_jit.clearance() or rn_margin_clear_core
    return bool(core(x0[0], x0[2], x0[3], x0[4], x0[5], lam, float(model.chief.a_m), float(tau[-1]),
                     float(threshold_m), float(n_sigma), float(q_rn_m2_s), float(growth_m_per_s), float(chunk_s),
                     model.da_rate_per_s, *model._entry_args))


def rn_margin_clear_core(da0: float, ex0: float, ey0: float, ix0: float, iy0: float, lam: float, a: float,
                         horizon: float, threshold_m: float, n_sigma: float, q_rn_m2_s: float,
                         growth_m_per_s: float, chunk_s: float, rate: float, j2: float, n: float, kappa: float,
                         eta: float, P: float, Q: float, S: float, T: float, argp_rate: float, exi: float,
                         eyi: float) -> bool:
    """rn_margin_clear on scalars (x5 of the ROE, lam >= lambda_max of the RN block of the
    covariance, the chief's a, the horizon; the model arguments of roe.stm1_entries): scalar
    arithmetic only, also compiled by kalman_jit (its callees bound to their compiled twins)."""
    m = max(1, math.ceil(horizon / chunk_s))
    h = horizon / m
    _, v_max, eps = secular_bounds_entries(da0, ex0, ey0, ix0, iy0, horizon, rate, j2, n, kappa, eta, P, Q, S, T,
                                           argp_rate, exi, eyi)
    sigma2 = 2.0 * a * a * lam * (1.0 + eps) ** 2
    limit = threshold_m + CLEAR_TOL_M
    first = True
    prev_s = prev_da = 0.0
    for k in range(m + 1):  # a handful of nodes: scalar math
        tk = h * k
        da, ex, ey, ix, iy = rn_elements1_entries(tk, da0, ex0, ey0, ix0, iy0, rate, j2, n, kappa, eta, P, Q, S, T,
                                                  argp_rate, exi, eyi)
        denom = ex * ex + ey * ey + ix * ix + iy * iy + math.hypot(ex + ix, ey + iy) * math.hypot(ex - ix, ey - iy)
        s_min = math.sqrt(2.0) * abs(ex * ix + ey * iy) / math.sqrt(denom) if denom > 0.0 else 0.0
        if not first:
            sep = a * (0.5 * (prev_s + s_min - v_max * h) - max(prev_da, abs(da)))
            grown = growth_m_per_s * (tk if growth_m_per_s >= 0.0 else tk - h)
            if not sep - n_sigma * (math.sqrt(sigma2 + q_rn_m2_s * tk) + grown) >= limit:
                return False
        first = False
        prev_s, prev_da = s_min, abs(da)
    return True


def _margin(model, roe0, cov0, t, n_sigma):
    sep, sigma = rn_margin(model, roe0, cov0, t)
    return sep - n_sigma * sigma


def _lipschitz_bound(model: RelativeOrbitModel, roe0: np.ndarray, cov0: np.ndarray,
                     t: np.ndarray, n_sigma: float) -> np.ndarray:
    """Upper bound [m/s] of |d margin / dt| on each interval [t_k, t_k+1] (K - 1,).

    margin = |J(u) x| - n sigma(u, P). d/du of J's RN rows acts only on (dex, dey) and (dix, diy)
    with unit-norm rows, so |d|J x|/du| <= a sqrt(|de|^2 + |di|^2) and, since sigma is the
    maximum over unit w of |L^T J^T w| (P = L L^T), |d sigma/du| <= a sqrt(lambda_max(P_4x4))
    with P_4x4 the (dex, dey, dix, diy) block. The slow secular change of x and P at fixed u
    (O(J2) rates) is bounded by ||J|| <= sqrt(2) a times finite differences on the grid. The
    slowly varying factors are taken as the larger of both interval ends plus 5 %.
    """
    chief = model.chief_at(t)
    a = chief[:, 0]
    u_rate = model.factors.arg_latitude_rate if model.j2 else model.factors.n
    x = model.propagate(roe0, t)
    phi = model.stm(t)
    p = phi @ cov0 @ np.swapaxes(phi, -1, -2)
    ei = x[:, [DEX, DEY, DIX, DIY]]
    p4 = p[:, 2:, 2:]
    per_node = a * u_rate * (np.linalg.norm(ei, axis=-1)
                             + n_sigma * np.sqrt(np.max(np.linalg.eigvalsh(p4), axis=-1)))
    dt = np.diff(t)
    drift = np.linalg.norm(np.diff(x, axis=0), axis=-1) / dt
    w, v = np.linalg.eigh(cov0)
    sqrt_cov = v * np.sqrt(np.maximum(w, 0.0))  # P0 = sqrt_cov sqrt_cov^T, fine if singular
    drift_sigma = np.linalg.norm(np.diff(phi @ sqrt_cov, axis=0), ord=2, axis=(-2, -1)) / dt
    slow = math.sqrt(2.0) * np.maximum(a[:-1], a[1:]) * (drift + n_sigma * drift_sigma)
    return 1.05 * (np.maximum(per_node[:-1], per_node[1:]) + slow)


def next_time_below(model: RelativeOrbitModel, roe0: np.ndarray, covariance0: np.ndarray,
                    threshold_m: float = GNC046_THRESHOLD_M, horizon_s: float = GNC046_HORIZON_S,
                    n_sigma: float = 3.0, grid_step_s: float = 10.0, tol_s: float = 1e-3,
                    resolution_m: float = 1e-3) -> float | None:
    """First time [s after the model epoch] within horizon_s at which the RN-plane separation
    minus n_sigma sigma (rn_margin) drops below threshold_m, or None (GNC-046).

    The margin is evaluated on a grid (vectorised). An interval is inspected further only if a
    sample at its end is below the threshold or a Lipschitz lower bound of the margin on it is
    more than resolution_m below the threshold, so dips between grid points deeper than
    resolution_m are never missed, whatever grid_step_s. Inspected intervals are subdivided
    16-fold, in time order, down to tol_s; the returned time is the first sample found below the
    threshold, at most tol_s after the first crossing.
    """
    x0 = np.asarray(roe0, dtype=float).reshape(6)
    cov0 = np.asarray(covariance0, dtype=float).reshape(6, 6)
    n_grid = max(1, math.ceil(horizon_s / grid_step_s))
    t = np.linspace(0.0, horizon_s, n_grid + 1)
    m = _margin(model, x0, cov0, t, n_sigma)
    if m[0] < threshold_m:
        return 0.0

    def earliest(t_nodes: np.ndarray, m_nodes: np.ndarray) -> float | None:
        dt = t_nodes[1] - t_nodes[0]
        lip = _lipschitz_bound(model, x0, cov0, t_nodes, n_sigma)
        lower = 0.5 * (m_nodes[:-1] + m_nodes[1:] - lip * dt)
        inspect = (m_nodes[1:] < threshold_m) | (lower < threshold_m - resolution_m)
        for k in np.flatnonzero(inspect):
            if dt <= tol_s:
                if m_nodes[k + 1] < threshold_m:
                    return float(t_nodes[k + 1])
                continue
            sub_t = np.linspace(t_nodes[k], t_nodes[k + 1], 17)
            found = earliest(sub_t, _margin(model, x0, cov0, sub_t, n_sigma))
            if found is not None:
                return found
        return None

    return earliest(t, m)


# ------------------------------------------------------------------ honest metrics (with da)

def min_rn_separation_orbit(roe: np.ndarray, a_m: float | np.ndarray, n_samples: int = 180,
                            zoom_levels: int = 7) -> np.ndarray:
    """Minimum over one orbit of the RN separation [m] of ROE [..., 6], including da.

    The RN trajectory is the ellipse (a da - a dex cos u - a dey sin u, a dix sin u - a diy cos u):
    its distance to the origin is minimised over u on a grid of n_samples, then zoomed
    (min_rn_separation_sampled); accurate to ~1e-9 relative, and to micrometres where the
    ellipse passes through the origin (a V-shaped minimum). Frozen ROE (no secular drift).
    """
    return min_rn_separation_sampled(roe, a_m, n_samples=n_samples, zoom_levels=zoom_levels)


_ROWS = {"rn": [0, 2], "3d": [0, 1, 2]}


def separation_track(model: RelativeOrbitModel, roe0: np.ndarray, dt_s: np.ndarray,
                     metric: str = "rn", osculating: bool = False) -> np.ndarray:
    """RN ("rn") or 3D ("3d") separation [m] at epoch + dt_s (K,) of mean ROE roe0 propagated with
    the model (J2 STM, drag rate of da and its along-track effect), through the linear ROE -> RTN
    map; with ``osculating`` both spacecraft's mean elements are mapped to osculating ones
    (meanosc.py, first-order J2 short-period terms) and to ECI, and the separation is the exact
    one in the chief's RTN frame (short-period J2 and the curvature of a large along-track
    offset included: the figure to compare with a truth trajectory)."""
    tau = np.atleast_1d(np.asarray(dt_s, dtype=float))
    chief = model.chief_at(tau)
    x = model.propagate(roe0, tau)
    if osculating:
        from .elements import nonsingular_from_roe, nonsingular_to_state
        from .meanosc import mean_to_osc
        from .truth import eci_to_rtn
        pair = np.stack([chief, nonsingular_from_roe(chief, x)], axis=-2)
        states = nonsingular_to_state(mean_to_osc(pair))
        rel = eci_to_rtn(states[..., 0, :], states[..., 1, :])
        return np.linalg.norm(rel[..., _ROWS[metric]], axis=-1)
    j = roe_to_rtn_matrix(chief[..., 0], chief[..., 5])[..., _ROWS[metric], :]
    return np.linalg.norm(np.einsum("...ij,...j->...i", j, x), axis=-1)


def _track_margin(model, roe0, cov0, t, metric, n_sigma, osculating=False):
    sep = separation_track(model, roe0, t, metric, osculating)
    if cov0 is None or n_sigma == 0.0:
        return sep
    chief = model.chief_at(t)
    phi = model.stm(t)
    p = phi @ cov0 @ np.swapaxes(phi, -1, -2)
    j = roe_to_rtn_matrix(chief[..., 0], chief[..., 5])[..., _ROWS[metric], :]
    c = j @ p @ np.swapaxes(j, -1, -2)
    lam = _lambda_max_2x2(c) if metric == "rn" else np.linalg.eigvalsh(c)[..., -1]
    return sep - n_sigma * np.sqrt(np.maximum(lam, 0.0))


def min_separation(model: RelativeOrbitModel, roe0: np.ndarray, horizon_s: float = GNC046_HORIZON_S,
                   metric: str = "rn", covariance0: np.ndarray | None = None, n_sigma: float = 0.0,
                   step_s: float | None = None, t0_s: float = 0.0, refine: int = 12,
                   osculating: bool = False) -> tuple[float, float]:
    """(t, d): the minimum d [m] over [t0_s, t0_s + horizon_s] of the RN or 3D separation
    (minus n_sigma sigma if a covariance is given) of ROE roe0 at the model epoch, and when [s].

    Includes da (radial offset) and the along-track drift it causes. The separation is sampled
    every step_s (default 1/180 of an orbit, ~32 s), then every grid local minimum within a
    Lipschitz allowance of the lowest sample is refined by repeated 10x zooms (to ~1e-9 s).
    ``osculating``: the exact separation of the osculating pair (separation_track).
    """
    x0 = np.asarray(roe0, dtype=float).reshape(6)
    cov0 = None if covariance0 is None else np.asarray(covariance0, dtype=float).reshape(6, 6)
    f = model.factors
    u_rate = f.arg_latitude_rate if model.j2 else f.n
    step = step_s or (TWO_PI / u_rate) / 180.0
    n = max(2, math.ceil(horizon_s / step))
    t = t0_s + np.linspace(0.0, horizon_s, n + 1)
    h = t[1] - t[0]
    m = _track_margin(model, x0, cov0, t, metric, n_sigma, osculating)
    # |d sep / dt| <= |d (J x)/dt| <= a u_rate (2 |de| + |di|) + slow terms; bound generously
    a = model.chief.a_m
    lip = 1.5 * a * u_rate * (3.0 * float(np.linalg.norm(x0[2:])) + 2.0 * abs(float(x0[0])))
    if cov0 is not None and n_sigma:
        lip += 3.0 * n_sigma * a * u_rate * math.sqrt(float(np.max(np.linalg.eigvalsh(cov0))) + 1e-30)
    lower = np.r_[m[0] <= m[1], (m[1:-1] <= m[:-2]) & (m[1:-1] <= m[2:]), m[-1] <= m[-2]]
    cand = np.flatnonzero(lower & (m <= m.min() + lip * h))
    best_t, best_m = float(t[np.argmin(m)]), float(m.min())
    if cand.size == 0:
        return best_t, best_m
    lo = np.maximum(t[cand] - h, t[0])
    hi = np.minimum(t[cand] + h, t[-1])
    offsets = np.linspace(0.0, 1.0, 21)
    for _ in range(refine):
        grid = lo[:, None] + (hi - lo)[:, None] * offsets[None, :]
        vals = _track_margin(model, x0, cov0, grid.ravel(), metric, n_sigma, osculating).reshape(grid.shape)
        k = np.argmin(vals, axis=1)
        tk = grid[np.arange(grid.shape[0]), k]
        width = (hi - lo) / 20.0
        lo, hi = np.maximum(tk - width, t[0]), np.minimum(tk + width, t[-1])
        i = int(np.argmin(vals[np.arange(grid.shape[0]), k]))
        if vals[i, k[i]] < best_m:
            best_t, best_m = float(tk[i]), float(vals[i, k[i]])
    return best_t, best_m
