"""Promela backend: the formation model of :mod:`visors_logic.verify.formation` for SPIN.

The model is not written by hand: it is the very transition relation Z3 proves, translated.
:class:`~visors_logic.semantics.member.MemberEncoding` builds each member's next state as a DAG of
terms; the formation adds the two channels, the link's constraints (``link`` in
assumptions.yaml) and the environment assumptions; the cross-check's input abstraction
(:mod:`visors_logic.verify.abstraction`) restricts the inputs. :class:`Translator` turns those
terms into straight-line Promela: every inner node of the DAG becomes one assignment to a
hidden temporary (``vl_t[i] = ...``), so the text is linear in the DAG's size; enumerations are
small integers (their values are listed in the header), ``ite`` is ``(c -> a : b)``.

One step of the formation is one ``atomic`` block: the environment chooses each member's input
(one of the abstraction's choices) and, for each message in flight, whether it is delivered and
whether it stays, and the slot a new message goes to; then one ``d_step`` computes both
members' next states, the channels, the link constraints, the assumptions and the bounds
(``vl_ok``), checks the properties and, when ``vl_ok``, commits the next state. Choice variables
are reset at the end of the step, so only states between steps are stored.

Properties are the same definitions as in ``prove``: a ``properties.yaml`` entry goes through
:class:`~visors_logic.verify.observe.Observer`, a built-in one is its Z3 function; each is
translated and asserted (invariants on the initial state and on every state a step reaches,
step properties on every step). A term the translation cannot express (reals, division) makes
that property "not expressible"; the member step itself always is.
"""
from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import z3

from ..semantics.ops import _SORTS
from ..verify.abstraction import is_role_command
from ..verify.pdr import input_terms, state_terms  # one flattening of a frame for every engine

_PREFIX = "vl_"
# Z3 operators with a direct Promela spelling: n-ary (joined) and binary comparisons.
_NARY = {z3.Z3_OP_AND: " && ", z3.Z3_OP_OR: " || ", z3.Z3_OP_ADD: " + ", z3.Z3_OP_SUB: " - ",
         z3.Z3_OP_MUL: " * "}
_COMPARE = {z3.Z3_OP_LE: "<=", z3.Z3_OP_LT: "<", z3.Z3_OP_GE: ">=", z3.Z3_OP_GT: ">"}


class NotExpressible(Exception):
    """A term the Promela translation has no counterpart for."""


def ident(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def _enum_domain(sort: z3.SortRef) -> tuple[str, ...] | None:
    for (_ctx, domain), (s, _consts) in _SORTS.items():
        if s == sort:
            return domain
    return None


class Translator:
    """Z3 terms -> straight-line Promela over named variables (one temp per inner DAG node)."""

    def __init__(self, names: dict[str, str], array: str = f"{_PREFIX}t"):
        self.names = names        # Z3 constant name -> Promela expression
        self.array = array        # the hidden array the temporaries live in
        self.memo: dict[int, str] = {}   # Z3 AST id -> text
        self.alive: list = []              # keeps every memoised AST alive (ids are reused after GC)
        self.lines: list[str] = []
        self.temps = 0

    def _leaf(self, e: z3.ExprRef) -> str | None:
        if z3.is_true(e):
            return "1"
        if z3.is_false(e):
            return "0"
        if z3.is_int_value(e):
            v = e.as_long()
            return str(v) if v >= 0 else f"({v})"
        if z3.is_const(e):
            k = e.decl().kind()
            if k == z3.Z3_OP_UNINTERPRETED:
                name = e.decl().name()
                if name not in self.names:
                    raise NotExpressible(f"no Promela variable for {name}")
                return self.names[name]
            if k == z3.Z3_OP_DT_CONSTRUCTOR:
                domain = _enum_domain(e.sort())
                if domain is None:
                    raise NotExpressible(f"enum constant {e} of an unknown sort")
                return str(domain.index(e.decl().name()))
            raise NotExpressible(f"constant {e} ({e.sort()})")
        return None

    def _node(self, e: z3.ExprRef, args: list[str]) -> str:
        k = e.decl().kind()
        if k in _NARY:
            return "(" + _NARY[k].join(args) + ")"
        if k == z3.Z3_OP_NOT:
            return f"(!{args[0]})"
        if k == z3.Z3_OP_IMPLIES:
            return f"((!{args[0]}) || {args[1]})"
        if k == z3.Z3_OP_ITE:
            return f"({args[0]} -> {args[1]} : {args[2]})"
        if k == z3.Z3_OP_EQ:
            return f"({args[0]} == {args[1]})"
        if k == z3.Z3_OP_DISTINCT:
            pairs = [f"({a} != {b})" for i, a in enumerate(args) for b in args[i + 1:]]
            return "(" + " && ".join(pairs) + ")"
        if k in _COMPARE:
            return f"({args[0]} {_COMPARE[k]} {args[1]})"
        if k == z3.Z3_OP_UMINUS:
            return f"(-{args[0]})"
        raise NotExpressible(f"operator {e.decl().name()} ({e.sort()})")

    def expr(self, root: z3.ExprRef) -> str:
        """The Promela text of ``root`` (a temp or a literal); emits the temps it needs."""
        stack = [(root, False)]
        while stack:
            e, expanded = stack.pop()
            self.alive.append(e)
            key = e.get_id()
            if key in self.memo:
                continue
            leaf = self._leaf(e)
            if leaf is not None:
                self.memo[key] = leaf
                continue
            if e.sort().kind() == z3.Z3_REAL_SORT:
                raise NotExpressible(f"real-valued term {e}")
            kids = e.children()
            if not expanded:
                stack.append((e, True))
                stack.extend((c, False) for c in kids if c.get_id() not in self.memo)
                continue
            text = self._node(e, [self.memo[c.get_id()] for c in kids])
            temp = f"{self.array}[{self.temps}]"
            self.temps += 1
            self.lines.append(f"{temp} = {text};")
            self.memo[key] = temp
        return self.memo[root.get_id()]


def _flatten(e: z3.ExprRef) -> list[z3.ExprRef]:
    out, stack = [], [e]
    while stack:
        x = stack.pop()
        if z3.is_and(x):
            stack.extend(reversed(x.children()))
        elif not z3.is_true(x):
            out.append(x)
    return out


def _ptype(sort: z3.SortRef) -> str:
    if sort.kind() == z3.Z3_BOOL_SORT:
        return "bit"
    if sort.kind() == z3.Z3_INT_SORT:
        return "int"
    if _enum_domain(sort) is not None:
        return "byte"
    raise NotExpressible(f"no Promela type for sort {sort}")


def _name(term) -> str:
    return term.decl().name()


def _var(term) -> str:
    """The Promela variable of a frame-0 constant (``m0_bus@0`` -> ``m0_bus``)."""
    return ident(_name(term).rsplit("@", 1)[0])


@dataclass
class PromelaModel:
    text: str
    properties: dict[str, str]            # property name -> its assertion's temp
    not_expressible: dict[str, str]       # property name -> why
    temps: int = 0
    enums: dict[str, tuple[str, ...]] = field(default_factory=dict)


def formation_promela(model, props: Sequence = (), title: str = "") -> PromelaModel:
    """The restricted formation ``model`` (a :class:`~visors_logic.verify.abstraction.
    RestrictedModel`) as a Promela model, with an assertion per property of ``props``
    (catalogue :class:`~visors_logic.verify.properties.Property` objects)."""
    f, g = model.frame(0), model.frame(1)
    model.add_inputs(f, 0)
    trans, outs = model.trans(f, g)
    state = state_terms(model, f)
    nxt = state_terms(model, g)
    inputs = input_terms(f)
    names = {_name(t): _var(t) for t in state + inputs}
    tr = Translator(names)

    # The environment's choice per member, and per message in flight.
    x_choices = model.choices
    lines_choice: list[str] = []
    defaults: dict[str, str] = {}
    for t in inputs:
        defaults[_var(t)] = "0"
    for x, inp in enumerate(f.inputs):
        branches = []
        for c in x_choices:
            sets = []
            for s, v in c.statuses:
                sets.append(f"{_var(inp['statuses'][s])} = {int(v)}")
            sets.append(f"{_var(inp['changed'])} = {int(c.changed)}")
            sets.append(f"{_var(inp['warning'])} = {int(c.warning)}")
            sets.append(f"{_var(inp['event'])} = {model.d.events.index(c.event)}")
            sets.append(f"{_var(inp['ground'])} = {model.d.ground.index(c.ground)}")
            sets.append(f"{_var(inp['bus_event'])} = {model.d.bus_events.index(c.bus_event)}")
            guard, mark = "", ""
            if model.abstraction.interleave and not c.idle:
                # at most one member gets an input, or both get a role command (busy0 == 2)
                role = is_role_command(c.ground)
                if x == 1:
                    guard = f"{_PREFIX}busy0 != 1 -> " if role else f"{_PREFIX}busy0 == 0 -> "
                else:
                    mark = f"; {_PREFIX}busy0 = {2 if role else 1}"
            branches.append(f"    :: {guard}{'; '.join(sets)}{mark} /* {c.label} */")
        lines_choice += [f"  /* member {x}: one input */", "    if", *branches, "    fi;"]
    for x, link in enumerate(f.link):
        for k, (valid, _e, _fl) in enumerate(f.channels[x]):
            dv, st = _var(link["deliver"][k]), _var(link["stay"][k])
            lines_choice.append(f"    if :: {_var(valid)} -> if :: {dv} = 1 :: skip fi; "
                                f"if :: {st} = 1 :: skip fi :: else -> skip fi;")
        if model.bound > 1:
            opts = " ".join(f":: {_var(link['slot'])} = {k}" for k in range(model.bound))
            lines_choice.append(f"    if {opts} fi;")

    # The step: ground epochs first (they read only the state), then everything else.
    for x, inp in enumerate(f.inputs):
        text = tr.expr(model.ground_epoch(f, x))
        tr.lines.append(f"{_var(inp['ground_epoch'])} = {text};")
    conjuncts = _flatten(trans)
    defs: dict[str, z3.ExprRef] = {}
    constraints = []
    next_names = {_name(t) for t in nxt}
    for c in conjuncts:
        if z3.is_eq(c) and z3.is_const(c.arg(0)) and _name(c.arg(0)) in next_names \
                and _name(c.arg(0)) not in defs:
            defs[_name(c.arg(0))] = c.arg(1)
        else:
            constraints.append(c)
    missing = next_names - set(defs)
    if missing:
        raise NotExpressible(f"next state not functional in {sorted(missing)[:3]}")
    commits = []
    state_vars = {_var(t) for t in state + inputs}
    for t in nxt:
        text = tr.expr(defs[_name(t)])
        if text in state_vars:  # commits are sequential: never read a variable already committed
            temp = f"{_PREFIX}t[{tr.temps}]"
            tr.temps += 1
            tr.lines.append(f"{temp} = {text};")
            text = temp
        tr.names[_name(t)] = text
    for t, t_next in zip(state, nxt):
        commits.append(f"{_var(t)} = {tr.names[_name(t_next)]}")
    env = list(model.assumptions(f).values())
    ok_parts = [tr.expr(c) for c in constraints] + [tr.expr(a) for a in env]
    tr.lines.append(f"{_PREFIX}ok = ({' && '.join(ok_parts) or '1'});")

    # Properties: invariants on the next state (and the initial one), step properties on the step.
    asserts: list[str] = []
    init_tr = Translator({_name(t): _var(t) for t in state}, f"{_PREFIX}i")
    init_asserts: list[str] = []
    expressible: dict[str, str] = {}
    skipped: dict[str, str] = {}
    for p in props:
        var = f"{_PREFIX}p_{ident(p.name)}"
        saved = len(tr.lines), tr.temps, dict(tr.memo)
        try:
            if p.kind == "invariant":
                text = tr.expr(p.invariant(model, g))
                init_text = init_tr.expr(p.invariant(model, f))
                init_asserts.append(f"{var} = {init_text}; assert({var});")
            elif p.kind == "step":
                text = tr.expr(p.step(model, f, g, outs))
            else:
                skipped[p.name] = "a table check (no formation state)"
                continue
        except NotExpressible as exc:
            tr.lines, tr.temps, tr.memo = tr.lines[:saved[0]], saved[1], saved[2]
            skipped[p.name] = str(exc)
            continue
        tr.lines.append(f"{var} = {text};")
        asserts.append(f"assert({var});")
        expressible[p.name] = var

    # Initial values: the model's init, solved.
    s = z3.Solver()
    s.add(model.init(f))
    assert s.check() == z3.sat
    m = s.model()

    def value(t) -> str:
        v = m.eval(t, model_completion=True)
        if z3.is_true(v):
            return "1"
        if z3.is_false(v):
            return "0"
        if z3.is_int_value(v):
            return str(v.as_long())
        domain = _enum_domain(v.sort())
        assert domain is not None  # neither bool nor int: an enum sort
        return str(domain.index(v.decl().name()))

    enums = {}
    for t in state + inputs:
        dom = _enum_domain(t.sort())
        if dom is not None:
            enums[_var(t)] = dom

    out: list[str] = []
    out.append(f"/* {title or 'formation model'}: generated by visors-logic (codegen/promela.py); do not edit.")
    out.append(f"   Restricted system: {model.abstraction.describe()}; {model.bound} slot(s) per ISL direction.")
    out.append("   Enumerations are integers, in the order:")
    for v, dom in sorted(enums.items()):
        out.append(f"     {v}: " + " ".join(f"{i}={d}" for i, d in enumerate(dom)))
    out.append("*/")
    out.append("")
    out.append("/* the state (stored) */")
    for t in state:
        out.append(f"{_ptype(t.sort())} {_var(t)} = {value(t)};")
    out.append("/* the environment's choices (reset every step, so not part of a stored state) */")
    for t in inputs:
        out.append(f"{_ptype(t.sort()) if _ptype(t.sort()) != 'bit' else 'bit'} {_var(t)};")
    if model.abstraction.interleave:
        out.append(f"byte {_PREFIX}busy0;")
    out.append("/* temporaries of the step (hidden: not part of the state) */")
    out.append(f"hidden int {_PREFIX}t[{max(tr.temps, 1)}];")
    out.append(f"hidden int {_PREFIX}i[{max(init_tr.temps, 1)}];")
    out.append(f"hidden int {_PREFIX}ok;")
    for var in list(expressible.values()):
        out.append(f"hidden int {var};")
    out.append("")
    out.append("active proctype formation() {")
    out.append("  d_step { /* invariants in the initial state */")
    out += ["    " + ln for ln in init_tr.lines]
    out += ["    " + ln for ln in init_asserts]
    out.append("    skip")
    out.append("  };")
    out.append("  do")
    out.append("  :: atomic {")
    out += lines_choice
    out.append("    d_step {")
    out += ["      " + ln for ln in tr.lines]
    out.append("      if")
    out.append(f"      :: {_PREFIX}ok ->")
    out += ["        " + a for a in asserts]
    out += ["        " + c + ";" for c in commits]
    out.append("      :: else -> skip")
    out.append("      fi;")
    resets = [f"{v} = 0" for v in defaults]
    if model.abstraction.interleave:
        resets += [f"{_PREFIX}busy0 = 0"]
    out.append("      " + "; ".join(resets))
    out.append("    }")
    out.append("  }")
    out.append("  od")
    out.append("}")
    return PromelaModel("\n".join(out) + "\n", expressible, skipped, tr.temps, enums)


def generate(model) -> dict[str, str]:
    """``generate --backend promela``: the restricted formation of the cross-check
    (:func:`visors_logic.verify.abstraction.default_abstraction`) with every property it can
    express, as ``promela/formation.pml`` (verify it with ``spin -a`` and ``gcc -DSAFETY``)."""
    from ..verify.abstraction import RestrictedModel, default_abstraction
    from ..verify.properties import catalogue
    spec = model.spec
    m = RestrictedModel(spec, default_abstraction(spec))
    pm = formation_promela(m, catalogue(spec), spec.name)
    lines = [pm.text.rstrip("\n"), "",
             "/* assertions: " + ", ".join(f"{v} = {k}" for k, v in pm.properties.items()) + " */"]
    if pm.not_expressible:
        lines.append("/* not expressible: " + ", ".join(sorted(pm.not_expressible)) + " */")
    return {"promela/formation.pml": "\n".join(lines) + "\n"}
