"""One step semantics: the runtime, the proofs and the tables are one definition.

The runtime is ``MemberEncoding`` over concrete values (runtime/step.py), the proofs the same
code over Z3 terms. What is left to check is what is not literally shared:

* the quiet-cycle shortcut of ``Runtime.step`` - proved with Z3 on the definition itself;
* the primitives of the two ops instantiations - checked against each other directly;
* the compiled guards of the concrete instantiation - against the Z3 interpreter, on every
  valuation of every guard's names;
* the table forms kept for ``decide``, codegen and the fuzz (``FaultResponder``, ``ModeTable``) -
  against the definition, exhaustively over their finite inputs;
* the meaning of a batch (several commands/events in one 1 Hz cycle) - consecutive steps.
"""
from __future__ import annotations

import itertools
from fractions import Fraction

import pytest
import z3
from hypothesis import given, settings
from hypothesis import strategies as st

from visors_logic.runtime.messages import RoleSwitchCommand
from visors_logic.runtime.state import GroundCommand, StepInputs
from visors_logic.runtime.step import Runtime
from visors_logic.semantics.member import NONE, MemberEncoding
from visors_logic.semantics.ops import PyOps, Z3Ops
from visors_logic.spec import expr as E
from visors_logic.verify.conformance import with_role_switch
from visors_logic.verify.formation import FormationModel


def healthy(spec):
    return {s.id: s.polarity == "working" for s in spec.statuses}


# ---------------------------------------------------------------- the quiet-cycle shortcut

def quiet_step(spec):
    """The definition's symbolic step of a member under a quiet input (no command, event, bus
    event, warning, message or changed diagnosis): (model, state, inputs, next state)."""
    model = FormationModel(spec)
    f = model.frame(0)
    model.add_inputs(f, 0)
    s, inp = f.members[0], dict(f.inputs[0])
    ops, d = model.ops, model.d
    inp.update(changed=z3.BoolVal(False), event=ops.enum(d.events, NONE), ground=ops.enum(d.ground, NONE),
               bus_event=ops.enum(d.bus_events, NONE), warning=z3.BoolVal(False), inbox=[])
    after, _ = model.enc.step(s, inp)
    return model, s, inp, after


def quiet_lemma(spec) -> z3.CheckSatResult:
    """sat iff some state under a quiet input (as Runtime.quiet defines it) changes."""
    model, s, inp, after = quiet_step(spec)
    app = model.enc.app_status
    precondition = z3.Not(z3.And(s["app"], z3.Or(s["demote"], z3.Not(inp["statuses"][app]))))
    solver = z3.Solver()
    solver.add(precondition, z3.Not(model.equal(after, s)))
    return solver.check()


@pytest.mark.parametrize("changes", [{}, {"epochs": False}, {"recv_switch": "self_promote"},
                                     {"demote_before_promote": False}],
                         ids=lambda c: ",".join(f"{k}={v}" for k, v in c.items()) or "visors")
def test_a_quiet_cycle_changes_nothing(visors_spec, changes):
    """Proved on the definition: what Runtime.step skips is the identity."""
    assert Runtime(visors_spec).auto_switch is None
    assert quiet_lemma(with_role_switch(visors_spec, **changes)) == z3.unsat


def test_the_quiet_lemma_is_not_vacuous(visors_spec):
    """Without its precondition (a pending demotion) the same query finds a change."""
    model, s, inp, after = quiet_step(with_role_switch(visors_spec, demote_before_promote=False))
    solver = z3.Solver()
    solver.add(z3.Not(model.equal(after, s)))
    assert solver.check() == z3.sat
    assert z3.is_true(solver.model().eval(s["demote"], model_completion=True)) \
        or z3.is_false(solver.model().eval(inp["statuses"][model.enc.app_status], model_completion=True))


def test_the_2022_variant_never_takes_the_shortcut(repo):
    """Its auto-switch buffer is re-armed every cycle: no cycle is quiet."""
    from visors_logic import load_spec

    rt = Runtime(load_spec(repo / "spec" / "visors_conops2022"))
    assert rt.auto_switch is not None
    assert not rt.quiet(rt.initial_state(), StepInputs(healthy(rt.spec)))


# ---------------------------------------------------------------- the primitives

VALUES = st.one_of(st.integers(-5, 5), st.fractions(min_value=-3, max_value=3, max_denominator=4))


def _z3_value(v):
    v = z3.simplify(v)
    if z3.is_true(v) or z3.is_false(v):
        return z3.is_true(v)
    if z3.is_int_value(v):
        return v.as_long()
    return Fraction(v.as_fraction())


def _lift(z, v):
    return z.real(v) if isinstance(v, Fraction) else z.int(v)


@settings(max_examples=300, deadline=None)
@given(a=VALUES, b=VALUES, c=st.booleans())
def test_primitives_agree(a, b, c):
    """Every primitive the definition uses means the same on values and on Z3 terms."""
    p, z = PyOps(), Z3Ops()
    za, zb, zc = _lift(z, a), _lift(z, b), z.bool(c)
    for name in ("eq", "ne", "lt", "le", "gt", "ge", "add", "sub", "mul", "max_"):
        assert _z3_value(getattr(z, name)(za, zb)) == getattr(p, name)(a, b), name
    assert _z3_value(z.div(za, zb)) == p.div(Fraction(a), Fraction(b))
    assert _z3_value(z.neg(za)) == p.neg(a)
    assert _z3_value(z.ite(zc, za, zb)) == p.ite(c, a, b)
    for xs in itertools.product((False, True), repeat=3):
        zs = [z.bool(x) for x in xs]
        assert _z3_value(z.and_(*zs)) == p.and_(*xs)
        assert _z3_value(z.or_(*zs)) == p.or_(*xs)
        assert _z3_value(z.not_(zs[0])) == p.not_(xs[0])
    domain = ("x", "y", "z")
    assert _z3_value(z.eq(z.enum(domain, "x"), z.enum(domain, "y"))) == p.eq(p.enum(domain, "x"), "y")


# ---------------------------------------------------------------- compiled guards

def _guards(spec):
    out = [t.guard for t in spec.mode_transitions if t.guard is not None]
    out.append(spec.role_switch.accept_when)
    if spec.fault_response.auto_switch is not None:
        out.append(spec.fault_response.auto_switch.when)
    return out


@pytest.mark.parametrize("spec_dir", ["visors", "visors_conops2022"])
def test_compiled_guards_equal_the_z3_interpreter_on_every_valuation(repo, spec_dir):
    from visors_logic import load_spec
    from visors_logic.semantics.exprs import to_z3

    spec = load_spec(repo / "spec" / spec_dir)
    enc = MemberEncoding(spec, PyOps())
    symbols = enc.symbols
    checked = 0
    for guard in _guards(spec):
        names = sorted(E.names(guard))
        domains = []
        for n in names:
            t = symbols[n]
            assert t == E.BOOL or t.kind == "enum", f"guard name {n} is not finite"
            domains.append((False, True) if t == E.BOOL else t.values)
        fast = E.compile_python(guard)
        zops = Z3Ops()
        for values in itertools.product(*domains):
            env = dict(zip(names, values))
            zenv = {n: (zops.bool(v) if symbols[n] == E.BOOL else zops.enum(symbols[n].values, v))
                    for n, v in env.items()}
            assert bool(fast(env)) == z3.is_true(z3.simplify(to_z3(guard, zenv, symbols, zops))), (guard, env)
            assert enc.guard(guard, env) == bool(fast(env))
            checked += 1
    assert checked > 10


# ---------------------------------------------------------------- the table forms

def _decision_fields(decision, member_dec):
    level = decision.level or NONE
    sub, act = decision.subsystem_action or (NONE, NONE)
    if level == NONE:
        return (NONE, decision.gated)
    return (level, decision.role_response, decision.mode_response, sub, act, decision.priority, decision.gated)


def _member_fields(d):
    if d["level"] == NONE:
        return (NONE, bool(d["gated"]))
    return (d["level"], d["role_resp"], d["mode_resp"], d["sub"], d["act"], d["prio"], bool(d["gated"]))


@pytest.mark.slow
def test_fault_responder_table_equals_the_definition(visors_spec):
    """FaultResponder (the lookup tables behind `decide` and the generated code) against the
    definition's decide, over every L2 input combination x L3 status x role x regime x episode
    priority class, and every L1 status combination x subsystem power x counter class."""
    spec = visors_spec
    rt = Runtime(spec)
    ref = MemberEncoding(spec, PyOps(reference=True))
    fr = spec.fault_response
    subs = fr.l1.subsystems
    limit = fr.l1.power_cycle_limit
    prios = sorted({-1, fr.l1.priority, fr.l3.priority, *(r.priority for r in fr.l2.rows)})
    prio_classes = sorted({p for q in prios for p in (q - 1, q, q + 1)})
    base = healthy(spec)
    l1_statuses = list(dict.fromkeys(r.status for r in fr.l1.rules))
    count = 0

    def check(statuses, role, regime, on, cycles, prio):
        nonlocal count
        want = _member_fields(ref.decide(statuses, role, regime, list(on), list(cycles), prio, statuses))
        got = _decision_fields(rt.responder.decide(statuses, role, regime, on, cycles, prio, statuses), None)
        assert got == want, (statuses, role, regime, on, cycles, prio)
        count += 1

    for role, regime in itertools.product(spec.role_ids, spec.regime_ids):
        for bits in itertools.product((True, False), repeat=len(fr.l2.inputs)):
            for l3 in (False, True):
                statuses = dict(base, **dict(zip(fr.l2.inputs, bits)))
                statuses[fr.l3.status] = l3
                for prio in prio_classes:
                    check(statuses, role, regime, (True,) * len(subs), (0,) * len(subs), prio)
        for faults in itertools.product((False, True), repeat=len(l1_statuses)):
            statuses = dict(base, **dict(zip(l1_statuses, faults)))
            for on in itertools.product((True, False), repeat=len(subs)):
                for cycles in itertools.product((0, limit - 1, limit), repeat=len(subs)):
                    for prio in (-1, fr.l1.priority):
                        check(statuses, role, regime, on, cycles, prio)
    assert count > 50_000


def test_mode_table_equals_the_definition(visors_spec):
    """ModeTable.fire (behind the `transitions` machine and the fuzz) against the definition's
    fire, for every mode x trigger x origin x role x regime x variable valuation, with the
    statuses the guards read healthy and each one failed."""
    spec = visors_spec
    rt = Runtime(spec)
    enc = MemberEncoding(spec, PyOps(reference=True))
    base = rt.member.concrete_initial(rt.initial_state())
    var_domains = [v.type.values if v.type.kind == "enum" else (False, True) for v in spec.variables]
    guard_statuses = sorted({n for t in spec.mode_transitions if t.guard is not None
                             for n in E.names(t.guard) if n in spec.status})
    diagnoses = [healthy(spec)] + [dict(healthy(spec), **{n: not healthy(spec)[n]}) for n in guard_statuses]
    triggers = sorted({t.trigger for t in spec.mode_transitions})
    count = 0
    for mode, role, regime, values in itertools.product(spec.mode_ids, spec.role_ids, spec.regime_ids,
                                                         itertools.product(*var_domains)):
        s = dict(base, mode=mode, role=role, regime=regime, vars=dict(zip(enc.var_ids, values)))
        for trigger, origin, statuses in itertools.product(triggers, ("ground", "autonomous"), diagnoses):
            after, taken = enc.fire(s, trigger, origin, True, statuses)
            got_mode, got_vars, edge = rt.modes.fire(mode, tuple(values), trigger, origin, role, regime, statuses)
            assert (got_mode, tuple(got_vars), edge is not None) == (
                after["mode"], tuple(after["vars"][v] for v in enc.var_ids), bool(taken)), \
                (mode, role, regime, values, trigger, origin)
            count += 1
    assert count > 4_000


# ---------------------------------------------------------------- batches

def test_a_batch_is_consecutive_steps(visors_spec):
    """Two ground commands in one cycle act as two cycles, the first carrying only its command."""
    rt = Runtime(visors_spec)
    ok = healthy(visors_spec)
    s0 = rt.initial_state()
    up = GroundCommand("bus", next(t.trigger for t in visors_spec.bus.transitions
                                   if t.kind == "command" and t.target == visors_spec.bus.hosts_software))
    regime_cmd = next(t.trigger for t in visors_spec.regime_transitions if t.kind == "command")
    s1 = rt.step(s0.evolve(bus=next(t.source for t in visors_spec.bus.transitions if t.trigger == up.name)),
                 StepInputs(ok, ground=(up,)), "dsc")[0]
    commands = (GroundCommand("regime", regime_cmd), GroundCommand("role", visors_spec.maneuvering_role, 3))
    batch, out = rt.step(s1, StepInputs(ok, ground=commands), "dsc")
    one_by_one = s1
    for c in commands:
        one_by_one = rt.step(one_by_one, StepInputs(ok, ground=(c,)), "dsc")[0]
    assert batch == one_by_one
    assert batch.role == visors_spec.maneuvering_role and batch.epoch == 3


def test_substeps_keep_the_order_of_one_cycle(visors_spec):
    """Commands first, then received messages and the diagnosis with the first event, then the
    remaining events: the order of the phases inside one step."""
    rt = Runtime(visors_spec)
    ok = healthy(visors_spec)
    cmds = tuple(GroundCommand.from_model_name(n) for n in rt.member.d.ground[1:3])
    events = rt.member.d.events[1:3]
    msg = RoleSwitchCommand("osc", 4)
    steps = list(rt.substeps(StepInputs(ok, True, events, cmds, (msg,), None, True)))
    assert [s["ground"] for s in steps] == [cmds[0].model_name, cmds[1].model_name, NONE]
    assert [s["event"] for s in steps] == [NONE, events[0], events[1]]
    assert [bool(s["inbox"]) for s in steps] == [False, True, False]
    assert [s["changed"] for s in steps] == [False, True, False]
    assert [s["warning"] for s in steps] == [True, False, False]


def test_2022_role_command_and_buffer_end_in_one_cycle_is_one_model_step(repo):
    """The case the reduction used to get wrong: the runtime's cycle is the model's single
    step, state for state (the same definition, one step)."""
    from visors_logic import load_spec

    spec = load_spec(repo / "spec" / "visors_conops2022")
    rt = Runtime(spec)
    a = spec.fault_response.auto_switch
    enc = MemberEncoding(spec, PyOps(reference=True))
    ok = healthy(spec)
    for state in [rt.initial_state().evolve(bus=spec.bus.hosts_software, app_running=True, role=a.role,
                                            regime=regime, switch_pending=pending)
                  for regime in spec.regime_ids for pending in (False, True)]:
        cmd = GroundCommand("role", spec.maneuvering_role, 2)
        after, _ = rt.step(state, StepInputs(ok, events=(a.buffer_event,), ground=(cmd,)), "dsc")
        m, _ = enc.step(enc.concrete_initial(state), {
            "statuses": ok, "changed": False, "event": a.buffer_event, "ground": cmd.model_name,
            "ground_epoch": 2, "bus_event": NONE, "warning": False, "inbox": []})
        assert rt.to_model(after) | {"cams": m["cams"]} == m
