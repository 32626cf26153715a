"""Fault response (FR): pick exactly one level for a diagnosis and say what it recommends.

[FM] Figures 11-12: L3 (collision risk) first and separately; else L1 (a subsystem HW error ->
turn it off, SW error -> power cycle it, bounded); else L2, the formation table of Figure 13.
The levels are tried in the spec's deconfliction order and the first that applies is the only
one returned. In the autonomous off-nominal regime an L1 or L2 response is held back unless its
priority passes the episode's gate (fault_response.yaml ``offnominal_gate``: ``higher``, the
default, or ``at_least``); L3 is always answered.

Everything that does not depend on the diagnosis is computed once in :class:`FaultResponder`:
the L2 table becomes a lookup array over the 2**n input combinations, and every possible
:class:`Decision` is built in advance, so one call costs a few dictionary reads.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

from ..spec import ir
from .state import NO_DECISION, Decision


class FaultResponder:
    """Compiled FR logic of one spec (identical on every member)."""

    def __init__(self, spec: ir.Spec):
        fr = spec.fault_response
        self.spec = spec
        self.order = fr.order
        self.gate_at_least = fr.offnominal_gate == "at_least"
        self.active_role = spec.facts.active_role
        self.fault_response_regimes = frozenset(spec.facts.fr_regimes)
        self.offnominal_regimes = frozenset(spec.facts.offnominal_regimes)
        self.l2_inputs = fr.l2.inputs
        self.l2_rows = fr.l2.rows
        self.l3_status = fr.l3.status
        self.l1 = fr.l1
        self.subsystem_index = {s: i for i, s in enumerate(fr.l1.subsystems)}
        roles = spec.role_ids
        self._l3 = {role: self._l3_decision(fr.l3, role) for role in roles}
        self._l3_override = None
        if fr.l3.active_override is not None:
            from ..spec import expr as E
            self._l3_override = (E.compile_python(fr.l3.active_override), Decision(
                "L3", mode_response=fr.l3.override_response, priority=fr.l3.priority,
                rule="l3.active_override",
                reason=f"{fr.l3.status}: {fr.l3.override_response} (active, {fr.l3.active_override_text})"))
        self._l1 = [(r.status, self.subsystem_index[r.subsystem], r.action,
                     Decision("L1", subsystem_action=(r.subsystem, r.action), priority=fr.l1.priority,
                              rule=f"l1.{r.status}", reason=f"{r.status}: {r.action} {r.subsystem}"))
                    for r in fr.l1.rules]
        self._l2 = {role: self._l2_lookup(role) for role in roles}
        # The call as one generated straight-line function (checked equal to candidate_loop).
        self.candidate: Callable[..., Decision] = self._straight_line()

    def _straight_line(self) -> Callable[..., Decision]:
        """:meth:`candidate_loop` unrolled for this spec: the levels in the spec's order, each
        L1 rule one test, the L2 index one expression. The source holds only this module's
        own tokens, indices and counts: status ids, decisions and tables are bound as values
        (``s3``, ``d3``), so no spec text is ever compiled. tests/test_l2_table.py checks it
        against the loop on every L2 input and L1 combination."""
        names: dict[str, Any] = {"NO": NO_DECISION, "L3": self._l3, "L2": self._l2, "ACTIVE": self.active_role,
                       "OVR": self._l3_override[0] if self._l3_override else None,
                       "OVR_D": self._l3_override[1] if self._l3_override else None}
        out = ["def candidate(statuses, role, subsystem_on, power_cycles, env=None):"]
        limit = int(self.l1.power_cycle_limit)
        for level in self.order:
            if level == "L3":
                names["S_L3"] = self.l3_status
                out.append("    if statuses[S_L3]:")
                if self._l3_override is not None:
                    out += ["        if role == ACTIVE and OVR(env if env is not None else statuses):",
                            "            return OVR_D"]
                out.append("        return L3[role]")
            elif level == "L1":
                for i, (status, sub, action, decision) in enumerate(self._l1):
                    names[f"s{i}"], names[f"d{i}"] = status, decision
                    test = f"statuses[s{i}] and subsystem_on[{int(sub)}]"
                    if action != "turn_off":
                        test += f" and power_cycles[{int(sub)}] < {limit}"
                    out += [f"    if {test}:", f"        return d{i}"]
            else:
                n = len(self.l2_inputs)
                terms = []
                for i, name in enumerate(self.l2_inputs):
                    names[f"i{i}"] = name
                    terms.append(f"({1 << (n - 1 - i)} if statuses[i{i}] else 0)")
                out += [f"    d = L2[role][{' | '.join(terms) or '0'}]", "    if d.level is not None:",
                        "        return d"]
        out.append("    return NO")
        scope = dict(names)
        exec(compile("\n".join(out), f"<fr of {self.spec.name}>", "exec"), scope)  # our own source
        return scope["candidate"]

    # -- precomputation
    def _l3_decision(self, l3: ir.L3, role: str) -> Decision:
        response = l3.if_active if role == self.active_role else l3.if_passive
        return Decision("L3", mode_response=response, priority=l3.priority,
                        rule="l3", reason=f"{l3.status}: {response} ({role})")

    def _l2_lookup(self, role: str) -> list[Decision]:
        """Decision for every input combination; index bit i (MSB first) = input i working."""
        n = len(self.l2_inputs)
        table: list[Decision] = []
        for index in range(1 << n):
            bits = tuple(bool(index >> (n - 1 - i) & 1) for i in range(n))
            row = next((r for r in self.l2_rows if r.matches(bits)), None)
            if row is None:
                pattern = "".join("1" if b else "0" for b in bits)
                table.append(Decision(None, reason=f"no L2 row matches {pattern}"))
            elif all(bits):
                # Every formation status working: no formation fault, nothing to respond to.
                # (Decided on the input, not on the row: a row without any '0' in its pattern
                # - e.g. a ground-edited "11-----" - still has its responses executed.)
                table.append(NO_DECISION)
            else:
                table.append(Decision(
                    "L2", role_response=row.if_active if role == self.active_role else row.if_passive,
                    mode_response=row.mode, priority=row.priority, rule=f"l2.row{row.index}",
                    reason=f"L2 row {row.index} ({row.pattern})"))
        return table

    # -- the call
    def l2_index(self, statuses: Mapping[str, bool]) -> int:
        index = 0
        for name in self.l2_inputs:
            index = (index << 1) | (1 if statuses[name] else 0)
        return index

    def candidate_loop(self, statuses: Mapping[str, bool], role: str,
                       subsystem_on: Sequence[bool], power_cycles: Sequence[int],
                       env: Mapping | None = None) -> Decision:
        """The response before regime rules and gating: the first level that applies.
        ``env`` (statuses plus the member's state names) is read only by an L3 override.
        (``candidate`` is this, unrolled per spec by :meth:`_straight_line`.)"""
        for level in self.order:
            if level == "L3":
                if statuses[self.l3_status]:
                    if (self._l3_override is not None and role == self.active_role
                            and self._l3_override[0](env if env is not None else statuses)):
                        return self._l3_override[1]
                    return self._l3[role]
            elif level == "L1":
                limit = self.l1.power_cycle_limit
                for status, sub, action, decision in self._l1:
                    if statuses[status] and subsystem_on[sub] and (
                            action == "turn_off" or power_cycles[sub] < limit):
                        return decision
            else:
                decision = self._l2[role][self.l2_index(statuses)]
                if decision.level is not None:
                    return decision
        return NO_DECISION

    def decide(self, statuses: Mapping[str, bool], role: str, regime: str,
               subsystem_on: Sequence[bool], power_cycles: Sequence[int],
               episode_priority: int, env: Mapping | None = None) -> Decision:
        """One FR call. Returns the decision to execute (``level`` None if nothing is)."""
        if regime not in self.fault_response_regimes:
            return Decision(None, reason=f"no fault response in the {regime} regime")
        decision = self.candidate(statuses, role, subsystem_on, power_cycles, env)
        # L3 is never gated: [FM] "L3 faults ... are always handled separately and with first
        # priority"; the gate exists so that low-level responses do not "jeopardize the
        # effectiveness of previous collision avoiding responses" (fault_response.yaml).
        if decision.level is None or decision.level == "L3" or regime not in self.offnominal_regimes:
            return decision
        passes = (decision.priority >= episode_priority if self.gate_at_least
                  else decision.priority > episode_priority)
        if passes:
            return decision
        return Decision(None, decision.role_response, decision.mode_response,
                        decision.subsystem_action, decision.priority, decision.rule, gated=True,
                        reason=f"{decision.reason}: held back, priority {decision.priority} "
                               f"below the episode's {episode_priority}")
