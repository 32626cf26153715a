"""Run the named properties on a spec and produce verdicts (``visors-logic prove``).

For the formation properties the procedure is:

1. **Houdini** over the spec-generated candidate lemmas plus every invariant property; the
   surviving conjunction holds initially and is inductive, so each surviving property is
   *proved for all depths* (method ``houdini+1-induction``).
2. An invariant that did not survive is tried by k-induction, its step case strengthened with
   the proved lemmas and its base case checked by BMC from the initial states to depth k-1
   (without the base case the constant ``false`` would be "proved": no state satisfies it, so
   no step leaves it); ``proved`` by ``k-induction`` only when both hold. Otherwise BMC
   searches to ``bmc_depth`` for a shortest counterexample (``violated``); when none exists the
   verdict is ``bounded`` to that depth, and ``unknown`` when the solver left a depth undecided.
3. A step property is checked on one transition from any state satisfying the proved lemmas
   (``proved`` by ``step-check``); if that fails, BMC looks for a reachable violation.
4. **Assumptions**: the unsat core of the final inductive check (with each environment
   assumption as a tracked literal) names the assumptions the proof used; each is then dropped
   in turn, the proof redone, and where the property is no longer proved BMC searches for the
   counterexample that shows why the assumption is needed.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import z3

from ..spec import ir
from . import engine, lemmas, trace
from .formation import FormationModel, Frame
from .properties import PROPERTIES, Property, catalogue

Progress = Callable[[str], None]


def _inv(p: Property) -> Callable[[FormationModel, Frame], Any]:
    """The predicate of an ``invariant`` property (its kind guarantees one)."""
    assert p.invariant is not None, p.name
    return p.invariant


def _step_of(p: Property) -> Callable[[FormationModel, Frame, Frame, list], Any]:
    """The relation of a ``step`` property (its kind guarantees one)."""
    assert p.step is not None, p.name
    return p.step


@dataclass
class Result:
    name: str
    status: str  # proved | violated | bounded | unknown
    method: str
    depth: int | None
    seconds: float
    text: str
    assumptions: list[str] = field(default_factory=list)
    assumption_checks: list[dict] = field(default_factory=list)
    counterexample: dict | None = None
    detail: str = ""
    # Non-vacuity of a proved property with premises (A implies B): the first step at which
    # some premise holds on a reachable state/transition, or None when none does within the
    # search depth ("vacuous" is then reported). Absent for properties without premises.
    vacuity: dict | None = None
    # What each engine said: [{"engine", "verdict", "seconds", "detail"}].
    engines: list[dict] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"name": self.name, "status": self.status, "method": self.method,
                "depth": self.depth, "seconds": round(self.seconds, 4), "text": self.text,
                "assumptions": self.assumptions, "assumption_checks": self.assumption_checks,
                "counterexample": self.counterexample, "detail": self.detail,
                "vacuity": self.vacuity, "engines": self.engines}


@dataclass
class Options:
    bound: int = 2            # channel slots per direction
    bmc_depth: int = 8        # counterexample search depth
    k_max: int = 3            # k-induction limit for invariants Houdini does not prove
    assumption_checks: bool = True
    timeout_ms: int = 120000
    engines: tuple[str, ...] = ("houdini", "spacer")  # unbounded engines, tried in this order
    all_engines: bool = False  # run every engine on every property and record each verdict
    spacer_timeout_ms: int = 60000
    vacuity: bool = True      # search a witness of each proved property's premises
    witness_depth: int = 8    # depth of that search and of the reachability report


def select(only: list[str] | None, catalogue=PROPERTIES) -> list:
    """Properties by name or group prefix (``formation`` selects ``formation.*``); KeyError for
    a name that selects nothing. Shared by prove and fuzz (``catalogue``)."""
    if not only:
        return list(catalogue)
    chosen = []
    for name in only:
        matches = [p for p in catalogue if p.name == name or p.name.startswith(name.rstrip("*.") + ".")]
        if not matches:
            raise KeyError(name)
        chosen += [p for p in matches if p not in chosen]
    return chosen


class Prover:
    def __init__(self, spec: ir.Spec, options: Options | None = None, progress: Progress | None = None):
        self.spec = spec
        self.opt = options or Options()
        self.progress = progress or (lambda msg: None)
        self.model = FormationModel(spec, bound=self.opt.bound)
        self.candidates = lemmas.candidates(self.model)
        self.catalogue = catalogue(spec)
        # Every invariant property is also a Houdini candidate: proving them together lets each
        # strengthen the others.
        self.property_candidates = {f"P:{p.name}": _inv(p) for p in self.catalogue
                                    if p.kind == "invariant"}
        self._houdini: dict[tuple[str, ...], engine.HoudiniResult] = {}
        self._witnesses: dict[str, list[engine.Trace]] = {}  # dropped assumption -> traces found
        self._step_solvers: dict[tuple, engine.StepSolver] = {}

    # ---------------------------------------------------------------- the run
    def run(self, props: list[Property]) -> list[Result]:
        results = self._run(props)
        if self.opt.vacuity:
            self._vacuity(props, results)
        return results

    def _vacuity(self, props: list[Property], results: list[Result]) -> None:
        """Kind 2's non-vacuity check: for every proved property with premises, a reachable
        state (or step) where a premise holds. All properties in one incremental search."""
        from . import reach
        targets = {}
        for p, r in zip(props, results):
            if r.status != "proved" or p.kind == "table":
                continue
            t = reach.antecedent_target(p.name, p.kind, p.invariant if p.kind == "invariant" else p.step)
            if t is not None and reach.has_antecedent(self.model, t):
                targets[p.name] = t
        if not targets:
            return
        self.progress(f"non-vacuity of {len(targets)} properties ...")
        found = reach.search(self.model, list(targets.values()), self.opt.witness_depth,
                             self.model.assumption_ids, self.opt.timeout_ms)
        for r in results:
            if r.name in found:
                k = found[r.name]
                r.vacuity = {"witnessed": isinstance(k, int), "step": k if isinstance(k, int) else None,
                             "depth": self.opt.witness_depth, "unknown": k == "unknown",
                             "on": targets[r.name].kind}

    def reachability(self) -> dict:
        """Which modes, roles, regimes and L2 rows the formation model reaches (a running
        member holds it, an executed FR call fires the row) within ``witness_depth`` steps;
        what is not reached is a finding with where it is written."""
        from . import reach
        targets = reach.spec_targets(self.model)
        found = reach.search(self.model, targets, self.opt.witness_depth, self.model.assumption_ids,
                             self.opt.timeout_ms)
        return {"depth": self.opt.witness_depth,
                "reached": {t.name: found[t.name] for t in targets},
                "findings": reach.findings(self.spec, found, targets, self.opt.witness_depth)}

    def _run(self, props: list[Property]) -> list[Result]:
        results = []
        for p in props:
            self.progress(f"{p.name} ...")
            t0 = time.perf_counter()
            if p.kind == "table":
                r = self._table(p)
            elif p.kind == "invariant":
                r = self._invariant(p)
            else:
                r = self._step(p)
            r.seconds = time.perf_counter() - t0
            self.progress(f"{p.name}: {r.status} ({r.seconds:.2f} s)")
            results.append(r)
        return results

    def _table(self, p: Property) -> Result:
        assert p.check is not None, p.name  # a 'table' property has its check
        verdict = p.check(self.spec)
        if verdict.holds:
            return Result(p.name, "proved", "z3-table", None, 0.0, p.text)
        return Result(p.name, "violated", "z3-table", None, 0.0, p.text,
                      counterexample={"table": verdict.witness}, detail=verdict.detail)

    # ---------------------------------------------------------------- invariants
    def houdini(self, assumptions: tuple[str, ...]) -> engine.HoudiniResult:
        if assumptions not in self._houdini:
            cands = {**self.candidates, **self.property_candidates}
            self._houdini[assumptions] = engine.houdini(self.model, cands, assumptions, self.opt.timeout_ms)
        return self._houdini[assumptions]

    def proved_lemmas(self, assumptions: tuple[str, ...]) -> dict:
        h = self.houdini(assumptions)
        cands = {**self.candidates, **self.property_candidates}
        return {**{n: cands[n] for n in h.kept}, **h.images}

    def _step_solver(self, assumptions: tuple[str, ...], kept: dict) -> engine.StepSolver:
        """One incremental solver per assumption set for every one-step check (the transition,
        the proved lemmas and the assumptions are asserted once)."""
        key = (assumptions, tuple(kept))
        if key not in self._step_solvers:
            self._step_solvers[key] = engine.StepSolver(self.model, kept, assumptions, self.opt.timeout_ms)
        return self._step_solvers[key]

    def _proves(self, p: Property, assumptions: tuple[str, ...]) -> str | None:
        """The method by which ``p`` is proved under ``assumptions``, or None."""
        kept = self.proved_lemmas(assumptions)
        if p.kind == "invariant":
            if f"P:{p.name}" in kept:
                return f"houdini+1-induction ({len(kept)} lemmas)"
            ki = engine.k_induction(self.model, kept, _inv(p), self.opt.k_max, assumptions,
                                    self.opt.timeout_ms)
            return (f"k-induction (k={ki.k}, base case to depth {ki.k - 1}, {len(kept)} lemmas)"
                    if ki.k else None)
        r = self._step_solver(assumptions, kept).check_prop(_step_of(p))
        return f"step-check under {len(kept)} proved lemmas" if r == z3.unsat else None

    def _invariant(self, p: Property) -> Result:
        bad = lambda u, i: z3.Not(_inv(p)(self.model, u.frame(i)))  # noqa: E731
        return self._decide(p, bad)

    def _step(self, p: Property) -> Result:
        return self._decide(p, self._step_bad(p))

    def _decide(self, p: Property, bad) -> Result:
        """Houdini (with k-induction), then BMC for a counterexample, then Spacer: the first
        complete argument wins; with ``all_engines`` every engine runs and a disagreement
        between them is reported as ``unknown`` (it would be a bug in one of them)."""
        full = self.model.assumption_ids
        runs: list[dict] = []
        method = None
        t0 = time.perf_counter()
        if "houdini" in self.opt.engines:
            method = self._proves(p, full)
            runs.append({"engine": "houdini", "verdict": "proved" if method else "not proved",
                         "seconds": round(time.perf_counter() - t0, 4), "detail": method or ""})
        spacer = None
        found: Result | None = None
        if not method:
            # A counterexample first: it is cheap, and a trace is what a user needs.
            found = self._search(p, bad)
        if "spacer" in self.opt.engines and (self.opt.all_engines or (found and found.status != "violated")):
            spacer = self._spacer(p)
            runs.append({"engine": "spacer", "verdict": spacer.status, "seconds": round(spacer.seconds, 4),
                         "detail": spacer.detail})
        if method:
            r = self._with_assumptions(Result(p.name, "proved", method, None, 0.0, p.text), p)
        elif spacer is not None and spacer.status == "proved" and found and found.status != "violated":
            r = Result(p.name, "proved", f"spacer (PDR, {spacer.detail})", None, 0.0, p.text,
                       assumptions=list(full),
                       detail="proved by Spacer without lemma templates; assumptions: all in force")
        else:
            assert found is not None
            r = found
            if r.status in ("bounded", "unknown") and spacer is not None and spacer.status == "violated":
                where = "beyond the BMC depth" if r.status == "bounded" else "(BMC undecided) within or beyond depth"
                r = Result(p.name, "violated", "spacer (PDR)", None, 0.0, p.text,
                           detail=f"Spacer: a violation is reachable {where} "
                                  f"{self.opt.bmc_depth}; raise --bmc-depth for the trace")
            elif r.status == "bounded" and spacer is not None:
                r.detail += f"; Spacer: {spacer.status} ({spacer.detail})"
        verdicts = {x["verdict"] for x in runs if x["verdict"] in ("proved", "violated")}
        if r.status == "violated":
            verdicts.add("violated")
        if len(verdicts) > 1:
            r = Result(p.name, "unknown", "engines disagree", None, 0.0, p.text,
                       detail="; ".join(f"{x['engine']}: {x['verdict']}" for x in runs)
                       + f"; final: {r.status} by {r.method}. This is a bug: please report it.")
        r.engines = runs
        return r

    def _spacer(self, p: Property):
        from .pdr import spacer
        self.progress(f"{p.name}: Spacer (PDR) ...")
        fn = _inv(p) if p.kind == "invariant" else _step_of(p)
        return spacer(self.model, p.kind, fn, self.model.assumption_ids, self.opt.spacer_timeout_ms)

    def _step_bad(self, p: Property):
        def bad(u, i):
            t, outs = u.step(i)
            return z3.Not(_step_of(p)(self.model, u.frame(i), u.frame(i + 1), outs))
        return bad

    def _search(self, p: Property, bad) -> Result:
        depth = self.opt.bmc_depth
        found = engine.bmc_search(self.model, bad, depth, self.model.assumption_ids, self.opt.timeout_ms,
                                  progress=lambda i: self.progress(f"{p.name}: BMC depth {i}"))
        tr = found.trace
        if tr is not None:
            if p.kind == "step":
                tr.length = tr.failing_step + 2
            cex = trace.decode(self.model, tr)
            return Result(p.name, "violated", "bmc", tr.failing_step, 0.0, p.text, counterexample=cex,
                          detail=f"counterexample of {tr.failing_step} steps")
        if not found.complete:
            return Result(p.name, "unknown", "bmc", None, 0.0, p.text,
                          detail=f"the solver could not decide depth {found.undecided[0]}; "
                                 "neither proved nor refuted")
        return Result(p.name, "bounded", "bmc", depth, 0.0, p.text,
                      detail=f"no counterexample up to depth {depth}; not proved for all depths")

    # ---------------------------------------------------------------- assumptions
    def _core(self, p: Property) -> list[str]:
        """Assumptions in the unsat core of the final inductive check for ``p``."""
        full = self.model.assumption_ids
        kept = self.proved_lemmas(full)
        if p.kind == "invariant":
            def conj(M, f, g, outs):
                return z3.And(*[pred(M, g) for pred in kept.values()])
        else:
            conj = _step_of(p)
        r, core = engine.check_step(self.model, kept, conj, full, self.opt.timeout_ms, track=True)
        return core if r == z3.unsat else list(full)

    def _with_assumptions(self, result: Result, p: Property) -> Result:
        core = self._core(p)
        needed: list[str] = []
        checks: list[dict[str, Any]] = []
        for a in core:
            rest = tuple(x for x in self.model.assumption_ids if x != a)
            if not self.opt.assumption_checks:
                needed.append(a)
                continue
            # Cheapest first: Houdini's (cached) lemmas, then a counterexample (an assumption is
            # usually needed), and k-induction only when neither decides.
            houdini_only = p.kind == "invariant" and f"P:{p.name}" in self.proved_lemmas(rest)
            if houdini_only or (p.kind == "step" and self._proves(p, rest)):
                checks.append({"dropped": a, "result": "still proved"})
                continue
            tr = self._reuse_witness(a, p)
            if tr is None:
                bad = (lambda u, i: z3.Not(_inv(p)(self.model, u.frame(i)))) if p.kind == "invariant" \
                    else self._step_bad(p)
                tr = engine.bmc(self.model, bad, self.opt.bmc_depth, rest, self.opt.timeout_ms)
                if tr is not None and p.kind == "invariant":
                    self._witnesses.setdefault(a, []).append(tr)
            if tr is None and p.kind == "invariant" and self._proves(p, rest):
                checks.append({"dropped": a, "result": "still proved"})
                continue
            needed.append(a)
            if tr is None:
                checks.append({"dropped": a, "result": "not proved",
                               "counterexample": None,
                               "detail": f"no counterexample up to depth {self.opt.bmc_depth}"})
            else:
                if p.kind == "step":
                    tr.length = tr.failing_step + 2
                checks.append({"dropped": a, "result": "violated", "steps": tr.failing_step,
                               "counterexample": trace.decode(self.model, tr)})
        result.assumptions = needed
        result.assumption_checks = checks
        return result


    def _reuse_witness(self, dropped: str, p: Property) -> engine.Trace | None:
        """A counterexample already found without ``dropped`` that also violates ``p``."""
        if p.kind != "invariant":
            return None
        for tr in self._witnesses.get(dropped, ()):
            for i in range(tr.length):
                if z3.is_false(tr.model.eval(_inv(p)(self.model, tr.frames[i]), model_completion=True)):
                    return engine.Trace(tr.model, tr.frames, i + 1, i)
        return None


def prove(spec: ir.Spec, only: list[str] | None = None, options: Options | None = None,
          progress: Progress | None = None) -> list[Result]:
    prover = Prover(spec, options, progress)
    return prover.run(select(only, prover.catalogue))
