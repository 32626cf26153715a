"""Fleet campaigns: campaign files whose ``base:`` is a seed-002 fleet scenario (``kind: fleet``).

The same file format, command, store, summary and report as VISORS campaigns (model.py); what
varies is a fleet's::

    kind: campaign
    name: aff_correction_monitor
    base: ../aff/fault_one_no_correction.yaml
    runs: 40
    seed: 12
    set: {duration_s: 21600, faults: []}
    vary:
      faults:                        # each entry: `count` faults, present with `probability`
        - what: {choice: [no_correction, stuck_thrusters]}   # default no_correction
          member: {integer: [0, 4]}  # optional; left out: uniform over the healthy members
          at_s: {uniform: [600, 7200]}
          count: {integer: [1, 2]}   # default 1: faults of this entry, on distinct members
          probability: 0.8
      aff: {range_sigma_m: {uniform: [0.01, 0.04]}, angle_sigma_arcsec: {uniform: [0.5, 2]}}
      monitor: {factor: .., grace_s: .., persistence_s: .., window: {integer: [5, 20]}}
      controller: {e_max_m: ..}
      formation: {radius_m: ..}
      noise_n: {loguniform: [1.0e-7, 1.0e-6]}
      response: {choice: [none, exclude]}   # or spec: the spec's Agents decide (needs a spec)

**Faulty members.** Faults are on distinct members and at least one member stays healthy (the
campaign is refused otherwise, located at the ``count``). Slot k of entry i draws its own
``what``, ``member`` and ``at_s`` (parameters ``faults[i][k].<key>``); a ``member`` left out
picks uniformly among the members not yet faulty (base faults first, then the entries in
order); a drawn ``member`` that is already faulty moves to the next healthy member (cyclically).
The run seed and the latent vector are those of model.py: run ``index`` is reproducible from
(campaign, seed, index) alone.

**Outcome classes** of a fleet run, the first that applies (``flags`` lists all that apply):

=================  =======================================================================
formation_break    a healthy observer's centre cost (Eq. 13) exceeded the break threshold
                   ([AFF] Section III.C: two or more members that stop correcting break it)
false_exclusion    a healthy observer excluded a healthy member (``response: exclude``)
false_alarm        the correction monitor flagged a healthy member
fault_missed       an injected fault was not flagged by the end of the run
failed_expectation some expectation of the scenario (or of the campaign's ``expect:``) failed
passed             none of the above
crashed            the simulation raised (a bug; the record holds the error)
=================  =======================================================================

Physics first (the formation lost, then a healthy member wrongly removed, then wrongly flagged),
then the monitor's misses, then the scenario's own expectations. A break the campaign expects
(the two-fault case without a response) is still a ``formation_break``: the outcome says what
happened, ``expect:`` what was wanted.

**Statistics** (summary.json ``fleet``): detection latency (first alarm by a healthy observer
minus the fault time; median, min, max and a histogram), faults detected with a Wilson interval,
false alarms per healthy member-hour (healthy members times the run length, summed over runs)
with the exact (Garwood) Poisson 95 % interval, formation breaks, and the delta-v and RMS
formation-error distributions.
"""
from __future__ import annotations

import math
from collections import Counter
from typing import Any

from ..fleet.scenario import response_of
from ..spec.errors import Collector
from ..spec.yamlsource import Node
from .model import DIST, SCHEMA, Param, _bounds, _dist_param
from .sampling import drawn_number

FLEET_FAULT_KINDS = ("no_correction", "stuck_thrusters")
RESPONSES = ("none", "exclude", "spec")  # spec: the spec's Agents decide (fleet/logic.py; needs a spec)
CLASSES = ("formation_break", "false_exclusion", "false_alarm", "fault_missed", "failed_expectation", "passed",
           "crashed")
COLORS = {"formation_break": "#c0392b", "false_exclusion": "#e67e22", "false_alarm": "#8e44ad",
          "fault_missed": "#2980b9", "failed_expectation": "#f1c40f", "passed": "#27ae60", "crashed": "#34495e"}

_prob = {"type": "number", "minimum": 0, "maximum": 1}
FAULT = {"type": "object", "additionalProperties": False, "required": ["at_s"],
         "properties": {"what": DIST, "member": DIST, "at_s": DIST, "count": DIST, "probability": _prob,
                        "note": {"type": "string"}}}
#: group -> keys of the fleet scenario each varies (the same names as in the scenario file)
GROUPS: dict[str, tuple[str, ...]] = {
    "aff": ("range_sigma_m", "angle_sigma_arcsec"),
    "monitor": ("factor", "grace_s", "persistence_s", "window"),
    "controller": ("e_max_m",),
    "formation": ("radius_m",),
}
SCALARS = ("noise_n", "response")
VARY: dict[str, Any] = {
    "type": "object", "additionalProperties": False,
    "properties": {"faults": {"type": "array", "items": FAULT},
                   **{g: {"type": "object", "additionalProperties": False, "properties": {k: DIST for k in keys}}
                      for g, keys in GROUPS.items()},
                   **{k: DIST for k in SCALARS}},
}
FLEET_SCHEMA: dict[str, Any] = {**SCHEMA, "title": "visors-logic fleet campaign",
                                "properties": {**SCHEMA["properties"], "vary": VARY}}
#: the lowest value each varied number may take, and whether it is excluded
_LOW = {"aff.range_sigma_m": (0.0, True), "aff.angle_sigma_arcsec": (0.0, True), "monitor.factor": (0.0, True),
        "monitor.grace_s": (0.0, False), "monitor.persistence_s": (0.0, False), "monitor.window": (1, False),
        "controller.e_max_m": (0.0, True), "formation.radius_m": (0.0, True), "noise_n": (0.0, False)}
_INTEGRAL = ("monitor.window",)

VISORS_ONLY = ("link_outages", "navigation", "initial_orbit", "bus_exit_warnings", "link", "timers")
FLEET_ONLY = (*GROUPS, *SCALARS)
VISORS_FAULT_ONLY = ("spacecraft", "duration_s", "signature", "bus_event", "warning_s", "persistent", "value")
FLEET_FAULT_ONLY = ("member", "count")


def foreign_keys(data: Node, fleet: bool, out: Collector) -> None:
    """Keys of the other kind of campaign, each refused where it is written."""
    vary = data.get("vary")
    if not isinstance(vary, Node):
        return
    here, other = ("a fleet scenario (kind: fleet)", "a VISORS") if fleet else ("a VISORS scenario", "a fleet")
    allowed = ("faults, " + ", ".join(FLEET_ONLY)) if fleet else ("faults, " + ", ".join(VISORS_ONLY))
    for key in vary:
        if key in (VISORS_ONLY if fleet else FLEET_ONLY):
            out.error(vary.key_at(key), f"vary.{key} is {other} campaign key; this campaign's base is {here}",
                      f"remove it (this campaign varies {allowed}), or base the campaign on "
                      + ("a scenarios/visors file" if fleet else "a scenarios/aff fleet file"))
    faults = vary.get("faults")
    if not isinstance(faults, list):
        return
    for i, f in enumerate(faults):
        if not isinstance(f, Node):
            continue
        for key in f:
            if key in (VISORS_FAULT_ONLY if fleet else FLEET_FAULT_ONLY):
                fix = ("a fleet fault names a member (integer or choice), what (no_correction or "
                       "stuck_thrusters), at_s, count and probability" if fleet else
                       "a VISORS fault names a spacecraft (dsc, osc, active, passive, both), what, at_s, "
                       "duration_s and probability")
                out.error(f.key_at(key), f"vary.faults[{i}].{key} is {other} fault key; this campaign's base is "
                          f"{here}", fix)


def _count_range(f: Any) -> tuple[int, int]:
    if "count" not in f:
        return 1, 1
    b = _bounds(f["count"])
    return (int(b[0]), int(b[1])) if b is not None else (1, 1)


def layout(vary: Node, out: Collector) -> list[Param]:
    """The latent coordinates of a fleet ``vary`` mapping, in a fixed order (the seed last)."""
    from ..errors import Location

    params: list[Param] = []
    quiet = Collector()  # slots after the first repeat their entry's distributions: report once

    def add(name: str, node: Any, loc: Any, to: Collector = out) -> None:
        p = _dist_param(name, node, loc, to)
        if p is not None:
            params.append(p)

    for i, f in enumerate(vary.get("faults") or []):
        if "probability" in f:
            params.append(Param(f"faults[{i}].occurs", "occurs", (float(f["probability"]),), f.at("probability")))
        if "count" in f:
            add(f"faults[{i}].count", f["count"], f.at("count"))
        for k in range(max(_count_range(f)[1], 0)):
            to = out if k == 0 else quiet
            for key in ("what", "at_s"):
                if key in f:
                    add(f"faults[{i}][{k}].{key}", f[key], f.at(key), to)
            if "member" in f:
                add(f"faults[{i}][{k}].member", f["member"], f.at("member"), to)
            else:
                params.append(Param(f"faults[{i}][{k}].member", "pick", (), f.loc))
    for group, keys in GROUPS.items():
        g: Any = vary.get(group) or {}
        for key in keys:
            if key in g:
                add(f"{group}.{key}", g[key], g.at(key))
    for key in SCALARS:
        if key in vary:
            add(key, vary[key], vary.at(key))
    params.append(Param("seed", "seed", (), vary.loc if isinstance(vary, Node) else Location("<campaign>")))
    return params


def _options(node: Any) -> list:
    if isinstance(node, dict) and "choice" in node:
        return list(node["choice"])
    return [node] if not isinstance(node, dict) else []


def _integral(node: Any) -> bool:
    """Does the distribution (or constant) take whole numbers only?"""
    def whole(x: Any) -> bool:
        return isinstance(x, int) and not isinstance(x, bool)
    if isinstance(node, dict):
        if "integer" in node:
            return True
        return "choice" in node and all(whole(x) for x in node["choice"])
    return whole(node)


def check_values(vary: Node, base: dict, out: Collector, has_spec: bool = False) -> None:
    """Values no run may take: unknown fault kinds, members outside the fleet, too many faulty
    members, fault times after the end, noise levels and thresholds out of range."""
    n = base.get("spacecraft")
    n = n if isinstance(n, int) and not isinstance(n, bool) else None
    duration = float(base.get("duration_s", 0.0) or 0.0)
    most = len({f.get("member") for f in base.get("faults") or [] if isinstance(f, dict)})
    faults = vary.get("faults") or []
    for i, f in enumerate(faults):
        if "what" in f:
            for w in _options(f["what"]):
                if w not in FLEET_FAULT_KINDS:
                    out.error(f.at("what"), f"unknown fleet fault kind {w!r}",
                              f"use one of {', '.join(FLEET_FAULT_KINDS)}")
        if "member" in f:
            b = _bounds(f["member"])
            if not _integral(f["member"]) or b is None:
                out.error(f.at("member"), f"faults[{i}].member must be a member's index: an integer, "
                          "{integer: [lo, hi]} or {choice: [...]} of integers",
                          "write e.g. member: {integer: [0, 4]}, or leave it out for any healthy member")
            elif n is not None and (b[0] < 0 or b[1] > n - 1):
                out.error(f.at("member"), f"faults[{i}].member can be {b[1] if b[1] > n - 1 else b[0]}: the fleet "
                          f"has members 0 to {n - 1}", f"keep member within [0, {n - 1}]")
        b = _bounds(f["at_s"])
        if b is not None and (b[1] > duration or b[0] < 0):
            out.error(f.at("at_s"), f"faults[{i}].at_s can be {b[1] if b[1] > duration else b[0]} s, outside the "
                      f"run (0 to {duration} s)", "keep the distribution within duration_s (see set:)")
        if "count" in f:
            b = _bounds(f["count"])
            if not _integral(f["count"]) or b is None or b[0] < 0:
                out.error(f.at("count"), f"faults[{i}].count must be a whole number of faults >= 0",
                          "write e.g. count: 2 or count: {integer: [1, 2]}")
                continue
        most += max(_count_range(f)[1], 0)
        if n is not None and most > n - 1:
            out.error(f.at("count") if "count" in f else f.loc,
                      f"up to {most} faulty members of {n}: at least one member must stay healthy "
                      "(faults are on distinct members)", f"keep the faults' counts to {n - 1} in all")
            break
    if "response" in vary:
        for r in _options(vary["response"]):
            if r not in RESPONSES:
                out.error(vary.at("response"), f"unknown response {r!r}", f"use one of {', '.join(RESPONSES)}")
            elif r == "spec" and not has_spec:
                out.error(vary.at("response"), "response: spec needs a spec whose Agents decide, and neither the "
                          "campaign nor its base scenario names one",
                          "add 'spec: <directory>' to the campaign (e.g. ../../spec/aff5), or use none/exclude")
    for group, keys in GROUPS.items():
        g: Any = vary.get(group) or {}
        for key in keys:
            if key in g:
                _check_low(f"{group}.{key}", g[key], g.at(key), out)
    if "noise_n" in vary:
        _check_low("noise_n", vary["noise_n"], vary.at("noise_n"), out)


def _check_low(name: str, node: Any, loc: Any, out: Collector) -> None:
    if name in _INTEGRAL and not _integral(node):
        out.error(loc, f"{name} takes whole numbers", f"write e.g. {name.split('.')[-1]}: {{integer: [5, 20]}}")
        return
    b = _bounds(node)
    low, strict = _LOW[name]
    if b is None:
        out.error(loc, f"{name} must be a number or a numeric distribution", "write e.g. {uniform: [lo, hi]}")
    elif b[0] < low or (strict and b[0] <= low):
        out.error(loc, f"{name} can be {b[0]}: it must be {'>' if strict else '>='} {low}",
                  f"keep the low end {'above' if strict else 'at or above'} {low}")


# ------------------------------------------------------------------ sampling


def _num(x: Any) -> Any:
    """A drawn value as the scenario file writes it (sampling.drawn_number): floats to 7
    significant digits at every magnitude, numpy integers as int."""
    return drawn_number(x, decimals=None)


def scenario(campaign, drawn: dict[str, Any], index: int) -> dict:
    """The concrete fleet scenario of run ``index`` from its drawn values (sampling.scenario)."""
    from .sampling import run_base

    sc = run_base(campaign, drawn, index)
    vary = campaign.vary

    def get(name: str, const: Any) -> Any:
        return _num(drawn[name]) if name in drawn else const

    n = int(sc["spacecraft"])
    faults = [dict(f) for f in sc.get("faults") or []]
    taken = {int(f["member"]) for f in faults}
    for i, f in enumerate(vary.get("faults") or []):
        if not get(f"faults[{i}].occurs", True):
            continue
        for k in range(int(get(f"faults[{i}].count", f.get("count", 1)))):
            healthy = [m for m in range(n) if m not in taken]
            name = f"faults[{i}][{k}].member"
            if "member" not in f:
                member = healthy[min(int(drawn[name] * len(healthy)), len(healthy) - 1)]
            else:
                member = int(get(name, f["member"]))
                while member in taken:  # distinct members: the next healthy one
                    member = (member + 1) % n
            taken.add(member)
            faults.append({"member": member, "at_s": get(f"faults[{i}][{k}].at_s", f["at_s"]),
                           "what": get(f"faults[{i}][{k}].what", f.get("what", "no_correction"))})
    sc["faults"] = faults
    for group, keys in GROUPS.items():
        g = vary.get(group)
        if g:
            section = dict(sc.get(group) or {})
            for key in keys:
                if key in g:
                    section[key] = get(f"{group}.{key}", g[key])
            sc[group] = section
    for key in SCALARS:
        if key in vary:
            sc[key] = get(key, vary[key])
    sc.pop("spec", None)
    if campaign.spec_dir is not None:  # absolute here; scenario_yaml writes it relative to its file
        sc["spec"] = str(campaign.spec_dir)
    return sc


# ------------------------------------------------------------------ records


def fault_class(sc: dict) -> str:
    """The faults a run injects by kind and count, with the response ('none': no fault)."""
    kinds = Counter(str(f.get("what", "no_correction")) for f in sc.get("faults") or [])
    text = "+".join(f"{c}x {k}" if c > 1 else k for k, c in sorted(kinds.items())) or "none"
    response = response_of(sc)
    return text + (f" / {response}" if response != "none" else "")


def _finite(x: Any) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def record(s: dict, checks: list[tuple[str, bool, str]], index: int, sc: dict, params: dict) -> dict[str, Any]:
    """The stored record of one finished fleet run, from the result's ``summary()`` and the
    scenario's expectations (fleet.scenario.evaluate). NaN (never) is stored as null."""
    n = int(s["n"])
    faults = []
    for f in s["faults"]:
        alarm = _finite(f["first_alarm_s"])
        faults.append({"member": int(f["member"]), "at_s": float(f["at_s"]), "kind": f["kind"],
                       "first_alarm_s": alarm, "latency_s": None if alarm is None else alarm - float(f["at_s"])})
    latencies = [f["latency_s"] for f in faults if f["latency_s"] is not None]
    missed = sum(1 for f in faults if f["latency_s"] is None)
    faulty = len({f["member"] for f in faults})
    brk = _finite(s["formation_break_s"])
    false_ex = int(s.get("false_exclusions", 0))
    failed = [name for name, ok, _ in checks if not ok]
    flags = [c for c, on in (("formation_break", brk is not None), ("false_exclusion", false_ex > 0),
                             ("false_alarm", s["false_alarms"] > 0), ("fault_missed", missed > 0),
                             ("failed_expectation", bool(failed))) if on]
    fuel_mm = [round(float(x) * 1e3, 4) for x in s["fuel_m_s"]]
    return {
        "index": index, "name": sc["name"], "seed": sc["seed"], "fault_class": fault_class(sc),
        "outcome": flags[0] if flags else "passed", "flags": flags, "failed_checks": failed,
        "n": n, "response": response_of(sc), "faults": faults,
        "detection_latency_s": latencies, "faults_detected": len(latencies), "faults_missed": missed,
        "false_alarms": int(s["false_alarms"]),
        "healthy_member_hours": (n - faulty) * float(s["duration_s"]) / 3600.0,
        "formation_break_s": brk, "false_exclusions": false_ex, "exclusions": len(s.get("exclusions", [])),
        "rms_formation_error_m": float(s["rms_formation_error_m"]),
        "rms_local_error_m": float(s["rms_local_error_m"]),
        "max_formation_error_m": float(s["max_formation_error_m"]),
        "max_centre_spread_m": float(s["max_centre_spread_m"]),
        "delta_v_mm_s": round(sum(fuel_mm), 4), "delta_v_by_member_mm_s": fuel_mm,
        "mean_delta_v_mm_s": round(float(s["mean_fuel_m_s"]) * 1e3, 4),
        "firings": int(sum(s["firings"])), "wall_s": round(float(s["wall_s"]), 4),
        "simulated_s": float(s["duration_s"]), "params": params,
    }


def crashed(index: int, sc: dict, params: dict, error: BaseException) -> dict[str, Any]:
    return {"index": index, "name": sc.get("name"), "seed": sc.get("seed"), "fault_class": fault_class(sc),
            "outcome": "crashed", "flags": ["crashed"], "failed_checks": [],
            "error": f"{type(error).__name__}: {error}", "params": params,
            "simulated_s": float(sc.get("duration_s", 0.0)), "wall_s": 0.0}


# ------------------------------------------------------------------ statistics


def poisson_interval(k: int, exposure: float, conf: float = 0.95) -> tuple[float, float]:
    """Exact (Garwood) interval of a Poisson rate: k events in ``exposure`` (k = 0: the upper end
    is -ln(0.025) / exposure = 3.69 / exposure). Bisection on the Poisson CDF (no scipy)."""
    if exposure <= 0:
        return 0.0, math.inf
    a = (1.0 - conf) / 2.0

    def cdf(j: int, mu: float) -> float:  # P(X <= j)
        term = total = math.exp(-mu)
        for i in range(1, j + 1):
            term *= mu / i
            total += term
        return total

    def solve(f, target: float) -> float:  # f decreasing in mu
        lo, hi = 0.0, max(10.0, 4.0 * (k + 5))
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if f(mid) > target:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    upper = solve(lambda mu: cdf(k, mu), a)
    lower = 0.0 if k == 0 else solve(lambda mu: cdf(k - 1, mu), 1.0 - a)
    return lower / exposure, upper / exposure


def distribution(values: list[float], bins: int = 20) -> dict[str, Any]:
    """count, median, min, max, mean and a histogram of the finite values."""
    import numpy as np

    from .stats import histogram
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], float)
    if v.size == 0:
        return {"count": 0, "median": None, "min": None, "max": None, "mean": None, "histogram": histogram([])}
    return {"count": int(v.size), "median": float(np.median(v)), "min": float(v.min()), "max": float(v.max()),
            "mean": float(v.mean()), "histogram": histogram(list(v), bins)}


def summarize(records: list[dict], runs_total: int, campaign) -> dict[str, Any]:
    """What ``DIR/summary.json`` holds for a fleet campaign."""
    from .stats import wilson

    def rate(k: int, n: int) -> dict[str, Any]:
        return {"count": k, "of": n, "rate": k / n if n else 0.0, "wilson95": list(wilson(k, n))}

    n = len(records)
    outcomes = Counter(r["outcome"] for r in records)
    flags = Counter(f for r in records for f in r["flags"])
    ok = [r for r in records if r["outcome"] != "crashed"]
    by_fault: dict[str, Counter] = {}
    for r in records:
        by_fault.setdefault(r["fault_class"], Counter())[r["outcome"]] += 1
    injected = sum(len(r["faults"]) for r in ok)
    detected = sum(r["faults_detected"] for r in ok)
    hours = sum(r["healthy_member_hours"] for r in ok)
    alarms = sum(r["false_alarms"] for r in ok)
    faulty_runs = [r for r in ok if r["faults"]]
    worst = sorted(ok, key=lambda r: (CLASSES.index(r["outcome"]), -r["rms_formation_error_m"]))[:10]
    failing = [r for r in records if r["outcome"] != "passed"]
    lo, hi = poisson_interval(alarms, hours)
    breaks_by: dict[str, list[int]] = {}
    for r in ok:
        b = breaks_by.setdefault(r["fault_class"], [0, 0])
        b[0] += r["formation_break_s"] is not None
        b[1] += 1
    return {
        "campaign": campaign.name, "kind": "fleet", "file": campaign.file, "seed": campaign.seed,
        "spec": str(campaign.spec_dir) if campaign.spec_dir is not None else None,
        "runs_total": runs_total, "runs_done": n,
        "outcomes": {c: outcomes.get(c, 0) for c in CLASSES},
        "flags": {c: flags.get(c, 0) for c in CLASSES if c != "passed"},
        "rates": {c: {"count": outcomes.get(c, 0), "rate": outcomes.get(c, 0) / n if n else 0.0,
                      "wilson95": list(wilson(outcomes.get(c, 0), n))} for c in CLASSES},
        "outcome_by_fault_class": {fc: dict(c) for fc, c in sorted(by_fault.items())},
        "fleet": {
            "members": sorted({r["n"] for r in ok}),
            "faults_injected": injected, "runs_with_faults": len(faulty_runs),
            "faults_detected": rate(detected, injected),
            "detection_latency_s": distribution([x for r in ok for x in r["detection_latency_s"]]),
            "false_alarms": alarms, "healthy_member_hours": hours,
            "false_alarms_per_healthy_member_hour": alarms / hours if hours else None,
            "false_alarms_per_healthy_member_hour_poisson95": [lo, hi],
            "runs_with_false_alarm": rate(sum(1 for r in ok if r["false_alarms"]), len(ok)),
            "formation_breaks": rate(sum(1 for r in ok if r["formation_break_s"] is not None), len(ok)),
            "formation_breaks_by_fault_class": {fc: rate(k, m) for fc, (k, m) in sorted(breaks_by.items())},
            "formation_break_s": distribution([r["formation_break_s"] for r in ok]),
            "false_exclusions": sum(r["false_exclusions"] for r in ok),
            "delta_v_mm_s": distribution([r["delta_v_mm_s"] for r in ok]),
            "mean_delta_v_per_member_mm_s": distribution([r["mean_delta_v_mm_s"] for r in ok]),
            "rms_formation_error_m": distribution([r["rms_formation_error_m"] for r in ok]),
        },
        "worst_runs": [{"index": r["index"], "seed": r["seed"], "campaign_seed": campaign.seed,
                        "outcome": r["outcome"], "fault_class": r["fault_class"],
                        "rms_formation_error_m": r["rms_formation_error_m"],
                        "formation_break_s": r["formation_break_s"], "false_alarms": r["false_alarms"],
                        "delta_v_mm_s": r["delta_v_mm_s"], "replay": f"runs/{r['index']}.yaml"} for r in worst],
        "failing_runs": [r["index"] for r in failing],
        "simulated_fleet_hours": sum(r.get("simulated_s", 0.0) for r in records) / 3600.0,
        "wall_s_total_in_workers": sum(r.get("wall_s", 0.0) for r in records),
    }
