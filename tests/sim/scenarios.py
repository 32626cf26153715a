"""Shared VISORS-like scenarios: 600 km sun-synchronous chief, 6U CubeSats, e/i formations.

Facts from the VISORS papers (Lightsey et al. ConOps 2022; Paletta et al.): near-circular
~600 km sun-synchronous LEO; standby relative orbit with 200 m minimum cross-track (RN)
separation; science orbit with 20 m minimum cross-track separation. 6U CubeSat: ~10 kg,
0.03-0.06 m^2 cross-section, Cd 2.2.
"""

from __future__ import annotations

import math

import numpy as np

from visors_logic.sim.constants import R_EARTH_M
from visors_logic.sim.elements import deputy_state_from_roe, kepler_to_state, sun_synchronous_inclination
from visors_logic.sim.truth import ballistic_coefficient

A_600_M = R_EARTH_M + 600e3
INC_SSO_RAD = sun_synchronous_inclination(A_600_M)
B_CHIEF = ballistic_coefficient(2.2, 0.040, 10.0)   # 0.0088 m^2/kg
B_DEPUTY = ballistic_coefficient(2.2, 0.045, 10.0)  # 0.0099 m^2/kg


def chief_state(e: float = 1e-3, argp_rad: float = math.pi / 2, mean_anomaly_rad: float = 0.2,
                raan_rad: float = 0.3, a_m: float = A_600_M, i_rad: float = INC_SSO_RAD) -> np.ndarray:
    """ECI state of the chief from osculating elements (default: frozen-like e = 1e-3, w = 90 deg)."""
    return kepler_to_state(a_m, e, i_rad, raan_rad, argp_rad, mean_anomaly_rad)


def ei_roe(sep_e_m: float, sep_i_m: float, angle_e_rad: float, angle_i_rad: float,
           dlambda_m: float = 0.0, da_m: float = 0.0, a_m: float = A_600_M) -> np.ndarray:
    """Dimensionless ROE of an e/i-vector separated relative orbit given in metres and angles."""
    return np.array([da_m, dlambda_m,
                     sep_e_m * math.cos(angle_e_rad), sep_e_m * math.sin(angle_e_rad),
                     sep_i_m * math.cos(angle_i_rad), sep_i_m * math.sin(angle_i_rad)]) / a_m


def standby_roe(angle_rad: float = math.radians(30.0)) -> np.ndarray:
    """Standby: parallel relative e/i vectors of 200 m, so the minimum RN separation is 200 m."""
    return ei_roe(200.0, 200.0, angle_rad, angle_rad)


def formation(chief: np.ndarray, roe: np.ndarray) -> np.ndarray:
    """States (2, 6): chief and a deputy whose osculating ROE w.r.t. the chief are `roe`."""
    return np.array([chief, deputy_state_from_roe(chief, roe)])
