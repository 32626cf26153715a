"""Counterexamples: decode a Z3 model into a step-by-step table, JSON and a replayable scenario.

Each row is one step of the formation: for each member its bus state, whether its software
runs, mode, role, regime, epoch (and the ghost CAM counter), the role messages in flight on
each link, and the inputs that drove the step (ground command, GNC event, bus event and warning,
the statuses that were not healthy, whether FD reported a changed diagnosis, which in-flight
messages were delivered).
"""
from __future__ import annotations

import json
from typing import Any

import z3

from ..semantics.member import NONE
from .formation import FormationModel, Frame


def _val(model: z3.ModelRef, term) -> Any:
    v = model.eval(term, model_completion=True)
    if z3.is_true(v):
        return True
    if z3.is_false(v):
        return False
    if z3.is_int_value(v):
        return v.as_long()
    return str(v)


def decode(fm: FormationModel, trace, names: tuple[str, ...] | None = None) -> dict:
    """A JSON-ready counterexample: {"steps": [...], "failing_step": k, "members": [...]}."""
    model = trace.model
    names = names or tuple(s.id for s in fm.spec.spacecraft)
    healthy = {s.id: s.polarity == "working" for s in fm.spec.statuses}
    steps = []
    for i in range(trace.length):
        f: Frame = trace.frames[i]
        row: dict[str, Any] = {"step": i, "members": [], "links": []}
        for x in fm.members:
            m = f.members[x]
            row["members"].append({
                "id": names[x], "bus": _val(model, m["bus"]), "app_running": _val(model, m["app"]),
                "mode": _val(model, m["mode"]), "role": _val(model, m["role"]),
                "regime": _val(model, m["regime"]), "epoch": _val(model, m["epoch"]),
                "cams": _val(model, m["cams"]),
                "variables": {k: _val(model, v) for k, v in m["vars"].items()},
                "power_cycles": [_val(model, c) for c in m["cycles"]],
            })
        for c, (x, y) in enumerate(fm.directions):
            slots = [{"slot": k, "epoch": _val(model, epoch),
                      "kind": "flag" if _val(model, flag) else "handover"}
                     for k, (valid, epoch, flag) in enumerate(f.channels[c]) if _val(model, valid)]
            row["links"].append({"from": names[x], "to": names[y], "in_flight": slots})
        if f.inputs and i < trace.length - 1:
            row["inputs"] = []
            for x in fm.members:
                inp = f.inputs[x]
                faults = sorted(k for k, t in inp["statuses"].items() if _val(model, t) != healthy[k])
                ground = _val(model, inp["ground"])
                entry = {
                    "id": names[x], "ground": None if ground == NONE else ground,
                    "event": _none(_val(model, inp["event"])),
                    "bus_event": _none(_val(model, inp["bus_event"])),
                    "bus_warning": _val(model, inp["warning"]),
                    "diagnosis_changed": _val(model, inp["changed"]), "unhealthy": faults,
                    "delivered": [k for c in fm.into(x)
                                  for k, (valid, _, _) in enumerate(trace.frames[i].channels[c])
                                  if _val(model, valid) and _val(model, f.link[c]["deliver"][k])],
                }
                if fm.n > 2:  # slot numbers per direction: say which
                    entry["delivered"] = [{"from": names[fm.directions[c][0]], "slot": k} for c in fm.into(x)
                                          for k, (valid, _, _) in enumerate(trace.frames[i].channels[c])
                                          if _val(model, valid) and _val(model, f.link[c]["deliver"][k])]
                    entry["peer"] = names[fm.remotes[x][_val(model, inp["peer"])]]
                if ground and ground.startswith("role__"):
                    entry["ground_epoch"] = _val(model, inp["ground_epoch"])
                row["inputs"].append(entry)
        steps.append(row)
    return {"failing_step": trace.failing_step, "members": list(names), "steps": steps,
            "app_status": fm.spec.facts.app_status}


def _none(v):
    return None if v == NONE else v


TABLE_HEAD = ("step", "member", "bus", "app", "mode", "role", "regime", "epoch", "in flight", "inputs")


def table_rows(cex: dict) -> list[tuple[str, ...]]:
    """One row of :data:`TABLE_HEAD` cells per member per step (the text table and the HTML
    report's). With more than two members a message in flight is named by its receiver."""
    many = len(cex["members"]) > 2
    rows: list[tuple[str, ...]] = []
    for st in cex["steps"]:
        inputs = {e["id"]: e for e in st.get("inputs", [])}
        for m in st["members"]:
            inp = inputs.get(m["id"])
            flight = ",".join(("flag" if s.get("kind") == "flag" else "") + f"e{s.get('epoch')}"
                              + (f">{link['to']}" if many else "")
                              for link in st.get("links", []) if link.get("from") == m["id"]
                              for s in link.get("in_flight", []))
            rows.append((str(st["step"]), m["id"], m["bus"], "up" if m["app_running"] else "down",
                         m["mode"], m["role"], m["regime"], str(m["epoch"]), flight or "-",
                         inputs_text(inp, cex.get("app_status", "")) if inp else ""))
    return rows


def table(cex: dict) -> str:
    """The counterexample as an aligned text table, one line per member per step."""
    rows = [TABLE_HEAD, *table_rows(cex)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(TABLE_HEAD))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    lines.append(f"property fails at step {cex['failing_step']}")
    return "\n".join(lines)


def inputs_text(inp: dict, app_status: str = "") -> str:
    """A member's inputs of one step in words (ground command, events, FD, deliveries)."""
    parts = []
    if inp["ground"]:
        g = inp["ground"].replace("__", ":")
        if "ground_epoch" in inp:
            g += f"@e{inp['ground_epoch']}"
        parts.append(f"ground {g}")
    if inp["event"]:
        parts.append(f"event {inp['event']}")
    if inp["bus_event"]:
        parts.append(f"bus {inp['bus_event']}")
    if inp["bus_warning"]:
        parts.append("bus warning")
    if inp["diagnosis_changed"]:
        parts.append("FD: " + (",".join(inp["unhealthy"]) or "healthy"))
    elif app_status and app_status in inp["unhealthy"]:
        # An unreported diagnosis does not reach FR; only the assert handler reads it.
        parts.append(f"FSW assert ({app_status}=0)")
    if inp["delivered"]:
        parts.append("rx " + ",".join(f"{d['from']} slot {d['slot']}" if isinstance(d, dict) else f"slot {d}"
                                     for d in inp["delivered"]))
    if inp.get("peer") and inp["diagnosis_changed"]:
        parts.append(f"peer {inp['peer']}")  # the remote the FR call is about (more than two)
    return "; ".join(parts)


def to_json(cex: dict) -> str:
    return json.dumps(cex, indent=2, sort_keys=True)
