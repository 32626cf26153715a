"""Every mode, event, subsystem and member id the simulation needs, in one place.

The simulation's GNC works on *meanings* (the [CONOPS] mission modes standby / transfer /
science / safe / escape, the GNC events orbit_reached / campaign_complete / cam_complete, the
link subsystem), never on a mission's ids: a spec declares which id has which meaning
(``meaning:`` fields, derived into ``spec.facts``, see :mod:`visors_logic.spec.facts`). This
module is the sim's only door to them. It reads ``spec.facts`` when the spec has it, and falls
back to the VISORS ids (an id that *is* the meaning word) for a spec object built without it.

Two facts have no declared meaning in the spec language yet and stay id-based fallbacks here:
the propulsion subsystem (``prop``: its L1 power cycles repair a prop SW fault and its power
gates burns) and the mode variable holding a Transfer's target (``transfer_target``, whose
values are mode ids).

Members are the spec's ``spacecraft`` in their declared order; the first is the geometric
reference of the plants (the ROE are those of the second relative to the first).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

MODE_MEANINGS = ("standby", "transfer", "science", "safe", "escape")
GNC_EVENTS = ("orbit_reached", "campaign_complete", "cam_complete")
#: Fallback ids for facts the spec language does not declare (module docstring).
PROP_SUBSYSTEM = "prop"
LINK_SUBSYSTEM = "isl"
TRANSFER_TARGET_VARIABLE = "transfer_target"
NOMINAL_REGIME = "autonomous_nominal"


@dataclass(frozen=True)
class Meanings:
    members: tuple[str, ...]
    mode: Mapping[str, str]            # meaning -> mode id
    meaning_of_mode: Mapping[str, str]  # mode id -> meaning ("" for a mode without one)
    gnc_event: Mapping[str, str]       # GNC event meaning -> trigger id
    link_subsystem: str | None
    prop_subsystem: str | None
    nominal_regime: str
    transfer_target: str | None        # the mode variable naming a Transfer's target mode

    def meaning(self, mode_id: str) -> str:
        return self.meaning_of_mode.get(mode_id, "")

    def other(self, member: str) -> str:
        """The other member of a two-spacecraft formation."""
        return next(m for m in self.members if m != member)

    def reference(self, member: str) -> bool:
        """Whether ``member`` is the plants' geometric reference (the first spacecraft)."""
        return member == self.members[0]


def of(spec) -> Meanings:
    """The meanings of ``spec`` (an ir.Spec), from ``spec.facts`` when it exists."""
    facts = getattr(spec, "facts", None)
    mode_ids = {m.id for m in spec.modes}
    subsystems = set(spec.fault_response.l1.subsystems)
    if facts is not None:
        mode = dict(facts.mode)
        events = dict(facts.gnc_event)
        link = facts.link_subsystem
        nominal = facts.nominal_regime or NOMINAL_REGIME
    else:
        mode = {m: m for m in MODE_MEANINGS if m in mode_ids}
        events = {e: e for e in GNC_EVENTS}
        link = LINK_SUBSYSTEM if LINK_SUBSYSTEM in subsystems else None
        nominal = NOMINAL_REGIME
    variables = {v.id for v in spec.variables}
    target = TRANSFER_TARGET_VARIABLE if TRANSFER_TARGET_VARIABLE in variables else None
    return Meanings(members=tuple(s.id for s in spec.spacecraft), mode=mode,
                    meaning_of_mode={v: k for k, v in mode.items()}, gnc_event=events, link_subsystem=link,
                    prop_subsystem=PROP_SUBSYSTEM if PROP_SUBSYSTEM in subsystems else None,
                    nominal_regime=nominal, transfer_target=target)
