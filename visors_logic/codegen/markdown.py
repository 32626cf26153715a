"""Backend: Markdown documentation of every table of a spec.

``docs/modes.md`` (modes, variables, triggers, transitions), ``docs/bus.md``,
``docs/regimes_roles.md``, ``docs/monitors.md`` (channels, statuses, the FD monitor table),
``docs/fault_response.md`` (order, gating, L3, L1, the L2 table as in [FM] Figure 13),
``docs/fmeca.md`` (both matrices with the printed RPN and S x L x O recomputed side by side) and
``docs/assumptions.md``. Cells come from the IR only; every entry keeps its citation.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .model import Model, float_text


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return float_text(value)
    text = str(value).replace("|", "\\|").replace("\n", " ")
    return text


def _code(value: Any) -> str:
    text = ("true" if value else "false") if isinstance(value, bool) else _cell(value)
    return f"`{text}`" if text else ""


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for row in rows:
        out.append("| " + " | ".join(str(c) for c in row) + " |")
    return out + [""]


def _page(model: Model, title: str) -> list[str]:
    return [f"# {title}", ""] + [f"> {line}" for line in model.header_lines()] + [""]


def generate(model: Model) -> dict[str, str]:
    pages = {
        "docs/modes.md": _modes(model),
        "docs/bus.md": _bus(model),
        "docs/regimes_roles.md": _regimes(model),
        "docs/monitors.md": _monitors(model),
        "docs/fault_response.md": _fault_response(model),
        "docs/fmeca.md": _fmeca(model),
        "docs/assumptions.md": _assumptions(model),
    }
    return {path: "\n".join(lines).rstrip("\n") + "\n" for path, lines in pages.items()}


# ---------------------------------------------------------------- pages

def _modes(model: Model) -> list[str]:
    spec = model.spec
    L = _page(model, f"Mission modes of `{model.name}`")
    L += [f"Initial mode: `{spec.mode_initial}`; boot default after commissioning: "
          f"`{spec.boot_default_mode}`. Diagram: [`../diagrams/modes.svg`](../diagrams/modes.svg).", ""]
    L += ["## Modes", ""]
    L += _table(["id", "title", "nominal", "maneuvers"],
                [(_code(m.id), _cell(m.title), _cell(m.nominal), _cell(m.maneuvers)) for m in spec.modes])
    L += ["## Mode variables", ""]
    L += _table(["id", "type", "initial"],
                [(_code(v.id), _cell(str(v.type)), _code(v.initial)) for v in spec.variables])
    L += ["## Triggers", ""]
    L += _table(["id", "source", "title"],
                [(_code(t.id), t.source, _cell(t.title)) for t in spec.triggers])
    own = [t for t in spec.mode_transitions if not t.generated]
    L += ["## Transitions", "",
          "`command` transitions fire only on a ground command (in every regime); `autonomous` ones "
          "only on an on-board trigger and only in the listed regimes. Guards on one (mode, trigger) "
          "were proved exclusive when the spec was loaded.", ""]
    L += _table(["id", "from", "to", "trigger", "kind", "guard", "sets", "regimes", "source"],
                [(_code(t.id), _code(t.source), _code(t.target), _code(t.trigger), t.kind,
                  _code(t.guard_text), _code(", ".join(f"{k} := {_cell(v)}" for k, v in t.sets)),
                  ", ".join(r for r in model.regimes if r in t.regimes), _cell(t.cite))
                 for t in own])
    generated = [t for t in spec.mode_transitions if t.generated]
    if generated:
        targets: list[str] = []
        for t in generated:
            if t.target not in targets:
                targets.append(t.target)
        L += ["## Ground commands to any mode (generated)", "",
              f"`command_any_to_any` adds {len(generated)} command transitions: trigger "
              "`cmd_mode_<target>` from every other mode. "
              f"{_cell(generated[0].cite)}", ""]
        L += _table(["trigger", "to", "from"],
                    [(_code(next(t.trigger for t in generated if t.target == target)), _code(target),
                      ", ".join(f"`{t.source}`" for t in generated if t.target == target))
                     for target in targets])
    return L


def _bus(model: Model) -> list[str]:
    spec = model.spec
    L = _page(model, f"Bus states of `{model.name}`")
    L += [f"Initial state: `{spec.bus.initial}`. The hosted software (all of this logic) runs only in "
          f"`{spec.bus.hosts_software}`. Diagram: [`../diagrams/bus.svg`](../diagrams/bus.svg).", ""]
    L += _table(["id", "title"], [(_code(s.id), _cell(s.title)) for s in spec.bus.states])
    L += ["## Transitions", ""]
    L += _table(["id", "from", "to", "trigger", "kind", "warning [s]"],
                [(_code(t.id), _code(t.source), _code(t.target), _code(t.trigger), t.kind,
                  " - ".join(f"{w:g}" for w in t.warning_s)) for t in spec.bus.transitions])
    return L


def _regimes(model: Model) -> list[str]:
    spec = model.spec
    rs = spec.role_switch
    L = _page(model, f"Operating regimes and roles of `{model.name}`")
    L += [f"Initial regime: `{spec.regime_initial}`. Diagram: "
          "[`../diagrams/regimes.svg`](../diagrams/regimes.svg). Role pairs are (this member, other member).", ""]
    L += _table(["id", "title", "allowed roles", "autonomous transitions", "fault response",
                 "priority-gated", "reset on entry"],
                [(_code(r.id), _cell(r.title), ", ".join("-".join(c) for c in r.role_combinations()),
                  _cell(r.autonomous_transitions), _cell(r.fault_response), _cell(r.id in model.gated_regimes),
                  ", ".join(f"`{x}`" for x in r.reset_on_entry)) for r in spec.regimes])
    L += ["## Regime transitions", ""]
    L += _table(["id", "from", "to", "trigger", "kind"],
                [(_code(t.id), _code(t.source), _code(t.target), _code(t.trigger), t.kind)
                 for t in spec.regime_transitions])
    L += ["## Roles", ""]
    L += _table(["id", "maneuvers", "title"], [(_code(r.id), _cell(r.maneuvers), _cell(r.title)) for r in spec.roles])
    L += ["## Role switch", "",
          f"- demote before promote: {_cell(rs.demote_before_promote)}"
          + ("" if rs.demote_before_promote else " (the sender demotes itself one step after its handover)"),
          f"- RecvSwitch: `{rs.recv_switch}`" + (" (a passive member promotes itself on its own row)"
                                                 if rs.recv_switch == "self_promote" else
                                                 " (a passive member promotes only on a received handover)"),
          (f"- epochs: yes, initial epoch {rs.epoch_initial}; a command is accepted only with an epoch "
           "strictly greater than the receiver's" if rs.epochs else
           "- epochs: no; every role message is accepted when accept_when holds"),
          f"- accepted when: `{_cell(rs.accept_when_text)}`",
          f"- on boot: role `{rs.role_on_boot}`, regime `{rs.regime_on_boot}`", ""]
    return L


def _monitors(model: Model) -> list[str]:
    spec = model.spec
    L = _page(model, f"Fault detection of `{model.name}`")
    L += [f"FD runs every {float_text(spec.fd_period_s)} s. A condition counts once it has held on every "
          "sample for at least its persistence; the conditions of a status combine by OR/AND; a "
          "status read by another monitor is diagnosed first in the same cycle; FD passes a "
          "diagnosis to FR only when it differs from the previous one ([FM] Fault Detection "
          "Implementation, Table 3).", ""]
    L += ["## Telemetry channels", ""]
    L += _table(["id", "type", "unit", "source", "nominal", "title"],
                [(_code(c.id), str(c.type), _cell(c.unit), c.source, _code(c.nominal), _cell(c.title))
                 for c in spec.channels])
    L += ["## Statuses", "", "`working` statuses are true when the function works (the L2 table's 1); "
          "their monitor diagnoses the fault (\"Not Running\", \"Disconnected\").", ""]
    L += _table(["id", "group", "polarity", "subsystem", "error", "title"],
                [(_code(s.id), s.group, s.polarity, _cell(s.subsystem), _cell(s.error), _cell(s.title))
                 for s in spec.statuses])
    L += ["## Monitor table (one row per condition, in diagnosis order)", "",
          "The columns of [FM] Table 3; these are the FD parallel arrays (`FD_*` parameters).", ""]
    rows = []
    for k, row in enumerate(model.fd_rows):
        c = row.condition
        if row.tabular:
            channel, compare, value = _code(c.channel), _code(c.compare), _code(c.value)
        else:
            channel, compare, value = f"`{_cell(c.text)}`", "", ""
        rows.append((k, channel, row.combine.upper(), compare, value, f"{float_text(c.persistence_s)} s",
                     _code(row.status), _cell(c.cite)))
    L += _table(["row", "telemetry channel", "combination", "comparison", "threshold", "persistence",
                 "status", "source"], rows)
    return L


def _fault_response(model: Model) -> list[str]:
    fr = model.fr
    L = _page(model, f"Fault response of `{model.name}`")
    op = ">=" if fr.offnominal_gate == "at_least" else ">"
    L += [f"One FR call prescribes exactly one level, the first that applies in the order "
          f"**{' > '.join(fr.order)}**. Fault response runs in {', '.join(f'`{r}`' for r in model.fr_regimes)}; "
          f"in {', '.join(f'`{r}`' for r in model.gated_regimes) or 'no regime'} an L1 or L2 response is "
          f"executed only if its priority {op} the highest priority handled in the episode (`offnominal_gate: "
          f"{fr.offnominal_gate}`); L3 is always answered. Decision flow: "
          "[`../diagrams/l2_decision.svg`](../diagrams/l2_decision.svg).", ""]
    L += ["## L3 (escape decision)", ""]
    L += _table(["status", "if active", "if passive", "priority"],
                [(_code(fr.l3.status), _code(fr.l3.if_active), _code(fr.l3.if_passive), fr.l3.priority)])
    if fr.l3.active_override is not None:
        L += [f"Active override: an active member for which `{_cell(fr.l3.active_override_text)}` holds gets "
              f"`{fr.l3.override_response}` instead of `{fr.l3.if_active}`.", ""]
    if fr.auto_switch is not None or fr.holding is not None:
        L += ["## Step-level rules", ""]
        if fr.holding is not None:
            L += [f"- Holding period: a new diagnosis is answered only at `{fr.holding.event}`, on the "
                  "diagnosis current then."]
        if fr.auto_switch is not None:
            a = fr.auto_switch
            L += [f"- Auto-switch: a `{a.role}` member for which `{_cell(a.when_text)}` holds starts a buffer; "
                  f"if it still holds at `{a.buffer_event}` it promotes itself without the other's approval, "
                  "takes the L3 escape and broadcasts a role-switch flag."]
        L.append("")
    L += ["## L1 (subsystem rules)", "",
          f"The first rule whose status is set and whose subsystem is on applies (a power cycle also "
          f"needs fewer than {fr.l1.power_cycle_limit} cycles of the subsystem in the episode). "
          f"Priority {fr.l1.priority}.", ""]
    L += _table(["#", "status", "subsystem", "action"],
                [(k + 1, _code(r.status), _code(r.subsystem), _code(r.action)) for k, r in enumerate(fr.l1.rules)])
    L += ["## L2 (formation table, [FM] Figure 13)", "",
          "1 = working, 0 = not, - = irrelevant; the first matching row is chosen. When every input "
          "is working there is no formation fault and nothing to respond to, whichever row matches.", ""]
    header = ["row"] + [f"`{i}`" for i in fr.l2.inputs] + ["role if active", "role if passive", "mode", "priority"]
    L += _table(header, [[r.index] + list(r.pattern) + [_code(r.if_active), _code(r.if_passive), _code(r.mode),
                                                         r.priority] for r in fr.l2.rows])
    lookup = model.l2_lookup
    unmatched = sum(1 for v in lookup if v == 0)
    faulty = [v for i, v in enumerate(lookup) if i != model.l2_all_working]
    hits = {r.index: sum(1 for v in faulty if v == r.index) for r in fr.l2.rows}
    L += [f"Of the {len(lookup)} input combinations, {len(lookup) - unmatched} match a row"
          + (f" and **{unmatched} match none**." if unmatched else " (the table is complete)."),
          "Faulty combinations answered by each row (first match): "
          + ", ".join(f"row {k}: {v}" for k, v in hits.items()) + ".", ""]
    return L


def _fmeca(model: Model) -> list[str]:
    L = _page(model, f"FMECA of `{model.name}`")
    L += ["RPN = severity x likelihood x observability, each rated 1-5. The column *RPN (paper)* is "
          "the value printed in the paper, *S x L x O* is recomputed from the ratings; the loader "
          "rejects a spec where they differ.", ""]
    for m in model.spec.fmeca:
        L += [f"## `{m.id}`", "", f"{_cell(m.cite)}. Functions: {', '.join(f'`{f}`' for f in m.functions)}; "
              f"members: {', '.join(f'`{x}`' for x in m.members)}.", ""]
        rows = []
        for s in m.scenarios:
            product = s.severity * s.likelihood * s.observability
            faults = ("not stated" if s.faults is None else
                      "; ".join(f"{f.function} ({f.member}, {f.onset}" + (f", {f.cause}" if f.cause else "") + ")"
                                for f in s.faults))
            rows.append((_cell(s.id), s.severity, s.likelihood, s.observability, s.rpn, product,
                         "yes" if product == s.rpn else "**NO**", _cell(faults), _cell(s.stated)))
        L += _table(["scenario", "S", "L", "O", "RPN (paper)", "S x L x O", "match", "faults", "stated"], rows)
        ranked = sorted(m.scenarios, key=lambda s: (-s.rpn, m.scenarios.index(s)))
        L += ["Highest RPN: " + ", ".join(f"#{s.id} ({s.rpn})" for s in ranked[:3]) + ".", ""]
    if not model.spec.fmeca:
        L += ["The spec has no FMECA.", ""]
    return L


def _assumptions(model: Model) -> list[str]:
    L = _page(model, f"Environment assumptions of `{model.name}`")
    L += _table(["id", "assumption", "source"],
                [(_code(a.id), _cell(a.text), _cell(a.cite)) for a in model.spec.assumptions])
    link = model.spec.link
    L += [f"The inter-satellite link holds at most {link.capacity} role messages per direction and may "
          + (", ".join(link.behaviours) if link.behaviours else "do none of drop, delay, duplicate, reorder")
          + " (`link` in assumptions.yaml).", ""]
    return L
