"""Earth constants and a simple atmosphere model for the formation simulation.

All values are SI (metres, seconds, radians, kilograms).

Gravity constants are those of the WGS-84 / EGM-2008 family that flight dynamics tools use for
LEO work; the differences between the common sets (EGM-96, JGM-3, WGS-84) are far below what a
two-CubeSat formation simulation can resolve.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

import numpy as np

#: Earth's gravitational parameter GM [m^3/s^2] (WGS-84 / EGM-2008).
MU_EARTH_M3_S2 = 3.986004418e14
#: Earth's equatorial radius [m] (WGS-84).
R_EARTH_M = 6378137.0
#: Unnormalised second zonal harmonic J2 [-] (EGM-2008: -C20 * sqrt(5)).
J2_EARTH = 1.08262668e-3
#: Earth's rotation rate about its pole relative to inertial space [rad/s] (IERS).
OMEGA_EARTH_RAD_S = 7.292115e-5
#: Mean motion of the Sun as seen from Earth: one revolution per tropical year [rad/s].
#: A sun-synchronous orbit's node must precess at this rate.
SUN_SYNCHRONOUS_RATE_RAD_S = 2.0 * math.pi / (365.2421897 * 86400.0)


@dataclass(frozen=True)
class ExponentialAtmosphere:
    """Piecewise exponential density model rho(h) = rho0_k * exp(-(h - h0_k) / H_k).

    Band k covers base_altitudes_m[k] <= h < base_altitudes_m[k + 1]; altitudes below the first
    base use the first band and altitudes above the last base use the last band. Altitude is
    geometric height above a spherical Earth of radius R_EARTH_M (the truth model does not model
    Earth's oblateness in the atmosphere; at 600 km the ellipsoidal height differs by up to 21 km,
    which only modulates density around the orbit and is irrelevant for a relative-motion study).

    The model is static (no solar activity, diurnal bulge or seasonal variation): it gives a
    representative mean density. Real densities at 600 km vary by an order of magnitude over a
    solar cycle, so differential-drag results scale with that uncertainty.
    """

    base_altitudes_m: tuple[float, ...]
    base_densities_kg_m3: tuple[float, ...]
    scale_heights_m: tuple[float, ...]

    def __post_init__(self) -> None:
        n = len(self.base_altitudes_m)
        if n == 0 or len(self.base_densities_kg_m3) != n or len(self.scale_heights_m) != n:
            raise ValueError("atmosphere table columns must be non-empty and of equal length")
        if any(b <= a for a, b in zip(self.base_altitudes_m, self.base_altitudes_m[1:])):
            raise ValueError("base altitudes must be strictly increasing")
        if any(h <= 0.0 for h in self.scale_heights_m) or any(r <= 0.0 for r in self.base_densities_kg_m3):
            raise ValueError("densities and scale heights must be positive")

    def band(self, altitude_m: float) -> int:
        """Index of the table band that holds a (scalar) altitude."""
        return max(0, bisect_right(self.base_altitudes_m, altitude_m) - 1)

    def band_bounds_m(self, k: int) -> tuple[float, float]:
        """Altitude interval [low, high) in which band k is used (open-ended at both table ends)."""
        low = -math.inf if k == 0 else self.base_altitudes_m[k]
        high = math.inf if k == len(self.base_altitudes_m) - 1 else self.base_altitudes_m[k + 1]
        return low, high

    def density(self, altitude_m: float | np.ndarray) -> float | np.ndarray:
        """Mass density [kg/m^3] at geometric altitude(s) above the spherical Earth."""
        h = np.asarray(altitude_m, dtype=float)
        k = np.clip(np.searchsorted(self.base_altitudes_m, h, side="right") - 1, 0, None)
        rho = (np.asarray(self.base_densities_kg_m3)[k]
               * np.exp(-(h - np.asarray(self.base_altitudes_m)[k]) / np.asarray(self.scale_heights_m)[k]))
        return float(rho) if rho.ndim == 0 else rho

    def scale_height(self, altitude_m: float) -> float:
        """Local density scale height H = -rho / (d rho / dh) [m] at a scalar altitude."""
        return self.scale_heights_m[self.band(altitude_m)]


# Vallado, "Fundamentals of Astrodynamics and Applications", 4th ed. (2013), Table 8-4
# "Exponential Atmospheric Model" (derived from CIRA-72 / U.S. Standard Atmosphere 1976 for a
# moderate solar activity). Columns: base altitude [km], nominal density [kg/m^3], scale height
# [km]. Around the VISORS altitude (500-700 km) it gives 6.97e-13 kg/m^3 at 500 km,
# 1.45e-13 kg/m^3 at 600 km and 3.61e-14 kg/m^3 at 700 km. The density is continuous at the band
# edges to the tabulated digits (each base density is the previous band evaluated there; checked
# in tests/sim/test_dynamics.py); only its log-slope 1/H jumps, so an orbit that straddles an
# edge sees no density jump.
_VALLADO_TABLE_KM = (
    (0.0, 1.225, 7.249),
    (25.0, 3.899e-2, 6.349),
    (30.0, 1.774e-2, 6.682),
    (40.0, 3.972e-3, 7.554),
    (50.0, 1.057e-3, 8.382),
    (60.0, 3.206e-4, 7.714),
    (70.0, 8.770e-5, 6.549),
    (80.0, 1.905e-5, 5.799),
    (90.0, 3.396e-6, 5.382),
    (100.0, 5.297e-7, 5.877),
    (110.0, 9.661e-8, 7.263),
    (120.0, 2.438e-8, 9.473),
    (130.0, 8.484e-9, 12.636),
    (140.0, 3.845e-9, 16.149),
    (150.0, 2.070e-9, 22.523),
    (180.0, 5.464e-10, 29.740),
    (200.0, 2.789e-10, 37.105),
    (250.0, 7.248e-11, 45.546),
    (300.0, 2.418e-11, 53.628),
    (350.0, 9.518e-12, 53.298),
    (400.0, 3.725e-12, 58.515),
    (450.0, 1.585e-12, 60.828),
    (500.0, 6.967e-13, 63.822),
    (600.0, 1.454e-13, 71.835),
    (700.0, 3.614e-14, 88.667),
    (800.0, 1.170e-14, 124.64),
    (900.0, 5.245e-15, 181.05),
    (1000.0, 3.019e-15, 268.00),
)

#: Vallado's piecewise exponential atmosphere (see _VALLADO_TABLE_KM).
VALLADO_ATMOSPHERE = ExponentialAtmosphere(
    base_altitudes_m=tuple(row[0] * 1e3 for row in _VALLADO_TABLE_KM),
    base_densities_kg_m3=tuple(row[1] for row in _VALLADO_TABLE_KM),
    scale_heights_m=tuple(row[2] * 1e3 for row in _VALLADO_TABLE_KM),
)
