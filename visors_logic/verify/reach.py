"""Non-vacuity and reachability: is what a proof talks about ever the case?

A proof of ``A implies B`` says nothing when no reachable state has ``A`` (Kind 2 reports such
a property as vacuous). And a mode nothing can reach, or an L2 row that never fires, is dead
spec: a finding even when every property is proved. Both are searches for a *witness*: a path
from the initial states, under the same environment assumptions as the proofs, to a state (or a
step) where a target holds. One incremental bounded search looks for every target at once.

A target not witnessed within the depth is reported as such, never as "unreachable for all
depths": that would need a proof (the prover's invariants sometimes give one; see
``unreachable_by_invariant``).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import z3

from ..spec import ir
from .engine import Unrolling, _solver
from .formation import FormationModel

# kind 'state': fn(model, frame) on frame i; kind 'step': fn(model, frame_i, frame_i+1, outs_i)
StateTarget = Callable[[FormationModel, Any], Any]


@dataclass(frozen=True)
class Target:
    name: str
    kind: str  # 'state' | 'step'
    fn: Callable
    where: str = ""  # file:line of what the target is about


def search(model: FormationModel, targets: list[Target], depth: int,
           assumptions: tuple[str, ...] | None = None, timeout_ms: int | None = 60000
           ) -> dict[str, int | None | str]:
    """Target name -> the step of its first witness, None (none up to ``depth``) or 'unknown'."""
    u = Unrolling(model)
    s = _solver(timeout_ms)
    s.add(model.init(u.frame(0)))
    found: dict[str, int | None | str] = {t.name: None for t in targets}
    open_ = list(targets)
    for i in range(depth + 1):
        if i > 0:
            t, _ = u.step(i - 1)
            s.add(t)
            s.add(*model.assumptions(u.frame(i - 1), assumptions).values())
        if not open_:
            break
        states = [t for t in open_ if t.kind == "state"]
        steps = [t for t in open_ if t.kind == "step"]
        for group, extra in ((states, None), (steps, i)):
            if not group:
                continue
            s.push()
            if extra is not None:
                t, outs = u.step(i)
                s.add(t)
                s.add(*model.assumptions(u.frame(i), assumptions).values())
            for tg in group:
                term = tg.fn(model, u.frame(i)) if tg.kind == "state" else \
                    tg.fn(model, u.frame(i), u.frame(i + 1), u.outs[i])
                s.push()
                s.add(term)
                r = s.check()
                s.pop()
                if r == z3.sat:
                    found[tg.name] = i
                    open_.remove(tg)
                elif r != z3.unsat:
                    found[tg.name] = "unknown"
            s.pop()
    return found


# ---------------------------------------------------------------- what the spec declares

def spec_targets(model: FormationModel) -> list[Target]:
    """Every mode, role and regime (held by a running member) and every L2 row (selected by an
    FR call)."""
    spec, enc = model.spec, model.enc
    out: list[Target] = []

    def held(field: str, make, value):
        def fn(M, f):
            return z3.Or(*[z3.And(m["app"], m[field] == make(value)) for m in f.members])
        return fn

    for m in spec.modes:
        out.append(Target(f"mode {m.id}", "state", held("mode", enc.mode_c, m.id), _where(m.loc)))
    for r in spec.roles:
        out.append(Target(f"role {r.id}", "state", held("role", enc.role_c, r.id), _where(r.loc)))
    for g in spec.regimes:
        out.append(Target(f"regime {g.id}", "state", held("regime", enc.regime_c, g.id), _where(g.loc)))
    rows = spec.fault_response.l2.rows
    for k, row in enumerate(rows):
        out.append(Target(f"l2 row {k + 1} {row.pattern}", "step", _row_fires(k), _where(row.loc)))
    return out


def _row_fires(k: int):
    """An FR call selects row k: it runs, row k is the first row matching its input, and no L3
    or L1 response pre-empts the table (the all-working row selects 'no response')."""
    def fn(M: FormationModel, f, g, outs):
        enc = M.enc
        rows = M.spec.fault_response.l2.rows
        parts = []
        for x in M.members:
            statuses = f.inputs[x]["statuses"]
            first = z3.And(enc.row_matches(rows[k], statuses),
                           *[z3.Not(enc.row_matches(r, statuses)) for r in rows[:k]])
            level = outs[x]["decision"]["level"]
            parts.append(z3.And(outs[x]["fr_ran"], first, level != enc.lvl("L1"), level != enc.lvl("L3")))
        return z3.Or(*parts)
    return fn


def _where(loc) -> str:
    return f"{loc.file}:{loc.line}" if getattr(loc, "line", 0) else ""


# ---------------------------------------------------------------- antecedents of properties

def antecedents(term) -> list[Any]:
    """The premises of the implications a property's formula is a conjunction of: for
    ``And(Implies(a1, b1), Or(Not(a2), b2), ...)`` the list [a1, a2]. Empty when the formula
    has no implication (nothing can be vacuous then)."""
    out: list[Any] = []
    stack = [term]
    while stack:
        t = stack.pop()
        if z3.is_and(t):
            stack.extend(reversed(t.children()))
        elif z3.is_implies(t):
            out.append(t.arg(0))
        elif z3.is_or(t) and t.num_args() >= 2 and z3.is_not(t.arg(0)):
            out.append(t.arg(0).arg(0))
    return out


def antecedent_target(name: str, kind: str, prop_fn) -> Target | None:
    """A target that is witnessed when some antecedent of the property holds on a reachable
    state (invariants) or transition (step properties). None when the property has none."""
    if kind == "invariant":
        def fn(M, f):
            ants = antecedents(prop_fn(M, f))
            return z3.Or(*ants) if ants else None
        return Target(name, "state", fn)

    def sfn(M, f, g, outs):
        ants = antecedents(prop_fn(M, f, g, outs))
        return z3.Or(*ants) if ants else None
    return Target(name, "step", sfn)


def has_antecedent(model: FormationModel, target: Target) -> bool:
    u = Unrolling(model)
    term = target.fn(model, u.frame(0)) if target.kind == "state" else \
        target.fn(model, u.frame(0), u.frame(1), u.step(0)[1])
    return term is not None


def findings(spec: ir.Spec, reach: dict[str, int | None | str], targets: list[Target], depth: int
             ) -> list[dict]:
    """Spec elements with no witness: each a finding with where it is written."""
    out = []
    for t in targets:
        if reach.get(t.name) is None:
            out.append({"target": t.name, "where": t.where,
                        "message": f"{t.name} is not reached within {depth} steps of the formation model"})
    return out
