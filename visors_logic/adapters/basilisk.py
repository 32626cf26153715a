"""The verified fault-management logic as a Basilisk module (``pip install -e '.[basilisk]'``).

:class:`VisorsFaultManagement` is a Basilisk Python module (a ``sysModel.SysModel`` subclass)
for one spacecraft. Add one per spacecraft to a flight-software task, connect its
``scStateInMsg`` to the spacecraft's ``scStateOutMsg``, give both modules the same
:class:`visors_logic.adapters.isl.IslLink`, and it

* runs the spec's :class:`visors_logic.runtime.agent.Agent` at the spec's FD period
  (``fd_period_s``, 1 Hz for VISORS, [FM] Fault Detection Implementation: "nominal rate of
  1Hz"): a task faster than that still ticks the agent once per FD period;
* reads the spacecraft's state message (``SCStatesMsg``: ``r_BN_N``, ``v_BN_N``) for navigation,
  and exchanges ISL messages (the agent's messages, its GNSS state, its burn announcements)
  with the other module through the link, which does only what the spec's ``assumptions.yaml``
  ``link`` allows (drop / delay / duplicate / reorder / capacity);
* commands the burns of the GNC stand-ins (:mod:`.member`) only while its agent may maneuver:
  ``burn_mode="impulsive"`` (default) adds the delta-v to the hub's velocity state through the
  spacecraft's state engine (``attach_spacecraft``), as Basilisk's own impulsive-maneuver
  scenarios do; ``burn_mode="finite"`` writes ``cmdForceOutMsg`` (``CmdForceInertialMsg``,
  for an ``extForceTorque`` effector) with force ``mass * dv / fd_period`` for one FD period.

Faults are injected through :attr:`logic` (``logic.telemetry_overrides``, ``logic.radio_ok``,
``logic.propulsion_ok``); ground commands through ``logic.ground``. See README "Inside
Basilisk" and ``examples/basilisk_pair.py``.

Basilisk's module API (``sysModel.SysModel``, ``ModelTag``, message readers made in
``__init__``, ``Reset(CurrentSimNanos)``, ``UpdateState(CurrentSimNanos)``, ``moduleID`` and
``bskLogger``) is that of its Python modules (``Basilisk/architecture/sysModel.py``, e.g.
``fswAlgorithms/thrFiringRound.py`` in bsk 2.12).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from ..runtime.step import Runtime
from ..spec import ir
from .isl import IslLink
from .member import MemberConfig, MemberLogic

try:
    from Basilisk.architecture import messaging, sysModel
except ImportError as exc:  # pragma: no cover - exercised only without bsk
    raise ImportError("the Basilisk adapter needs Basilisk: pip install -e '.[basilisk]' (PyPI package bsk)") from exc

NANO = 1e-9


class VisorsFaultManagement(sysModel.SysModel):
    """One spacecraft's payload fault-management software inside Basilisk (module docstring)."""

    def __init__(self, spec: ir.Spec, spacecraft_id: str, link: IslLink, config: MemberConfig | None = None,
                 runtime: Runtime | None = None, burn_mode: str = "impulsive", mass_kg: float = 10.0):
        super().__init__()
        if burn_mode not in ("impulsive", "finite"):
            raise ValueError(f"burn_mode must be 'impulsive' or 'finite', got {burn_mode!r}")
        self.ModelTag = f"visorsFM_{spacecraft_id}"
        self.scStateInMsg = messaging.SCStatesMsgReader()
        self.cmdForceOutMsg = messaging.CmdForceInertialMsg()
        self.spec = spec
        self.logic = MemberLogic(spec, spacecraft_id, link, config, runtime)
        self.burn_mode, self.mass_kg = burn_mode, float(mass_kg)
        self.fd_period_ns = int(round(spec.fd_period_s / NANO))
        self._next_tick_ns = 0
        self._force_until_ns: int | None = -1
        self._force = np.zeros(3)
        self._spacecraft: Any = None
        self._last_ns: int | None = None
        self._warned_slow = False

    @property
    def agent(self):
        return self.logic.agent

    def attach_spacecraft(self, sc_object: Any) -> None:
        """Give the module the spacecraft whose hub velocity impulsive burns change (its state
        object exists once the simulation is initialised: it is looked up at each burn)."""
        self._spacecraft = sc_object

    def Reset(self, CurrentSimNanos):  # noqa: N802,N803 - Basilisk's method names
        if not self.scStateInMsg.isLinked():
            self.bskLogger.bskLog(sysModel.BSK_ERROR, f"{self.ModelTag}.scStateInMsg is not linked")
        if self.burn_mode == "impulsive" and self._spacecraft is None:
            self.bskLogger.bskLog(sysModel.BSK_ERROR,
                                  f"{self.ModelTag}: impulsive burns need attach_spacecraft(scObject)")
        self._next_tick_ns = int(CurrentSimNanos)
        self._last_ns = None
        self._force_until_ns = -1
        self._force = np.zeros(3)
        self.cmdForceOutMsg.write(messaging.CmdForceInertialMsgPayload(), CurrentSimNanos, self.moduleID)

    def UpdateState(self, CurrentSimNanos):  # noqa: N802,N803 - Basilisk's method names
        now = int(CurrentSimNanos)
        if self._last_ns is not None and now - self._last_ns > self.fd_period_ns and not self._warned_slow:
            self._warned_slow = True
            self.bskLogger.bskLog(sysModel.BSK_WARNING,
                                  f"{self.ModelTag}: its task runs every {(now - self._last_ns) / 1e9:g} s, slower "
                                  f"than the spec's FD period {self.spec.fd_period_s:g} s: FD persistence and "
                                  "timeouts are then judged on a coarser clock than the one proved")
        self._last_ns = now
        if now >= self._next_tick_ns:
            self._next_tick_ns = now + self.fd_period_ns
            msg = self.scStateInMsg()
            state = np.concatenate([np.asarray(msg.r_BN_N, float), np.asarray(msg.v_BN_N, float)])
            dv = self.logic.step(now / 1e9, state)
            if dv is not None:
                self.command_burn(dv)
        payload = messaging.CmdForceInertialMsgPayload()
        if self._force_until_ns is None:  # a finite burn starts with this write
            self._force_until_ns = now + self.fd_period_ns
        if now < self._force_until_ns:
            payload.forceRequestInertial = self._force.tolist()
        self.cmdForceOutMsg.write(payload, CurrentSimNanos, self.moduleID)

    def command_burn(self, dv_eci: np.ndarray) -> None:
        """Execute an ECI delta-v [m/s]: at once on the hub's velocity (impulsive), or as a
        constant force over the FD period that starts at this module's next output (finite).
        The module calls it for the burns of its GNC; a scenario may call it too."""
        if self.burn_mode == "impulsive":
            sc = self._spacecraft
            velocity = sc.dynManager.getStateObject(sc.hub.nameOfHubVelocity)
            v = np.asarray(velocity.getState(), float).reshape(3)
            velocity.setState((v + dv_eci).reshape(3, 1).tolist())
        else:
            self._force = self.mass_kg * np.asarray(dv_eci, float) / self.spec.fd_period_s
            self._force_until_ns = None
