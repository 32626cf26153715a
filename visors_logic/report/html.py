"""The report page: pure functions from results to one HTML document (see the package docstring).

Every text that comes from a spec, a scenario or a result is escaped (``html.escape``); the
SVG diagrams are Graphviz's own output with its XML prolog and DOCTYPE removed so they can be
inlined; plots are ``data:image/png;base64`` URIs.
"""
from __future__ import annotations

import base64
import datetime as _dt
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from html import escape
from typing import Any

from ..spec import ir

VERDICT_CLASS = {"proved": "ok", "violated": "bad", "bounded": "warn", "unknown": "warn"}

CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:0 auto;max-width:1200px;padding:1em 2em;
color:#1b1f23;line-height:1.4}
h1{margin-bottom:.2em}h2{border-bottom:1px solid #d0d7de;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}
th,td{border:1px solid #d0d7de;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f6f8fa}code,pre{font-family:ui-monospace,Menlo,Consolas,monospace;font-size:.88em}
pre{background:#f6f8fa;padding:.6em;overflow-x:auto}
.ok{color:#116329;font-weight:600}.bad{color:#a40e26;font-weight:600}.warn{color:#9a6700;font-weight:600}
.diagram{overflow-x:auto;border:1px solid #d0d7de;margin:.6em 0;padding:.4em}
.diagram svg{max-width:100%;height:auto}
img.plot{max-width:100%;border:1px solid #d0d7de;margin:.4em 0}
.muted{color:#57606a}details{margin:.3em 0}
.cex td.fail{background:#ffebe9}
table.cex{display:block;overflow-x:auto}
"""


@dataclass
class ScenarioReport:
    """One scenario's outcome for the page: a simulation (checks, summary, PNG plots) or a
    replayed counterexample trace (``replay``)."""

    name: str
    file: str
    passed: bool
    description: str = ""
    outcome: str = ""
    checks: list[dict] = field(default_factory=list)     # {"name", "passed", "detail"}
    facts: dict[str, Any] = field(default_factory=dict)  # a few headline numbers
    plots: list[tuple[str, bytes]] = field(default_factory=list)  # (title, PNG bytes)
    replay: dict | None = None


def _svg_inline(svg: bytes) -> str:
    text = svg.decode("utf-8", errors="replace")
    text = re.sub(r"<\?xml[^>]*\?>", "", text)
    text = re.sub(r"<!DOCTYPE[^>]*>", "", text, flags=re.S)
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    return text.strip()


def _verdict(status: str) -> str:
    return f'<span class="{VERDICT_CLASS.get(status, "warn")}">{escape(status)}</span>'


def _table(header: Sequence[str], rows: Iterable[Sequence[Any]], cls: str = "") -> str:
    out = [f'<table{f" class={chr(34)}{cls}{chr(34)}" if cls else ""}><thead><tr>']
    out += [f"<th>{escape(str(h))}</th>" for h in header]
    out.append("</tr></thead><tbody>")
    for r in rows:
        out.append("<tr>" + "".join(c if isinstance(c, _Raw) else f"<td>{escape(str(c))}</td>" for c in r) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


class _Raw(str):
    """A table cell already rendered as ``<td>...</td>``."""


def _loc(loc: Any) -> str:
    return escape(str(loc)) if loc is not None and str(loc) else ""


# ---------------------------------------------------------------- sections

def _diagrams(svgs: Mapping[str, bytes] | None, dots: Mapping[str, str]) -> str:
    out = ['<section id="diagrams"><h2>Diagrams</h2>']
    if svgs is None:
        out.append('<p class="warn">Graphviz <code>dot</code> is not installed: the diagrams are shown as DOT '
                   "source (install graphviz to get SVG).</p>")
        for name, text in dots.items():
            out.append(f"<h3>{escape(name)}</h3><pre>{escape(text)}</pre>")
    else:
        for name, svg in svgs.items():
            title = name.rsplit("/", 1)[-1].removesuffix(".dot").replace("_", " ")
            out.append(f'<h3>{escape(title)}</h3><div class="diagram" data-diagram="{escape(name)}">'
                       f"{_svg_inline(svg)}</div>")
    out.append("</section>")
    return "".join(out)


def _l2(spec: ir.Spec) -> str:
    l2 = spec.fault_response.l2
    header = ["row", *l2.inputs, "role if active", "role if passive", "mode", "priority", "where"]
    rows = [[r.index, *list(r.pattern), r.if_active, r.if_passive, r.mode, r.priority, str(r.loc)] for r in l2.rows]
    return ('<section id="l2"><h2>L2 table ([FM] Figure 13)</h2>'
            '<p class="muted">1 = working, 0 = not, - = irrelevant; the first matching row is chosen.</p>'
            + _table(header, rows) + "</section>")


def _cex_table(cex: dict) -> str:
    from ..verify.trace import TABLE_HEAD, table_rows  # the same cells as the text report's table

    failing = cex.get("failing_step")
    rows = []
    for cells in table_rows(cex):
        cls = ' class="fail"' if cells[0] == str(failing) else ""
        rows.append([_Raw(f"<td{cls}>{escape(str(c))}</td>") for c in cells])
    return _table(list(TABLE_HEAD), rows, "cex") + f"<p>property fails at step {escape(str(failing))}</p>"


def _properties(spec: ir.Spec, results: Sequence[Any], warnings: Sequence[str]) -> str:
    texts = {a.id: a.text.strip() for a in spec.assumptions}
    counts: dict[str, int] = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    out = ['<section id="properties"><h2>Properties</h2><p>'
           + ", ".join(f"{n} {_verdict(k)}" for k, n in sorted(counts.items())) + f" of {len(results)}</p>"]
    rows = []
    for r in results:
        engines = "; ".join(f"{e.get('engine')}: {e.get('verdict')}" for e in r.engines) or r.method
        rows.append([_Raw(f'<td><a href="#p-{escape(r.name)}">{escape(r.name)}</a></td>'),
                     _Raw(f"<td>{_verdict(r.status)}</td>"), r.method, engines,
                     "" if r.depth is None else r.depth, f"{r.seconds:.2f}", ", ".join(r.assumptions) or "-"])
    out.append(_table(["property", "verdict", "method", "engines", "depth", "seconds", "assumptions"], rows))
    for r in results:
        out.append(f'<article id="p-{escape(r.name)}"><h3>{escape(r.name)} &mdash; {_verdict(r.status)}</h3>')
        out.append(f"<p>{escape(r.text)}</p><p>method: <code>{escape(r.method)}</code>"
                   + (f", depth {r.depth}" if r.depth is not None else "") + f", {r.seconds:.2f} s</p>")
        if r.detail:
            out.append(f'<p class="muted">{escape(r.detail)}</p>')
        if r.assumptions:
            out.append("<p>assumptions used:</p><ul>" + "".join(
                f"<li><code>{escape(a)}</code>: {escape(texts.get(a, ''))}</li>" for a in r.assumptions) + "</ul>")
        if r.assumption_checks:
            rows = [[c.get("dropped", ""), c.get("result", ""), c.get("steps", "") or "", c.get("detail", "")]
                    for c in r.assumption_checks]
            out.append(_table(["without assumption", "result", "counterexample steps", "detail"], rows))
        if r.counterexample and "steps" in r.counterexample:
            out.append("<h4>Counterexample</h4>" + _cex_table(r.counterexample))
        elif r.counterexample:
            import json
            out.append(f"<h4>Counterexample</h4><pre>{escape(json.dumps(r.counterexample, indent=1))}</pre>")
        for c in r.assumption_checks:
            if c.get("counterexample"):
                out.append(f"<details><summary>counterexample without <code>{escape(c['dropped'])}</code>"
                           f"</summary>{_cex_table(c['counterexample'])}</details>")
        out.append("</article>")
    if warnings:
        out.append("<h3>Warnings</h3><ul>" + "".join(f"<li>{escape(w)}</li>" for w in warnings) + "</ul>")
    out.append("</section>")
    return "".join(out)


def _scenarios(scenarios: Sequence[ScenarioReport]) -> str:
    if not scenarios:
        return ""
    out = ['<section id="scenarios"><h2>Scenarios</h2>']
    out.append(_table(["scenario", "result", "file"], [
        [_Raw(f'<td><a href="#s-{escape(s.name)}">{escape(s.name)}</a></td>'),
         _Raw(f'<td><span class="{"ok" if s.passed else "bad"}">{"PASS" if s.passed else "FAIL"}</span></td>'),
         s.file] for s in scenarios]))
    for s in scenarios:
        out.append(f'<article id="s-{escape(s.name)}"><h3>{escape(s.name)} &mdash; '
                   f'<span class="{"ok" if s.passed else "bad"}">{"PASS" if s.passed else "FAIL"}</span></h3>')
        if s.description:
            out.append(f"<p>{escape(s.description)}</p>")
        if s.outcome:
            out.append(f'<p class="muted">expected: {escape(s.outcome)}</p>')
        if s.facts:
            out.append(_table(["quantity", "value"], [[k, v] for k, v in s.facts.items()]))
        if s.checks:
            out.append(_table(["check", "result", "detail"], [
                [c["name"], _Raw(f'<td><span class="{"ok" if c["passed"] else "bad"}">'
                                 f'{"PASS" if c["passed"] else "FAIL"}</span></td>'), c.get("detail", "")]
                for c in s.checks]))
        if s.replay is not None:
            mism = s.replay.get("mismatches") or []
            out.append(f"<p>replay of the counterexample to <code>{escape(str(s.replay.get('property', '')))}"
                       f"</code>: {'reproduced' if s.passed else 'not reproduced'}</p>")
            if mism:
                out.append("<ul>" + "".join(f"<li>{escape(str(m))}</li>" for m in mism) + "</ul>")
        for title, png in s.plots:
            data = base64.b64encode(png).decode("ascii")
            out.append(f'<figure><img class="plot" alt="{escape(title)}" src="data:image/png;base64,{data}">'
                       f"<figcaption>{escape(title)}</figcaption></figure>")
        out.append("</article>")
    out.append("</section>")
    return "".join(out)


def render(spec: ir.Spec, spec_dir: str, results: Sequence[Any], *, svgs: Mapping[str, bytes] | None,
           dots: Mapping[str, str], warnings: Sequence[str] = (), scenarios: Sequence[ScenarioReport] = (),
           options: Mapping[str, Any] | None = None, version: str = "") -> str:
    """The whole page. ``results``: :class:`visors_logic.verify.prove.Result` objects."""
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    proved = sum(r.status == "proved" for r in results)
    passed = sum(s.passed for s in scenarios)
    head = (f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{escape(spec.name)} — visors-logic report</title><style>{CSS}</style></head><body>")
    intro = [f"<h1>{escape(spec.title or spec.name)}</h1>",
             f"<p class=\"muted\">spec <code>{escape(spec.name)}</code> from <code>{escape(spec_dir)}</code>; "
             f"generated {escape(now)} by visors-logic {escape(version)}</p>",
             f"<p><b>{proved}/{len(results)}</b> properties proved"
             + (f"; <b>{passed}/{len(scenarios)}</b> scenarios passed" if scenarios else "") + ".</p>"]
    if options:
        intro.append('<p class="muted">prove options: ' + escape(", ".join(f"{k}={v}" for k, v in options.items()))
                     + "</p>")
    toc = ('<nav><a href="#diagrams">Diagrams</a> · <a href="#l2">L2 table</a> · <a href="#properties">Properties</a>'
           + (' · <a href="#scenarios">Scenarios</a>' if scenarios else "") + "</nav>")
    body = [head, *intro, toc, _diagrams(svgs, dots), _l2(spec), _properties(spec, results, warnings),
            _scenarios(scenarios), "</body></html>"]
    return "".join(body) + "\n"
