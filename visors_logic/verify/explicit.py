"""A third opinion: explicit-state breadth-first exploration of the *runtime itself*.

Where Z3 and SPIN both decide the encoding (:mod:`.encode`, translated for SPIN), this explores
the restricted formation (:mod:`.abstraction`) by running the runtime's own
:meth:`~visors_logic.runtime.step.Runtime.step` on concrete states: two members, each
direction of the link a channel of ``bound`` slots (valid, epoch, flag) with the formation
model's semantics (per message in flight: delivered or not, kept or not; a new message into a
slot the environment picks; the spec's ``link`` options as constraints), each member's input
one of the abstraction's choices, the same counter bounds, and the spec's environment
assumptions (the formation model's own Z3 predicates, compiled once to Python and evaluated on
the concrete state). Properties of ``properties.yaml`` are checked with the same
:class:`~.observe.Observer`, over :class:`~.ops.PyOps`.

The ghost CAM counter is kept as the model keeps it: +1 on an entry into the CAM mode not made
by a ground command; 0 on entry into a ground-controlled regime (a regime command's edge, or a
boot with a ground-controlled boot regime). Under the abstraction a step has one input, so a
step with a ground command makes no autonomous mode change.

The search is exhaustive (every reachable state of the restricted system, deduplicated) up to
``max_states``; a violation is reported with the shortest depth at which BFS found it.
"""
from __future__ import annotations

import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import z3

from ..runtime.messages import RoleSwitchCommand, RoleSwitchFlag, carries_role
from ..runtime.state import AgentState, GroundCommand, StepInputs
from ..runtime.step import Runtime
from ..semantics.member import NONE, MemberEncoding
from ..semantics.ops import _SORTS, PyOps
from ..spec import ir
from .abstraction import Abstraction, Choice, RestrictedModel, is_role_command
from .observe import Observer

Slot = tuple[bool, int, bool]


def _domain(sort) -> tuple[str, ...] | None:
    for (_c, dom), (s, _k) in _SORTS.items():
        if s == sort:
            return dom
    return None


def compile_z3(term: z3.ExprRef, name: str = "pred"):
    """A Z3 boolean/int term over named constants as a Python function of a dict of values
    (enums as the index of their value)."""
    memo: dict[int, str] = {}
    alive, lines, n = [], [], [0]

    def leaf(e):
        if z3.is_true(e):
            return "True"
        if z3.is_false(e):
            return "False"
        if z3.is_int_value(e):
            return f"({e.as_long()})"
        if z3.is_const(e):
            k = e.decl().kind()
            if k == z3.Z3_OP_UNINTERPRETED:
                return f"v[{e.decl().name()!r}]"
            if k == z3.Z3_OP_DT_CONSTRUCTOR:
                return str(_domain(e.sort()).index(e.decl().name()))
        return None

    ops = {z3.Z3_OP_LE: "<=", z3.Z3_OP_LT: "<", z3.Z3_OP_GE: ">=", z3.Z3_OP_GT: ">",
           z3.Z3_OP_EQ: "==", z3.Z3_OP_ADD: "+", z3.Z3_OP_SUB: "-", z3.Z3_OP_MUL: "*"}
    stack = [(term, False)]
    while stack:
        e, expanded = stack.pop()
        alive.append(e)
        if e.get_id() in memo:
            continue
        lf = leaf(e)
        if lf is not None:
            memo[e.get_id()] = lf
            continue
        kids = e.children()
        if not expanded:
            stack.append((e, True))
            stack.extend((c, False) for c in kids if c.get_id() not in memo)
            continue
        a = [memo[c.get_id()] for c in kids]
        k = e.decl().kind()
        if k == z3.Z3_OP_AND:
            text = "(" + " and ".join(a) + ")"
        elif k == z3.Z3_OP_OR:
            text = "(" + " or ".join(a) + ")"
        elif k == z3.Z3_OP_NOT:
            text = f"(not {a[0]})"
        elif k == z3.Z3_OP_IMPLIES:
            text = f"((not {a[0]}) or {a[1]})"
        elif k == z3.Z3_OP_ITE:
            text = f"({a[1]} if {a[0]} else {a[2]})"
        elif k == z3.Z3_OP_DISTINCT:
            text = "(" + " and ".join(f"({x} != {y})" for i, x in enumerate(a) for y in a[i + 1:]) + ")"
        elif k == z3.Z3_OP_UMINUS:
            text = f"(-{a[0]})"
        elif k in ops:
            text = "(" + f" {ops[k]} ".join(a) + ")"
        else:
            raise ValueError(f"cannot compile {e.decl().name()}")
        t = f"t{n[0]}"
        n[0] += 1
        lines.append(f"    {t} = {text}")
        memo[e.get_id()] = t
    src = f"def {name}(v):\n" + "\n".join(lines) + f"\n    return {memo[term.get_id()]}\n"
    scope: dict[str, Any] = {}
    exec(compile(src, f"<{name}>", "exec"), scope)  # generated from a Z3 term, not user text
    return scope[name]


def _ground_command(name: str, epoch: int) -> GroundCommand:
    kind, _, arg = name.partition("__")
    return GroundCommand(kind, arg, epoch)


@dataclass
class ExplicitResult:
    verdicts: dict[str, str]          # property -> proved | violated | incomplete
    depth_of: dict[str, int]          # violated property -> BFS depth of the first violation (for a
    #                                   step property: of the state the violating step leaves)
    states: int
    transitions: int
    complete: bool
    seconds: float
    depth: int = 0
    not_checked: list[str] = field(default_factory=list)


class Explorer:
    """Breadth-first search of the restricted formation over ``Runtime.step``."""

    def __init__(self, spec: ir.Spec, abstraction: Abstraction = Abstraction()):
        self.spec = spec
        self.a = abstraction
        self.model = RestrictedModel(spec, abstraction)
        self.bound = self.model.bound
        self.runtime = Runtime(spec)
        self.enc = MemberEncoding(spec, PyOps())
        self.observer = Observer(spec, self.enc)
        self.choices: list[Choice] = self.model.choices
        self.link = spec.link
        self.ids = self.observer.ids
        ground_regimes = frozenset(spec.facts.ground_regimes)
        self.ground_regimes = ground_regimes
        self.regime_into_ground = {(t.source, t.trigger) for t in spec.regime_transitions
                                   if t.target in ground_regimes}
        self.escape = spec.facts.escape_mode
        # The environment assumptions, as the formation model states them, compiled to Python.
        f = self.model.frame(0)
        self.model.add_inputs(f, 0)
        self._frame = f
        env = FormationModelAssumptions(self.model, f)
        self.assume = compile_z3(env, "assumptions") if env is not None else (lambda v: True)
        self._cache: dict = {}
        self._plan_cache: Any = None  # (members, chans, inputs), built on first use
        self._choice_cache: dict = {}
        self._inputs_cache: dict = {}

    # ---------------------------------------------------------------- valuations for the assumptions
    def _plan(self):
        """Z3 constant names of frame 0, with where each value comes from (built once)."""
        f = self._frame
        members = []
        for x in range(2):
            fm, rows = f.members[x], []
            for k in MemberEncoding.STATE_FIELDS:
                if k == "vars":
                    terms = [(fm[k][i], (k, i)) for i in self.enc.var_ids]
                elif k in ("cycles", "on"):
                    terms = [(t, (k, j)) for j, t in enumerate(fm[k])]
                else:
                    terms = [(fm[k], (k, None))]
                for term, where in terms:
                    rows.append((term.decl().name(), where, _domain(term.sort())))
            members.append(rows)
        chans = [[tuple(t.decl().name() for t in slot) for slot in f.channels[x]] for x in range(2)]
        inputs = []
        for x in range(2):
            inp = f.inputs[x]
            inputs.append(({s: t.decl().name() for s, t in inp["statuses"].items()},
                           {k: inp[k].decl().name() for k in ("changed", "warning", "event", "ground",
                                                              "bus_event", "ground_epoch")}))
        return members, chans, inputs

    def _state_values(self, state) -> dict:
        if self._plan_cache is None:
            self._plan_cache = self._plan()
        members, chans, _inputs = self._plan_cache
        v: dict = {}
        for x in range(2):
            m = self.enc.concrete_initial(state[x])
            m["cams"] = state[2 + x]
            for name, (k, sub), dom in members[x]:
                val = m[k] if sub is None else m[k][sub]
                v[name] = dom.index(val) if dom is not None else val
            for names, slot in zip(chans[x], state[4 + x]):
                for name, val in zip(names, slot):
                    v[name] = val
        return v

    def _choice_values(self, x: int, c: Choice) -> dict:
        key = (x, c.label)
        hit = self._choice_cache.get(key)
        if hit is None:
            if self._plan_cache is None:
                self._plan_cache = self._plan()
            st, other = self._plan_cache[2][x]
            d = self.model.d
            hit = {st[s]: val for s, val in c.statuses}
            hit.update({other["changed"]: c.changed, other["warning"]: c.warning,
                        other["event"]: d.events.index(c.event), other["ground"]: d.ground.index(c.ground),
                        other["bus_event"]: d.bus_events.index(c.bus_event)})
            self._choice_cache[key] = hit
        return hit

    # ---------------------------------------------------------------- one member
    def _member(self, s: AgentState, cams: int, c: Choice, epoch: int, inbox: tuple[Slot, ...]):
        key = (s, cams, c.label, epoch, inbox)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        msgs = tuple(RoleSwitchFlag("remote", e) if fl else RoleSwitchCommand("remote", e)
                     for _valid, e, fl in inbox)
        ground = (_ground_command(c.ground, epoch),) if c.ground != NONE else ()
        inputs = StepInputs(dict(c.statuses), c.changed, (c.event,) if c.event != NONE else (),
                            ground, msgs, c.bus_event if c.bus_event != NONE else None, c.warning)
        after, out = self.runtime.step(s, inputs, "self")
        sent = [(m.epoch, isinstance(m, RoleSwitchFlag)) for m in out.messages
                if carries_role(m) or isinstance(m, RoleSwitchFlag)]
        if len(sent) > 1:
            raise AssertionError(f"the runtime sent {len(sent)} role messages in one step: {sent}")
        n = cams
        if c.ground != NONE:
            if (s.regime, c.ground.partition("__")[2]) in self.regime_into_ground and s.app_running:
                n = 0
        elif self.escape and s.mode != self.escape and after.mode == self.escape:
            n = cams + 1
        booted = (not s.app_running) and after.app_running
        if booted and self.spec.role_switch.regime_on_boot in self.ground_regimes:
            n = 0
        hit = (after, n, sent[0] if sent else None)
        self._cache[key] = hit
        return hit

    # ---------------------------------------------------------------- the link
    def _link_options(self, ch: tuple[Slot, ...]):
        """Every (deliver, stay) choice per slot; invalid slots neither (it changes nothing)."""
        per_slot = [[(d, s) for d in (False, True) for s in (False, True)] if valid else [(False, False)]
                    for valid, _e, _f in ch]
        out: list[list] = [[]]
        for opts in per_slot:
            out = [o + [x] for o in out for x in opts]
        return out

    def _allowed(self, ch, ds, send, slot) -> bool:
        spec = self.link
        kept = [valid and stay for (valid, _e, _f), (_d, stay) in zip(ch, ds)]
        for k, ((valid, _e, _f), (deliver, stay)) in enumerate(zip(ch, ds)):
            placing = send and slot == k
            if not spec.drop:
                if valid and not (deliver or stay):
                    return False
                if placing and kept[k]:
                    return False
            if not spec.delay and valid and stay and not deliver:
                return False
            if not spec.duplicate and valid and deliver and stay:
                return False
            if not spec.reorder:
                if placing and any(kept[k + 1:]):
                    return False
                if valid and deliver and any(kept[:k]):
                    return False
        return True

    def _next_channel(self, ch, ds, sent, slot):
        out = []
        for k, ((valid, epoch, flag), (_d, stay)) in enumerate(zip(ch, ds)):
            kept = valid and stay
            placed = sent is not None and slot == k and not kept
            out.append((kept or placed, sent[0] if placed else epoch, sent[1] if placed else flag))
        return tuple(out)

    # ---------------------------------------------------------------- properties
    def _env(self, state):
        members = []
        for s, cm in zip(state[:2], state[2:4]):
            m = self.enc.concrete_initial(s)
            m["cams"] = cm
            members.append(m)
        return self.observer.state(members, [list(ch) for ch in state[4:]])

    def _inputs_env(self, c0: Choice, c1: Choice):
        """The step's inputs as step properties read them (when the observer offers them)."""
        if not hasattr(self.observer, "inputs"):
            return None
        key = (c0.label, c1.label)
        hit = self._inputs_cache.get(key)
        if hit is None:
            ins = [{"statuses": dict(c.statuses), "changed": c.changed, "event": c.event,
                    "ground": c.ground, "bus_event": c.bus_event, "warning": c.warning} for c in (c0, c1)]
            hit = self._inputs_cache[key] = self.observer.inputs(ins)
        return hit

    def _in_caps(self, state) -> bool:
        a = self.a
        if any(s.epoch > a.epoch_cap for s in state[:2]) or any(c > a.cams_cap for c in state[2:4]):
            return False
        return all(e <= a.epoch_cap for ch in state[4:] for _v, e, _f in ch)

    def _fresh(self, state) -> int:
        es = [s.epoch for s in state[:2]] + [e if v else 0 for ch in state[4:] for v, e, _f in ch]
        return max(es) + 1

    def _pairs(self):
        idle = self.choices[0]
        if not self.a.interleave:
            return [(c0, c1) for c0 in self.choices for c1 in self.choices]
        out = [(idle, idle)]
        out += [(c, idle) for c in self.choices[1:]] + [(idle, c) for c in self.choices[1:]]
        roles = [c for c in self.choices if is_role_command(c.ground)]
        out += [(c0, c1) for c0 in roles for c1 in roles]
        return out

    def explore(self, props: Sequence[ir.PropertyDef], max_states: int = 200_000) -> ExplicitResult:
        t0 = time.perf_counter()
        init = self.runtime.initial_state()
        empty = tuple((False, 0, False) for _ in range(self.bound))
        start = (init, init, 0, 0, empty, empty)
        inv = [p for p in props if p.kind == "always"]
        stp = [p for p in props if p.kind == "step"]
        verdicts: dict[str, str] = {}
        depth_of: dict[str, int] = {}

        def violate(p, depth):
            if p.id not in verdicts:
                verdicts[p.id] = "violated"
                depth_of[p.id] = depth

        env0 = self._env(start)
        for p in inv:
            if not self.observer.holds(p, env0):
                violate(p, 0)
        seen = {start: 0}
        queue = deque([start])
        transitions = 0
        complete = True
        pairs = self._pairs()
        max_depth = 0
        while queue:
            state = queue.popleft()
            depth = seen[state]
            max_depth = max(max_depth, depth)
            if not self._in_caps(state):
                continue
            env_now = self._env(state) if stp else None
            fresh = self._fresh(state)
            sv = self._state_values(state)
            ge_names = [self._plan_cache[2][x][1]["ground_epoch"] for x in range(2)]
            s0, s1, k0, k1, ch0, ch1 = state
            links = [self._link_options(ch0), self._link_options(ch1)]
            for c0, c1 in pairs:
                ge = (fresh if is_role_command(c0.ground) else 0, fresh if is_role_command(c1.ground) else 0)
                v = dict(sv)
                v.update(self._choice_values(0, c0))
                v.update(self._choice_values(1, c1))
                v[ge_names[0]], v[ge_names[1]] = ge
                if not self.assume(v):
                    continue
                for ds0 in links[0]:
                    inbox1 = tuple(sl for sl, (d, _s) in zip(ch0, ds0) if sl[0] and d)
                    for ds1 in links[1]:
                        inbox0 = tuple(sl for sl, (d, _s) in zip(ch1, ds1) if sl[0] and d)
                        a0, n0, sent0 = self._member(s0, k0, c0, ge[0], inbox0)
                        a1, n1, sent1 = self._member(s1, k1, c1, ge[1], inbox1)
                        for slot0 in range(self.bound):
                            if not self._allowed(ch0, ds0, sent0 is not None, slot0):
                                continue
                            nch0 = self._next_channel(ch0, ds0, sent0, slot0)
                            for slot1 in range(self.bound):
                                if not self._allowed(ch1, ds1, sent1 is not None, slot1):
                                    continue
                                nch1 = self._next_channel(ch1, ds1, sent1, slot1)
                                nxt = (a0, a1, n0, n1, nch0, nch1)
                                transitions += 1
                                if stp:
                                    assert env_now is not None  # computed whenever there are step properties
                                    env_next = self._env(nxt)
                                    ins = self._inputs_env(c0, c1)
                                    extra = () if ins is None else (ins,)
                                    for p in stp:
                                        if (p.id not in verdicts
                                                and not self.observer.holds(p, env_now, env_next, *extra)):
                                            violate(p, depth)  # the step from depth (BMC's step index)
                                if nxt in seen:
                                    continue
                                seen[nxt] = depth + 1
                                if inv:
                                    env_next = self._env(nxt)
                                    for p in inv:
                                        if p.id not in verdicts and not self.observer.holds(p, env_next):
                                            violate(p, depth + 1)
                                if len(seen) > max_states:
                                    complete = False
                                    queue.clear()
                                    break
                                queue.append(nxt)
            if not complete:
                break
        for p in props:
            verdicts.setdefault(p.id, "proved" if complete else "incomplete")
        return ExplicitResult(verdicts, depth_of, len(seen), transitions, complete,
                              time.perf_counter() - t0, max_depth)


def FormationModelAssumptions(model: RestrictedModel, f):
    """The conjunction of the formation model's environment assumptions on frame ``f`` (the
    abstraction's own restriction excluded: the explorer enumerates only its choices)."""
    from .formation import FormationModel
    parts = list(FormationModel.assumptions(model, f).values())
    return z3.And(*parts) if parts else None
