"""``visors-logic prove``: run the named properties and report verdicts."""
from __future__ import annotations

import sys
from pathlib import Path

from ..errors import EXIT_BAD_INPUT as EXIT_INVALID  # noqa: F401
from ..errors import EXIT_FINDING as EXIT_FAILED
from ..errors import EXIT_OK


def register(sub) -> None:
    p = sub.add_parser("prove", help="prove the safety properties of a spec (exit 0 all proved, 1 not, 2 invalid)")
    p.add_argument("spec_dir", type=Path, nargs="?",
                   help="the spec directory (optional with --list: then the built-in properties)")
    p.add_argument("--format", choices=("text", "json", "junit", "sarif"), default="text",
                   help="sarif: a SARIF 2.1.0 log, each property a result at its file:line")
    p.add_argument("--out", type=Path, help="write the report here instead of stdout")
    p.add_argument("--only", nargs="+", metavar="NAME",
                   help="check only these properties (a prefix such as 'l2' selects a group)")
    p.add_argument("--bound", type=int, default=None,
                   help="role messages each ISL direction holds (default: the spec's link capacity)")
    p.add_argument("--bmc-depth", type=int, default=8, help="counterexample search depth (default 8)")
    p.add_argument("--no-assumption-checks", action="store_true",
                   help="skip re-proving without each assumption (faster)")
    p.add_argument("--save-counterexamples", type=Path, metavar="DIR",
                   help="write each counterexample as a replayable scenario YAML into DIR")
    p.add_argument("--engines", default="houdini,spacer", metavar="LIST",
                   help="unbounded engines to use, in order (default houdini,spacer): houdini = "
                        "invariant strengthening over spec-generated lemmas + k-induction; spacer = "
                        "Z3 Spacer (PDR/IC3 over Horn clauses), no templates")
    p.add_argument("--all-engines", action="store_true",
                   help="run every engine on every property and record each verdict (they must agree)")
    p.add_argument("--spacer-timeout", type=float, default=60.0, metavar="S",
                   help="seconds Spacer may take per property (default 60)")
    p.add_argument("--no-vacuity", action="store_true",
                   help="skip the search for a reachable premise of each proved property")
    p.add_argument("--no-reachability", action="store_true",
                   help="skip the report of reachable modes, roles, regimes and L2 rows "
                        "(it runs when no --only is given)")
    p.add_argument("--strict", action="store_true",
                   help="a vacuous property or an unreached mode/role/regime/L2 row is a finding (exit 1)")
    p.add_argument("--list", action="store_true", help="list the properties and exit")
    p.add_argument("--verbose", "-v", action="store_true", help="show the counterexamples behind each assumption")
    p.add_argument("--cross-check", choices=("spin",), default=None,
                   help="decide every property SPIN can express with Z3 and with SPIN on the same restricted "
                        "formation (verify/abstraction.py) and compare; exit 1 on any disagreement")
    p.add_argument("--cross-check-inputs", default="formation", metavar="formation|all|LABEL,...",
                   help="the restriction's input choices: 'formation' (default: no L1 subsystem faults), "
                        "'all', or a comma-separated list of choice labels such as 'bus:deployed'")
    p.add_argument("--spin-timeout", type=float, default=1800.0, metavar="S",
                   help="seconds SPIN's search may take (default 1800; an unfinished search is no verdict)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..errors import UsageError, require_pair
    from ..spec.load import load_spec
    from . import report
    from .properties import catalogue
    from .prove import Options, Prover, select

    if args.spec_dir is None and not args.list:
        raise UsageError("prove needs a spec directory (or --list for the built-in properties)")
    spec = load_spec(args.spec_dir) if args.spec_dir is not None else None
    props_all = catalogue(spec)
    if args.list:
        for prop in props_all:
            origin = prop.where if prop.origin == "spec" else "built in"
            print(f"{prop.name:48} {prop.kind:9} {origin:34} {prop.text}")
        return EXIT_OK
    assert spec is not None
    try:
        props = select(args.only, props_all)
    except KeyError as exc:
        names = ", ".join(p.name for p in props_all)
        raise UsageError(f"unknown property {exc.args[0]!r}; the properties are: {names}") from None
    if getattr(args, "cross_check", None):
        require_pair(spec, "prove --cross-check spin")
        from .spin import run_cross_check
        return run_cross_check(spec, args, [p.name for p in props] if args.only else None)
    bound = spec.link.capacity if args.bound is None else args.bound
    if bound < 1 or args.bmc_depth < 0:
        raise UsageError("--bound must be >= 1 and --bmc-depth >= 0")
    engines = tuple(e.strip() for e in args.engines.split(",") if e.strip())
    unknown = [e for e in engines if e not in ("houdini", "spacer")]
    if unknown or not engines:
        raise UsageError(f"--engines takes houdini and/or spacer, not {', '.join(unknown) or 'nothing'}")
    if args.spacer_timeout <= 0:
        raise UsageError("--spacer-timeout must be > 0")
    opts = Options(bound=bound, bmc_depth=args.bmc_depth,
                   assumption_checks=not args.no_assumption_checks, vacuity=not args.no_vacuity,
                   engines=engines, all_engines=args.all_engines,
                   spacer_timeout_ms=int(args.spacer_timeout * 1000))
    from ..console import progress_reporter

    progress = progress_reporter()  # a live line on a terminal, a line every few s otherwise
    prover = Prover(spec, opts, progress)
    results = prover.run(props)
    reach = None
    if not args.only and not args.no_reachability:
        progress("reachability of modes, roles, regimes and L2 rows ...")
        reach = prover.reachability()
    progress.done()
    options = {"bound": opts.bound, "bmc_depth": opts.bmc_depth, "k_max": opts.k_max,
               "assumption_checks": opts.assumption_checks, "engines": list(opts.engines),
               "all_engines": opts.all_engines}
    if args.format == "json":
        text = report.to_json(spec.name, str(args.spec_dir), results, options, reach)
    elif args.format == "junit":
        text = report.to_junit(spec.name, results, spec, props_all)
    elif args.format == "sarif":
        import json

        from ..sarif import from_prove
        text = json.dumps(from_prove(spec, results, props_all), indent=2)
    else:
        text = report.to_text(spec.name, results, args.verbose, reach)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text if text.endswith("\n") else text + "\n", encoding="utf-8")
        s = report.summary(results)
        print(f"{spec.name}: {s['proved']}/{s['total']} proved; report written to {args.out}")
    else:
        print(text)
    if args.save_counterexamples:
        for path in report.save_counterexamples(results, str(args.spec_dir), args.save_counterexamples):
            print(f"counterexample scenario: {path}", file=sys.stderr)
    if not all(r.status == "proved" for r in results):
        return EXIT_FAILED
    if args.strict and report.warnings(results, reach):
        return EXIT_FAILED
    return EXIT_OK
