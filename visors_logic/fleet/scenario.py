"""Fleet scenarios (seed 002) as data: ``kind: fleet`` YAML files under ``scenarios/aff/``.

Validated like the VISORS scenarios (:mod:`visors_logic.sim.scenario`): the located YAML
reader (:func:`visors_logic.spec.yamlsource.load_yaml_file`: resource limits, no NaN or
infinite numbers), a JSON Schema (:data:`SCHEMA`, every error located at file:line:column with
a fix), then the checks of meaning the schema cannot express (a fault on a member that does
not exist, a fault after the end, formation positions of the wrong count or dimension, the
CRTBP in 2D, a period that is not a multiple of the dwell). Problems raise
:class:`visors_logic.errors.ScenarioError` (exit 2), all at once.

Keys (all but ``kind``, ``name``, ``duration_s``, ``spacecraft`` optional)::

    kind: fleet
    name: fig7_switched_unweighted        # [a-z][a-z0-9_]*
    description: ..., cite: "[AFF] Fig. 7"
    seed: 3
    duration_s: 14400
    spacecraft: 8                          # N
    dim: 2                                 # 2 (the paper's 2D study) or 3
    dynamics: free                         # free (Section III.C) | crtbp (Eq. 1; dim 3)
    mass_kg: 50, thrust_n: 1.0e-3, bias_n: [20.0e-6, 25.0e-6], noise_n: 1.0e-6
    tick_s: 1
    aff: {period_s: 4, range_sigma_m: 0.02, angle_sigma_arcsec: 1, noiseless: false}
    controller: {e_max_m: 1.0}
    architecture: {kind: switched | fixed | leader_follower,
                   weighting: identity | information | information_decoupled,
                   q: 1, schedule: optimal | round_robin, period: 7, dwell: 1, sensors: 2, leader: 0}
    formation: {radius_m: 100, positions_m: [[x, y], ...]}
    crtbp: {order: 6, lissajous_m: [1.0e8, 1.0e8]}
    filter: {noise_n: 20.0e-6}
    faults: [{member: 3, at_s: 600, what: no_correction | stuck_thrusters}]
    monitor: {factor: 1.5, grace_s: 600, persistence_s: 120, window: 10}
    response: none | exclude | spec        # exclude: an observer drops a member its monitor flags
    spec: ../../spec/aff5                  # every member hosts this spec's Agent (path from this file)
    expect: {max_rms_formation_error_m: 1.0, max_mean_fuel_m_s: 0.05, max_centre_spread_m: 0.5,
             faults_detected_within_s: 3600, no_false_alarms: true, formation_breaks: false,
             no_false_exclusions: true, max_rms_healthy_error_m: 1.0, safe_mode_before_break: true}

``response: exclude`` (see :mod:`.sim`) makes ``formation_breaks`` read the centre cost over
the members each observer still uses; ``no_false_exclusions`` (no healthy observer excluded a
healthy member) needs it. ``spec``: every member hosts one runtime Agent of that spec
(:mod:`.logic`; a directory that ``visors-logic check`` accepts, with as many spacecraft as
``spacecraft`` and a channel of ``meaning: remote_execution``); ``response: spec`` (the default
with a spec) excludes a remote when the status the spec's roles.yaml ``exclusion`` names is
lost in the observer's diagnosis (same effect on the cost as ``exclude``).
``max_rms_healthy_error_m``: the RMS over the members without a fault of their true error from
their own centralised centre.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np

from ..errors import Diagnostic, Location, ScenarioError
from ..spec.load import locate, path_text
from ..spec.yamlsource import Node, load_yaml_file, nonfinite
from .monitor import MonitorConfig
from .sim import Fault, FleetConfig, FleetResult

_pos = {"type": "number", "exclusiveMinimum": 0}
_nonneg = {"type": "number", "minimum": 0}

SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "visors-logic fleet scenario (seed 002, AFF formation keeping)",
    "type": "object", "additionalProperties": False,
    "required": ["kind", "name", "duration_s", "spacecraft"],
    "properties": {
        "kind": {"const": "fleet"},
        "name": {"type": "string", "pattern": "^[a-z][a-z0-9_]*$"},
        "description": {"type": "string"}, "cite": {"type": "string"},
        "seed": {"type": "integer", "minimum": 0},
        "duration_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 7 * 86400},
        "spacecraft": {"type": "integer", "minimum": 2, "maximum": 64},
        "dim": {"enum": [2, 3]},
        "dynamics": {"enum": ["free", "crtbp"]},
        "mass_kg": _pos, "thrust_n": _pos, "noise_n": _nonneg,
        "tick_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 60},
        "bias_n": {"type": "array", "items": _nonneg, "minItems": 2, "maxItems": 2},
        "aff": {"type": "object", "additionalProperties": False, "properties": {
            "period_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 600},
            "range_sigma_m": _pos, "angle_sigma_arcsec": _pos, "noiseless": {"type": "boolean"}}},
        "controller": {"type": "object", "additionalProperties": False, "properties": {"e_max_m": _pos}},
        "architecture": {"type": "object", "additionalProperties": False, "properties": {
            "kind": {"enum": ["switched", "fixed", "leader_follower"]},
            "weighting": {"enum": ["identity", "information", "information_decoupled"]},
            "q": _nonneg, "schedule": {"enum": ["optimal", "round_robin"]},
            "period": {"type": "integer", "minimum": 1, "maximum": 256},
            "dwell": {"type": "integer", "minimum": 1, "maximum": 256},
            "sensors": {"type": "integer", "minimum": 1}, "leader": {"type": "integer", "minimum": 0}}},
        "formation": {"type": "object", "additionalProperties": False, "properties": {
            "radius_m": _pos,
            "positions_m": {"type": "array", "items": {"type": "array", "items": {"type": "number"},
                                                       "minItems": 2, "maxItems": 3}}}},
        "crtbp": {"type": "object", "additionalProperties": False, "properties": {
            "order": {"type": "integer", "minimum": 2, "maximum": 20},
            "lissajous_m": {"type": "array", "items": _nonneg, "minItems": 2, "maxItems": 2}}},
        "filter": {"type": "object", "additionalProperties": False, "properties": {"noise_n": _pos}},
        "faults": {"type": "array", "items": {
            "type": "object", "additionalProperties": False, "required": ["member", "at_s"],
            "properties": {"member": {"type": "integer", "minimum": 0}, "at_s": _nonneg,
                           "what": {"enum": ["no_correction", "stuck_thrusters"]},
                           "note": {"type": "string"}}}},
        "monitor": {"type": "object", "additionalProperties": False, "properties": {
            "factor": _pos, "grace_s": _nonneg, "persistence_s": _nonneg,
            "window": {"type": "integer", "minimum": 1, "maximum": 1000}}},
        "response": {"enum": ["none", "exclude", "spec"]},
        "spec": {"type": "string", "minLength": 1},
        "expect": {"type": "object", "additionalProperties": False, "properties": {
            "max_rms_formation_error_m": _pos, "max_mean_fuel_m_s": _pos, "max_centre_spread_m": _pos,
            "faults_detected_within_s": _pos, "no_false_alarms": {"type": "boolean"},
            "formation_breaks": {"type": "boolean"}, "no_false_exclusions": {"type": "boolean"},
            "max_rms_healthy_error_m": _pos, "safe_mode_before_break": {"type": "boolean"}}},
    },
}


@dataclass
class FleetScenario:
    name: str
    file: str
    config: FleetConfig
    expect: dict
    description: str = ""


def _schema_errors(data: Node) -> list[Diagnostic]:
    out = []
    validator = jsonschema.Draft202012Validator(SCHEMA)
    for err in sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.absolute_path))):
        path = list(err.absolute_path)
        if err.validator == "additionalProperties" and isinstance(err.instance, Node):
            allowed = list(err.schema.get("properties", {}))
            for key in err.instance:
                if key not in allowed:
                    close = difflib.get_close_matches(str(key), allowed, n=1)
                    hint = (f"did you mean {close[0]!r}? " if close else "") + f"allowed keys: {', '.join(allowed)}"
                    out.append(Diagnostic(err.instance.key_at(key), f"unknown key {key!r} in {path_text(path)}", hint))
            continue
        if err.validator == "required":
            out.append(Diagnostic(locate(data, path), f"{path_text(path)}: {err.message}",
                                  "add the key (see visors_logic/fleet/scenario.py for the format)"))
            continue
        hint = {"enum": "use one of " + ", ".join(map(str, err.schema.get("enum", []))),
                "const": f"write {err.schema.get('const')!r}"}.get(str(err.validator), "fix the value")
        out.append(Diagnostic(locate(data, path), f"{path_text(path)}: {err.message}", hint))
    return out


def _sub(data: Node, key: str) -> Node:
    """The mapping under ``key`` (an empty one located at the file's top when absent)."""
    value = data.get(key)
    return value if isinstance(value, Node) else Node(data.loc)


def is_fleet(path: Path) -> bool:
    """Is this file a fleet scenario (``kind: fleet``)? Cheap: a line-level look, no YAML
    parse (an unreadable file is not; the VISORS loader then reports it)."""
    try:
        with open(path, encoding="utf-8") as fh:
            head = fh.read(65536)
    except (OSError, UnicodeDecodeError):
        return False
    return any(line.split("#")[0].strip().replace(" ", "") in ("kind:fleet", "kind:'fleet'", 'kind:"fleet"')
               for line in head.splitlines())


def response_of(data) -> str:
    """A fleet scenario's response: as written, else ``spec`` when it names a spec (its Agents
    decide), else ``none``."""
    return str(data.get("response", "spec" if "spec" in data else "none"))


def load(path: str | Path) -> FleetScenario:
    """Read and validate one fleet scenario; raise :class:`ScenarioError` with every problem."""
    path = Path(path)
    data = load_yaml_file(path, ScenarioError)
    if not isinstance(data, Node):
        raise ScenarioError([Diagnostic(getattr(data, "loc", Location(str(path), 1, 1)),
                                        "a fleet scenario must be a YAML mapping", "start it with 'kind: fleet'")])
    bad = [Diagnostic(loc, f"{where} is {value!r}, not a finite number", "write a finite number")
           for loc, value, where in nonfinite(data)]
    if bad:
        raise ScenarioError(bad)
    problems = _schema_errors(data)
    if problems:
        raise ScenarioError(problems)
    n = int(data["spacecraft"])
    dim = int(data.get("dim", 2))
    dynamics = data.get("dynamics", "free")
    dur = float(data["duration_s"])
    arch = _sub(data, "architecture")
    form = _sub(data, "formation")
    aff_ = _sub(data, "aff")
    crt = _sub(data, "crtbp")
    mon = _sub(data, "monitor")
    out: list[Diagnostic] = []
    if dynamics == "crtbp" and dim != 3:
        out.append(Diagnostic(data.at("dynamics"), "the CRTBP truth (Eq. 1) is three-dimensional",
                              "set 'dim: 3', or use 'dynamics: free' for the 2D study"))
    period = int(arch.get("period", n - 1))
    dwell = int(arch.get("dwell", 1))
    if period % dwell:
        out.append(Diagnostic(arch.at("dwell"), f"the schedule period {period} is not a multiple of the dwell {dwell}",
                              "choose T and N with T/N an integer ([AFF] Section III.B)"))
    kind = arch.get("kind", "switched")
    sensors = int(arch.get("sensors", 2 if kind == "fixed" else 1))
    if kind == "fixed" and not 1 <= sensors <= n - 1:
        out.append(Diagnostic(arch.at("sensors"), f"{sensors} sensors for {n - 1} remote members",
                              f"use 1 to {n - 1}"))
    if kind != "fixed" and "sensors" in arch and sensors != 1:
        out.append(Diagnostic(arch.at("sensors"), f"a {kind} architecture has one AFF sensor",
                              "remove 'sensors', or use 'kind: fixed'"))
    leader = int(arch.get("leader", 0))
    if leader >= n:
        out.append(Diagnostic(arch.at("leader"), f"leader {leader} is not a member (0..{n - 1})", "name a member"))
    positions = None
    if "positions_m" in form:
        pts = form["positions_m"]
        if len(pts) != n:
            out.append(Diagnostic(form.at("positions_m"), f"{len(pts)} positions for {n} spacecraft",
                                  "give one position per spacecraft"))
        for k, p in enumerate(pts):
            if len(p) != dim:
                out.append(Diagnostic(pts.at(k), f"position {k} has {len(p)} coordinates, not {dim}",
                                      f"write {dim} coordinates (dim: {dim})"))
        if not out:
            positions = np.array(pts, dtype=float)
            positions = positions - positions.mean(axis=0)
            d = np.linalg.norm(positions[:, None] - positions[None], axis=2) + np.eye(n)
            if d.min() < 1.0:
                out.append(Diagnostic(form.at("positions_m"), "two reference positions are less than 1 m apart",
                                      "spread the formation: the AFF bearings are undefined at zero range"))
    faults = []
    for k, f in enumerate(data.get("faults", []) or []):
        if f["member"] >= n:
            out.append(Diagnostic(f.at("member"), f"member {f['member']} does not exist (0..{n - 1})", "name a member"))
        if f["at_s"] > dur:
            out.append(Diagnostic(f.at("at_s"), f"fault at {f['at_s']} s is after the end of the run ({dur} s)",
                                  "move it earlier or lengthen duration_s"))
        faults.append(Fault(int(f["member"]), float(f["at_s"]), f.get("what", "no_correction")))
        del k
    tick = float(data.get("tick_s", 1.0))
    aff_period = float(aff_.get("period_s", 4.0))
    if aff_period + 1e-9 < tick or abs(aff_period / tick - round(aff_period / tick)) > 1e-9:
        out.append(Diagnostic(aff_.at("period_s") if "period_s" in aff_ else data.at("tick_s"),
                              f"the AFF period {aff_period} s is not a whole number of ticks of {tick} s",
                              "make aff.period_s a multiple of tick_s"))
    response = response_of(data)
    spec = _spec(path, data, n, out)
    if response == "spec" and "spec" not in data:
        out.append(Diagnostic(data.at("response"), "response: spec needs a spec whose Agents decide",
                              "add 'spec: <directory>' (e.g. ../../spec/aff5), or use 'response: exclude'"))
    exp_ = _sub(data, "expect")
    if "no_false_exclusions" in exp_ and response == "none":
        out.append(Diagnostic(exp_.at("no_false_exclusions"), "no_false_exclusions needs a response that excludes",
                              "add 'response: exclude', or remove the expectation"))
    if "safe_mode_before_break" in exp_ and "spec" not in data:
        out.append(Diagnostic(exp_.at("safe_mode_before_break"), "safe_mode_before_break needs a spec whose "
                              "Agents choose the mode", "add 'spec: <directory>' (e.g. ../../spec/aff5), "
                              "or remove the expectation"))
    if out:
        raise ScenarioError(out)
    bias = data.get("bias_n", [20e-6, 25e-6])
    cfg = FleetConfig(
        n=n, dim=dim, dynamics=dynamics, duration_s=dur, tick_s=tick, aff_period_s=aff_period,
        mass_kg=float(data.get("mass_kg", 50.0)), thrust_n=float(data.get("thrust_n", 1e-3)),
        bias_range_n=(float(min(bias)), float(max(bias))), noise_n=float(data.get("noise_n", 1e-6)),
        e_max_m=float((data.get("controller", {}) or {}).get("e_max_m", 1.0)),
        architecture=kind, sensors=sensors, weighting=arch.get("weighting", "identity"),
        q=float(arch.get("q", 1.0)), leader=leader, schedule=arch.get("schedule", "optimal"),
        schedule_period=period, schedule_dwell=dwell,
        filter_noise_n=float((data.get("filter", {}) or {}).get("noise_n", 20e-6)),
        range_sigma_m=float(aff_.get("range_sigma_m", 0.02)),
        angle_sigma_arcsec=float(aff_.get("angle_sigma_arcsec", 1.0)), noiseless=bool(aff_.get("noiseless", False)),
        formation=positions, formation_radius_m=float(form.get("radius_m", 100.0)),
        lissajous_m=tuple(float(x) for x in crt.get("lissajous_m", (1e8, 1e8))),  # type: ignore[arg-type]
        crtbp_order=int(crt.get("order", 6)), faults=faults,
        monitor=MonitorConfig(factor=float(mon.get("factor", 1.5)), grace_s=float(mon.get("grace_s", 600.0)),
                              persistence_s=float(mon.get("persistence_s", 120.0)),
                              window=int(mon.get("window", 10))),
        response=response, spec=spec,
        seed=int(data.get("seed", 1)), name=data["name"])
    return FleetScenario(data["name"], str(path), cfg, dict(data.get("expect", {}) or {}),
                         data.get("description", ""))


def _spec(path: Path, data: Node, n: int, out: list[Diagnostic]):
    """The IR of the scenario's ``spec`` (None without one, or when it cannot host the fleet:
    each reason a located error at the ``spec`` key)."""
    if "spec" not in data:
        return None
    from ..errors import BadInput
    from ..spec.load import load_spec
    from .logic import requirements

    where = data.at("spec")
    root = (path.parent / data["spec"]).resolve()
    if not root.is_dir():
        out.append(Diagnostic(where, f"spec directory {data['spec']!r} ({root}) does not exist",
                              "give the spec directory relative to this scenario file, e.g. ../../spec/aff5"))
        return None
    try:
        spec = load_spec(root)
    except BadInput as exc:
        diags = getattr(exc, "diagnostics", [])
        first = f"{diags[0].location}: {diags[0].message}" if diags else str(exc)
        out.append(Diagnostic(where, f"the spec {data['spec']!r} is not valid ({len(diags) or 1} problem(s); "
                              f"the first: {first})", f"run visors-logic check {root}"))
        return None
    problems = requirements(spec, n)
    for p in problems:
        out.append(Diagnostic(where, f"the spec {data['spec']!r} cannot host this fleet: {p}",
                              "use a spec with one spacecraft per fleet member (spec/aff5, spec/aff16) "
                              "that extends spec/visors's monitors"))
    return None if problems else spec


def evaluate(sc: FleetScenario, result: FleetResult) -> list[tuple[str, bool, str]]:
    """Each expectation of the scenario: (name, passed, detail)."""
    s = result.summary()
    checks: list[tuple[str, bool, str]] = []
    exp = sc.expect
    if "max_rms_formation_error_m" in exp:
        v = s["rms_formation_error_m"]
        checks.append(("max_rms_formation_error_m", v <= exp["max_rms_formation_error_m"],
                       f"RMS formation error {v:.3f} m (limit {exp['max_rms_formation_error_m']} m)"))
    if "max_mean_fuel_m_s" in exp:
        v = s["mean_fuel_m_s"]
        checks.append(("max_mean_fuel_m_s", v <= exp["max_mean_fuel_m_s"],
                       f"mean delta-v {v * 1000:.2f} mm/s (limit {exp['max_mean_fuel_m_s'] * 1000:.2f} mm/s)"))
    if "max_centre_spread_m" in exp:
        v = s["max_centre_spread_m"]
        checks.append(("max_centre_spread_m", v <= exp["max_centre_spread_m"],
                       f"local centres at most {v:.4f} m apart (limit {exp['max_centre_spread_m']} m)"))
    if "faults_detected_within_s" in exp:
        lim = exp["faults_detected_within_s"]
        for f in s["faults"]:
            lat = f["first_alarm_s"] - f["at_s"]
            ok = lat == lat and lat <= lim
            checks.append((f"fault_detected[{f['member']}]", ok,
                           f"member {f['member']} ({f['kind']} at {f['at_s']} s): "
                           + (f"first alarm after {lat:.0f} s" if lat == lat else "never detected")
                           + f" (limit {lim} s)"))
    if exp.get("no_false_alarms"):
        checks.append(("no_false_alarms", s["false_alarms"] == 0,
                       f"{s['false_alarms']} healthy member(s) flagged"))
    if "no_false_exclusions" in exp:
        v = s.get("false_exclusions", 0)
        checks.append(("no_false_exclusions", (v == 0) == exp["no_false_exclusions"],
                       f"{v} healthy member(s) excluded by a healthy observer"))
    if "max_rms_healthy_error_m" in exp:
        h = result.healthy()
        v = float(np.sqrt(np.mean(result.healthy_err[:, h] ** 2))) if result.healthy_err is not None and h.any() \
            else float("nan")
        checks.append(("max_rms_healthy_error_m", v <= exp["max_rms_healthy_error_m"],
                       f"RMS error of the healthy members from their centre {v:.3f} m "
                       f"(limit {exp['max_rms_healthy_error_m']} m)"))
    if "safe_mode_before_break" in exp:
        checks.append(_safe_before_break(sc, result, s["formation_break_s"], bool(exp["safe_mode_before_break"])))
    if "formation_breaks" in exp:
        broke = s["formation_break_s"] == s["formation_break_s"]
        checks.append(("formation_breaks", broke == exp["formation_breaks"],
                       f"centre cost (Eq. 13) above its threshold at {s['formation_break_s']:.0f} s" if broke
                       else "the centre cost (Eq. 13) stayed below its threshold"))
    return checks


def _safe_before_break(sc: FleetScenario, result: FleetResult, brk: float, want: bool) -> tuple[str, bool, str]:
    """``safe_mode_before_break``: every member's Agent entered the spec's Safe mode (``meaning:
    safe``) before the formation broke (or the formation never broke), [AFF] Section III.C: "once
    the cost rises above a certain threshold, the formation can be set to a safe mode"."""
    spec = sc.config.spec
    safe = spec.facts.mode.get("safe", "") if spec is not None else ""
    members = (result.logic or {}).get("members", [])
    entries = [min((x["t"] for x in m["states"] if x["mode"] == safe), default=math.nan) for m in members]
    all_safe = bool(entries) and not any(math.isnan(t) for t in entries)
    ok = all_safe and (math.isnan(brk) or max(entries) < brk)
    if all_safe:
        detail = (f"every member in {safe} at {min(entries):.0f}-{max(entries):.0f} s, "
                  + (f"the formation broke at {brk:.0f} s" if not math.isnan(brk) else "the formation never broke"))
    else:
        n_safe = sum(not math.isnan(t) for t in entries)
        detail = f"{n_safe} of {len(members)} member(s) entered {safe or 'a safe mode'}"
    return "safe_mode_before_break", ok == want, detail
