"""``visors-logic sim SCENARIO... [--spec DIR] [--plot DIR] [--json] [--out FILE]``.

Runs each scenario (or replays a prove counterexample), prints one pass/fail line per
expectation, saves results (JSON + .npz arrays) and optional PNG plots. Exit 0 when every
expectation passes, 1 when some fail, 2 when a scenario or the spec is invalid or missing.

The spec of a scenario is ``--spec``, else the scenario's ``spec:`` key resolved against the
scenario file's directory, else the nearest ``spec/visors`` in the scenario's directory or one
above it (``scenarios/visors/x.yaml`` -> ``spec/visors``); never the current directory.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from ..errors import EXIT_OK, Diagnostic, Location, MissingFile, ScenarioError, outcome

DEFAULT_SPEC = Path("spec/visors")  # looked up from the scenario's directory upwards


def register(sub) -> None:
    p = sub.add_parser("sim", help="simulate scenarios with the verified logic in the loop")
    p.add_argument("scenarios", nargs="+", type=Path, metavar="SCENARIO")
    p.add_argument("--spec", type=Path, default=None, metavar="SPEC_DIR",
                   help="spec directory (default: the scenario's spec: key, relative to the "
                        "scenario file, else the nearest spec/visors above the scenario)")
    p.add_argument("--plot", type=Path, default=None, metavar="DIR", help="write PNG plots here")
    p.add_argument("--dynamics", choices=("truth", "roe"), default=None,
                   help="override every scenario's plant: truth (ECI, J2 + drag) or roe (the GNC's model)")
    p.add_argument("--every-second", action="store_true",
                   help="tick both agents every second instead of stepping on events (the reference)")
    p.add_argument("--json", action="store_true", help="print a JSON report on stdout")
    p.add_argument("--junit", type=Path, default=None, metavar="FILE",
                   help="also write JUnit XML: a test suite per scenario, a test case per check")
    p.add_argument("--out", type=Path, default=None, metavar="FILE",
                   help="results JSON (arrays go to FILE with .npz); default sim-results/<name>.json")
    p.add_argument("--check", action="store_true",
                   help="only validate the scenarios (and their specs) and run nothing: exit 0 "
                        "valid, 2 invalid")
    p.set_defaults(func=cmd_sim)


def _progress(name: str):
    from ..console import fraction_reporter

    return fraction_reporter(name)


def resolve_spec(scenario: Path, declared, override=None) -> Path:
    """The spec directory a scenario runs against (see the module docstring)."""
    if override is not None:
        return Path(override)
    if declared:
        where = Path(str(declared))
        if where.is_absolute():
            return where
        beside = scenario.parent / where
        if beside.exists():
            return beside
        # Traces saved by prove/fuzz before paths were written relative to the trace hold the
        # path as typed on the command line; accept it only when the scenario cannot mean
        # anything else, and say so.
        if where.is_dir():
            print(f"visors-logic: warning: {scenario}: spec {str(declared)!r} is not found next to "
                  f"the scenario; using {where} from the current directory (write the path "
                  "relative to the scenario file)", file=sys.stderr)
            return where
        raise MissingFile([Diagnostic(Location(str(scenario)), f"the scenario's spec {str(declared)!r} "
                                      f"is not found (looked for {beside})",
                                      "write 'spec:' relative to the scenario file, or pass --spec")],
                          "scenario")
    for folder in (scenario.resolve().parent, *scenario.resolve().parents):
        candidate = folder / DEFAULT_SPEC
        if candidate.is_dir():
            return candidate
    raise ScenarioError([Diagnostic(Location(str(scenario)), "the scenario names no spec and there "
                                    "is no spec/visors at or above its directory",
                                    "add 'spec: PATH' to the scenario (relative to it) or pass "
                                    "--spec DIR")])


def cmd_sim(args) -> int:
    from ..fleet.command import run_paths, split  # kind: fleet scenarios (seed 002) run there
    fleet, args.scenarios = split(list(args.scenarios))
    if fleet:
        if args.scenarios:
            from ..errors import UsageError
            raise UsageError("fleet scenarios (kind: fleet) and VISORS scenarios go in separate sim runs")
        return run_paths(fleet, json_out=args.json, check=args.check, out=args.out,
                         quiet=bool(getattr(args, "quiet", False)))
    from ..spec.load import load_spec
    from .scenario import load_scenario, read_document

    specs = {}

    def spec_for(path: Path, declared):
        where = resolve_spec(path, declared, args.spec)
        key = str(where)
        if key not in specs:
            specs[key] = load_spec(where)
        return specs[key]

    # validate everything first: an invalid scenario exits 2 before any run, and every
    # scenario's problems are reported together (a spec's errors are reported once)
    from ..errors import SpecError
    from .scenario import check_trace

    jobs: list[tuple[str, Path, Any, Any]] = []
    problems: list[Diagnostic] = []
    spec_problems: list[Diagnostic] = []
    for path in args.scenarios:
        try:
            doc = read_document(path)
            try:
                spec = spec_for(path, doc.get("spec"))
            except SpecError as exc:
                if exc.subject != "spec":
                    raise
                # the spec itself: its errors are reported once, however many scenarios use it
                spec_problems.extend(d for d in exc.diagnostics if d not in spec_problems)
                continue
            if doc.get("source") in ("prove", "fuzz"):
                check_trace(doc, spec)
                jobs.append(("replay", path, spec, None))
            else:
                jobs.append(("sim", path, spec, load_scenario(path, spec)))
        except SpecError as exc:  # this scenario (or its file) is invalid
            problems.extend(exc.diagnostics)
    if spec_problems:
        raise SpecError(spec_problems + problems)
    if problems:
        files = {d.location.file for d in problems}
        raise ScenarioError(problems, "scenarios" if len(files) > 1 else "scenario")
    if args.check:
        if not getattr(args, "quiet", False):
            for kind, path, spec, _ in jobs:
                what = "trace" if kind == "replay" else "scenario"
                print(f"{path}: {what} is valid (spec {spec.name!r})")
        return EXIT_OK
    # the simulation's heavy modules only once every input is known to be valid: a bad input
    # is refused in a fraction of a second
    from . import results as R
    from .engine import run_scenario
    from .replay import replay

    report, ok = [], True
    # With --json stdout holds exactly one JSON document; the PASS/FAIL lines go to stderr.
    text_out = sys.stderr if args.json else sys.stdout
    for kind, path, spec, sc in jobs:
        if kind == "replay":
            r = replay(path, spec)
            passed = r["reproduced"]
            print(f"{'PASS' if passed else 'FAIL'}  {r['name']}: replay of prove counterexample to "
                  f"{r['property']} ({len(r['trace'])} steps) reproduces the proof's trace", file=text_out)
            for m in r["mismatches"]:
                print(f"        {m}", file=text_out)
            report.append({"scenario": r["name"], "kind": "replay", "passed": passed, **r})
            ok &= passed
            continue
        result = run_scenario(sc, spec, _progress(sc.name), dynamics=args.dynamics,
                              event_stepping=not args.every_second)
        checks = R.evaluate(result)
        passed = all(c.passed for c in checks)
        ok &= passed
        print(f"{sc.name} ({sc.duration_s / 3600:.1f} h simulated in {result.wall_s:.1f} s)", file=text_out)
        for c in checks:
            print(f"  {'PASS' if c.passed else 'FAIL'}  {c.name}: {c.detail}", file=text_out)
        out = args.out if (args.out and len(jobs) == 1) else (
            (args.out.parent if args.out else Path("sim-results")) / f"{sc.name}.json")
        js, npz = R.save(result, checks, out)
        summary = R.summary(result, checks)
        summary["results"] = {"json": str(js), "npz": str(npz)}
        if args.plot:
            from .plots import plot_all
            summary["plots"] = [str(p) for p in plot_all(result, args.plot)]
        report.append(summary)
    if args.json:
        print(json.dumps({"passed": ok, "scenarios": report}, indent=2, default=str))
    if args.junit:
        _write_junit(args.junit, [(path, r) for (_, path, _, _), r in zip(jobs, report)])
    return outcome(ok)


def _write_junit(out: Path, runs: list[tuple[Path, dict]]) -> None:
    """One <testsuite> per scenario (visors_logic/junit.py), one <testcase> per check, located
    at the scenario file; a replayed trace is one case."""
    from ..junit import Case, Suite, to_xml

    suites = []
    for path, r in runs:
        name = str(r.get("scenario", path.stem))
        if r.get("kind") == "replay":
            why = "\n".join(map(str, r["mismatches"]))
            cases = [Case("reproduces the proof's trace", name, 0.0, str(path), 0,
                          None if r["passed"] else ("mismatch", "replay differs", why))]
        else:
            share = float(r.get("wall_s", 0.0)) / max(1, len(r["checks"]))
            cases = [Case(c["name"], name, share, str(path), 0,
                          None if c["passed"] else ("expectation", c["detail"], c["detail"])) for c in r["checks"]]
        suites.append(Suite(f"sim {name}", cases, package="sim", properties={"scenario": str(path)}))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(to_xml(suites), encoding="utf-8")
