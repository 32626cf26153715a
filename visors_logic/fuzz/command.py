"""``visors-logic fuzz``: drive the spec's runtime agents over a faulty ISL and check the properties."""
from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import EXIT_BAD_INPUT as EXIT_INVALID  # noqa: F401
from ..errors import EXIT_OK


def register(sub) -> None:
    p = sub.add_parser(
        "fuzz", help="fuzz the spec's runtime agents over a faulty link against the named properties "
                     "(exit 0 none violated, 1 violated, 2 invalid)")
    p.add_argument("spec_dir", type=Path)
    p.add_argument("--examples", type=int, default=200, metavar="N", help="runs to try (default 200)")
    p.add_argument("--steps", type=int, default=50, metavar="N",
                   help="rules per run; one rule may tick up to 301 s (default 50)")
    p.add_argument("--seed", type=int, help="seed for a repeatable campaign (default: random, reported)")
    p.add_argument("--only", nargs="+", metavar="NAME",
                   help="check only these properties (a prefix such as 'formation' selects a group)")
    p.add_argument("--drop-assumption", action="append", default=[], metavar="NAME",
                   help="do not enforce this environment assumption (repeatable)")
    p.add_argument("--role-bound", type=int, default=None, metavar="N",
                   help="role messages each ISL direction holds (default: the spec's link capacity, "
                        "as prove --bound)")
    p.add_argument("--shrink-time", type=float, default=20.0, metavar="S",
                   help="seconds to spend shrinking a failure (default 20)")
    p.add_argument("--save", type=Path, metavar="FILE", help="write a violation's trace as a scenario YAML")
    p.add_argument("--json", action="store_true", help="print a JSON report")
    p.add_argument("--junit", type=Path, metavar="FILE",
                   help="also write JUnit XML: one test case per property checked (the violated one fails)")
    p.add_argument("--list", action="store_true", help="list the properties and assumptions and exit")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..errors import UsageError, outcome
    from ..spec.load import load_spec

    spec = load_spec(args.spec_dir)
    try:
        import hypothesis  # noqa: F401
    except ImportError:
        raise UsageError("visors-logic fuzz needs hypothesis: pip install 'hypothesis>=6.100'") from None
    from ..runtime.step import RuntimeBuildError
    from . import assumptions as A
    from . import report
    from .harness import FuzzSetupError
    from .properties import catalogue
    from .runner import FuzzOptions, resolve, run_fuzz

    props_all = catalogue(spec)
    if args.list:
        for prop in props_all:
            print(f"{prop.name:40} {prop.kind:9} {prop.text}")
        print("droppable assumptions: " + ", ".join(A.droppable(spec)))
        return EXIT_OK
    role_bound = spec.link.capacity if args.role_bound is None else args.role_bound
    if args.examples < 1 or args.steps < 1 or role_bound < 1 or not 0 <= args.shrink_time < float("inf"):
        raise UsageError("--examples, --steps and --role-bound must be >= 1, --shrink-time >= 0")
    opts = FuzzOptions(examples=args.examples, steps=args.steps, seed=args.seed, only=args.only,
                       drop=tuple(args.drop_assumption), role_bound=role_bound,
                       shrink_seconds=args.shrink_time)
    try:
        resolve(spec, opts)
    except KeyError as exc:
        name = exc.args[0]
        if any(p.name == name or p.name.startswith(name.rstrip("*.") + ".") for p in props_all):
            raise
        if name in (args.only or []):
            names = ", ".join(p.name for p in props_all)
            raise UsageError(f"unknown property {name!r}; the fuzzer checks: {names}") from None
        declared = [a.id for a in spec.assumptions]
        why = "is not enforced by the fuzzer" if name in declared else "is not an assumption of this spec"
        raise UsageError(f"assumption {name!r} {why}; droppable: "
                         f"{', '.join(A.droppable(spec)) or 'none'}") from None

    from ..console import progress_reporter

    progress = progress_reporter()  # a live line on a terminal, a line every few s otherwise
    try:
        result = run_fuzz(spec, opts, str(args.spec_dir), None if progress.quiet else progress)
    except (FuzzSetupError, RuntimeBuildError) as exc:
        raise UsageError(str(exc)) from None
    progress.done()
    if args.save and not result.passed and result.trace:
        import yaml

        args.save.parent.mkdir(parents=True, exist_ok=True)
        doc = report.scenario(result)
        # The spec path relative to the saved file: sim resolves it against the file, not the cwd.
        doc["spec"] = os.path.relpath(Path(args.spec_dir).resolve(), args.save.resolve().parent)
        args.save.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
        print(f"counterexample scenario: {args.save}", file=sys.stderr)
    print(report.to_json(result) if args.json else report.to_text(result))
    if args.junit:
        _write_junit(args.junit, spec, result)
    return outcome(result.passed)


def _write_junit(out: Path, spec, result) -> None:
    """One <testcase> per property the campaign checked (visors_logic/junit.py), at the
    property's entry in properties.yaml (or the spec element a built-in check is about)."""
    from ..junit import Case, Suite, to_xml
    from ..sarif import property_location

    where = {d.id: str(d.loc) for d in spec.properties}
    v = result.violation
    cases = []
    for name in result.properties:
        loc = property_location(spec, name, where.get(name, ""))
        failure = None
        if v is not None and v.property == name:
            failure = ("violated", v.message, f"step {v.step}" + (f", member {v.member}" if v.member else "")
                       + f": {v.message}")
        share = result.seconds / max(1, len(result.properties))  # one campaign checks them all together
        cases.append(Case(name, result.spec, share, loc.file, loc.line, failure,
                          stdout=f"{result.examples} examples, {result.ticks} ticks, seed {result.seed}"))
    suite = Suite(f"fuzz {result.spec}", cases, package="fuzz",
                  properties={"seed": str(result.seed), "examples": str(result.examples),
                              "assumptions": ", ".join(result.in_force), "dropped": ", ".join(result.dropped)})
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(to_xml([suite]), encoding="utf-8")
