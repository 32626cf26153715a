"""``visors-logic fleet SCENARIO... [--json] [--check] [--out FILE]`` (seed 002 fleets).

Runs each ``kind: fleet`` scenario (:mod:`.scenario`) through the N-spacecraft closed loop
(:mod:`.sim`) and prints one PASS/FAIL line per expectation, with a summary line (RMS
formation error, mean delta-v, firings, detection times). ``visors-logic sim`` hands the
fleet scenarios it is given to :func:`run_paths`, so both commands run them. Exit 0 when
every expectation passes, 1 when one fails, 2 when a scenario is invalid (every problem,
located, before anything runs).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import EXIT_OK, ScenarioError, outcome


def register(sub) -> None:
    p = sub.add_parser("fleet", help="simulate seed-002 fleet scenarios (AFF formation keeping at L2)")
    p.add_argument("scenarios", nargs="+", type=Path, metavar="SCENARIO")
    p.add_argument("--json", action="store_true", help="print a JSON report on stdout")
    p.add_argument("--out", type=Path, default=None, metavar="FILE", help="also write the JSON report here")
    p.add_argument("--check", action="store_true", help="only validate the scenarios: exit 0 valid, 2 invalid")
    p.set_defaults(func=cmd_fleet)


def cmd_fleet(args) -> int:
    return run_paths(list(args.scenarios), json_out=bool(args.json), check=bool(args.check),
                     out=args.out, quiet=bool(getattr(args, "quiet", False)))


def split(paths: list[Path]) -> tuple[list[Path], list[Path]]:
    """(fleet scenarios, the others) among ``paths``, in order."""
    from .scenario import is_fleet

    fleet = [p for p in paths if is_fleet(p)]
    return fleet, [p for p in paths if p not in fleet]


def run_paths(paths: list[Path], json_out: bool = False, check: bool = False, out: Path | None = None,
              quiet: bool = False) -> int:
    """Validate every scenario, then run them; the exit code of the command."""
    from .scenario import evaluate, load

    scenarios, problems = [], []
    for path in paths:
        try:
            scenarios.append(load(path))
        except ScenarioError as exc:
            problems.extend(exc.diagnostics)
    if problems:
        files = {d.location.file for d in problems}
        raise ScenarioError(problems, "scenarios" if len(files) > 1 else "scenario")
    if check:
        if not quiet:
            for sc in scenarios:
                print(f"{sc.file}: fleet scenario is valid ({sc.config.n} spacecraft)")
        return EXIT_OK
    from ..console import fraction_reporter
    from .sim import run

    text = sys.stderr if json_out else sys.stdout
    report, ok = [], True
    for sc in scenarios:
        result = run(sc.config, fraction_reporter(sc.name))
        checks = evaluate(sc, result)
        s = result.summary()
        passed = all(c[1] for c in checks)
        ok &= passed
        c = sc.config
        print(f"{sc.name} ({c.n} spacecraft, {c.dim}D {c.dynamics}, {c.duration_s / 3600:.2f} h simulated in "
              f"{result.wall_s:.1f} s): RMS formation error {s['rms_formation_error_m']:.3f} m (from the "
              f"centre each member holds {s['rms_local_error_m']:.3f} m), mean delta-v "
              f"{s['mean_fuel_m_s'] * 1000:.2f} mm/s, {sum(s['firings'])} firings", file=text)
        if result.logic is not None:
            lg = result.logic
            regimes = sorted({m["regime"] for m in lg["members"]})
            print(f"  spec {lg['spec']}: {c.n} Agents x {lg['agent_ticks']} ticks ({result.logic_wall_s:.1f} s), "
                  f"{lg['diagnosis_changes']} diagnosis changes, {lg['fr_decisions']} FR decisions, "
                  f"{len(s.get('exclusions', []))} exclusions; regimes now: {', '.join(regimes)}", file=text)
        for name, good, detail in checks:
            print(f"  {'PASS' if good else 'FAIL'}  {name}: {detail}", file=text)
        report.append({**s, "passed": passed, "checks": [{"name": n, "passed": g, "detail": d} for n, g, d in checks]})
    doc = {"passed": ok, "scenarios": report}
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(doc, indent=2, default=str), encoding="utf-8")
    if json_out:
        print(json.dumps(doc, indent=2, default=str))
    return outcome(ok)
