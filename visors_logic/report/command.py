"""``visors-logic report SPEC_DIR [--scenarios ...] --out report.html`` (see the package docstring).

Exit codes as every command: 0 the page is written and everything in it passed (every property
proved, every scenario passed); 1 the page is written and shows a finding; 2 bad input (spec,
scenario, arguments) before anything runs.
"""
from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from ..errors import EXIT_FINDING, EXIT_OK, UsageError


def register(sub) -> None:
    p = sub.add_parser("report", help="write one self-contained HTML page: diagrams, L2 table, proofs, scenarios",
                       description="Prove the spec's properties, run the scenarios given, and write one "
                                   "self-contained HTML page (inline SVG diagrams, the L2 table, every "
                                   "property with its verdict, method, assumptions and counterexample, "
                                   "scenario checks and plots).")
    p.add_argument("spec_dir", type=Path)
    p.add_argument("--out", type=Path, required=True, metavar="FILE", help="the HTML file to write")
    p.add_argument("--scenarios", nargs="+", type=Path, default=[], metavar="SCENARIO",
                   help="scenario files to simulate (run against SPEC_DIR) or counterexample traces to replay")
    p.add_argument("--only", nargs="+", metavar="NAME", help="prove only these properties (names or group prefixes)")
    p.add_argument("--bmc-depth", type=int, default=8, help="counterexample search depth (default 8)")
    p.add_argument("--no-assumption-checks", action="store_true",
                   help="do not re-prove each property without each assumption it used")
    p.add_argument("--dynamics", choices=("truth", "roe"), default=None,
                   help="override every scenario's plant (as sim --dynamics)")
    p.set_defaults(func=run)


def _version() -> str:
    try:
        from importlib.metadata import version
        return version("visors-logic")
    except Exception:  # not installed (run from a checkout)
        from .. import __version__
        return __version__


def run(args) -> int:
    from ..codegen import graphviz
    from ..codegen.model import Model
    from ..console import progress_reporter
    from ..sim.scenario import is_counterexample, load_scenario, read_document
    from ..spec.load import load_spec
    from ..verify import report as prove_report
    from ..verify.prove import Options, Prover, select

    spec = load_spec(args.spec_dir)
    if args.bmc_depth < 0:
        raise UsageError("--bmc-depth must be >= 0")
    # validate every input before the long work: a bad scenario exits 2 at once
    jobs: list[tuple[str, Path, Any]] = []
    for path in args.scenarios:
        if is_counterexample(path):
            from ..sim.scenario import check_trace
            check_trace(read_document(path), spec)
            jobs.append(("replay", path, None))
        else:
            jobs.append(("sim", path, load_scenario(path, spec)))
    from ..verify.properties import catalogue
    try:
        names = {p.name for p in select(args.only, catalogue(spec))}
    except KeyError as exc:
        known = ", ".join(p.name for p in catalogue(spec))
        raise UsageError(f"unknown property {exc.args[0]!r}; the properties are: {known}") from None
    progress = progress_reporter()
    opts = Options(bound=spec.link.capacity, bmc_depth=args.bmc_depth,
                   assumption_checks=not args.no_assumption_checks)
    prover = Prover(spec, opts, progress)
    props = [p for p in prover.catalogue if p.name in names]
    results = prover.run(props)
    reach = None
    if not args.only:
        progress("reachability of modes, roles, regimes and L2 rows ...")
        reach = prover.reachability()
    progress("diagrams ...")
    dots = graphviz.generate(Model(spec))
    svgs = graphviz.render_svg(list(dots.items()))
    scenarios = [_scenario(kind, path, sc, spec, args.dynamics, progress) for kind, path, sc in jobs]
    progress.done()
    from .html import render
    page = render(spec, str(args.spec_dir), results, svgs=svgs, dots=dots,
                  warnings=prove_report.warnings(results, reach), scenarios=scenarios,
                  options={"bound": opts.bound, "bmc_depth": opts.bmc_depth,
                           "assumption_checks": opts.assumption_checks}, version=_version())
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(page, encoding="utf-8")
    proved = sum(r.status == "proved" for r in results)
    passed = sum(s.passed for s in scenarios)
    print(f"{spec.name}: {proved}/{len(results)} proved"
          + (f", {passed}/{len(scenarios)} scenarios passed" if scenarios else "")
          + f"; report written to {args.out}")
    ok = proved == len(results) and passed == len(scenarios)
    return EXIT_OK if ok else EXIT_FINDING


def _scenario(kind: str, path: Path, sc: Any, spec, dynamics: str | None, progress):
    from .html import ScenarioReport

    if kind == "replay":
        from ..sim.replay import replay
        progress(f"replay {path} ...")
        r = replay(path, spec)
        return ScenarioReport(str(r.get("name", path.stem)), str(path), bool(r["reproduced"]),
                              description=f"replay of a counterexample to {r.get('property', '?')}", replay=r)
    from ..sim import results as R
    from ..sim.engine import run_scenario
    from ..sim.plots import plot_all

    progress(f"simulate {sc.name} ...")
    result = run_scenario(sc, spec, dynamics=dynamics)
    checks = R.evaluate(result)
    s = R.summary(result, checks)
    facts = {"simulated": f"{sc.duration_s / 3600:.2f} h ({s['dynamics']} dynamics) in {s['wall_s']:.1f} s",
             "final": "; ".join(f"{m}: {v['mode']}/{v['role']}/{v['regime']}" for m, v in s["final"].items()),
             "min RN separation [m]": f"{s['min_rn_separation_m']:.2f}",
             "min 3-D separation [m]": f"{s['min_3d_separation_m']:.2f}",
             "delta-v [mm/s]": ", ".join(f"{m} {v}" for m, v in s["delta_v_mm_s"].items()),
             "CAMs": ", ".join(f"{m} {v}" for m, v in s["cams"].items()),
             "role switches": s["role_switches"]}
    with tempfile.TemporaryDirectory(prefix="visors-report-") as tmp:
        plots = [(p.stem.removeprefix(sc.name + "_").replace("_", " "), p.read_bytes())
                 for p in plot_all(result, Path(tmp))]
    return ScenarioReport(sc.name, str(path), all(c.passed for c in checks), sc.description, sc.outcome,
                          [c.as_dict() for c in checks], facts, plots)
