"""Backend: Graphviz diagrams (DOT, and SVG rendered by the ``dot`` binary).

* ``modes``       - mission modes: autonomous transitions solid, command-only dashed, guards,
  assignments and regimes as labels; the ground's any-to-any command edges (``generated``) are
  summarised in one note instead of being drawn one by one;
* ``bus``         - BCT bus states, the state that hosts the software highlighted;
* ``regimes``     - operating regimes with their allowed role combinations;
* ``l2_decision`` - the response decision flow in the style of [FM] Figure 7: the levels in the
  spec's order, then a decision tree over the L2 table's inputs in order, leaves = table rows.

SVG: :func:`render_svg` runs ``dot -Tsvg`` (several in parallel). Graphviz output is
deterministic for a given input and version; dot writes its version in a comment.
"""
from __future__ import annotations

import shutil
import subprocess
from collections.abc import Sequence

from .model import L2Node, Model, one_line

FONT = "Helvetica"
DIAGRAMS = ("modes", "bus", "regimes", "l2_decision")
INSTALL_HINT = ("Graphviz `dot` was not found: wrote the DOT files only. Install Graphviz "
                "(e.g. `apt-get install graphviz`, `brew install graphviz`) and rerun "
                "`visors-logic generate` to get the SVG files, or run `dot -Tsvg FILE.dot -o FILE.svg`.")


def relpath(name: str, ext: str) -> str:
    return f"diagrams/{name}.{ext}"


def q(text: str) -> str:
    """A DOT double-quoted string; newlines become centred line breaks."""
    text = str(text).replace("\\", "\\\\").replace('"', '\\"')
    return '"' + text.replace("\n", "\\n") + '"'


class _Dot:
    def __init__(self, name: str, model: Model, rankdir: str = "LR"):
        self.lines = [f"// {name}.dot - {one_line(model.spec.title)}"]
        self.lines += [f"// {line}" for line in model.header_lines()]
        self.lines += [f"digraph {name} {{",
                       f"  graph [rankdir={rankdir}, fontname={q(FONT)}, fontsize=11, labelloc=t, nodesep=0.35];",
                       f"  node [fontname={q(FONT)}, fontsize=10];",
                       f"  edge [fontname={q(FONT)}, fontsize=8];"]

    def add(self, line: str) -> None:
        self.lines.append("  " + line)

    def node(self, ident: str, **attrs: str) -> None:
        self.add(f"{q(ident)} [{_attrs(attrs)}];")

    def edge(self, a: str, b: str, **attrs: str) -> None:
        self.add(f"{q(a)} -> {q(b)} [{_attrs(attrs)}];")

    def text(self) -> str:
        return "\n".join(self.lines + ["}"]) + "\n"


def _attrs(attrs: dict[str, str]) -> str:
    return ", ".join(f"{k}={q(v)}" for k, v in attrs.items())


def generate(model: Model) -> dict[str, str]:
    return {relpath(name, "dot"): fn(model) for name, fn in
            (("modes", modes), ("bus", bus), ("regimes", regimes), ("l2_decision", l2_decision))}


# ---------------------------------------------------------------- modes

def modes(model: Model) -> str:
    spec = model.spec
    d = _Dot("modes", model)
    d.add(f"label={q(f'{spec.title}: mission modes')};")
    d.node("__initial", shape="point", width="0.12", label="")
    for mode in spec.modes:
        shape = "box" if mode.nominal else "octagon"
        style = "rounded,filled" if mode.nominal else "filled"
        color = "#dbeafe" if mode.nominal else "#fee2e2"
        notes = ["nominal" if mode.nominal else "off-nominal"]
        notes.append("maneuvers" if mode.maneuvers else "no maneuvers")
        d.node(mode.id, shape=shape, style=style, fillcolor=color,
               label=f"{mode.title}\n({mode.id})\n{', '.join(notes)}")
    d.edge("__initial", spec.mode_initial, label="initial", style="bold")
    if spec.boot_default_mode != spec.mode_initial:
        d.node("__boot", shape="point", width="0.08", label="")
        d.edge("__boot", spec.boot_default_mode, label="boot default\nafter commissioning", style="dotted")
    all_regimes = set(model.regimes)
    for t in spec.mode_transitions:
        if t.generated:
            continue
        parts = [t.trigger]
        if t.guard_text:
            parts.append(f"[{t.guard_text}]")
        if t.sets:
            parts.append("/ " + ", ".join(f"{k} := {_value(v)}" for k, v in t.sets))
        if t.kind == "autonomous" and set(t.regimes) != all_regimes:
            parts.append("in " + ", ".join(r for r in model.regimes if r in t.regimes))
        attrs = {"label": "\n".join(parts), "tooltip": f"{t.id}: {t.cite}" if t.cite else t.id}
        if t.kind == "command":
            attrs.update(style="dashed", color="#1d4ed8", fontcolor="#1d4ed8")
        else:
            attrs.update(color="#111827")
        d.edge(t.source, t.target, **attrs)
    generated = [t for t in spec.mode_transitions if t.generated]
    if generated:
        triggers = []
        for t in generated:
            if t.trigger not in triggers:
                triggers.append(t.trigger)
        lines = [f"Ground command to any mode: {len(generated)} generated edges, not drawn",
                 "from every mode to every other mode, in every regime:"]
        lines += [f"{trig} -> {next(t.target for t in generated if t.trigger == trig)}" for trig in triggers]
        d.node("__any_to_any", shape="note", style="filled", fillcolor="#f3f4f6", color="#6b7280",
               label="\\l".join(lines) + "\\l")
    d.add("subgraph cluster_legend {")
    d.add('  label="legend"; fontsize=9; color="#9ca3af";')
    d.add('  "__l1" [shape=plaintext, label="", width=0.1]; "__l2" [shape=plaintext, label="", width=0.1];')
    d.add('  "__l3" [shape=plaintext, label="", width=0.1]; "__l4" [shape=plaintext, label="", width=0.1];')
    d.add('  "__l1" -> "__l2" [label="autonomous (on-board trigger)"];')
    d.add('  "__l3" -> "__l4" [label="command only (ground)", style=dashed, color="#1d4ed8", fontcolor="#1d4ed8"];')
    d.add("}")
    return _fix_labels(d.text())


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def _fix_labels(text: str) -> str:
    # Left-justified note lines use the DOT escape \l; q() doubled their backslash.
    return text.replace("\\\\l", "\\l")


# ---------------------------------------------------------------- bus

def bus(model: Model) -> str:
    spec = model.spec
    d = _Dot("bus", model)
    d.add(f"label={q(f'{spec.title}: bus states (BCT XB1)')};")
    d.node("__initial", shape="point", width="0.12", label="")
    for s in spec.bus.states:
        if s.id == spec.bus.hosts_software:
            d.node(s.id, shape="box", style="rounded,filled,bold", fillcolor="#dcfce7",
                   label=f"{s.title}\n({s.id})\nhosted software (HSA) runs here")
        else:
            d.node(s.id, shape="box", style="rounded", label=f"{s.title}\n({s.id})")
    d.edge("__initial", spec.bus.initial, label="initial", style="bold")
    for t in spec.bus.transitions:
        parts = [t.trigger]
        if t.warning_s:
            lo, hi = min(t.warning_s), max(t.warning_s)
            parts.append(f"warning {lo:g}-{hi:g} s")
        attrs = {"label": "\n".join(parts), "tooltip": t.id}
        if t.kind == "command":
            attrs.update(style="dashed", color="#1d4ed8", fontcolor="#1d4ed8")
        d.edge(t.source, t.target, **attrs)
    into = [t.id for t in spec.bus.transitions
            if t.target == spec.bus.hosts_software and t.kind == "autonomous"]
    claim = (f"No autonomous transition into {spec.bus.hosts_software}." if not into else
             f"AUTONOMOUS transitions into {spec.bus.hosts_software}: {', '.join(into)}")
    d.node("__note", shape="note", fontsize="9", style="filled", fillcolor="#f3f4f6",
           label=f"dashed: ground command only; solid: autonomous.\\l{claim}\\l")
    return _fix_labels(d.text())


# ---------------------------------------------------------------- regimes

def regimes(model: Model) -> str:
    spec = model.spec
    d = _Dot("regimes", model)
    d.add(f"label={q(f'{spec.title}: operating regimes and allowed roles (this member, other member)')};")
    d.node("__initial", shape="point", width="0.12", label="")
    for r in spec.regimes:
        pairs = ", ".join("-".join(c) for c in r.role_combinations())
        lines = [r.title, f"({r.id})", f"roles: {pairs}",
                 f"autonomous transitions: {'yes' if r.autonomous_transitions else 'no'}",
                 f"fault response: {'yes' if r.fault_response else 'no'}"
                 + (" (priority-gated)" if r.id in model.gated_regimes else "")]
        if r.reset_on_entry:
            lines.append("on entry reset: " + ", ".join(r.reset_on_entry))
        d.node(r.id, shape="box", style="rounded,filled",
               fillcolor="#fef3c7" if r.id in model.gated_regimes else
               "#dbeafe" if r.autonomous_transitions else "#e5e7eb",
               label="\n".join(lines))
    d.edge("__initial", spec.regime_initial, label="initial", style="bold")
    for t in spec.regime_transitions:
        attrs = {"label": t.trigger, "tooltip": t.id}
        if t.kind == "command":
            attrs.update(style="dashed", color="#1d4ed8", fontcolor="#1d4ed8")
        d.edge(t.source, t.target, **attrs)
    return d.text()


# ---------------------------------------------------------------- L2 decision flow

def l2_decision(model: Model) -> str:
    spec, fr = model.spec, model.fr
    d = _Dot("l2_decision", model, rankdir="TB")
    heading = (f"{spec.title}: fault response decision (one level per FR call, order "
               f"{' > '.join(fr.order)}; [FM] Figures 7 and 13)")
    d.add(f"label={q(heading)};")
    d.node("start", shape="circle", style="filled", fillcolor="#2563eb", color="#2563eb", width="0.2",
           label="", tooltip="a changed diagnosis reaches FR")
    title = {s.id: s.title for s in spec.statuses}
    prev, prev_label = "start", ""
    for level in fr.order:
        node = f"level_{level}"
        if level == "L3":
            d.node(node, shape="diamond", style="filled", fillcolor="#fee2e2",
                   label=f"L3: {title.get(fr.l3.status, fr.l3.status)}?\n({fr.l3.status})")
            override = (f"\nif active and {fr.l3.active_override_text}: {fr.l3.override_response}"
                        if fr.l3.active_override is not None else "")
            d.node("l3_out", shape="box", style="rounded,filled", fillcolor="#fecaca",
                   label=f"L3 response (priority {fr.l3.priority})\nif active: {fr.l3.if_active}\n"
                         f"if passive: {fr.l3.if_passive}{override}")
            d.edge(node, "l3_out", label="yes")
        elif level == "L1":
            d.node(node, shape="diamond", style="filled", fillcolor="#fef3c7",
                   label="L1: subsystem error\nwith an action left?")
            rules = [f"{r.status}: {r.action} {r.subsystem}" for r in fr.l1.rules]
            d.node("l1_out", shape="box", style="rounded,filled", fillcolor="#fde68a",
                   label=f"L1 response (priority {fr.l1.priority}), first rule that applies:\\l"
                         + "\\l".join(rules) + f"\\lpower_cycle only while < {fr.l1.power_cycle_limit}"
                         " cycles this episode\\lturn_off only while the subsystem is on\\l")
            d.edge(node, "l1_out", label="yes")
        else:
            d.node(node, shape="box", style="dashed", label="L2: formation table\n(inputs in order)")
            _l2_tree(d, model, node)
        d.edge(prev, node, label=prev_label)
        prev, prev_label = node, "no" if level != "L2" else "no row responds"
    d.node("none", shape="box", style="rounded", label="no response")
    d.edge(prev, "none", label=prev_label)
    extra = []
    if fr.holding is not None:
        extra.append(f"Holding period: a new diagnosis is answered only at {fr.holding.event}.")
    if fr.auto_switch is not None:
        a = fr.auto_switch
        extra.append(f"Auto-switch: a {a.role} member for which {a.when_text} holds at {a.buffer_event}")
        extra.append("promotes itself, takes the L3 escape and broadcasts a role-switch flag.")
    if extra:
        d.node("step_rules", shape="note", fontsize="9", style="filled", fillcolor="#f3f4f6",
               label="\\l".join(extra) + "\\l")
    if model.gated_regimes:
        op = ">=" if fr.offnominal_gate == "at_least" else ">"
        d.node("gate", shape="note", fontsize="9", style="filled", fillcolor="#f3f4f6",
               label=f"Only in {', '.join(model.fr_regimes)}. In {', '.join(model.gated_regimes)} an "
                     f"L1/L2 response is executed only if\\lits priority {op} the highest priority handled "
                     "in the episode; L3 always.\\l")
    return _fix_labels(d.text())


def _l2_tree(d: _Dot, model: Model, entry: str) -> None:
    fr = model.fr
    spec = model.spec
    title = {s.id: s.title for s in spec.statuses}
    inputs = fr.l2.inputs
    root = model.l2_decision_tree()
    leaves: set[int] = set()

    def ident(node: L2Node) -> str:
        if node.all_working:
            return "all_working"
        if node.leaf:
            return f"row_{node.row}"
        return f"l2_{node.prefix or 'root'}"

    def emit(node: L2Node) -> None:
        if node.leaf:
            key = -1 if node.all_working else node.row
            if key in leaves:
                return
            leaves.add(key)
            if node.all_working:
                matched = f"\n(row {node.row} matches)" if node.row else ""
                d.node("all_working", shape="box", style="rounded,filled", fillcolor="#dcfce7",
                       label=f"every status working:\nno formation fault, no response{matched}")
                return
            if node.row == 0:
                d.node("row_0", shape="box", style="rounded,filled", fillcolor="#fecaca",
                       label="no row matches\n(table incomplete)\nno L2 response")
                return
            row = model.l2_row(node.row)
            d.node(ident(node), shape="box", style="rounded,filled", fillcolor="#e0e7ff",
                   label=f"row {row.index} ({row.pattern}), priority {row.priority}\n"
                         f"if active: {row.if_active}\nif passive: {row.if_passive}\nmode: {row.mode}")
            return
        name = inputs[node.depth]
        d.node(ident(node), shape="diamond", style="filled", fillcolor="#f1f5f9",
               label=f"{title.get(name, name)}?\n({name})")
        working, failed = node.children
        emit(working)
        emit(failed)
        d.edge(ident(node), ident(working), label="1 working")
        d.edge(ident(node), ident(failed), label="0 not", style="bold", color="#b91c1c", fontcolor="#b91c1c")

    emit(root)
    d.edge(entry, ident(root), label="")


# ---------------------------------------------------------------- rendering

def dot_binary() -> str | None:
    return shutil.which("dot")


def dot_version(dot: str | None = None) -> str | None:
    dot = dot or dot_binary()
    if not dot:
        return None
    out = subprocess.run([dot, "-V"], capture_output=True, text=True, check=False)
    return (out.stderr or out.stdout).strip()


def render_svg(sources: Sequence[tuple[str, str]], dot: str | None = None) -> dict[str, bytes] | None:
    """Render DOT texts ``(name, text)`` to SVG bytes, in parallel; None if ``dot`` is missing."""
    dot = dot or dot_binary()
    if not dot:
        return None
    procs = []
    for name, text in sources:
        proc = subprocess.Popen([dot, "-Tsvg"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE)
        procs.append((name, text, proc))
    out: dict[str, bytes] = {}
    errors = []
    for name, text, proc in procs:
        stdout, stderr = proc.communicate(text.encode("utf-8"))
        if proc.returncode != 0:
            errors.append(f"{name}: dot failed ({proc.returncode}): {stderr.decode(errors='replace').strip()}")
        out[name] = stdout
    if errors:
        raise RuntimeError("; ".join(errors))
    return out
