"""Prove reports: text, JSON and JUnit XML, and counterexamples saved as replayable scenarios.

Every property has a stable name, a verdict, a method, a depth, a time and, when it fails, a
counterexample (step-by-step table in text, structured in JSON). Counterexamples are written as
scenario files (YAML) that ``visors-logic sim`` replays.
"""
from __future__ import annotations

import json
import os
import re
from collections.abc import Iterable
from pathlib import Path

import yaml

from . import trace
from .prove import Result


def summary(results: list[Result]) -> dict:
    counts: dict[str, float] = {k: sum(r.status == k for r in results)
                                for k in ("proved", "violated", "bounded", "unknown")}
    counts["total"] = len(results)
    counts["seconds"] = round(sum(r.seconds for r in results), 3)
    return counts


def warnings(results: list[Result], reach: dict | None = None) -> list[str]:
    """Findings that do not change a verdict: proved properties whose premises never hold
    within the witness depth (vacuous), spec elements the formation model never reaches."""
    out = []
    for r in results:
        v = r.vacuity
        if r.status == "proved" and v and not v["witnessed"] and not v.get("unknown"):
            out.append(f"{r.name}: proved, but vacuously: no premise holds on a reachable "
                       f"{v['on']} within {v['depth']} steps")
    for f in (reach or {}).get("findings", []):
        out.append(f"{f['where'] + ': ' if f['where'] else ''}{f['message']}")
    return out


def to_json(spec_name: str, spec_dir: str, results: list[Result], options: dict,
            reach: dict | None = None) -> str:
    doc = {"spec": spec_name, "spec_dir": spec_dir, "options": options,
           "properties": [r.as_dict() for r in results], "summary": summary(results),
           "reachability": reach, "warnings": warnings(results, reach)}
    return json.dumps(doc, indent=2, sort_keys=True)


def _reach_text(reach: dict) -> list[str]:
    groups: dict[str, list[int]] = {}
    for name, k in reach["reached"].items():
        g = name.split()[0] if not name.startswith("l2 row") else "L2 rows"
        done = groups.setdefault(g, [0, 0])
        done[0] += isinstance(k, int)
        done[1] += 1
    label = {"mode": "modes", "role": "roles", "regime": "regimes", "L2 rows": "L2 rows"}
    parts = [f"{label.get(g, g)} {a}/{b}" for g, (a, b) in groups.items()]
    return [f"reachability (within {reach['depth']} steps): " + ", ".join(parts)]


def to_text(spec_name: str, results: list[Result], verbose: bool = False,
            reach: dict | None = None) -> str:
    width = max(len(r.name) for r in results) if results else 10
    lines = [f"spec {spec_name}: {len(results)} properties"]
    for r in results:
        depth = f" depth {r.depth}" if r.depth is not None else ""
        lines.append(f"  {r.status.upper():9} {r.name.ljust(width)}  {r.method}{depth}  {r.seconds:.2f}s")
        if r.assumptions:
            lines.append(f"            assumes: {', '.join(r.assumptions)}")
        for c in r.assumption_checks:
            if c["result"] == "violated":
                lines.append(f"            without {c['dropped']}: counterexample in {c['steps']} steps")
            elif c["result"] == "not proved":
                lines.append(f"            without {c['dropped']}: not proved ({c.get('detail', '')})")
        if r.status != "proved" and r.detail:
            lines.append(f"            {r.detail}")
        if r.counterexample:
            if "steps" in r.counterexample:
                lines.append(_indent(trace.table(r.counterexample), 12))
            else:
                lines.append(_indent(json.dumps(r.counterexample, sort_keys=True), 12))
        if verbose:
            for c in r.assumption_checks:
                if c.get("counterexample"):
                    lines.append(f"            counterexample without {c['dropped']}:")
                    lines.append(_indent(trace.table(c["counterexample"]), 12))
    if reach is not None:
        lines += _reach_text(reach)
    for w in warnings(results, reach):
        lines.append(f"  warning: {w}")
    s = summary(results)
    lines.append(f"{s['proved']} proved, {s['violated']} violated, {s['bounded']} bounded, "
                 f"{s['unknown']} unknown in {s['seconds']:.1f} s")
    return "\n".join(lines)


def to_junit(spec_name: str, results: list[Result], spec=None, catalogue=()) -> str:
    """JUnit XML (:mod:`visors_logic.junit`): one test case per property, failing unless proved;
    with ``spec`` (and the property ``catalogue``) each case names the file:line of the
    property's entry (or of the spec element a built-in property is about)."""
    from ..junit import Case, Suite, to_xml
    from ..sarif import property_location

    where = {p.name: p.where for p in catalogue}
    cases = []
    for r in results:
        loc = property_location(spec, r.name, where.get(r.name, "")) if spec is not None else None
        failure = None
        if r.status != "proved":
            body = r.detail
            if r.counterexample and "steps" in r.counterexample:
                body += "\n" + trace.table(r.counterexample)
            failure = (r.status, r.status + ": " + r.method, body)
        cases.append(Case(r.name, spec_name, r.seconds, loc.file if loc else "", loc.line if loc else 0, failure,
                          stdout="method: " + r.method + "; assumes: " + ", ".join(r.assumptions)))
    props = {"spec": spec_name, **({"spec_dir": str(spec.source)} if spec is not None else {})}
    return to_xml([Suite("prove " + spec_name, cases, package=spec_name, properties=props)])


def _indent(text: str, n: int) -> str:
    pad = " " * n
    return "\n".join(pad + line for line in text.splitlines())


def scenario(result_name: str, spec_dir: str, cex: dict) -> dict:
    """A counterexample as a scenario the simulation can replay, step by step (1 step = 1 s)."""
    steps = []
    for st in cex["steps"]:
        for entry in st.get("inputs", []):
            item = {k: v for k, v in entry.items() if v not in (None, False, [], {})}
            if len(item) > 1:
                steps.append({"t": float(st["step"]), **item})
    start = cex["steps"][0]
    return {
        "kind": "scenario",
        "name": f"cex_{re.sub(r'[^a-z0-9_]', '_', result_name.lower())}",
        "description": f"Counterexample to {result_name} found by visors-logic prove",
        "spec": spec_dir,
        "source": "prove",
        "property": result_name,
        "failing_step": cex["failing_step"],
        "initial": [{"id": m["id"], "bus": m["bus"], "app_running": m["app_running"], "mode": m["mode"],
                     "role": m["role"], "regime": m["regime"], "epoch": m["epoch"]}
                    for m in start["members"]],
        "replay": steps,
        "expected_trace": [{"step": st["step"], "members": [
            {k: m[k] for k in ("id", "bus", "app_running", "mode", "role", "regime", "epoch")}
            for m in st["members"]]} for st in cex["steps"]],
    }


def save_counterexamples(results: Iterable[Result], spec_dir: str, out_dir: Path) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    # The scenario's spec path is relative to the scenario file (how `sim` resolves it), so the
    # saved files replay from any working directory.
    spec_rel = os.path.relpath(Path(spec_dir).resolve(), out_dir.resolve())
    written = []
    for r in results:
        if r.counterexample and "steps" in r.counterexample:
            doc = scenario(r.name, spec_rel, r.counterexample)
            path = out_dir / f"{doc['name']}.yaml"
            path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
            written.append(path)
    return written
