"""SARIF 2.1.0 logs of ``check`` and ``prove`` (``--format sarif``), so CI shows findings as code
annotations at file:line (GitHub code scanning, GitLab, Azure DevOps, VS Code's SARIF viewer).

One run per log, tool ``visors-logic``. ``check``: one result per error / warning / note of the
spec (rule ``spec/error``, ``spec/warning``, ``spec/note``), at the diagnostic's file, line and
column, the fix in the message. ``prove``: one rule per property (its text and citation) and one
result per property: ``kind: pass`` for a proved one, ``kind: fail`` with level ``error`` for a
violated one (the counterexample's length and failing step in the message, the table in the
result's properties) and level ``warning`` for bounded / unknown, located at the property's
entry in ``properties.yaml`` or, for a built-in property, at the spec element it is about
(:func:`property_location`). Paths are relative to the current directory where they lie under
it (``uriBaseId`` ``%SRCROOT%``, declared in ``originalUriBaseIds``), as code-scanning tools
expect for a run from the repository root.
"""
from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from .errors import Diagnostic, Location
from .spec import ir

SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
VERSION = "2.1.0"


def _version() -> str:
    try:
        from importlib.metadata import version
        return version("visors-logic")
    except Exception:  # not installed (run from a checkout)
        from . import __version__
        return __version__


def _parse_where(where: str) -> Location | None:
    """``file:line[:column]`` (a property's ``where``) as a Location."""
    if not where:
        return None
    parts = where.rsplit(":", 2)
    nums: list[int] = []
    while len(parts) > 1 and parts[-1].isdigit():
        nums.insert(0, int(parts.pop()))
    file = ":".join(parts)
    return Location(file, nums[0] if nums else 0, nums[1] if len(nums) > 1 else 0)


def property_location(spec: ir.Spec, name: str, where: str = "") -> Location:
    """Where a property is written down: its ``properties.yaml`` entry, or for a built-in
    property the spec element it is about (the L2 table, the monitors, the L1/L3 rules, the
    modes, the roles, the regimes), else the spec directory."""
    loc = _parse_where(where)
    if loc is not None:
        return loc
    fr = spec.fault_response
    group = name.split(".", 1)[0]
    candidates: list[Any] = []
    if group == "l2":
        candidates = [fr.l2]
    elif group == "fd":
        candidates = list(spec.monitors[:1])
    elif group == "fr":
        candidates = [fr.l3] if "l3" in name else list(fr.l1.rules[:1]) or [fr.l2]
    elif group == "modes":
        candidates = list(spec.modes[:1])
    elif group in ("formation", "roles"):
        candidates = list(spec.roles[:1])
    elif group == "regimes":
        candidates = list(spec.regimes[:1])
    for c in candidates:
        loc = getattr(c, "loc", None)
        if isinstance(loc, Location) and loc.file:
            return loc
    return Location(spec.source)


def _uri(file: str) -> dict[str, str]:
    path = Path(file)
    cwd = Path.cwd()
    try:
        rel = path.resolve().relative_to(cwd.resolve())
        return {"uri": rel.as_posix(), "uriBaseId": "%SRCROOT%"}
    except ValueError:
        return {"uri": path.resolve().as_uri()}


def _location(loc: Location, message: str | None = None) -> dict[str, Any]:
    physical: dict[str, Any] = {"artifactLocation": _uri(loc.file)}
    if loc.line:
        region: dict[str, int] = {"startLine": loc.line}
        if loc.column:
            region["startColumn"] = loc.column
        physical["region"] = region
    out: dict[str, Any] = {"physicalLocation": physical}
    if message:
        out["message"] = {"text": message}
    return out


def _log(rules: Sequence[dict], results: Sequence[dict], properties: dict | None = None) -> dict[str, Any]:
    run: dict[str, Any] = {
        "tool": {"driver": {"name": "visors-logic", "version": _version(), "semanticVersion": _version(),
                            "rules": list(rules)}},
        "originalUriBaseIds": {"%SRCROOT%": {"uri": Path.cwd().resolve().as_uri() + "/"}},
        "columnKind": "unicodeCodePoints",
        "results": list(results),
    }
    if properties:
        run["properties"] = properties
    return {"$schema": SCHEMA, "version": VERSION, "runs": [run]}


# ---------------------------------------------------------------- check

CHECK_RULES = {
    "error": ("spec/error", "The spec is refused: fix the input at the location given."),
    "warning": ("spec/warning", "A spec warning: check reports it; check --strict refuses it."),
    "note": ("spec/note", "A note: what a code generator backend would refuse for this spec."),
}


def from_diagnostics(diagnostics: Iterable[Diagnostic], notes: Iterable[Diagnostic] = (),
                     spec_dir: str = "") -> dict[str, Any]:
    """The SARIF log of ``check``: errors and warnings (``diagnostics``) and notes."""
    rules = [{"id": rid, "name": rid.replace("/", "_"), "shortDescription": {"text": text},
              "defaultConfiguration": {"level": level}} for level, (rid, text) in CHECK_RULES.items()]
    index = {level: k for k, level in enumerate(CHECK_RULES)}
    results = []
    for d, level in [(d, d.severity if d.severity in CHECK_RULES else "error") for d in diagnostics] + \
            [(d, "note") for d in notes]:
        text = d.message + (f" (fix: {d.hint})" if d.hint else "")
        results.append({"ruleId": CHECK_RULES[level][0], "ruleIndex": index[level], "level": level,
                        "message": {"text": text}, "locations": [_location(d.location)]})
    return _log(rules, results, {"spec_dir": spec_dir} if spec_dir else None)


# ---------------------------------------------------------------- prove

def _cex_summary(cex: dict | None) -> str:
    if not cex or "steps" not in cex:
        return ""
    return f"; counterexample of {len(cex['steps'])} steps, the property fails at step {cex.get('failing_step')}"


def from_prove(spec: ir.Spec, results: Sequence[Any], catalogue: Sequence[Any] = ()) -> dict[str, Any]:
    """The SARIF log of ``prove``: ``results`` are :class:`visors_logic.verify.prove.Result`,
    ``catalogue`` the properties (for their text, citation and ``where``)."""
    from .verify import trace

    props = {p.name: p for p in catalogue}
    rules, out = [], []
    for k, r in enumerate(results):
        p = props.get(r.name)
        cite = getattr(p, "cite", "") or ""
        rules.append({"id": r.name, "name": r.name.replace(".", "_"), "shortDescription": {"text": r.text},
                      "fullDescription": {"text": r.text + (f" ({cite})" if cite else "")},
                      "help": {"text": f"{r.text}. Source: {cite or 'built in'}."},
                      "properties": {"origin": getattr(p, "origin", "built-in")}})
        loc = property_location(spec, r.name, getattr(p, "where", ""))
        res: dict[str, Any] = {"ruleId": r.name, "ruleIndex": k, "locations": [_location(loc)],
                               "properties": {"verdict": r.status, "method": r.method, "depth": r.depth,
                                              "seconds": round(r.seconds, 4), "assumptions": list(r.assumptions)}}
        if r.status == "proved":
            res.update(kind="pass", level="none",
                       message={"text": f"{r.name}: proved by {r.method}"
                                + (f" assuming {', '.join(r.assumptions)}" if r.assumptions else "")})
        else:
            level = "error" if r.status == "violated" else "warning"
            detail = f" ({r.detail})" if r.detail else ""
            res.update(kind="fail", level=level,
                       message={"text": f"{r.name}: {r.status} ({r.method}){detail}{_cex_summary(r.counterexample)}"
                                f": {r.text}"})
            if r.counterexample and "steps" in r.counterexample:
                res["properties"]["counterexample"] = trace.table(r.counterexample)
        out.append(res)
    return _log(rules, out, {"spec": spec.name, "spec_dir": os.fspath(spec.source)})
