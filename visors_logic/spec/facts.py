"""Facts derived from a spec, computed once: what backends need to know besides the tables.

:class:`Facts` is reached as ``spec.facts`` (computed on first use; :func:`~.load.load_spec`
uses it to refuse a spec that lacks a fact a backend needs, so a loaded spec's facts are
computed at load). Every backend reads these instead of deriving them again or naming an id:

* what the ids mean (``meaning:`` in the spec, :mod:`.vocabulary`): the mode for each mode
  meaning, the trigger each mode response fires, the FSW app status, the link subsystem, the
  channels the link fills, the GNC events;
* the regime classes: the nominal regime (the source of the regime transition on
  ``fault_response``, [FM] Figure 9), the off-nominal ones (fault-response regimes other than
  the nominal one), the fault-response, autonomous and ground-controlled regimes;
* the mode classes: nominal and maneuvering modes.

A fact the spec does not give is absent from its mapping (or ``None``),
and :data:`REQUIRED` lists those a backend needs, which ``load_spec`` reports
located, with the fix (:func:`visors_logic.spec.lint.backend_errors`).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from . import vocabulary as V
from .errors import Location

if TYPE_CHECKING:
    from .ir import Spec


def _frozen(d: dict[str, str]) -> Mapping[str, str]:
    return MappingProxyType(dict(d))


@dataclass(frozen=True)
class Implicit:
    """An id that has a meaning because its id is the meaning word (``check`` warns)."""

    kind: str  # 'mode' | 'trigger' | 'variable' | 'mirror' (then ``meaning`` is the mirrored status)
    id: str
    meaning: str
    loc: Location


@dataclass(frozen=True)
class Facts:
    """What the backends know of a spec beyond its tables (see the module docstring)."""

    #: mode meaning (:data:`~.vocabulary.MODE_MEANINGS`) -> mode id
    mode: Mapping[str, str]
    #: firing mode response (switch_to_safe, revert_to_standby, escape) -> mode trigger id
    mode_response_trigger: Mapping[str, str]
    #: GNC event meaning (orbit_reached, campaign_complete, cam_complete) -> trigger id
    gnc_event: Mapping[str, str]
    #: status meaning (app, planning, execution) -> status id
    status: Mapping[str, str]
    #: channel meaning (since_remote, remote_shutdown, remote_planning, remote_execution) -> id
    channel: Mapping[str, str]
    #: mode-variable meaning (transfer_target: the mode a Transfer heads for) -> variable id
    variable: Mapping[str, str]
    #: the FSW app status the assert handler reads ([FM] Table 4 "FSW App Running (Local)");
    #: "" when the spec declares none (load_spec refuses such a spec)
    app_status: str
    #: the subsystem that is the inter-satellite link, if the spec has one
    link_subsystem: str | None
    #: the autonomous nominal regime: the source of the regime transition on fault_response
    nominal_regime: str | None
    #: fault-response regimes other than the nominal one (where the off-nominal gate applies)
    offnominal_regimes: tuple[str, ...]
    #: regimes with fault_response: true
    fr_regimes: tuple[str, ...]
    #: regimes with autonomous_transitions: true
    autonomous_regimes: tuple[str, ...]
    #: regimes with autonomous_transitions: false (roles and modes set only by the ground)
    ground_regimes: tuple[str, ...]
    #: modes with maneuvers: true
    maneuvering_modes: tuple[str, ...]
    #: modes with nominal: true
    nominal_modes: tuple[str, ...]
    #: the maneuvering (active) and non-maneuvering (passive) role
    active_role: str
    passive_role: str
    #: formation status -> the same status in the remote's view (``mirror:`` in monitors.yaml,
    #: both directions); a formation status not in it is shared by both views (the link)
    mirror: Mapping[str, str]
    #: ids whose meaning comes from their id alone (``check`` warns about each)
    implicit: tuple[Implicit, ...] = ()

    @property
    def safe_mode(self) -> str:
        return self.mode["safe"]

    @property
    def escape_mode(self) -> str | None:
        return self.mode.get("escape")

    def mode_of(self, meaning: str) -> str | None:
        return self.mode.get(meaning)


def derive(spec: Spec) -> Facts:
    """The facts of ``spec`` (use ``spec.facts``, which caches this)."""
    implicit: list[Implicit] = []

    def by_meaning(items, kind: str, implicit_words: tuple[str, ...] = ()) -> dict[str, str]:
        out: dict[str, str] = {}
        for item in items:
            if item.meaning:
                out.setdefault(item.meaning, item.id)
        for item in items:
            # implicit: the id is the meaning word, and no other id declares that meaning
            if not item.meaning and item.id in implicit_words and item.id not in out:
                out[item.id] = item.id
                implicit.append(Implicit(kind, item.id, item.id, item.loc))
        return out

    modes = by_meaning(spec.modes, "mode", V.IMPLICIT["mode"])
    triggers = by_meaning([t for t in spec.triggers if t.source == "autonomous"], "trigger",
                          V.IMPLICIT["trigger"])
    statuses = by_meaning(spec.statuses, "status")
    channels = by_meaning(spec.channels, "channel")
    variables = by_meaning(spec.variables, "variable", V.IMPLICIT["variable"])
    subsystems = by_meaning(spec.subsystems, "subsystem")
    nominal = next((t.source for t in spec.regime_transitions if t.trigger == V.FAULT_RESPONSE_TRIGGER),
                   None)
    fr_regimes = tuple(r.id for r in spec.regimes if r.fault_response)
    roles = spec.roles
    mirror: dict[str, str] = {}
    for s in spec.statuses:
        if s.mirror:
            mirror.setdefault(s.id, s.mirror)
            mirror.setdefault(s.mirror, s.id)
    if not mirror:
        # DECISION (implicit mirrors): a spec that pairs no status by ``mirror:`` pairs its
        # formation statuses by name, x_local <-> x_remote ([FM] Table 4's "(Local)" and
        # "(Remote)"); check warns about each pair.
        formation = {s.id: s for s in spec.statuses if s.group == "formation"}
        for ident, s in formation.items():
            if ident.endswith("_local") and ident[:-6] + "_remote" in formation:
                other = ident[:-6] + "_remote"
                mirror[ident], mirror[other] = other, ident
                implicit.append(Implicit("mirror", ident, other, s.loc))
    return Facts(
        mode=_frozen(modes),
        mode_response_trigger=_frozen({k: v for k, v in triggers.items() if k in V.FIRING_MODE_RESPONSES}),
        gnc_event=_frozen({k: v for k, v in triggers.items() if k in V.GNC_EVENTS}),
        status=_frozen(statuses),
        channel=_frozen(channels),
        variable=_frozen(variables),
        app_status=statuses.get("app", ""),
        link_subsystem=subsystems.get("link"),
        nominal_regime=nominal,
        offnominal_regimes=tuple(r for r in fr_regimes if r != nominal),
        fr_regimes=fr_regimes,
        autonomous_regimes=tuple(r.id for r in spec.regimes if r.autonomous_transitions),
        ground_regimes=tuple(r.id for r in spec.regimes if not r.autonomous_transitions),
        maneuvering_modes=tuple(m.id for m in spec.modes if m.maneuvers),
        nominal_modes=tuple(m.id for m in spec.modes if m.nominal),
        active_role=next((r.id for r in roles if r.maneuvers), ""),
        passive_role=next((r.id for r in roles if not r.maneuvers), ""),
        mirror=_frozen(mirror),
        implicit=tuple(implicit),
    )


#: The meanings a spec must give because a backend needs them: every mode meaning (the
#: properties, the fault responses and the simulation's GNC), the trigger of every firing mode
#: response (FR executes them), and the app status (the assert handler).
REQUIRED = {
    "mode": V.MODE_MEANINGS,
    "trigger": V.FIRING_MODE_RESPONSES,
    "status": ("app",),
}
