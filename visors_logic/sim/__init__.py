"""Formation simulation backend: orbital dynamics of the two VISORS spacecraft.

truth     -- absolute ECI propagation (two-body + J2 + drag, RK4) and RTN relative motion
elements  -- Keplerian / nonsingular elements, quasi-nonsingular ROE and their inverses
roe       -- fast secular ROE model (J2 STM, differential drag, GVE impulses, ROE -> RTN map)
safety    -- passive-safety closed forms and the GNC-046 collision-risk look-ahead
constants -- Earth constants and the exponential atmosphere
"""

from .roe import ChiefOrbit, RelativeOrbitModel
from .safety import min_rn_separation, next_time_below
from .truth import ForceModel, Impulse, Trajectory, eci_to_rtn, propagate

__all__ = [
    "ChiefOrbit",
    "ForceModel",
    "Impulse",
    "RelativeOrbitModel",
    "Trajectory",
    "eci_to_rtn",
    "min_rn_separation",
    "next_time_below",
    "propagate",
]
