"""An unbounded engine that needs no lemma templates: PDR/IC3 by Z3's Spacer over Horn clauses.

The formation model becomes three constrained Horn clauses over one unknown predicate ``Inv``
on the flattened state (both members and both channels)::

    init(s)                                  -> Inv(s)
    Inv(s) and T(s, x, s') and A(s, x)       -> Inv(s')        (x: inputs, A: assumptions)
    Inv(s) and not P(s)                      -> false          (invariant P)
    Inv(s) and T(s, x, s') and A(s, x) and not P(s, x, s') -> false   (step property P)

``sat`` means Spacer found an inductive ``Inv`` that excludes every violation: the property
holds for all depths (base case included: ``Inv`` contains the initial states). ``unsat``
means a violation is reachable (the concrete counterexample then comes from BMC). Anything else
(timeout, ``unknown``) decides nothing. Unlike :func:`.engine.houdini` this needs no candidate
lemmas from the spec, so designs the templates do not anticipate (no epochs, other protocols)
can still be proved.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import z3

from ..semantics.member import MemberEncoding
from .engine import Unrolling
from .formation import FormationModel, Frame


@dataclass
class PDRResult:
    status: str  # 'proved' | 'violated' | 'unknown'
    seconds: float
    detail: str = ""


def state_terms(model: FormationModel, f: Frame) -> list[Any]:
    """Every state variable of a frame, in a fixed order."""
    out: list[Any] = []
    for m in f.members:
        for k in MemberEncoding.STATE_FIELDS:
            v = m[k]
            if isinstance(v, dict):
                out += [v[n] for n in model.enc.var_ids]
            elif isinstance(v, list):
                out += v
            else:
                out.append(v)
    for ch in f.channels:
        for slot in ch:
            out += list(slot)
    return out


def input_terms(f: Frame) -> list[Any]:
    out: list[Any] = []
    for inp in f.inputs:
        for v in inp.values():
            out += list(v.values()) if isinstance(v, dict) else [v]
    for link in f.link:
        out += list(link["deliver"]) + list(link["stay"]) + [link["slot"]]
    return out


def spacer(model: FormationModel, kind: str, prop: Callable, assumptions: tuple[str, ...] | None = None,
           timeout_ms: int = 60000) -> PDRResult:
    """Decide ``prop`` (an invariant ``prop(M, f)`` or a step property ``prop(M, f, g, outs)``)
    for all depths with Spacer."""
    t0 = time.perf_counter()
    u = Unrolling(model)
    f, g = u.frame(0), u.frame(1)
    trans, outs = u.step(0)
    v0, v1 = state_terms(model, f), state_terms(model, g)
    xs = input_terms(f)
    inv = z3.Function(f"Inv_{id(model)}_{kind}", *[v.sort() for v in v0], z3.BoolSort())
    env = z3.And(*model.assumptions(f, assumptions).values())
    s = z3.SolverFor("HORN")
    s.set("timeout", int(timeout_ms))
    s.add(z3.ForAll(v0, z3.Implies(model.init(f), inv(*v0))))
    s.add(z3.ForAll(v0 + v1 + xs, z3.Implies(z3.And(inv(*v0), trans, env), inv(*v1))))
    if kind == "invariant":
        s.add(z3.ForAll(v0, z3.Implies(z3.And(inv(*v0), z3.Not(prop(model, f))), z3.BoolVal(False))))
    else:
        bad = z3.Not(prop(model, f, g, outs))
        s.add(z3.ForAll(v0 + v1 + xs, z3.Implies(z3.And(inv(*v0), trans, env, bad), z3.BoolVal(False))))
    r = s.check()
    seconds = time.perf_counter() - t0
    if r == z3.sat:
        size = _conjuncts(s.model(), inv)
        return PDRResult("proved", seconds, f"inductive invariant of {size} conjuncts")
    if r == z3.unsat:
        return PDRResult("violated", seconds, "a violation is reachable")
    return PDRResult("unknown", seconds, s.reason_unknown() or "unknown")


def _conjuncts(m: z3.ModelRef, inv) -> int:
    try:
        body = m[inv].else_value()
    except Exception:  # an interpretation without else (should not happen for Spacer)
        return 0
    return len(body.children()) if z3.is_and(body) else 1
