"""The three seams of the closed-loop simulation: dynamics, navigation and telemetry.

A user with their own propagator (Orekit, GMAT output, a table, their own code) drives the
verified agents through :class:`~.engine.Simulation` without touching the engine by passing
objects that satisfy these protocols (structural typing: no base class to inherit):

* :class:`Dynamics` -- the formation's true motion (the "plant"). The built-in implementations
  are :class:`~.plant.RoePlant` (secular J2 + drag ROE model) and :class:`~.plant.TruthPlant`
  (ECI two-body + J2 + drag, RK4); tests/sim/test_interfaces.py drives the engine with a
  third, a 60-line pure-Keplerian plant written against this protocol only.
* :class:`NavigationFilter` (made per member by a :class:`NavigationFactory`) -- what each
  member's GNC believes; the built-in one is the Kalman filter :class:`~.gnc.Navigation`.
* :class:`TelemetrySource` -- the telemetry channels a member's agent reads (the FD inputs);
  the built-in one is :meth:`~.engine.Simulation.fault_telemetry`, which derives them from the
  injected faults, the subsystems' power and the GNC-046 service.

Conventions (those of the built-ins): times are seconds from the scenario start; spacecraft
are indexed in the spec's ``spacecraft`` order, the first being the geometric reference; the
relative state is that of the second relative to the first, as quasi-nonsingular *mean* ROE
(elements.py; dimensionless, a_c x in metres) and as RTN position/velocity in the first's
frame; a delta-v is (R, T, N) [m/s] in the burning spacecraft's own RTN frame. The GNC's own
predictions use a :class:`~.roe.RelativeOrbitModel` (mean chief elements at an epoch), which
a plant hands out with :meth:`Dynamics.model_at`.

Event stepping (events.py) asks these objects about future seconds, so their queries must be
pure functions of t between the engine's own calls (``impulse``, ``update``): a telemetry
source must give the same values for the same (state, t), a plant the same state for the same
t.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from .roe import RelativeOrbitModel

if TYPE_CHECKING:
    from .engine import MemberSim, Simulation
    from .gnc import NavConfig


@runtime_checkable
class Dynamics(Protocol):
    """The formation's true relative motion (module docstring for the conventions)."""

    #: A short name recorded with the results ("roe", "truth", or the user's).
    kind: str

    def mean_roe(self, t: float) -> np.ndarray:
        """The true mean ROE (6,) at t: what a differential-GNSS measurement observes."""
        ...

    def model_at(self, t: float) -> RelativeOrbitModel:
        """A mean-element relative orbit model with its epoch at t (the chief's absolute
        navigation: the GNC predicts and plans with it)."""
        ...

    def impulse(self, t: float, spacecraft: int, dv_rtn: np.ndarray) -> None:
        """Apply an impulsive delta-v (R, T, N) [m/s] of spacecraft ``spacecraft`` at t."""
        ...

    def history(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Relative RTN states (K, 6) [m, m/s] and mean ROE (K, 6) at the given times (called once,
        at the end, for the recorded trajectory and every separation check)."""
        ...


@runtime_checkable
class NavigationFilter(Protocol):
    """One member's relative navigation (its estimate of the mean ROE and their covariance)."""

    #: The time [s] of the current estimate, and of the last measurement update.
    t: float
    t_meas: float
    #: The model the estimate is propagated with (epoch ``t``).
    model: RelativeOrbitModel | None

    @property
    def meas_period_s(self) -> float:
        """How often a measurement is taken while navigation is healthy [s]."""
        ...

    @property
    def sigma(self) -> float:
        """A conservative RN-plane 1-sigma [m] of the current covariance (GNC-046's input)."""
        ...

    @property
    def q_rn(self) -> float:
        """Growth rate [m^2/s] of the RN variance without measurements (GNC-046's look-ahead)."""
        ...

    def measurement_due(self, t: float, degraded: bool) -> bool:
        """Whether a measurement is to be processed at t (never while ``degraded``)."""
        ...

    def update(self, t: float, true_mean_roe: np.ndarray, model: RelativeOrbitModel) -> None:
        """Process one measurement of the true mean ROE at t (the filter adds its own noise)."""
        ...

    def impulse(self, t: float, dv_rtn: np.ndarray, sign: float, exec_sigma_m_s: np.ndarray) -> None:
        """A known manoeuvre at t: +1 ``sign`` for the ROE's deputy, -1 for the reference."""
        ...

    def estimate(self, t: float) -> np.ndarray:
        """The mean-ROE estimate (6,) propagated to t (t is never before the last call)."""
        ...

    def covariance(self) -> np.ndarray:
        """The estimate's covariance (6, 6), dimensionless ROE."""
        ...


class NavigationFactory(Protocol):
    """Makes one member's filter at the start: (member id, the scenario's navigation settings,
    chief semi-major axis [m], the member's own random stream, true mean ROE at 0, model at 0)."""

    def __call__(self, member: str, config: NavConfig, a_m: float, rng: np.random.Generator,
                 x0: np.ndarray, model: RelativeOrbitModel, /) -> NavigationFilter:
        ...


class TelemetrySource(Protocol):
    """The telemetry channels (spec ``monitors.yaml`` channel id -> value) a member's agent reads
    at t. Only channels the spec declares; pure in (simulation state, t) (module docstring)."""

    def __call__(self, sim: Simulation, member: MemberSim, t: float, /) -> Mapping[str, Any]:
        ...


def builtin_navigation(member: str, config: NavConfig, a_m: float, rng: np.random.Generator,
                       x0: np.ndarray, model: RelativeOrbitModel) -> NavigationFilter:
    """The built-in :class:`NavigationFactory`: the Kalman filter of gnc.py."""
    from .gnc import Navigation
    return Navigation(config, a_m, rng, x0, model)


__all__ = ["Dynamics", "NavigationFactory", "NavigationFilter", "TelemetrySource", "builtin_navigation"]
