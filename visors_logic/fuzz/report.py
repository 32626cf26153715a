"""Fuzz reports: a readable step table, JSON, and the trace as a replayable scenario YAML.

The scenario has the shape :func:`visors_logic.verify.report.scenario` writes for a prove
counterexample (``kind: scenario``, ``initial``, ``replay``, ``expected_trace``, 1 step = one FD
period), with ``source: fuzz``. Its ``replay`` items carry the fuzzer's inputs - ground command,
GNC and bus events, bus warning, ``telemetry`` writes and ``link_in`` (the behaviour of the link
towards that member; both persist until changed) - which :func:`visors_logic.fuzz.shrink.replay_scenario`
re-runs through the spec's Agents, and also what each step saw in a prove counterexample's words
(``unhealthy``, ``diagnosis_changed``, ``delivered``), so the pure step function can replay it
the way ``visors_logic.sim.replay`` replays a prove counterexample. A top-level ``link`` block
holds the link bounds.
"""
from __future__ import annotations

import json
import re
from typing import Any

from .runner import FuzzResult

STATE_KEYS = ("id", "bus", "app_running", "mode", "role", "regime", "epoch")


def _inputs_text(e: dict) -> str:
    parts = []
    if e.get("ground"):
        g = e["ground"].replace("__", ":")
        if "ground_epoch" in e:
            g += f"@e{e['ground_epoch']}"
        parts.append(f"ground {g}")
    if e.get("event"):
        parts.append(f"event {e['event']}")
    if e.get("bus_event"):
        parts.append(f"bus {e['bus_event']}")
    if e.get("bus_warning"):
        parts.append("bus warning")
    if e.get("telemetry"):
        parts.append("tm " + ",".join(f"{k}={_v(v)}" for k, v in e["telemetry"].items()))
    changed = e.get("link_changed")
    if isinstance(changed, dict):  # more than two members: the directions into it that changed
        if changed:
            parts.append("link in: " + ",".join(f"{sender} {b}" for sender, b in changed.items()))
    elif changed:
        parts.append(f"link in: {e['link_in']}")
    if e.get("received"):
        parts.append("rx " + ",".join(e["received"]))
    fr = e.get("fr")
    if fr:
        if fr["level"]:
            what = fr["rule"]
            extra = [r for r in (fr["role_response"], fr["mode_response"])
                     if r not in ("no_switch", "no_mode_switch")]
            parts.append(f"FR {fr['level']} {what}" + (f" ({', '.join(extra)})" if extra else ""))
        elif fr["gated"]:
            parts.append(f"FR held back {fr['rule']}")
        else:
            parts.append("FD: " + (",".join(e.get("unhealthy", [])) or "healthy"))
    elif e.get("diagnosis_changed"):
        parts.append("FD: " + (",".join(e.get("unhealthy", [])) or "healthy") + " (no FR call)")
    if e.get("peers"):  # more than two members: the remotes the tick's FR calls were about
        parts.append("peer " + ",".join(e["peers"]))
    if e.get("sent"):
        parts.append("tx " + ",".join(e["sent"]))
    return "; ".join(parts)


def _v(v) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    return str(v)


def _state(m: dict) -> tuple:
    return tuple(m[k] for k in ("bus", "app_running", "mode", "role", "regime", "epoch", "cams"))


def table(trace: dict, violation=None, max_quiet: int = 2) -> str:
    """One line per member per step; runs of quiet steps (no input, no change) are folded.
    With more than two members a message in flight is named by its receiver (``e2>r2``), as in
    prove's table (:func:`visors_logic.verify.trace.table_rows`), and so is a direction's
    behaviour."""
    head = ("step", "member", "bus", "app", "mode", "role", "regime", "epoch", "cams", "in flight", "inputs")
    rows: list[tuple] = [head]
    steps = [dict(st) for st in trace["steps"]]
    failing = trace.get("failing_step")
    behaviour: dict[Any, str] = {}
    for st in steps:  # the link behaviour persists: show it where it changes
        inputs = []
        for e in st.get("inputs", []):
            e = dict(e)
            link_in = e.get("link_in", "deliver")
            if isinstance(link_in, dict):  # more than two members: {sender: behaviour}
                e["link_changed"] = {sender: b for sender, b in link_in.items()
                                     if b != behaviour.get((sender, e["id"]), "deliver")}
                behaviour.update({(sender, e["id"]): b for sender, b in link_in.items()})
            else:
                e["link_changed"] = link_in != behaviour.get(e["id"], "deliver")
                behaviour[e["id"]] = link_in
            inputs.append(e)
        st["inputs"] = inputs

    def quiet(i: int) -> bool:
        st = steps[i]
        if i == failing or i + 1 == failing or i == len(steps) - 1 or i == 0:
            return False
        if i > 0 and [_state(m) for m in st["members"]] != [_state(m) for m in steps[i - 1]["members"]]:
            return False
        return not any(_inputs_text({k: v for k, v in e.items() if k not in ("received",)})
                       for e in st.get("inputs", []))

    i = 0
    while i < len(steps):
        if quiet(i):
            j = i
            while j < len(steps) and quiet(j):
                j += 1
            if j - i > max_quiet:
                rows.append((f"{i}-{j - 1}", "", "", "", "", "", "", "", "", "", f"({j - i} quiet steps)"))
                i = j
                continue
        st = steps[i]
        inputs_by_id = {e["id"]: e for e in st.get("inputs", [])}
        many = len(st["members"]) > 2
        for k, m in enumerate(st["members"]):
            e = inputs_by_id.get(m["id"])
            if not many:
                link = st["links"][k]  # from member k to the other
                flight = ",".join(f["message"].split("#")[0] + f"@e{f['epoch']}" for f in link["in_flight"]) or "-"
                if link.get("behaviour", "deliver") != "deliver":
                    flight += f" [{link['behaviour']}]"
            else:
                out = [lk for lk in st["links"] if lk["from"] == m["id"]]
                flight = ",".join(f["message"].split("#")[0] + f"@e{f['epoch']}>{lk['to']}"
                                  for lk in out for f in lk["in_flight"]) or "-"
                odd = [f"{lk['behaviour']}>{lk['to']}" for lk in out if lk.get("behaviour", "deliver") != "deliver"]
                if odd:
                    flight += f" [{','.join(odd)}]"
            rows.append((str(st["step"]), m["id"], m["bus"], "up" if m["app_running"] else "down",
                         m["mode"], m["role"], m["regime"], str(m["epoch"]), str(m.get("cams", "")),
                         flight, _inputs_text(e) if e else ""))
        i += 1
    widths = [max(len(r[k]) for r in rows) for k in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    if violation is not None:
        lines.append(f"{violation.property} fails at step {failing}: {violation.message}")
    return "\n".join(lines)


def to_text(result: FuzzResult) -> str:
    lines = [f"fuzz {result.spec}: {result.examples} examples, {result.ticks} ticks in "
             f"{result.seconds:.1f} s ({result.examples_per_s:.1f} examples/s), seed {result.seed}"]
    lines.append(f"  properties: {', '.join(result.properties)}")
    lines.append(f"  assumptions in force: {', '.join(result.in_force) or 'none'}"
                 + (f"; dropped: {', '.join(result.dropped)}" if result.dropped else ""))
    if result.passed:
        lines.append("no violation found")
        return "\n".join(lines)
    v = result.violation
    assert v is not None  # not passed
    head = f"VIOLATED {v.property}" + (f" ({v.member})" if v.member else "") + f" at step {v.step}"
    if result.trace:
        head += f", shrunk to a trace of {len(result.trace['steps']) - 1} steps"
        sh = result.shrink
        if sh:
            head += (f" ({sh['inputs_after']} inputs; from {sh['inputs_before']} inputs over "
                     f"{sh['ticks_before']} steps)")
    lines.append(head)
    lines.append(f"  {v.message}")
    if result.trace:
        lines.append(table(result.trace, v))
    if result.detail:
        lines.append(result.detail)
    lines.append(f"repeat with: --seed {result.seed}")
    return "\n".join(lines)


def to_json(result: FuzzResult) -> str:
    return json.dumps(result.as_dict(), indent=2, sort_keys=True, default=str)


def scenario(result: FuzzResult) -> dict:
    """The shrunk trace as a scenario (shape of :func:`visors_logic.verify.report.scenario`)."""
    trace, v = result.trace, result.violation
    assert trace is not None and v is not None  # only a failed campaign has a scenario
    steps = trace["steps"]
    return {
        "kind": "scenario",
        "name": f"fuzz_{re.sub(r'[^a-z0-9_]', '_', v.property.lower())}",
        "description": f"Counterexample to {v.property} found by visors-logic fuzz (seed {result.seed}): "
                       f"{v.message}",
        "spec": result.spec_dir,
        "source": "fuzz",
        "property": v.property,
        "failing_step": trace["failing_step"],
        "initial": [{k: m[k] for k in STATE_KEYS} for m in steps[0]["members"]],
        "replay": replay_entries(result),
        "expected_trace": [{"step": st["step"], "members": [{k: m[k] for k in STATE_KEYS}
                                                            for m in st["members"]]} for st in steps],
        "link": {"role_bound": result.options["role_bound"], "other_bound": result.options["other_bound"]},
        "seed": result.seed,
        "assumptions": result.in_force,
    }


def replay_entries(result: FuzzResult) -> list[dict]:
    """The inputs of the minimised program, each tick's entry extended with what the step saw,
    in the words of a prove counterexample: ``unhealthy`` statuses, ``diagnosis_changed`` (FD
    handed FR a new diagnosis) and ``delivered`` (indices of the control messages received among
    those still undelivered towards the member, in sending order). The first three make a fuzz
    scenario replayable by the pure step function, like a prove counterexample."""
    if result.program is None:
        return []
    assert result.trace is not None  # set together with the program
    entries = {(e["t"], e["id"]): e for e in result.program.to_entries(result.period)}
    for st in result.trace["steps"][:-1]:
        for e in st.get("inputs", []):
            extra: dict[str, Any] = {}
            if e.get("unhealthy"):
                extra["unhealthy"] = list(e["unhealthy"])
            if e.get("diagnosis_changed"):
                extra["diagnosis_changed"] = True
            if e.get("delivered"):
                extra["delivered"] = list(e["delivered"])
            if extra:
                key = (float(st["t"]), e["id"])
                entries.setdefault(key, {"t": key[0], "id": e["id"]}).update(extra)
    members = result.trace["members"]
    return sorted(entries.values(), key=lambda e: (e["t"], members.index(e["id"])))
