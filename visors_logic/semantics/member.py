"""One member's step, written once over ``ops``: the runtime and the proofs' transition relation.

:class:`MemberEncoding` is the only definition of what a member does in one step: (0) the
pending demotion of ``demote_before_promote: false``, (1) the assert handler / bus warning and
its shutdown notice, (2) bus transitions, (3) a ground command, (4) received role messages
(with more than two members, the freshest handover), (5) fault response (after a holding
period, when the spec has one), (5b) the 2022 chief auto-switch, (6) a GNC event, and the
outgoing role message. With :class:`~.ops.PyOps` it
computes the next state of concrete values: :class:`visors_logic.runtime.step.Runtime` is an
adapter around exactly this code. With :class:`~.ops.Z3Ops` the same code yields the Z3 terms
of the formation proofs.

One step takes at most one ground command and one GNC event. The runtime gives a batch (several
commands or events in one 1 Hz cycle) one defined meaning in terms of this: consecutive steps,
the first carrying everything else (see ``Runtime.step``); so every runtime behaviour is a
behaviour of the model, exactly. Received messages are only the role-carrying ones
(role-switch commands, delegating shutdown notices, role-switch flags); state-of-health traffic
reaches the control logic only through FD, which the model replaces by an arbitrary diagnosis
every step.

Concrete fast paths, each checked against its symbolic twin: guards are evaluated by the
compiled Python interpreter of the expression language (equal to the Z3 interpreter by the
hypothesis test in tests/verify/test_exprs.py), and work under a condition that is already
decided is skipped (``ops.known_false``).
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from ..spec import expr as E
from ..spec import ir
from ..spec.guards import guard_symbols
from ..spec.vocabulary import FAULT_RESPONSE_TRIGGER, LEVELS, MODE_RESPONSES, NONE, ROLE_RESPONSES
from ..spec.vocabulary import L1_ACTIONS as ACTIONS
from .exprs import interpret

State = dict  # see MemberEncoding.STATE_FIELDS
DECISION_FIELDS = ("level", "role_resp", "mode_resp", "sub", "act", "prio")

def mode_response_triggers(spec: ir.Spec) -> dict[str, str]:
    """FR mode response -> the mode trigger it fires (the spec's declared meanings)."""
    return dict(spec.facts.mode_response_trigger)


def app_status(spec: ir.Spec) -> str:
    """The status the assert handler reads: the local flight-software app is working."""
    return spec.facts.app_status


def escape_mode(spec: ir.Spec) -> str | None:
    """The collision-avoidance mode (the ghost CAM counter counts entries into it)."""
    return spec.facts.escape_mode


@dataclass(frozen=True)
class Domains:
    """The finite domains of a spec, in a fixed order (enum sorts are built from these)."""

    bus: tuple[str, ...]
    modes: tuple[str, ...]
    roles: tuple[str, ...]
    regimes: tuple[str, ...]
    subsystems: tuple[str, ...]
    ground: tuple[str, ...]
    events: tuple[str, ...]
    bus_events: tuple[str, ...]

    @staticmethod
    def of(spec: ir.Spec) -> Domains:
        fr_triggers = set(mode_response_triggers(spec).values())
        ground = [NONE]
        ground += [f"mode__{t.id}" for t in spec.triggers if t.source == "ground"]
        ground += [f"regime__{t}" for t in sorted({r.trigger for r in spec.regime_transitions
                                                    if r.kind == "command"})]
        ground += [f"role__{r}" for r in spec.role_ids]
        ground += [f"power_on__{s}" for s in spec.fault_response.l1.subsystems]
        ground += ["commissioned"]
        ground += [f"bus__{t}" for t in sorted({b.trigger for b in spec.bus.transitions
                                                 if b.kind == "command"})]
        events = [NONE] + [t.id for t in spec.triggers
                           if t.source == "autonomous" and t.id not in fr_triggers]
        bus_events = [NONE] + sorted({b.trigger for b in spec.bus.transitions if b.kind == "autonomous"})
        return Domains(spec.bus.state_ids, spec.mode_ids, spec.role_ids, spec.regime_ids,
                       spec.fault_response.l1.subsystems, tuple(ground), tuple(events),
                       tuple(bus_events))


class MemberEncoding:
    """The step of one member over ``ops``; all methods are pure functions of their arguments."""

    STATE_FIELDS = ("bus", "app", "mode", "role", "regime", "vars", "epoch", "prio",
                    "cycles", "on", "commissioned", "cams", "holding", "pending", "demote")

    def __init__(self, spec: ir.Spec, ops):
        self.spec = spec
        self.ops = ops
        self.d = Domains.of(spec)
        self.app_status = app_status(spec)
        self.trigger_of = mode_response_triggers(spec)
        self.escape_mode = escape_mode(spec)
        self._compiled: dict[int, Any] = {}  # id(expr) -> compiled Python guard (concrete ops)
        # Concrete fast path of decide: the FR lookup tables (runtime.response.FaultResponder),
        # checked equal to _decide exhaustively (tests/verify/test_one_semantics.py). Set by the
        # runtime; None: decide is _decide.
        self.table: Any = None
        self._as_dict: dict[int, tuple[Any, dict]] = {}  # id(Decision) -> (Decision, its fields)
        fr = spec.fault_response
        self.fr = fr
        facts = spec.facts
        self.active = facts.active_role
        self.passive = facts.passive_role
        self.symbols = guard_symbols(spec)
        rs = spec.role_switch
        self.epochs = rs.epochs  # role messages carry and check an epoch
        self.self_promote = rs.recv_switch == "self_promote"
        self.demote_first = rs.demote_before_promote
        self.many = len(spec.spacecraft) > 2  # role messages from several senders in one cycle
        self.hosts = spec.bus.hosts_software
        self.fr_regimes = list(facts.fr_regimes)
        self.offnominal_regimes = list(facts.offnominal_regimes)
        self.autonomous_regimes = list(facts.autonomous_regimes)
        self.ground_regimes = list(facts.ground_regimes)
        self.maneuvering_modes = list(facts.maneuvering_modes)
        self.var_ids = [v.id for v in spec.variables]
        self.var_types = {v.id: v.type for v in spec.variables}
        self.by_trigger: dict[str, list[ir.ModeTransition]] = {}
        for t in spec.mode_transitions:
            self.by_trigger.setdefault(t.trigger, []).append(t)

    # ---------------------------------------------------------------- values
    def mode_c(self, m):
        return self.ops.enum(self.d.modes, m)

    def role_c(self, r):
        return self.ops.enum(self.d.roles, r)

    def regime_c(self, r):
        return self.ops.enum(self.d.regimes, r)

    def bus_c(self, b):
        return self.ops.enum(self.d.bus, b)

    def value_c(self, var: str, value):
        t = self.var_types[var]
        if t == E.BOOL:
            return self.ops.bool(value)
        if t.kind == "enum":
            return self.ops.enum(t.values, value)
        return self.ops.int(value)

    def lvl(self, v):
        return self.ops.enum(LEVELS, v)

    def rresp(self, v):
        return self.ops.enum(ROLE_RESPONSES, v)

    def mresp(self, v):
        return self.ops.enum(MODE_RESPONSES, v)

    def act(self, v):
        return self.ops.enum(ACTIONS, v)

    def sub_c(self, v):
        return self.ops.enum((NONE, *self.d.subsystems), v)

    def is_one_of(self, term, values, make):
        ops = self.ops
        return ops.or_(*[ops.eq(term, make(v)) for v in values]) if values else ops.false

    def merge(self, c, a: State, b: State) -> State:
        """ite(c, a, b) field by field."""
        ops = self.ops
        if ops.known_false(c):
            return b
        if ops.known_true(c):
            return a
        out: dict[str, Any] = {}
        for k in self.STATE_FIELDS:
            if k == "vars":
                out[k] = {v: ops.ite(c, a[k][v], b[k][v]) for v in self.var_ids}
            elif k in ("cycles", "on"):
                out[k] = [ops.ite(c, x, y) for x, y in zip(a[k], b[k])]
            else:
                out[k] = ops.ite(c, a[k], b[k])
        return out

    def concrete_initial(self, runtime_state) -> State:
        """An encoding state from a runtime :class:`AgentState` (ghost counter 0)."""
        ops = self.ops
        return {
            "bus": self.bus_c(runtime_state.bus), "app": ops.bool(runtime_state.app_running),
            "mode": self.mode_c(runtime_state.mode), "role": self.role_c(runtime_state.role),
            "regime": self.regime_c(runtime_state.regime),
            "vars": {v: self.value_c(v, x) for v, x in zip(self.var_ids, runtime_state.variables)},
            "epoch": ops.int(runtime_state.epoch), "prio": ops.int(runtime_state.episode_priority),
            "cycles": [ops.int(c) for c in runtime_state.power_cycles],
            "on": [ops.bool(o) for o in runtime_state.subsystem_on],
            "commissioned": ops.bool(runtime_state.commissioned), "cams": ops.int(0),
            "holding": ops.bool(runtime_state.holding), "pending": ops.bool(runtime_state.switch_pending),
            "demote": ops.bool(runtime_state.demote_pending),
        }

    # ---------------------------------------------------------------- guards and machines
    def env(self, s: State, statuses: Mapping[str, Any]) -> dict:
        env = dict(statuses)
        env.update(s["vars"])
        env.update(mode=s["mode"], role=s["role"], regime=s["regime"])
        return env

    def guard(self, expr: E.Expr | None, env) -> Any:
        if expr is None:
            return self.ops.true
        if self.ops.reference:
            return interpret(expr, self.ops, env, self.symbols)
        fn = self._compiled.get(id(expr))
        if fn is None:
            fn = self._compiled[id(expr)] = E.compile_python(expr)
        return bool(fn(env))

    def fire(self, s: State, trigger: str, origin: str, cond, statuses) -> tuple[State, Any]:
        """Offer mode ``trigger`` when ``cond`` holds; returns (state, whether an edge was taken)."""
        ops = self.ops
        if ops.known_false(cond):
            return s, ops.false
        kind = "command" if origin == "ground" else "autonomous"
        env = None
        mode, values, taken = s["mode"], dict(s["vars"]), ops.false
        for t in self.by_trigger.get(trigger, ()):
            if t.kind != kind:
                continue
            en = ops.and_(cond, ops.eq(s["mode"], self.mode_c(t.source)))
            if kind == "autonomous":
                en = ops.and_(en, self.is_one_of(s["regime"], sorted(t.regimes), self.regime_c))
            if ops.known_false(en):
                continue
            if env is None:
                env = self.env(s, statuses)
            en = ops.and_(en, self.guard(t.guard, env))
            mode = ops.ite(en, self.mode_c(t.target), mode)
            for var, value in t.sets:
                values[var] = ops.ite(en, self.value_c(var, value), values[var])
            taken = ops.or_(taken, en)
            ops.note(en, lambda t=t: f"mode: {t.source} -> {t.target} ({trigger})")
            ops.fired(en, origin, t)
        out = dict(s)
        out["mode"], out["vars"] = mode, values
        return out, taken

    def regime_fire(self, s: State, trigger: str, cond) -> State:
        ops = self.ops
        if ops.known_false(cond):
            return s
        out = dict(s)
        out["vars"] = dict(s["vars"])
        out["cycles"] = list(s["cycles"])
        for t in self.spec.regime_transitions:
            if t.trigger != trigger:
                continue
            en = ops.and_(cond, ops.eq(s["regime"], self.regime_c(t.source)))
            if ops.known_false(en):
                continue
            ops.note(en, lambda t=t: f"regime: {t.source} -> {t.target} ({trigger})")
            out["regime"] = ops.ite(en, self.regime_c(t.target), out["regime"])
            resets = self.spec.regime[t.target].reset_on_entry
            if "power_cycle_counters" in resets:
                out["cycles"] = [ops.ite(en, ops.int(0), c) for c in out["cycles"]]
            if "episode_priority" in resets:
                out["prio"] = ops.ite(en, ops.int(-1), out["prio"])
            for var in resets:
                if var in self.var_ids:
                    out["vars"][var] = ops.ite(en, self.value_c(var, self.spec.variable[var].initial),
                                               out["vars"][var])
            if t.target in self.ground_regimes:
                out["cams"] = ops.ite(en, ops.int(0), out["cams"])  # ghost: an episode ends
        return out

    def boot(self, s: State) -> State:
        ops = self.ops
        spec = self.spec
        rs = spec.role_switch
        out = dict(s)
        out["app"] = ops.true
        out["mode"] = ops.ite(s["commissioned"], self.mode_c(spec.boot_default_mode),
                              self.mode_c(spec.mode_initial))
        out["role"] = self.role_c(rs.role_on_boot)
        out["regime"] = self.regime_c(rs.regime_on_boot)
        out["vars"] = {v.id: self.value_c(v.id, v.initial) for v in spec.variables}
        out["prio"] = ops.int(-1)
        out["cycles"] = [ops.int(0) for _ in self.d.subsystems]
        out["holding"], out["pending"], out["demote"] = ops.false, ops.false, ops.false
        if rs.regime_on_boot in self.ground_regimes:
            out["cams"] = ops.int(0)
        return out

    def stop(self, s: State) -> State:
        out = dict(s)
        out["app"] = self.ops.false
        out["role"] = self.role_c(self.passive)
        out["holding"], out["pending"], out["demote"] = self.ops.false, self.ops.false, self.ops.false
        return out

    # ---------------------------------------------------------------- fault response
    def decide(self, statuses, role, regime, on, cycles, prio, env=None) -> dict:
        """The FR decision as terms: level, role/mode response, subsystem action, priority.
        ``env`` (statuses and state names) is read only by an L3 active override. Concrete
        decisions come from the FR lookup tables when the runtime attached them (``table``)."""
        if self.ops.reference:
            return self._decide(statuses, role, regime, on, cycles, prio, env)
        if self.table is None:
            return self._decide(statuses, role, regime, on, cycles, prio, env)
        decision = self.table.decide(statuses, role, regime, on, cycles, prio, env)
        found = self._as_dict.get(id(decision))
        if found is None or found[0] is not decision:
            found = (decision, self._fields(decision))
            if decision.level is not None:  # the tables' prebuilt decisions: one dict each
                self._as_dict[id(decision)] = found
        return found[1]

    def _fields(self, decision) -> dict:
        """A Decision (of the tables) as the definition's decision dict."""
        sub, act = decision.subsystem_action or (NONE, NONE)
        fields = {"level": decision.level or NONE, "role_resp": decision.role_response,
                  "mode_resp": decision.mode_response, "sub": sub, "act": act, "prio": decision.priority,
                  "rule": decision.rule, "gated": decision.gated, "decision": decision}
        if decision.level is None:
            fields.update(level=NONE, role_resp="no_switch", mode_resp="no_mode_switch", sub=NONE, act=NONE,
                          prio=-1)
        return fields

    def _decide(self, statuses, role, regime, on, cycles, prio, env=None) -> dict:
        ops = self.ops
        none = self._none_decision()
        cand = none
        for level in reversed(self.fr.order):
            dec, applies = self._level(level, statuses, role, on, cycles, env)
            cand = self._ite_dec(applies, dec, cand)
        in_fr = self.is_one_of(regime, self.fr_regimes, self.regime_c)
        in_off = self.is_one_of(regime, self.offnominal_regimes, self.regime_c)
        if self.fr.offnominal_gate == "at_least":
            passes = ops.ge(cand["prio"], prio)
        else:
            passes = ops.gt(cand["prio"], prio)
        has = ops.ne(cand["level"], self.lvl(NONE))
        # L3 is never gated ([FM] "always handled separately and with first priority").
        l3 = ops.eq(cand["level"], self.lvl("L3"))
        gated = ops.and_(in_fr, has, in_off, ops.not_(l3), ops.not_(passes))
        result = dict(self._ite_dec(ops.or_(ops.not_(in_fr), gated), none, cand))
        result["gated"] = gated
        if not ops.symbolic:
            # What the runtime reports: the rule that answered (or was held back), and where.
            result["candidate"] = cand
            result["in_fr"] = in_fr
        return result

    def _none_decision(self, rule: str = "") -> dict:
        ops = self.ops
        dec = {"level": self.lvl(NONE), "role_resp": self.rresp("no_switch"),
               "mode_resp": self.mresp("no_mode_switch"), "sub": self.sub_c(NONE),
               "act": self.act(NONE), "prio": ops.int(-1)}
        if not ops.symbolic:
            dec["rule"] = rule
        return dec

    def _ite_dec(self, c, a: dict, b: dict) -> dict:
        ops = self.ops
        if ops.known_false(c):
            return b
        if ops.known_true(c):
            return a
        return {k: ops.ite(c, a[k], b[k]) for k in (DECISION_FIELDS if ops.symbolic else a)}

    def _level(self, level: str, statuses, role, on, cycles, env=None):
        ops = self.ops
        is_active = ops.eq(role, self.role_c(self.active))
        if level == "L3":
            l3 = self.fr.l3
            active_resp = self.mresp(l3.if_active)
            override = ops.false
            if l3.active_override is not None:
                override = self.guard(l3.active_override, env if env is not None else statuses)
                active_resp = ops.ite(override, self.mresp(l3.override_response), active_resp)
            dec = {"level": self.lvl("L3"), "role_resp": self.rresp("no_switch"),
                   "mode_resp": ops.ite(is_active, active_resp, self.mresp(l3.if_passive)),
                   "sub": self.sub_c(NONE), "act": self.act(NONE), "prio": ops.int(l3.priority)}
            if not ops.symbolic:
                overridden = l3.active_override is not None and is_active and override
                dec["rule"] = "l3.active_override" if overridden else "l3"
            return dec, statuses[l3.status]
        if level == "L1":
            dec, applies = self._none_decision(), ops.false
            limit = self.fr.l1.power_cycle_limit
            for rule in reversed(self.fr.l1.rules):
                i = self.d.subsystems.index(rule.subsystem)
                ok = ops.and_(statuses[rule.status], on[i])
                if rule.action == "power_cycle":
                    ok = ops.and_(ok, ops.lt(cycles[i], ops.int(limit)))
                rule_dec = {"level": self.lvl("L1"), "role_resp": self.rresp("no_switch"),
                            "mode_resp": self.mresp("no_mode_switch"), "sub": self.sub_c(rule.subsystem),
                            "act": self.act(rule.action), "prio": ops.int(self.fr.l1.priority)}
                if not ops.symbolic:
                    rule_dec["rule"] = f"l1.{rule.status}"
                dec = self._ite_dec(ok, rule_dec, dec)
                applies = ops.or_(applies, ok)
            return dec, applies
        dec = self._none_decision()
        for row in reversed(self.fr.l2.rows):
            row_dec = {"level": self.lvl("L2"),
                       "role_resp": ops.ite(is_active, self.rresp(row.if_active), self.rresp(row.if_passive)),
                       "mode_resp": self.mresp(row.mode), "sub": self.sub_c(NONE),
                       "act": self.act(NONE), "prio": ops.int(row.priority)}
            if not ops.symbolic:
                row_dec["rule"] = f"l2.row{row.index}"
            dec = self._ite_dec(self.row_matches(row, statuses), row_dec, dec)
        # Every formation status working: no formation fault, nothing to respond to (decided on
        # the input, as FaultResponder does, whatever row matches it).
        all_working = ops.and_(*[statuses[n] for n in self.fr.l2.inputs])
        dec = self._ite_dec(all_working, self._none_decision(), dec)
        return dec, ops.ne(dec["level"], self.lvl(NONE))

    def row_matches(self, row: ir.L2Row, statuses):
        ops = self.ops
        parts = []
        for name, c in zip(self.fr.l2.inputs, row.pattern):
            if c == "1":
                parts.append(statuses[name])
            elif c == "0":
                parts.append(ops.not_(statuses[name]))
        return ops.and_(*parts)

    # ---------------------------------------------------------------- the step
    def step(self, s: State, inp: Mapping[str, Any]) -> tuple[State, dict]:
        """Next state and outputs.

        ``inp``: ``statuses`` (the diagnosis), ``changed`` (FD passes it to FR), ``event`` (one
        GNC event or ``none``), ``ground`` (one ground command by its model name or ``none``),
        ``ground_epoch``, ``bus_event``, ``warning`` (bus exit warning), ``inbox`` (role-carrying
        messages as (valid, epoch, is_flag) slots, in arrival order). Outputs: ``send`` (valid,
        epoch, is_flag) the role message sent; ``notice`` (sent, delegating, epoch) the shutdown
        notice; ``decision`` and whether FR ran/executed; the mode around FR.
        """
        ops = self.ops
        statuses = inp["statuses"]
        active = self.role_c(self.active)

        # 0. demote_before_promote: false: the demotion after last step's handover
        if not self.demote_first:
            dem = ops.and_(s["demote"], s["app"])
            if not ops.known_false(dem):
                s = dict(s)
                s["role"] = ops.ite(dem, self.role_c(self.passive), s["role"])
                s["demote"] = ops.ite(dem, ops.false, s["demote"])
                ops.note(dem, lambda: f"role: demoted to {self.passive} (handover sent last step)")

        # 1. assert handler / bus warning: a stopping app sends its shutdown notice, delegating
        # the active role when the FR row for its own dying app says send_switch
        stopping = ops.and_(s["app"], ops.or_(inp["warning"], ops.not_(statuses[self.app_status])))
        notice, notice_epoch = ops.false, s["epoch"]
        if not ops.known_false(stopping):
            dying = dict(statuses)
            dying[self.app_status] = ops.false
            d0 = self.decide(dying, s["role"], s["regime"], s["on"], s["cycles"], s["prio"], self.env(s, dying))
            delegate = ops.and_(ops.ne(d0["level"], self.lvl(NONE)),
                                ops.eq(d0["role_resp"], self.rresp("send_switch")), ops.eq(s["role"], active))
            notice = ops.and_(stopping, delegate)
            s = dict(s)
            if self.epochs:
                s["epoch"] = ops.ite(notice, ops.add(s["epoch"], ops.int(1)), s["epoch"])
            notice_epoch = s["epoch"]
            ops.note(stopping, lambda: f"app stopping: shutdown notice (delegate={notice}, epoch={notice_epoch})")
            s = self.merge(stopping, self.stop(s), s)

        # 2. bus: the autonomous bus event, then a ground bus command
        if not ops.known_false(ops.ne(inp["bus_event"], ops.enum(self.d.bus_events, NONE))):
            s = self._bus(s, lambda trig: ops.eq(inp["bus_event"], ops.enum(self.d.bus_events, trig))
                          if trig in self.d.bus_events else ops.false)
        if not ops.known_false(ops.ne(inp["ground"], ops.enum(self.d.ground, NONE))):
            s = self._bus(s, lambda trig: ops.eq(inp["ground"], ops.enum(self.d.ground, f"bus__{trig}"))
                          if f"bus__{trig}" in self.d.ground else ops.false)
        up = s["app"]

        # 3. ground command
        s = self._ground(s, inp, up, statuses)

        # 4. received role messages, in slot order: handovers, and (2022) role-switch flags.
        # With more than two members they may come from several senders in one cycle, in an
        # order no member controls: the member takes the freshest handover (highest epoch), so
        # the outcome does not depend on the arrival order (and the formation is symmetric).
        inbox = inp["inbox"]
        if self.many and len(inbox) > 1:
            inbox = [self._freshest(inbox)]
        for valid, epoch, is_flag in inbox:
            if ops.known_false(ops.and_(up, valid)):
                continue
            fresh = ops.gt(epoch, s["epoch"]) if self.epochs else ops.true
            allowed = self.guard(self.spec.role_switch.accept_when, self.env(s, statuses))
            acc = ops.and_(up, valid, ops.not_(is_flag), fresh, allowed)
            ops.note(ops.and_(up, valid, ops.not_(is_flag), ops.not_(acc)),
                     lambda epoch=epoch, fresh=fresh: f"role switch (epoch {epoch}) refused: "
                     + ("stale epoch" if not fresh else "accept_when is false"))
            ops.note(acc, lambda epoch=epoch, role=s["role"]:
                     f"role switch accepted (epoch {epoch}): {role} -> {self.active}")
            s = dict(s)
            s["role"] = ops.ite(acc, active, s["role"])
            if self.epochs:
                s["epoch"] = ops.ite(acc, epoch, s["epoch"])
            s = self.regime_fire(s, FAULT_RESPONSE_TRIGGER, acc)
            flag = ops.and_(up, valid, is_flag, fresh, self.autonomous(s))
            ops.note(ops.and_(flag, ops.eq(s["role"], active)),
                     lambda epoch=epoch: f"role switch flag (epoch {epoch}): demoted")
            s = dict(s)
            s["role"] = ops.ite(flag, self.role_c(self.passive), s["role"])
            if self.epochs:
                s["epoch"] = ops.ite(flag, epoch, s["epoch"])

        # 5. fault response (after the holding period, when the spec has one)
        run = ops.and_(up, inp["changed"])
        if self.fr.holding is not None:
            hold_end = ops.and_(up, s["holding"], ops.eq(inp["event"], ops.enum(self.d.events, self.fr.holding.event)))
            start = ops.and_(run, ops.not_(s["holding"]), ops.not_(hold_end))
            if not ops.known_false(start):
                d_new = self.decide(statuses, s["role"], s["regime"], s["on"], s["cycles"], s["prio"],
                                    self.env(s, statuses))
                start = ops.and_(start, ops.ne(d_new["level"], self.lvl(NONE)))
            ops.note(start, lambda: "holding period starts")
            ops.note(hold_end, lambda: "holding period over: answering the current diagnosis")
            s = dict(s)
            s["holding"] = ops.ite(hold_end, ops.false, ops.ite(start, ops.true, s["holding"]))
            run = hold_end
        fr_regime = s["regime"]
        fr_args: dict | None = None
        mode_before_fr = s["mode"]
        if ops.known_false(run):
            d = self._none_decision()
            d["gated"] = ops.false
            exe, sent, sent_epoch = ops.false, ops.false, s["epoch"]
        else:
            d = self.decide(statuses, s["role"], fr_regime, s["on"], s["cycles"], s["prio"], self.env(s, statuses))
            if not ops.symbolic:  # what the FR call was asked (the runtime reports it)
                fr_args = {"statuses": statuses, "role": s["role"], "regime": fr_regime,
                           "subsystem_on": tuple(s["on"]), "power_cycles": tuple(s["cycles"]),
                           "episode_priority": s["prio"]}
            exe = ops.and_(run, ops.ne(d["level"], self.lvl(NONE)))
            s, sent, sent_epoch = self._execute(s, d, exe, statuses)
        mode_after_fr = s["mode"]

        # 5b. (2022) chief auto-switch after its buffer
        flag_sent, flag_epoch = ops.false, s["epoch"]
        if self.fr.auto_switch is not None:
            s, flag_sent, flag_epoch = self._auto_switch(s, inp, up, statuses)

        # 6. GNC event
        for ev in self.d.events[1:]:
            cond = ops.and_(up, ops.eq(inp["event"], ops.enum(self.d.events, ev)))
            if ops.known_false(cond):
                continue
            before = s["mode"]
            s, _ = self.fire(s, ev, "autonomous", cond, statuses)
            s = self._count_escape(s, before)

        send_valid = ops.or_(notice, sent, flag_sent)
        send_epoch = ops.ite(notice, notice_epoch, ops.ite(sent, sent_epoch, flag_epoch))
        send_flag = ops.and_(flag_sent, ops.not_(notice), ops.not_(sent))
        return s, {"send": (send_valid, send_epoch, send_flag), "decision": d, "fr_ran": run,
                   "executed": exe, "stopping": stopping, "fr_regime": fr_regime,
                   "notice": (stopping, notice, notice_epoch), "sent": (sent, sent_epoch), "fr_args": fr_args,
                   "mode_before_fr": mode_before_fr, "mode_after_fr": mode_after_fr}

    def _freshest(self, inbox):
        """The delivered handover with the highest epoch, as one inbox slot (more than two
        members: there are no role-switch flags then, ``check`` refuses the auto-switch). Of
        handovers with equal epochs any is the same: the first accepted makes the rest stale."""
        ops = self.ops
        best_valid, best_epoch = ops.false, ops.int(0)
        for valid, epoch, is_flag in inbox:
            v = ops.and_(valid, ops.not_(is_flag))
            if ops.known_false(v):
                continue
            take = ops.and_(v, ops.or_(ops.not_(best_valid), ops.gt(epoch, best_epoch)))
            best_epoch = ops.ite(take, epoch, best_epoch)
            best_valid = ops.or_(best_valid, v)
        return (best_valid, best_epoch, ops.false)

    def _count_escape(self, s: State, before) -> State:
        """Ghost counter of autonomous CAMs: every entry into Escape that no ground command
        made (ground commands are applied in phase 3; this is called after later phases)."""
        if self.escape_mode is None:
            return s
        ops = self.ops
        escape = self.mode_c(self.escape_mode)
        entered = ops.and_(ops.ne(before, escape), ops.eq(s["mode"], escape))
        s = dict(s)
        s["cams"] = ops.ite(entered, ops.add(s["cams"], ops.int(1)), s["cams"])
        return s

    def _auto_switch(self, s: State, inp, up, statuses):
        ops = self.ops
        a = self.fr.auto_switch
        assert a is not None  # called only for a spec with an auto-switch
        eligible = ops.and_(up, ops.eq(s["role"], self.role_c(a.role)),
                            self.is_one_of(s["regime"], self.fr_regimes, self.regime_c))
        cond = ops.and_(eligible, self.guard(a.when, self.env(s, statuses)))
        buffer = ops.eq(inp["event"], ops.enum(self.d.events, a.buffer_event))
        go = ops.and_(s["pending"], cond, buffer)
        pending_before = s["pending"]
        ops.note(ops.and_(ops.not_(go), ops.ne(cond, pending_before)),
                 lambda: "auto-switch buffer " + ("starts" if cond else "cancelled"))
        s = dict(s)
        s["pending"] = ops.ite(go, ops.false, cond)
        s["role"] = ops.ite(go, self.role_c(self.active), s["role"])
        if self.epochs:
            s["epoch"] = ops.ite(go, ops.add(s["epoch"], ops.int(1)), s["epoch"])
        epoch = s["epoch"]
        ops.note(go, lambda: f"auto-switch: promoted to {self.active} (epoch {epoch}), flag sent")
        before = s["mode"]
        # [CONOPS] the chief waits out its buffer in Safe (Runtime._auto_switch).
        start = ops.and_(cond, ops.not_(go), ops.not_(pending_before))
        s, _ = self.fire(s, self.trigger_of["switch_to_safe"], "autonomous", start, statuses)
        s = self._escape(s, go, statuses)
        s = self._count_escape(s, before)
        s = self.regime_fire(s, FAULT_RESPONSE_TRIGGER, ops.or_(go, start))
        return s, go, epoch

    def _escape(self, s: State, cond, statuses) -> State:
        """Runtime._escape: the Escape response goes through Safe in the same step."""
        s, _ = self.fire(s, self.trigger_of["switch_to_safe"], "autonomous", cond, statuses)
        s, _ = self.fire(s, self.trigger_of["escape"], "autonomous", cond, statuses)
        return s

    def _bus(self, s: State, cond_of: Callable[[str], Any]) -> State:
        ops = self.ops
        bus = s["bus"]
        was_up = ops.eq(bus, self.bus_c(self.hosts))
        new_bus, leaving, entering = bus, ops.false, ops.false
        for t in self.spec.bus.transitions:
            en = ops.and_(cond_of(t.trigger), ops.eq(bus, self.bus_c(t.source)))
            if ops.known_false(en):
                continue
            ops.note(en, lambda t=t: f"bus: {t.source} -> {t.target} ({t.trigger})")
            new_bus = ops.ite(en, self.bus_c(t.target), new_bus)
            if t.target != self.hosts:
                leaving = ops.or_(leaving, en)
            else:
                entering = ops.or_(entering, en)
        if ops.known_false(ops.or_(leaving, entering)):
            return s
        s = dict(s)
        s["bus"] = new_bus
        stop_c = ops.and_(was_up, leaving, s["app"])
        boot_c = ops.and_(ops.not_(was_up), entering)
        ops.note(stop_c, lambda: "app stopped with the bus leaving the software-hosting state")
        ops.note(boot_c, lambda: "app booted")
        s = self.merge(stop_c, self.stop(s), s)
        return self.merge(boot_c, self.boot(s), s)

    def _ground(self, s: State, inp, up, statuses) -> State:
        ops = self.ops
        g = inp["ground"]

        def is_cmd(name):
            return ops.and_(up, ops.eq(g, ops.enum(self.d.ground, name)))

        if ops.known_false(ops.and_(up, ops.ne(g, ops.enum(self.d.ground, NONE)))):
            return s
        for name in self.d.ground[1:]:
            if ops.known_false(is_cmd(name)):
                continue
            if name.startswith("mode__"):
                s, _ = self.fire(s, name[6:], "ground", is_cmd(name), statuses)
            elif name.startswith("regime__"):
                s = self.regime_fire(s, name[8:], is_cmd(name))
            elif name.startswith("role__"):
                c = is_cmd(name)
                s = dict(s)
                s["role"] = ops.ite(c, self.role_c(name[6:]), s["role"])
                if self.epochs:
                    s["epoch"] = ops.ite(c, ops.max_(s["epoch"], inp["ground_epoch"]), s["epoch"])
                ops.note(c, lambda name=name, s=s: f"ground: role {name[6:]} (epoch {s['epoch']})")
            elif name.startswith("power_on__"):
                i = self.d.subsystems.index(name[10:])
                s = dict(s)
                s["on"] = list(s["on"])
                s["on"][i] = ops.or_(s["on"][i], is_cmd(name))
            elif name == "commissioned":
                s = dict(s)
                s["commissioned"] = ops.or_(s["commissioned"], is_cmd(name))
        return s

    def _execute(self, s: State, d: dict, exe, statuses):
        ops = self.ops
        if ops.known_false(exe):
            return s, ops.false, s["epoch"]
        s = dict(s)
        s["on"], s["cycles"] = list(s["on"]), list(s["cycles"])
        for i, sub in enumerate(self.d.subsystems):
            this = ops.and_(exe, ops.eq(d["sub"], self.sub_c(sub)))
            s["on"][i] = ops.ite(ops.and_(this, ops.eq(d["act"], self.act("turn_off"))), ops.false, s["on"][i])
            s["cycles"][i] = ops.ite(ops.and_(this, ops.eq(d["act"], self.act("power_cycle"))),
                                     ops.add(s["cycles"][i], ops.int(1)), s["cycles"][i])
        send = ops.and_(exe, ops.eq(d["role_resp"], self.rresp("send_switch")),
                        ops.eq(s["role"], self.role_c(self.active)))
        if self.epochs:
            s["epoch"] = ops.ite(send, ops.add(s["epoch"], ops.int(1)), s["epoch"])
        if self.demote_first:
            s["role"] = ops.ite(send, self.role_c(self.passive), s["role"])
        else:  # the demotion waits for the start of the next step (phase 0)
            s["demote"] = ops.ite(send, ops.true, s["demote"])
        sent_epoch = s["epoch"]
        ops.note(send, lambda: f"role: demoted to {self.passive}, switch command sent (epoch {sent_epoch})"
                 if self.demote_first else f"role: switch command sent (epoch {sent_epoch}), demotion next step")
        if self.self_promote:
            promote = ops.and_(exe, ops.not_(send), ops.eq(d["role_resp"], self.rresp("recv_switch")),
                               ops.eq(s["role"], self.role_c(self.passive)),
                               self.guard(self.spec.role_switch.accept_when, self.env(s, statuses)))
            s["role"] = ops.ite(promote, self.role_c(self.active), s["role"])
            if self.epochs:
                s["epoch"] = ops.ite(promote, ops.add(s["epoch"], ops.int(1)), s["epoch"])
            ops.note(promote, lambda: f"role: promoted to {self.active} on its own row (epoch {s['epoch']})")
        before = s["mode"]
        escape = ops.and_(exe, ops.eq(d["mode_resp"], self.mresp("escape")))
        for response, trigger in self.trigger_of.items():
            if response != "escape":
                s, _ = self.fire(s, trigger, "autonomous",
                                 ops.and_(exe, ops.eq(d["mode_resp"], self.mresp(response))), statuses)
        s = self._escape(s, escape, statuses)
        s = self._count_escape(s, before)
        s = self.regime_fire(s, FAULT_RESPONSE_TRIGGER, exe)
        s["prio"] = ops.ite(exe, ops.max_(s["prio"], d["prio"]), s["prio"])
        return s, send, sent_epoch

    # ---------------------------------------------------------------- predicates
    def maneuvering(self, s: State):
        ops = self.ops
        return ops.and_(s["app"], ops.eq(s["role"], self.role_c(self.active)),
                        self.is_one_of(s["mode"], self.maneuvering_modes, self.mode_c))

    def autonomous(self, s: State):
        return self.is_one_of(s["regime"], self.autonomous_regimes, self.regime_c)
