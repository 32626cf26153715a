"""Model-checking engines over :class:`~.formation.FormationModel`.

* :func:`bmc` — bounded model checking from the initial state, depth by depth, for a concrete
  counterexample;
* :func:`houdini` — invariant strengthening: from a set of candidate lemmas keep the largest
  subset that holds initially and is inductive (each lemma is preserved by every transition
  from a state satisfying all kept lemmas, under the environment assumptions). Whatever
  survives is proved for ALL depths (1-induction of the conjunction);
* :func:`k_induction` — plain k-induction strengthened with proved lemmas, for properties the
  lemmas alone do not make 1-inductive.

All queries go to Z3's SMT solver (no CHC engine is needed: the strengthening lemmas are
generated from the spec, see :mod:`.lemmas`).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import z3

from .formation import FormationModel, Frame

StatePred = Callable[[FormationModel, Frame], Any]
TransPred = Callable[[FormationModel, Frame, Frame, list], Any]


# Share frames and encoded steps between unrollings of one model (benchmarks/bench_prove.py
# turns it off to measure the gain against the unshared baseline in the same run).
SHARE_UNROLLINGS = True


class Unrolling:
    """Frames 0..n with inputs, and the transition constraints between them (built lazily).

    Frame i's variables are named by i alone, so every unrolling of one model has the same
    terms: they are built once per model and shared (encoding a step is the expensive part of
    a query, far more than solving it).
    """

    def __init__(self, model: FormationModel):
        self.model = model
        cache = getattr(model, "_unrolling_cache", None) if SHARE_UNROLLINGS else None
        if cache is None:
            cache = ([], [], [])
            if SHARE_UNROLLINGS:
                try:
                    model._unrolling_cache = cache  # type: ignore[attr-defined]
                except AttributeError:  # a model that takes no attributes: no sharing
                    pass
        self.frames: list[Frame] = cache[0]
        self.trans: list[Any] = cache[1]
        self.outs: list[list] = cache[2]

    def frame(self, i: int) -> Frame:
        while len(self.frames) <= i:
            j = len(self.frames)
            f = self.model.frame(j)
            self.model.add_inputs(f, j)
            self.frames.append(f)
        return self.frames[i]

    def step(self, i: int):
        """T(frame i, frame i+1) and the outputs of step i."""
        while len(self.trans) <= i:
            j = len(self.trans)
            t, outs = self.model.trans(self.frame(j), self.frame(j + 1))
            self.trans.append(t)
            self.outs.append(outs)
        return self.trans[i], self.outs[i]


@dataclass
class Trace:
    """A counterexample: the model's values at each step (decoded by :mod:`.trace`)."""

    model: Any
    frames: list[Frame]
    length: int
    failing_step: int


@dataclass
class HoudiniResult:
    kept: list[str]
    dropped: dict[str, str]
    seconds: float
    queries: int = 0
    # Under symmetry reduction: the kept candidates' images under permutations of the members
    # that are not candidates themselves (label -> predicate); they are invariants too, and
    # part of the inductive conjunction (a step check from the kept lemmas should assume them).
    images: dict[str, StatePred] = field(default_factory=dict)


def _solver(timeout_ms: int | None) -> z3.Solver:
    s = z3.Solver()
    if timeout_ms:
        s.set("timeout", timeout_ms)
    return s


@dataclass
class BMCResult:
    """The outcome of a bounded search: a counterexample, or the depths it could not decide."""

    trace: Trace | None
    depth: int
    undecided: list[int] = field(default_factory=list)  # depths the solver answered 'unknown'

    @property
    def complete(self) -> bool:
        """No counterexample exists up to ``depth`` (every depth answered unsat)."""
        return self.trace is None and not self.undecided


def bmc_search(model: FormationModel, bad: Callable[[Unrolling, int], Any], depth: int,
               assumptions: tuple[str, ...] | None = None, timeout_ms: int | None = None,
               start: int = 0, progress: Callable[[int], None] | None = None) -> BMCResult:
    """Look for a path from the initial state with ``bad(u, i)`` at some step start <= i <= depth.

    The counterexample found is a shortest one: depths are tried in increasing order.
    """
    u = Unrolling(model)
    s = _solver(timeout_ms)
    s.add(model.init(u.frame(0)))
    undecided: list[int] = []
    for i in range(depth + 1):
        if i > 0:
            t, _ = u.step(i - 1)
            s.add(t)
            s.add(*model.assumptions(u.frame(i - 1), assumptions).values())
        if i >= start:
            if progress:
                progress(i)
            s.push()
            s.add(bad(u, i))
            # ``bad`` may read frame i's inputs and outputs (transition properties); constrain them.
            if len(u.trans) > i:
                s.add(u.trans[i])
                s.add(*model.assumptions(u.frame(i), assumptions).values())
            r = s.check()
            if r == z3.sat:
                # Frames past i+1 may exist (shared with other unrollings) but are unconstrained.
                return BMCResult(Trace(s.model(), u.frames[:i + 2], i + 1, i), depth, undecided)
            if r != z3.unsat:
                undecided.append(i)
            s.pop()
    return BMCResult(None, depth, undecided)


def bmc(model: FormationModel, bad: Callable[[Unrolling, int], Any], depth: int,
        assumptions: tuple[str, ...] | None = None, timeout_ms: int | None = None,
        start: int = 0, progress: Callable[[int], None] | None = None) -> Trace | None:
    """The counterexample of :func:`bmc_search`, if any."""
    return bmc_search(model, bad, depth, assumptions, timeout_ms, start, progress).trace


# Reduce Houdini by the symmetry of identical members (benchmarks/bench_prove_members.py turns
# it off to measure the gain in the same run; tests hold both to the same verdicts).
SYMMETRY = True


def permuted(model: FormationModel, f: Frame, perm: tuple[int, ...]) -> Frame:
    """``f`` with member ``x``'s state at position ``perm[x]``, and each direction (x, y)'s
    channel at (perm[x], perm[y])."""
    members: list[Any] = [None] * len(f.members)
    for x, m in enumerate(f.members):
        members[perm[x]] = m
    index = {d: c for c, d in enumerate(model.directions)}
    channels: list[Any] = [None] * len(f.channels)
    for c, (x, y) in enumerate(model.directions):
        channels[index[(perm[x], perm[y])]] = f.channels[c]
    return Frame(members, channels)


def _image(pred: StatePred, perm: tuple[int, ...]) -> StatePred:
    """``pred`` read on the frame permuted by ``perm``: its image under that permutation."""
    def image(M: FormationModel, f: Frame) -> Any:
        return pred(M, permuted(M, f, perm))
    return image


def _orbits(model: FormationModel, candidates: dict[str, StatePred]) -> dict[str, list[tuple[str, StatePred]]]:
    """Candidates grouped into orbits of the members' symmetric group: a per-member or
    per-direction template's instances form one orbit; a ``formation.*`` lemma is its own; any
    other candidate (a property) is completed by its images, the predicate on permuted frames.
    Sound because the formation is symmetric: N copies of one member definition, one channel
    per ordered pair with the same link constraints, an initial state and assumptions that
    treat every member alike (the peer a step is about is an input, any remote). A candidate
    found equal to its images (the counts of ``formation.*``, most properties) is its own
    orbit; for one that is not, all N! - 1 images join the premise."""
    import itertools

    from . import lemmas

    groups: dict[str, list[tuple[str, StatePred]]] = {}
    n = model.n
    perms = [p for p in itertools.permutations(range(n)) if p != tuple(range(n))]
    # The symmetric group is generated by a swap and a rotation: a predicate equal to its
    # images under both is equal to all its images (one state query each, no transition).
    generators = [(1, 0, *range(2, n)), (*range(1, n), 0)] if n > 2 else [(1, 0)]
    f = model.frame(0)
    solver = _solver(10000)
    for name, pred in candidates.items():
        key = lemmas.orbit_key(name)
        if key is not None:
            groups.setdefault(key, []).append((name, pred))
            continue
        term = pred(model, f)
        symmetric = True
        for g in generators:
            solver.push()
            solver.add(term != pred(model, permuted(model, f, g)))
            symmetric = solver.check() == z3.unsat
            solver.pop()
            if not symmetric:
                break
        images = [] if symmetric else [(f"{name}@{''.join(map(str, p))}", _image(pred, p)) for p in perms]
        groups[name] = [(name, pred), *images]
    return groups


def houdini(model: FormationModel, candidates: dict[str, StatePred],
            assumptions: tuple[str, ...] | None = None, timeout_ms: int | None = 60000) -> HoudiniResult:
    """The largest inductive subset of ``candidates`` (names kept, and why the others fell).

    On a model whose members are interchangeable (``model.symmetric``) the candidates are
    closed under the permutations of the members and checked one representative per orbit:
    under a premise that is itself closed under the permutations, a candidate is preserved by
    every step exactly when each of its images is. An orbit is kept or dropped whole."""
    t0 = time.perf_counter()
    if SYMMETRY and getattr(model, "symmetric", False):
        groups = _orbits(model, candidates)
    else:
        groups = {name: [(name, pred)] for name, pred in candidates.items()}
    u = Unrolling(model)
    f, g = u.frame(0), u.frame(1)
    trans, _ = u.step(0)
    preds_f = {k: [p(model, f) for _, p in members] for k, members in groups.items()}
    preds_g = {k: [p(model, g) for _, p in members] for k, members in groups.items()}
    kept = set(groups)
    dropped: dict[str, str] = {}

    def drop(key: str, why: str) -> None:
        kept.discard(key)
        for name, _ in groups[key]:
            if name in candidates:
                dropped[name] = why

    queries = 0
    init = _solver(timeout_ms)
    init.add(model.init(f))
    for key in list(kept):
        queries += 1
        init.push()
        init.add(z3.Not(preds_f[key][0]))
        if init.check() != z3.unsat:
            drop(key, "does not hold initially")
        init.pop()
    step = _solver(timeout_ms)
    step.add(trans)
    step.add(*model.assumptions(f, assumptions).values())
    # Each pass checks every kept orbit under the conjunction kept at the start of the pass. A
    # candidate that fails there fails under any weaker conjunction too, so it is dropped at
    # once - and so is every other candidate the same counterexample step falsifies (read off
    # its model, no query). Passes repeat until one drops nothing: what is left is inductive
    # relative to itself, the same largest inductive subset as one drop per pass.
    changed = True
    while changed:
        changed = False
        step.push()
        step.add(*[t for key in kept for t in preds_f[key]])
        for key in list(kept):
            if key not in kept:
                continue
            queries += 1
            step.push()
            step.add(z3.Not(preds_g[key][0]))
            r = step.check()
            if r == z3.sat:
                m = step.model()
                for other in list(kept):
                    if other != key and any(z3.is_false(m.eval(t, model_completion=True)) for t in preds_g[other]):
                        drop(other, "not inductive")
            step.pop()
            if r != z3.unsat:
                drop(key, "not inductive" if r == z3.sat else f"solver: {r}")
                changed = True
        step.pop()
    names = [n for n in candidates if n not in dropped]
    images = {label: pred for key in kept for label, pred in groups[key] if label not in candidates}
    return HoudiniResult(names, dropped, time.perf_counter() - t0, queries, images)


def check_step(model: FormationModel, invariants: dict[str, StatePred], prop: TransPred,
               assumptions: tuple[str, ...] | None = None, timeout_ms: int | None = 60000,
               track: bool = False):
    """Is ``prop(f, g, outs)`` true on every transition from a state satisfying ``invariants``?

    Returns (z3 result, model or unsat core of tracked assumption names).
    """
    u = Unrolling(model)
    f, g = u.frame(0), u.frame(1)
    trans, outs = u.step(0)
    s = _solver(timeout_ms)
    s.add(trans)
    s.add(*[p(model, f) for p in invariants.values()])
    named = model.assumptions(f, assumptions)
    if track:
        for name, a in named.items():
            s.assert_and_track(a, name)
    else:
        s.add(*named.values())
    s.add(z3.Not(prop(model, f, g, outs)))
    r = s.check()
    if r == z3.sat:
        return r, Trace(s.model(), u.frames[:2], 2, 0)
    if r == z3.unsat and track:
        return r, sorted(str(c) for c in s.unsat_core())
    return r, None


class StepSolver:
    """:func:`check_step` for many properties against one set of invariants and assumptions:
    the transition, invariants and assumptions are asserted once; each property is one
    push/check/pop."""

    def __init__(self, model: FormationModel, invariants: dict[str, StatePred],
                 assumptions: tuple[str, ...] | None = None, timeout_ms: int | None = 60000):
        self.model = model
        u = Unrolling(model)
        self.f, self.g = u.frame(0), u.frame(1)
        trans, self.outs = u.step(0)
        self.s = _solver(timeout_ms)
        self.s.add(trans)
        self.s.add(*[p(model, self.f) for p in invariants.values()])
        self.s.add(*model.assumptions(self.f, assumptions).values())

    def check_prop(self, prop: TransPred):
        self.s.push()
        self.s.add(z3.Not(prop(self.model, self.f, self.g, self.outs)))
        r = self.s.check()
        self.s.pop()
        return r


@dataclass
class KInduction:
    """A k-induction verdict: ``k`` when both cases hold, else which case failed."""

    k: int | None
    base_violation: Trace | None = None  # a counterexample of length < k from the initial states
    reason: str = ""


def k_induction(model: FormationModel, invariants: dict[str, StatePred], prop: StatePred,
                k_max: int, assumptions: tuple[str, ...] | None = None,
                timeout_ms: int | None = 60000) -> KInduction:
    """Smallest k <= k_max for which ``prop`` is k-inductive relative to ``invariants`` AND holds on
    every path of fewer than k steps from the initial states (the base case).

    Step case alone proves nothing: the constant ``False`` is 1-inductive (no state satisfies
    it, so no successor violates it). The base case is checked by BMC from ``model.init`` under
    the same assumptions before ``k`` is returned; a base-case failure is a real counterexample.
    ``invariants`` must be proved invariants (Houdini's survivors): they only strengthen the
    step case.
    """
    for k in range(1, k_max + 1):
        u = Unrolling(model)
        s = _solver(timeout_ms)
        for i in range(k):
            t, _ = u.step(i)
            s.add(t)
            s.add(*model.assumptions(u.frame(i), assumptions).values())
            s.add(*[p(model, u.frame(i)) for p in invariants.values()])
            s.add(prop(model, u.frame(i)))
        s.add(z3.Not(prop(model, u.frame(k))))
        r = s.check()
        if r != z3.unsat:
            continue
        # Base case: no path from the initial states violates prop at depth < k.
        bad = lambda uu, i: z3.Not(prop(model, uu.frame(i)))  # noqa: E731
        base = bmc_search(model, bad, k - 1, assumptions, timeout_ms)
        if base.trace is not None:
            return KInduction(None, base.trace, f"base case fails at depth {base.trace.failing_step}")
        if not base.complete:
            return KInduction(None, None, f"base case undecided at depth {base.undecided[0]} (solver)")
        return KInduction(k)
    return KInduction(None, None, f"not k-inductive for k <= {k_max}")
