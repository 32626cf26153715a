"""Backend: a standalone Python module with the compiled decision logic of one spec.

The module (``python/<spec>_logic_tables.py``) imports nothing but the standard library, so a
flight simulation can vendor the single file. It holds

* the fault response as data - the L1 rules and the L2 table as parallel arrays, the L2 table
  also expanded to a lookup over every input combination - and ``decide()``, with the semantics
  of :meth:`visors_logic.runtime.response.FaultResponder.decide` (levels in the spec's order,
  off-nominal priority gating, the same :class:`Decision` fields and reasons);
* the mode machine: ``fire()`` with the semantics of :meth:`ModeTable.fire`, guards compiled
  from the expression AST to Python source through the :class:`~visors_logic.spec.expr.Backend`
  interface (no ``eval``); ``regime_fire()``, ``bus_fire()`` and ``role_switch_accepted()``;
* the FD monitor table and a ``FaultDetector`` with the persistence semantics of
  :class:`visors_logic.runtime.detection.FaultDetector`.
"""
from __future__ import annotations

from collections.abc import Callable

from ..spec import expr as E
from ..spec import ir
from .model import CodegenError, Model, float_text, one_line, py_literal


def module_name(model: Model) -> str:
    return f"{model.name}_logic_tables"


def relpath(model: Model) -> str:
    return f"python/{module_name(model)}.py"


# ---------------------------------------------------------------- expressions -> Python source

class PythonSource:
    """An expression :class:`~visors_logic.spec.expr.Backend` that yields Python source text.

    ``resolve`` maps a name to the source that reads it. The text is fully parenthesised;
    ``and``/``or`` are wrapped in ``bool()`` so they yield booleans exactly like the runtime's
    ``all()``/``any()``; ``/`` is the total division of the runtime (``x / 0 == 0``).
    """

    def __init__(self, resolve: Callable[[str], str]):
        self.resolve = resolve

    def const(self, value, context):
        if isinstance(value, float):
            return float_text(value)
        return repr(value)

    def var(self, name):
        return self.resolve(name)

    def not_(self, operand):
        return f"(not {operand})"

    def and_(self, operands):
        return "bool(" + " and ".join(operands) + ")"

    def or_(self, operands):
        return "bool(" + " or ".join(operands) + ")"

    def compare(self, op, left, right):
        return f"({left} {op} {right})"

    def arith(self, op, left, right):
        if op == "/":
            return f"_div({left}, {right})"
        return f"({left} {op} {right})"

    def neg(self, operand):
        return f"(-{operand})"


def guard_source(model: Model, expr: E.Expr) -> str:
    """Source of a guard over (mode, role, regime, variables, statuses), like ModeTable.env:
    mode/role/regime shadow variables, which shadow statuses."""
    index = {v: i for i, v in enumerate(model.variables)}

    def resolve(name: str) -> str:
        if name in ("mode", "role", "regime"):
            return name
        if name in index:
            return f"variables[{index[name]}]"
        return f"statuses[{name!r}]"

    return E.fold(expr, PythonSource(resolve), model.guard_symbols())


def condition_source(model: Model, expr: E.Expr, guard: bool = False) -> str:
    """Source of an expression reading a mapping ``env`` by name (FD conditions; with
    ``guard``, an expression over the guard names such as the L3 override)."""
    symbols = model.guard_symbols() if guard else model.fd_symbols()
    return E.fold(expr, PythonSource(lambda name: f"env[{name!r}]"), symbols)


# ---------------------------------------------------------------- the module

def generate(model: Model) -> dict[str, str]:
    problems = model.unknown_features()
    if problems:
        raise CodegenError("python", problems)
    return {relpath(model): _Writer(model).text()}


class _Writer:
    def __init__(self, model: Model):
        self.m = model
        self.lines: list[str] = []

    def w(self, *lines: str) -> None:
        self.lines.extend(lines)

    def text(self) -> str:
        m = self.m
        spec = m.spec
        title = one_line(spec.title).replace("\\", "/").replace('"', "'")
        self.w('"""' + f"{title}: compiled fault-management logic of spec {m.name!r}.", "")
        self.w(*m.header_lines(), "")
        self.w("Standalone: imports only the Python standard library, so a flight simulation can",
               "vendor this one file. The semantics are those of visors_logic's runtime, and the",
               "visors-logic test suite checks the two agree on every input:", "",
               "* decide(...)                 FaultResponder.decide (FR levels, L2 table, gating)",
               "* fire(...)                   ModeTable.fire (mission-mode transition function)",
               "* regime_fire(...), bus_fire(...), role_switch_accepted(...)  Runtime's regime,",
               "                              bus and role-switch rules",
               "* FaultDetector               FaultDetector (persistence, OR/AND, report on change)",
               '"""')
        self.w("from __future__ import annotations", "",
               "from typing import Any, Mapping, NamedTuple, Optional, Sequence", "")
        self.identity()
        self.decision_class()
        self.fr_tables()
        self.decide()
        self.mode_machine()
        self.regimes_bus_roles()
        self.fd()
        return "\n".join(self.lines).rstrip("\n") + "\n"

    # -- identity and vocabularies
    def identity(self) -> None:
        m, spec = self.m, self.m.spec
        self.w(f"SPEC_NAME = {m.name!r}",
               f"SPEC_FINGERPRINT = {m.fingerprint!r}",
               "",
               "# ---------------------------------------------------------------- vocabularies",
               "",
               f"MODES = {py_literal(m.modes)}",
               f"MODE_INITIAL = {spec.mode_initial!r}",
               f"BOOT_DEFAULT_MODE = {spec.boot_default_mode!r}  # after commissioning",
               f"MANEUVERING_MODES = {py_literal(tuple(x.id for x in spec.modes if x.maneuvers))}",
               f"ROLES = {py_literal(m.roles)}",
               f"ACTIVE_ROLE = {m.active_role!r}  # the role that maneuvers",
               f"PASSIVE_ROLE = {m.passive_role!r}",
               "# The role-switch protocol (roles.yaml role_switch): whether role messages carry and check",
               "# an epoch; what RecvSwitch means (on_command | self_promote); whether a delegating member",
               "# demotes itself before promoting the remote (else one step after).",
               f"ROLE_SWITCH_EPOCHS = {spec.role_switch.epochs!r}",
               f"RECV_SWITCH = {spec.role_switch.recv_switch!r}",
               f"DEMOTE_BEFORE_PROMOTE = {spec.role_switch.demote_before_promote!r}",
               f"REGIMES = {py_literal(m.regimes)}",
               f"REGIME_INITIAL = {spec.regime_initial!r}",
               f"BUS_STATES = {py_literal(m.bus_states)}",
               f"BUS_INITIAL = {spec.bus.initial!r}",
               f"BUS_HOSTS_SOFTWARE = {spec.bus.hosts_software!r}",
               f"TRIGGERS = {py_literal(m.triggers)}",
               f"GROUND_TRIGGERS = {py_literal(tuple(t.id for t in spec.triggers if t.source == 'ground'))}",
               "# Mode variables, in the order of the `variables` tuple fire() takes and returns.",
               f"VARIABLES = {py_literal(m.variables)}",
               f"VARIABLE_INITIAL = {py_literal(tuple(v.initial for v in spec.variables))}",
               f"STATUSES = {py_literal(m.statuses)}",
               "# Healthy value of every status: True for 'working' statuses, False for faults.",
               "STATUS_HEALTHY = {")
        for s in spec.statuses:
            self.w(f"    {s.id!r}: {s.polarity == 'working'!r},")
        self.w("}",
               f"CHANNELS = {py_literal(m.channels)}",
               "CHANNEL_NOMINAL = {")
        for c in spec.channels:
            self.w(f"    {c.id!r}: {py_literal(c.nominal)},")
        self.w("}", f"SUBSYSTEMS = {py_literal(m.subsystems)}  # order of subsystem_on / power_cycles", "")

    def decision_class(self) -> None:
        self.w("", "class Decision(NamedTuple):",
               '    """One FR call\'s result (fields as visors_logic.Decision)."""', "",
               "    level: Optional[str]",
               "    role_response: str = 'no_switch'",
               "    mode_response: str = 'no_mode_switch'",
               "    subsystem_action: Optional[tuple] = None  # (subsystem, 'turn_off'|'power_cycle')",
               "    priority: int = -1",
               "    rule: str = ''",
               "    gated: bool = False",
               "    reason: str = ''", "",
               "    def as_dict(self) -> dict:",
               "        action = None",
               "        if self.subsystem_action:",
               "            action = {'subsystem': self.subsystem_action[0], 'action': self.subsystem_action[1]}",
               "        return {'level': self.level, 'role_response': self.role_response,",
               "                'mode_response': self.mode_response, 'subsystem_action': action,",
               "                'priority': self.priority, 'rule': self.rule, 'gated': self.gated,",
               "                'reason': self.reason}", "", "",
               "NO_DECISION = Decision(None, reason='no fault diagnosed')", "")

    # -- fault response data
    def fr_tables(self) -> None:
        m, fr = self.m, self.m.fr
        l2 = fr.l2
        self.w("# ---------------------------------------------------------------- fault response tables",
               "",
               "# Deconfliction order, highest first ([FM] Figure 12); one level per call.",
               f"FR_ORDER = {py_literal(fr.order)}",
               f"OFFNOMINAL_GATE = {fr.offnominal_gate!r}  # 'at_least': priority >= episode's; 'higher': >",
               f"FAULT_RESPONSE_REGIMES = frozenset({py_literal(m.fr_regimes)})",
               "# Regimes where a response must pass the episode's priority (the off-nominal ones).",
               f"GATED_REGIMES = frozenset({py_literal(m.gated_regimes)})",
               "",
               "# L3: imminent collision / passive safety violation.",
               f"L3_STATUS = {fr.l3.status!r}",
               f"L3_IF_ACTIVE = {fr.l3.if_active!r}",
               f"L3_IF_PASSIVE = {fr.l3.if_passive!r}",
               f"L3_PRIORITY = {fr.l3.priority!r}",
               "# An active member for which L3_ACTIVE_OVERRIDE holds gets L3_OVERRIDE_RESPONSE instead.",
               f"L3_ACTIVE_OVERRIDE = {fr.l3.active_override_text if fr.l3.active_override is not None else None!r}",
               f"L3_OVERRIDE_RESPONSE = {fr.l3.override_response!r}",
               "",
               "# L1: subsystem rules as parallel arrays, first applicable rule wins.",
               f"L1_POWER_CYCLE_LIMIT = {fr.l1.power_cycle_limit!r}",
               f"L1_PRIORITY = {fr.l1.priority!r}",
               f"L1_STATUS = {py_literal(tuple(r.status for r in fr.l1.rules))}",
               f"L1_SUBSYSTEM = {py_literal(tuple(r.subsystem for r in fr.l1.rules))}",
               f"L1_ACTION = {py_literal(tuple(r.action for r in fr.l1.rules))}",
               "",
               "# L2 ([FM] Figure 13) as parallel arrays, one per column; cells '1' working, '0' not,",
               "# '-' irrelevant. L2_ROW is the row number as printed.",
               f"L2_INPUTS = {py_literal(l2.inputs)}",
               f"L2_ROW = {py_literal(tuple(r.index for r in l2.rows))}",
               "L2_INPUT_COLUMNS = {")
        for i, name in enumerate(l2.inputs):
            cells = "".join(r.pattern[i] for r in l2.rows)
            self.w(f"    {name!r}: {cells!r},")
        self.w("}",
               f"L2_IF_ACTIVE = {py_literal(tuple(r.if_active for r in l2.rows))}",
               f"L2_IF_PASSIVE = {py_literal(tuple(r.if_passive for r in l2.rows))}",
               f"L2_MODE = {py_literal(tuple(r.mode for r in l2.rows))}",
               f"L2_PRIORITY = {py_literal(tuple(r.priority for r in l2.rows))}",
               "",
               "# The table expanded: the row number chosen (first match) for every one of the",
               f"# {len(m.l2_lookup)} input combinations, 0 if no row matches. Index bit i (most",
               "# significant first) is L2_INPUTS[i] working.",
               "L2_LOOKUP = (")
        lookup = m.l2_lookup
        for start in range(0, len(lookup), 16):
            self.w("    " + " ".join(f"{v},".rjust(3) for v in lookup[start:start + 16]).rstrip())
        self.w(")", "")
        # Precomputed decisions, built at import from the data above.
        self.w("",
               "def _l2_decisions(role: str) -> tuple:",
               '    """The decision for every input index. With every input working there is no formation',
               '    fault: nothing to respond to, whichever row matches."""',
               "    active = role == ACTIVE_ROLE",
               "    rows = {}",
               "    for k, number in enumerate(L2_ROW):",
               "        pattern = ''.join(L2_INPUT_COLUMNS[name][k] for name in L2_INPUTS)",
               "        rows[number] = Decision(",
               "            'L2', L2_IF_ACTIVE[k] if active else L2_IF_PASSIVE[k], L2_MODE[k], None,",
               "            L2_PRIORITY[k], f'l2.row{number}', False, f'L2 row {number} ({pattern})')",
               "    all_working = len(L2_LOOKUP) - 1",
               "    return tuple(rows[n] if n and index != all_working else None for index, n in enumerate(L2_LOOKUP))",
               "",
               "",
               "_L2 = {role: _l2_decisions(role) for role in ROLES}",
               "_L3 = {role: Decision('L3', 'no_switch', L3_IF_ACTIVE if role == ACTIVE_ROLE else L3_IF_PASSIVE,",
               "                      None, L3_PRIORITY, 'l3',",
               "                      reason=f'{L3_STATUS}: "
               "{L3_IF_ACTIVE if role == ACTIVE_ROLE else L3_IF_PASSIVE} ({role})')",
               "       for role in ROLES}",
               "_L1 = tuple(Decision('L1', 'no_switch', 'no_mode_switch', (sub, action), L1_PRIORITY,",
               "                     f'l1.{status}', False, f'{status}: {action} {sub}')",
               "            for status, sub, action in zip(L1_STATUS, L1_SUBSYSTEM, L1_ACTION))",
               "")
        if fr.l3.active_override is not None:
            self.w("_L3_OVERRIDE = Decision('L3', 'no_switch', L3_OVERRIDE_RESPONSE, None, L3_PRIORITY, "
                   "'l3.active_override',",
                   "                        reason=f'{L3_STATUS}: {L3_OVERRIDE_RESPONSE} "
                   "(active, {L3_ACTIVE_OVERRIDE})')",
                   "", "",
                   "def _l3_override(env):",
                   f"    # {one_line(fr.l3.active_override_text)}",
                   f"    return {condition_source(m, fr.l3.active_override, guard=True)}", "")

    def decide(self) -> None:
        m, fr = self.m, self.m.fr
        sub_index = {s: i for i, s in enumerate(m.subsystems)}
        n = len(fr.l2.inputs)
        self.w("",
               "def decide(statuses: Mapping[str, bool], role: str, regime: str, subsystem_on: Sequence[bool],",
               "           power_cycles: Sequence[int], episode_priority: int,",
               "           env: Optional[Mapping[str, Any]] = None) -> Decision:",
               '    """One FR call: at most one level, in FR_ORDER; gated in GATED_REGIMES.',
               "",
               "    ``env`` (the statuses plus mode, role, regime and the mode variables by name) is read",
               '    only by an L3 active override; without it the override reads ``statuses``."""',
               "    if regime not in FAULT_RESPONSE_REGIMES:",
               "        return Decision(None, reason=f'no fault response in the {regime} regime')",
               "    d = None")
        for level in fr.order:
            self.w(f"    # -- {level}")
            indent = "        " if level != fr.order[0] else "    "
            if level != fr.order[0]:
                self.w("    if d is None:")
            if level == "L3":
                self.w(f"{indent}if statuses[{fr.l3.status!r}]:")
                if fr.l3.active_override is not None:
                    self.w(f"{indent}    if role == ACTIVE_ROLE"
                           " and _l3_override(env if env is not None else statuses):",
                           f"{indent}        d = _L3_OVERRIDE",
                           f"{indent}    else:",
                           f"{indent}        d = _L3[role]")
                else:
                    self.w(f"{indent}    d = _L3[role]")
            elif level == "L1":
                for k, rule in enumerate(fr.l1.rules):
                    i = sub_index[rule.subsystem]
                    cond = f"statuses[{rule.status!r}] and subsystem_on[{i}]"
                    if rule.action == "power_cycle":
                        cond += f" and power_cycles[{i}] < {fr.l1.power_cycle_limit}"
                    kw = "if" if k == 0 else "elif"
                    self.w(f"{indent}{kw} {cond}:", f"{indent}    d = _L1[{k}]")
                if not fr.l1.rules:
                    self.w(f"{indent}pass")
            else:
                terms = [f"({1 << (n - 1 - i)} if statuses[{name!r}] else 0)"
                         for i, name in enumerate(fr.l2.inputs)]
                self.w(f"{indent}d = _L2[role][")
                for i, term in enumerate(terms):
                    self.w(f"{indent}    {term}" + (" |" if i < len(terms) - 1 else ""))
                self.w(f"{indent}]")
        op = ">=" if fr.offnominal_gate == "at_least" else ">"
        self.w("    if d is None:",
               "        return NO_DECISION",
               f"    if regime in GATED_REGIMES and d.level != 'L3' and not d.priority {op} episode_priority:",
               "        key = (id(d), episode_priority)  # d is one of the module's constant decisions",
               "        held = _HELD.get(key)",
               "        if held is None:",
               "            if len(_HELD) > 4096:",
               "                _HELD.clear()",
               "            held = _HELD[key] = Decision(",
               "                None, d.role_response, d.mode_response, d.subsystem_action, d.priority, d.rule, True,",
               "                f\"{d.reason}: held back, priority {d.priority} below the episode's "
               "{episode_priority}\")",
               "        return held",
               "    return d", "", "",
               "_HELD: dict = {}  # gated decisions, built once per (decision, episode priority)", "")

    # -- mode machine
    def mode_machine(self) -> None:
        m, spec = self.m, self.m.spec
        self.w("", "# ---------------------------------------------------------------- mission modes", "",
               "# Every mode transition: id -> (source, target, trigger, kind, regimes, guard text, sets,",
               "# generated). 'generated' marks the ground any-to-any command edges.",
               "MODE_TRANSITIONS = {")
        for t in spec.mode_transitions:
            regimes = tuple(r for r in m.regimes if r in t.regimes)
            self.w(f"    {t.id!r}: ({t.source!r}, {t.target!r}, {t.trigger!r}, {t.kind!r}, "
                   f"{py_literal(regimes)}, {t.guard_text!r}, {py_literal(t.sets)}, {t.generated!r}),")
        self.w("}", "", "",
               "def _div(a, b):",
               "    return a / b if b != 0 else 0.0  # total division, as the runtime and the proofs", "")
        # One function per distinct guard (identical guards share it).
        guard_name: dict[str, str] = {}
        by_source: dict[str, str] = {}
        for t in m.guarded_transitions:
            assert t.guard is not None  # guarded_transitions have a guard
            source = guard_source(m, t.guard)
            if source not in by_source:
                by_source[source] = f"_guard_{len(by_source)}"
                users = [u.id for u in m.guarded_transitions
                         if u.guard is not None and guard_source(m, u.guard) == source]
                self.w("", f"def {by_source[source]}(mode, role, regime, variables, statuses):",
                       f"    # {one_line(t.guard_text)}  ({', '.join(users)})",
                       f"    return {source}", "")
            guard_name[t.id] = by_source[source]
        var_index = {v: i for i, v in enumerate(m.variables)}
        groups: dict[tuple[str, str], list[ir.ModeTransition]] = {}
        for t in spec.mode_transitions:
            groups.setdefault((t.source, t.trigger), []).append(t)
        self.w("", "# (mode, trigger) -> candidate edges in spec order:",
               "# (id, kind, regimes, guard, sets as (variable index, value), target)",
               "_EDGES = {")
        for (source, trigger), edges in groups.items():
            self.w(f"    ({source!r}, {trigger!r}): (")
            for t in edges:
                regimes = tuple(r for r in m.regimes if r in t.regimes)
                sets = tuple((var_index[k], v) for k, v in t.sets)
                self.w(f"        ({t.id!r}, {t.kind!r}, frozenset({py_literal(regimes)}), "
                       f"{guard_name.get(t.id, 'None')}, {py_literal(sets)}, {t.target!r}),")
            self.w("    ),")
        self.w("}",
               "_TRIGGER_SET = frozenset(TRIGGERS)", "", "",
               "def fire(mode: str, variables: tuple, trigger: str, origin: str, role: str, regime: str,",
               "         statuses: Mapping[str, bool]) -> tuple:",
               '    """Apply a trigger: returns (mode, variables, transition id or None).',
               "",
               "    origin 'ground' fires only command edges; any other origin only autonomous edges",
               "    whose regimes include ``regime``. Guards were proved exclusive at load, so at most one",
               '    edge is enabled. An unknown trigger raises KeyError."""',
               "    if trigger not in _TRIGGER_SET:",
               "        raise KeyError(f'unknown mode trigger {trigger!r}')",
               "    want = 'command' if origin == 'ground' else 'autonomous'",
               "    for tid, kind, regimes, guard, sets, target in _EDGES.get((mode, trigger), ()):",
               "        if kind != want or (want == 'autonomous' and regime not in regimes):",
               "            continue",
               "        if guard is None or guard(mode, role, regime, variables, statuses):",
               "            if sets:",
               "                values = list(variables)",
               "                for i, v in sets:",
               "                    values[i] = v",
               "                variables = tuple(values)",
               "            return target, variables, tid",
               "    return mode, variables, None", "")

    def regimes_bus_roles(self) -> None:
        m, spec = self.m, self.m.spec
        self.w("", "# ---------------------------------------------------------------- regimes, bus, roles", "",
               "# Allowed roles per regime, one per spacecraft in mission order (two: this member, the other).",
               "REGIME_ALLOWED_ROLES = {")
        for r in spec.regimes:
            self.w(f"    {r.id!r}: {py_literal(tuple(sorted(r.allowed_roles)))},")
        self.w("}", "REGIME_AUTONOMOUS_TRANSITIONS = {")
        for r in spec.regimes:
            self.w(f"    {r.id!r}: {r.autonomous_transitions!r},")
        self.w("}", "# What entering a regime resets (power_cycle_counters, episode_priority, a variable).",
               "REGIME_RESET_ON_ENTRY = {")
        for r in spec.regimes:
            self.w(f"    {r.id!r}: {py_literal(r.reset_on_entry)},")
        self.w("}", "# (regime, trigger) -> (transition id, target)", "_REGIME_EDGES = {")
        for t in spec.regime_transitions:
            if m.regime_edge(t.source, t.trigger) is t:
                self.w(f"    ({t.source!r}, {t.trigger!r}): ({t.id!r}, {t.target!r}),")
        self.w("}", "# (bus state, trigger) -> (transition id, target)", "_BUS_EDGES = {")
        for bt in spec.bus.transitions:
            if m.bus_edge(bt.source, bt.trigger) is bt:
                self.w(f"    ({bt.source!r}, {bt.trigger!r}): ({bt.id!r}, {bt.target!r}),")
        self.w("}", "BUS_TRANSITION_KIND = {")
        for bt in spec.bus.transitions:
            self.w(f"    {bt.id!r}: {bt.kind!r},")
        self.w("}", "", "",
               "def regime_fire(regime: str, trigger: str) -> tuple:",
               '    """(regime, transition id or None); apply REGIME_RESET_ON_ENTRY[new] on a change."""',
               "    edge = _REGIME_EDGES.get((regime, trigger))",
               "    return (regime, None) if edge is None else (edge[1], edge[0])", "", "",
               "def bus_fire(bus: str, trigger: str) -> tuple:",
               '    """(bus state, transition id or None). The HSA runs only in BUS_HOSTS_SOFTWARE."""',
               "    edge = _BUS_EDGES.get((bus, trigger))",
               "    return (bus, None) if edge is None else (edge[1], edge[0])", "", "",
               "def _accept_when(mode, role, regime, variables, statuses):",
               f"    # {one_line(spec.role_switch.accept_when_text)}",
               f"    return {guard_source(m, spec.role_switch.accept_when)}", "", "",
               "def role_switch_accepted(message_epoch: int, epoch: int, mode: str, role: str, regime: str,",
               "                         variables: tuple, statuses: Mapping[str, bool]) -> bool:",
               '    """Whether a received role-switch command (or delegating notice) is accepted:',
               '    fresh (epoch strictly greater, when ROLE_SWITCH_EPOCHS) and the spec\'s accept_when holds."""',
               "    allowed = bool(_accept_when(mode, role, regime, variables, statuses))",
               ("    return message_epoch > epoch and allowed" if spec.role_switch.epochs else
                "    return allowed  # epochs: false: no freshness check"), "", "",
               "def recv_switch_promotes(role_response: str, mode: str, role: str, regime: str,",
               "                         variables: tuple, statuses: Mapping[str, bool]) -> bool:",
               '    """Whether an executed FR decision promotes this member by its own row (Runtime._execute):',
               '    only with RECV_SWITCH == \'self_promote\', for a passive member whose row says recv_switch',
               '    and whose accept_when holds; with \'on_command\' RecvSwitch only expects a handover."""',
               ("    return (role_response == 'recv_switch' and role == PASSIVE_ROLE"
                "\n            and bool(_accept_when(mode, role, regime, variables, statuses)))"
                if spec.role_switch.recv_switch == "self_promote" else "    return False"), "")
        fr = m.fr
        a, h = fr.auto_switch, fr.holding
        self.w("", "# Step-level rules of the spec (applied by the caller around decide(), as Runtime.step does).",
               "# AUTO_SWITCH: a member in `role` for which `when` holds starts a buffer; if it still holds at",
               "# `buffer_event` it promotes itself, takes the L3 escape and broadcasts a role-switch flag.",
               "AUTO_SWITCH = "
               f"{None if a is None else {'role': a.role, 'when': a.when_text, 'buffer_event': a.buffer_event}!r}",
               "# HOLDING_EVENT: a new diagnosis is answered only at this event (end of the holding period).",
               f"HOLDING_EVENT = {None if h is None else h.event!r}")
        if a is not None:
            self.w("", "",
                   "def auto_switch_condition(mode, role, regime, variables, statuses):",
                   f"    # {one_line(a.when_text)}",
                   f"    return bool({guard_source(m, a.when).removeprefix('bool(').removesuffix(')')})"
                   if guard_source(m, a.when).startswith("bool(") else f"    return bool({guard_source(m, a.when)})")
        self.w("")

    # -- fault detection
    def fd(self) -> None:
        m, spec = self.m, self.m.spec
        self.w("", "# ---------------------------------------------------------------- fault detection", "",
               f"FD_PERIOD_S = {float_text(spec.fd_period_s)}",
               "# The monitor table ([FM] Table 3), one row per condition, as parallel arrays. FD_CHANNEL is",
               "# the telemetry channel (or an earlier-diagnosed status) compared; None for a general",
               "# 'when' expression (FD_TEXT). FD_STATUS names the status whose FAULT the row diagnoses.",
               f"FD_STATUS = {py_literal(tuple(r.status for r in m.fd_rows))}",
               f"FD_COMBINE = {py_literal(tuple(r.combine for r in m.fd_rows))}",
               f"FD_CHANNEL = {py_literal(tuple(r.condition.channel or None for r in m.fd_rows))}",
               f"FD_COMPARE = {py_literal(tuple(r.condition.compare or None for r in m.fd_rows))}",
               f"FD_THRESHOLD = {py_literal(tuple(r.condition.value if r.tabular else None for r in m.fd_rows))}",
               f"FD_PERSISTENCE_S = {py_literal(tuple(float(r.condition.persistence_s) for r in m.fd_rows))}",
               f"FD_TEXT = {py_literal(tuple(r.condition.text for r in m.fd_rows))}", "")
        for k, row in enumerate(m.fd_rows):
            self.w("", f"def _cond_{k}(env):", f"    # {row.status}: {one_line(row.condition.text)}",
                   f"    return {condition_source(m, row.condition.expr)}", "")
        self.w("", "# Monitors in diagnosis order: (status, polarity is 'working', combine is 'and',",
               "# ((condition, persistence_s), ...))",
               "MONITORS = (")
        k = 0
        for mon in spec.monitors:
            working = spec.status[mon.status].polarity == "working"
            conds = []
            for c in mon.conditions:
                conds.append(f"(_cond_{k}, {float_text(c.persistence_s)})")
                k += 1
            inner = ", ".join(conds) + ("," if len(conds) == 1 else "")
            self.w(f"    ({mon.status!r}, {working!r}, {mon.combine == 'and'!r}, ({inner})),")
        self.w(")",
               "_EPS = 1e-9", "", "",
               "class FaultDetector:",
               '    """FD of one member: a condition counts once it has held on every sample for at',
               "    least its persistence; a status read by a later monitor is diagnosed first, in the",
               '    same cycle; step() reports a diagnosis only when it differs from the last one."""', "",
               "    def __init__(self, period_s: float = FD_PERIOD_S):",
               "        self.period = period_s",
               "        self.healthy = dict(STATUS_HEALTHY)",
               "        self.reset()", "",
               "    def reset(self) -> None:",
               '        """Forget persistence history (app restart)."""',
               "        self._runs = [[0] * len(conds) for (_, _, _, conds) in MONITORS]",
               "        self.last_reported = dict(self.healthy)", "",
               "    def evaluate(self, telemetry: Mapping[str, Any]) -> dict:",
               '        """One FD cycle: the full diagnosis (status -> value by its polarity)."""',
               "        env = dict(telemetry)",
               "        statuses = {}",
               "        period = self.period",
               "        for (status, working, all_of, conds), runs in zip(MONITORS, self._runs):",
               "            fired = []",
               "            for i, (fn, persistence) in enumerate(conds):",
               "                if fn(env):",
               "                    runs[i] += 1",
               "                    fired.append((runs[i] - 1) * period + _EPS >= persistence)",
               "                else:",
               "                    runs[i] = 0",
               "                    fired.append(False)",
               "            fault = all(fired) if all_of else any(fired)",
               "            value = (not fault) if working else fault",
               "            statuses[status] = value",
               "            env[status] = value",
               "        return statuses", "",
               "    def step(self, telemetry: Mapping[str, Any]) -> tuple:",
               '        """Run one cycle; returns (diagnosis, whether it is passed to FR)."""',
               "        statuses = self.evaluate(telemetry)",
               "        changed = statuses != self.last_reported",
               "        if changed:",
               "            self.last_reported = statuses",
               "        return statuses, changed")
