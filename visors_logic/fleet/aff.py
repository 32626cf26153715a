"""The Autonomous Formation Flying sensor: range, azimuth, elevation (seed 002, Eqs. 6-7).

[AFF] Section III: "the measurements provided by a single AFF sensor are relative range,
azimuth and elevation, each corrupted with white gaussian noise" with the nominal performance
(2 cm, 1 arcsec) of Ref. 5 (Aung et al., StarLight AFF), bearings in the inertial frame (here:
the L2 frame, whose rotation is known). Measurement of member j by member i::

    z_i(k, j) = h(x_i(k), j) + v_i(k)                                               (Eq. 6)
    h = [R_ji, theta_ji, phi_ji] = [|x_ji|, atan(x2/x1), atan(x3 / sqrt(x1^2 + x2^2))]  (Eq. 7)

(atan2 is used so the azimuth covers the whole circle). In 2D (``dim`` = 2) the measurement
is [R, theta]. :func:`jacobian` is dh/dx_ji of one relative state [p, v]; :func:`stack_jacobian`
places it in the columns of member j's block of the stacked state (C_j of Eqs. 11-12).
"""
from __future__ import annotations

import math

import numpy as np

RANGE_SIGMA_M = 0.02
ARCSEC = math.pi / (180 * 3600)
ANGLE_SIGMA_RAD = 1.0 * ARCSEC


def h(p: np.ndarray) -> np.ndarray:
    """Eq. 7 for a relative position ``p`` (dim 2 or 3)."""
    r = float(np.linalg.norm(p))
    az = math.atan2(p[1], p[0])
    if len(p) == 2:
        return np.array([r, az])
    return np.array([r, az, math.atan2(p[2], math.hypot(p[0], p[1]))])


def noise_cov(dim: int, range_sigma: float = RANGE_SIGMA_M, angle_sigma: float = ANGLE_SIGMA_RAD) -> np.ndarray:
    """R of Eq. 6: diag(2 cm, 1 arcsec[, 1 arcsec])^2."""
    return np.diag([range_sigma**2] + [angle_sigma**2] * (dim - 1))


def measure(p: np.ndarray, rng: np.random.Generator, r_cov: np.ndarray) -> np.ndarray:
    """A noisy measurement (Eq. 6) of the true relative position ``p``."""
    z = h(p)
    if r_cov.any():
        z = z + rng.normal(size=len(z)) * np.sqrt(np.diag(r_cov))
    return z


def jacobian(p: np.ndarray) -> np.ndarray:
    """dh/d[p, v] at ``p`` (velocity columns zero): shape (dim, 2 dim)."""
    dim = len(p)
    out = np.zeros((dim, 2 * dim))
    x, y = p[0], p[1]
    rxy2 = x * x + y * y
    r = math.sqrt(rxy2 + (p[2] ** 2 if dim == 3 else 0.0))
    out[0, :dim] = p / r
    out[1, 0], out[1, 1] = -y / rxy2, x / rxy2
    if dim == 3:
        z = p[2]
        rxy = math.sqrt(rxy2)
        r2 = r * r
        out[2, 0] = -x * z / (rxy * r2)
        out[2, 1] = -y * z / (rxy * r2)
        out[2, 2] = rxy / r2
    return out


def stack_jacobian(x_stack: np.ndarray, slot: int, dim: int) -> np.ndarray:
    """C_j: the Jacobian of h(x_i, j) over the whole stacked state, j in block ``slot``."""
    s = 2 * dim
    c = np.zeros((dim, len(x_stack)))
    c[:, slot * s:(slot + 1) * s] = jacobian(x_stack[slot * s:slot * s + dim])
    return c


def wrap_innovation(nu: np.ndarray) -> np.ndarray:
    """Angles of an innovation z - h wrapped to (-pi, pi]."""
    out = nu.copy()
    out[1:] = (out[1:] + math.pi) % (2 * math.pi) - math.pi
    return out


def h_batch(p: np.ndarray) -> np.ndarray:
    """Eq. 7 for many relative positions ``p`` (M, dim) at once: (M, dim)."""
    r = np.linalg.norm(p, axis=1)
    az = np.arctan2(p[:, 1], p[:, 0])
    if p.shape[1] == 2:
        return np.stack([r, az], axis=1)
    return np.stack([r, az, np.arctan2(p[:, 2], np.hypot(p[:, 0], p[:, 1]))], axis=1)


def jacobian_batch(p: np.ndarray) -> np.ndarray:
    """:func:`jacobian` for many positions (M, dim): (M, dim, 2 dim)."""
    m, dim = p.shape
    out = np.zeros((m, dim, 2 * dim))
    x, y = p[:, 0], p[:, 1]
    rxy2 = x * x + y * y
    r2 = rxy2 + (p[:, 2] ** 2 if dim == 3 else 0.0)
    r = np.sqrt(r2)
    out[:, 0, :dim] = p / r[:, None]
    out[:, 1, 0], out[:, 1, 1] = -y / rxy2, x / rxy2
    if dim == 3:
        z = p[:, 2]
        rxy = np.sqrt(rxy2)
        out[:, 2, 0] = -x * z / (rxy * r2)
        out[:, 2, 1] = -y * z / (rxy * r2)
        out[:, 2, 2] = rxy / r2
    return out
