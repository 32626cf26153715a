"""Simulation scenarios as data: YAML files validated like the spec (JSON Schema, then meaning).

A scenario says where the formation starts (relative orbit, per-spacecraft bus, mode, role and
regime), how long to run, the link, the GNC parameters, a timeline of injected faults and
ground commands, and what must hold (``expect``). Errors raise :class:`SpecError` located at
file:line:column with a fix hint. A counterexample written by ``visors-logic prove
--save-counterexamples`` (``source: prove``) is also a scenario: it is replayed step by step
(see replay.py) instead of simulated.

Fault kinds (``what``), each on ``spacecraft`` dsc | osc | active | passive | both (active and
passive are resolved from the initial roles), from ``at_s`` for ``duration_s`` (absent = to the
end):

=====================  =====================================================================
isl_hw                 the member's ISL radio is dead (sends and receives nothing); with
                       ``signature: overcurrent`` (default) its supply current reads 2 A, so
                       FD diagnoses ISL HW Error; ``signature: none`` is a silent failure
isl_outage             link blackout in both directions (no telemetry signature)
fsw_assert             an FSW assert: the assert handler sends the shutdown notice, the app stops
bus_exit_sudden        the bus leaves FRP without warning (``bus_event``, default bus_fault)
bus_exit_warning       the ~5 min warning (``warning_s``, default 300) then the exit
prop_hw                prop temperature 60 C (> 50 C for 1 min: Prop HW Error)
prop_sw                the prop controller's heartbeat stops (cleared by a power cycle unless
                       ``persistent: true``)
nav_diverged           relative navigation not converged (sigma grows)
planner_fail           guidance fails to produce a plan (planner_ok false)
collision_risk_forced  the GNC-046 channel reads ``value`` s (default 3600) to a risk
adcs_pointing          attitude control off target by ``value`` deg (default 10; > 5 deg for 1 min:
                       maneuver execution not working)
=====================  =====================================================================
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import Diagnostic, ScenarioError
from ..spec.errors import Collector, Location, SpecError  # noqa: F401  (SpecError: compatibility)
from ..spec.yamlsource import Node, Seq, load_yaml_file, nonfinite

FAULT_KINDS = ("isl_hw", "isl_outage", "fsw_assert", "bus_exit_sudden", "bus_exit_warning", "prop_hw",
               "prop_sw", "nav_diverged", "planner_fail", "collision_risk_forced", "adcs_pointing")
WHO = ("dsc", "osc", "active", "passive", "both")
GROUND_KINDS = ("mode", "regime", "role", "power_on", "bus", "commissioned")

# [CONOPS] Table 4 delta-v budget per item [mm/s] and its contingency.
DELTA_V_TABLE4 = {
    "formation_acquisition": (1000.0, 0.50),
    "standby_keeping_weeks": (110.0, 0.10),
    "transfer": (300.0, 0.10),
    "science_keeping_orbits": (8.14, 0.20),
    "escape": (150.0, 0.10),
    "standby_reacquisition": (300.0, 0.10),
}

_num = {"type": "number"}
_member_state = {
    "type": "object", "additionalProperties": False,
    "properties": {"role": {"type": "string"}, "mode": {"type": "string"}, "regime": {"type": "string"},
                   "bus": {"type": "string"}, "app_running": {"type": "boolean"},
                   "transfer_target": {"type": "string"}, "epoch": {"type": "integer", "minimum": 0}},
}
_final = {
    "type": "object", "additionalProperties": False,
    "properties": {"role": {"type": "string"}, "mode": {"type": "string"}, "regime": {"type": "string"},
                   "bus": {"type": "string"}, "app_running": {"type": "boolean"}},
}
_range = {"oneOf": [{"type": "integer", "minimum": 0},
                    {"type": "object", "additionalProperties": False,
                     "properties": {"min": {"type": "integer", "minimum": 0},
                                    "max": {"type": "integer", "minimum": 0}}}]}

SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "visors-logic simulation scenario",
    "type": "object",
    "additionalProperties": False,
    "required": ["kind", "name", "duration_s", "spacecraft"],
    "properties": {
        "kind": {"const": "scenario"},
        "name": {"type": "string", "pattern": "^[a-z][a-z0-9_]*$"},
        "description": {"type": "string"},
        "cite": {"type": "string"},
        "fmeca": {"type": "string"},
        "spec": {"type": "string"},
        "seed": {"type": "integer", "minimum": 0},
        "duration_s": {"type": "number", "exclusiveMinimum": 0, "maximum": 30 * 86400},
        "dynamics": {"enum": ["roe", "truth"]},
        "record_step_s": {"type": "number", "exclusiveMinimum": 0},
        "orbit": {"type": "object", "additionalProperties": False,
                  "properties": {"altitude_km": {"type": "number", "minimum": 150, "maximum": 2000},
                                 "inclination_deg": {"type": ["number", "null"]}, "eccentricity": _num,
                                 "j2": {"type": "boolean"}, "drag": {"type": "boolean"}}},
        "ballistic_m2_kg": {"type": "object", "additionalProperties": False,
                            "properties": {"dsc": _num, "osc": _num}},
        "formation": {"type": "object", "additionalProperties": False,
                      "properties": {"relative_orbit": {"enum": ["standby", "science", "custom"]},
                                     "angle_deg": _num,
                                     "roe_m": {"type": "array", "items": _num, "minItems": 6, "maxItems": 6}}},
        "spacecraft": {"type": "object", "additionalProperties": False, "required": ["dsc", "osc"],
                       "properties": {"dsc": _member_state, "osc": _member_state}},
        "timers": {"type": "object", "additionalProperties": False,
                   "properties": {"hold_s": {"type": "number", "minimum": 0},
                                  "buffer_s": {"type": "number", "minimum": 0}}},
        "link": {"type": "object", "additionalProperties": False,
                 "properties": {"latency_s": {"type": "number", "minimum": 0},
                                "loss_probability": {"type": "number", "minimum": 0, "maximum": 1},
                                "duplicate_probability": {"type": "number", "minimum": 0, "maximum": 1},
                                "duplicate_lag_s": {"type": "number", "minimum": 1, "maximum": 600},
                                "reorder_probability": {"type": "number", "minimum": 0, "maximum": 1},
                                "reorder_lag_s": {"type": "number", "minimum": 1, "maximum": 600},
                                "delay_probability": {"type": "number", "minimum": 0, "maximum": 1},
                                "max_extra_delay_s": {"type": "number", "minimum": 1, "maximum": 600}}},
        "gnc": {"type": "object", "additionalProperties": False,
                "properties": {k: _num for k in (
                    "transfer_orbits", "science_orbits", "lead_s", "standby_deadband_m", "science_deadband_m",
                    "standby_tolerance_m", "science_tolerance_m", "cam_safe_m", "cam_lead_s", "exec_scale",
                    "exec_abs_m_s", "nav_sigma_m", "nav_growth_m_per_s", "nav_reconverge_s", "risk_period_s",
                    "nav_meas_period_s", "nav_accel_noise",
                    "risk_grid_s")}},
        "faults": {"type": "array", "items": {
            "type": "object", "additionalProperties": False, "required": ["what", "spacecraft", "at_s"],
            "properties": {"what": {"enum": list(FAULT_KINDS)}, "spacecraft": {"enum": list(WHO)},
                           "at_s": {"type": "number", "minimum": 0},
                           "duration_s": {"type": "number", "exclusiveMinimum": 0},
                           "signature": {"enum": ["overcurrent", "none"]},
                           "bus_event": {"enum": ["bus_fault", "low_battery"]},
                           "warning_s": {"type": "number", "minimum": 0},
                           "persistent": {"type": "boolean"}, "value": _num, "note": {"type": "string"}}}},
        "ground": {"type": "array", "items": {
            "type": "object", "additionalProperties": False, "required": ["at_s", "spacecraft", "kind"],
            "properties": {"at_s": {"type": "number", "minimum": 0}, "spacecraft": {"enum": list(WHO)},
                           "kind": {"enum": list(GROUND_KINDS)}, "name": {"type": "string"},
                           "epoch": {"type": "integer", "minimum": 0}}}},
        "expect": {"type": "object", "additionalProperties": False, "properties": {
            "final": {"type": "object", "additionalProperties": False,
                      "properties": {"dsc": _final, "osc": _final}},
            "min_rn_separation_m": _num,
            "final_min_rn_m": _num,
            "never_both_active": {"type": "boolean"},
            "never_both_maneuvering": {"type": "boolean"},
            "cam_count": _range,
            "role_switches": _range,
            "delta_v_max_mm_s": {"type": "object", "additionalProperties": False,
                                 "properties": {"dsc": _num, "osc": _num, "total": _num}},
            "delta_v_budget": {"type": "object", "additionalProperties": False,
                               "properties": {k: _num for k in DELTA_V_TABLE4}},
            "events": {"type": "array", "items": {"type": "string"}},
        }},
        "outcome": {"type": "string"},
    },
}


#: gnc settings of the first navigation stand-in (truth + AR(1) noise) that the Kalman filter
#: (gnc.Navigation) replaced: still accepted by the schema so an old scenario gets a located
#: error with the replacement instead of a generic "unknown key", never silently ignored.
LEGACY_GNC = {
    "nav_growth_m_per_s": "remove it: without measurements the filter's covariance now grows through its "
                          "process noise; set gnc.nav_accel_noise [m/s^1.5] to change how fast",
    "nav_reconverge_s": "remove it: the filter reconverges from its measurements; set gnc.nav_meas_period_s "
                        "to change how often they come",
}
#: Fault fields that only some kinds read; on any other kind they are a located error.
FAULT_FIELDS = {
    "signature": ("isl_hw",),
    "bus_event": ("bus_exit_sudden", "bus_exit_warning"),
    "warning_s": ("bus_exit_warning",),
    "persistent": ("prop_sw",),
    "value": ("collision_risk_forced", "adcs_pointing"),
}

# Ranges that keep the GNC stand-ins and the orbit meaningful and bounded (a 1e-9 s risk grid
# would be 10^14 samples, an eccentricity >= 1 no orbit at all): out of range is a located
# error, not a hang or a crash. Applied to whichever of these keys the schema above declares.
_GNC_RANGES: dict[str, dict[str, float]] = {
    "transfer_orbits": {"minimum": 1}, "science_orbits": {"minimum": 1},
    "standby_deadband_m": {"exclusiveMinimum": 0}, "science_deadband_m": {"exclusiveMinimum": 0},
    "standby_tolerance_m": {"exclusiveMinimum": 0}, "science_tolerance_m": {"exclusiveMinimum": 0},
    "cam_safe_m": {"exclusiveMinimum": 0}, "lead_s": {"minimum": 0}, "cam_lead_s": {"minimum": 0},
    "exec_scale": {"minimum": 0}, "exec_abs_m_s": {"minimum": 0}, "nav_sigma_m": {"minimum": 0},
    "nav_growth_m_per_s": {"minimum": 0}, "nav_reconverge_s": {"minimum": 0},
    "nav_meas_period_s": {"minimum": 1}, "nav_accel_noise": {"minimum": 0},
    "risk_period_s": {"minimum": 1}, "risk_grid_s": {"minimum": 1, "maximum": 3600},
}
for _key, _gnc_range in _GNC_RANGES.items():
    if _key in SCHEMA["properties"]["gnc"]["properties"]:
        SCHEMA["properties"]["gnc"]["properties"][_key] = {"type": "number", **_gnc_range}
SCHEMA["properties"]["orbit"]["properties"]["eccentricity"] = {"type": "number", "minimum": 0,
                                                               "maximum": 0.1}


@dataclass
class Fault:
    what: str
    spacecraft: str  # dsc | osc (expanded)
    at_s: float
    duration_s: float | None = None
    signature: str = "overcurrent"
    bus_event: str = "bus_fault"
    warning_s: float = 300.0
    persistent: bool = False
    value: float = 3600.0

    @property
    def end_s(self) -> float:
        return math.inf if self.duration_s is None else self.at_s + self.duration_s


@dataclass
class Ground:
    at_s: float
    spacecraft: str
    kind: str
    name: str = ""
    epoch: int = 0


@dataclass
class Scenario:
    name: str
    file: str
    duration_s: float
    spacecraft: dict
    description: str = ""
    outcome: str = ""
    fmeca: str = ""
    spec: str | None = None
    seed: int = 1
    dynamics: str = "truth"  # judged on the truth plant by default (ISSUE 10); "roe" is the fast option
    record_step_s: float = 10.0
    orbit: dict = field(default_factory=dict)
    ballistic: dict = field(default_factory=lambda: {"dsc": 0.0088, "osc": 0.0099})
    formation: dict = field(default_factory=lambda: {"relative_orbit": "standby"})
    link: dict = field(default_factory=dict)
    gnc: dict = field(default_factory=dict)
    timers: dict = field(default_factory=dict)  # hold_s / buffer_s (engine.DEFAULT_TIMERS_S)
    faults: list[Fault] = field(default_factory=list)
    ground: list[Ground] = field(default_factory=list)
    expect: dict = field(default_factory=dict)
    raw: Any = None


def _resolve(who: str, roles: dict) -> list[str]:
    if who == "both":
        return ["dsc", "osc"]
    if who in ("active", "passive"):
        return [m for m in ("dsc", "osc") if roles.get(m) == who]
    return [who]


def read_document(path: Path) -> Node:
    """A scenario or trace file as located YAML, read within the reader's resource limits;
    every problem (missing, a directory, a symlink loop, too large, bad YAML, not a mapping,
    a NaN or infinite number) is a located :class:`ScenarioError`."""
    data = load_yaml_file(path, ScenarioError)
    if not isinstance(data, Node):
        raise ScenarioError(_diag(getattr(data, "loc", Location(str(path), 1, 1)),
                                  "a scenario must be a YAML mapping",
                                  "start the file with 'kind: scenario'"))
    bad = [Diagnostic(loc, f"{where} is {value!r}, not a finite number",
                      "write a finite number: times, durations and thresholds must be finite")
           for loc, value, where in nonfinite(data)]
    if bad:
        raise ScenarioError(bad)
    return data


def _diag(loc, msg, hint):
    return [Diagnostic(loc, msg, hint)]


def load_scenario(path: str | Path, spec=None) -> Scenario:
    """Read, validate and build one scenario. ``spec`` (an ir.Spec) enables the checks of names
    against the spec (modes, roles, regimes, triggers); without it they are skipped."""
    from ..errors import require_pair

    if spec is not None:
        require_pair(spec, "the formation simulation")
    path = Path(path)
    return _build(read_document(path), str(path), spec)


def scenario_from_data(data: dict, spec=None, where: str = "<scenario>") -> Scenario:
    """:func:`load_scenario` of a scenario already in memory as plain data (what the YAML file
    would hold: dicts, lists, str, numbers, bools, None), validated the same way by the same code;
    ``where`` names it in errors (every location is its line 1, column 1: for errors located at
    the line, write the file and use load_scenario)."""
    from ..errors import require_pair

    if spec is not None:
        require_pair(spec, "the formation simulation")
    loc = Location(str(where), 1, 1)

    def located(value: Any) -> Any:
        if isinstance(value, dict):
            node = Node(loc)
            for key, item in value.items():
                node[key] = located(item)
                node.key_locs[key] = node.value_locs[key] = loc
            return node
        if isinstance(value, (list, tuple)):
            seq = Seq(loc)
            for item in value:
                seq.append(located(item))
                seq.item_locs.append(loc)
            return seq
        return value

    doc = located(data)
    if not isinstance(doc, Node):
        raise ScenarioError(_diag(loc, "a scenario must be a mapping", "give it 'kind: scenario'"))
    bad = [Diagnostic(at, f"{what} is {value!r}, not a finite number",
                      "write a finite number: times, durations and thresholds must be finite")
           for at, value, what in nonfinite(doc)]
    if bad:
        raise ScenarioError(bad)
    return _build(doc, str(where), spec)


def _build(data: Node, file: str, spec) -> Scenario:
    """Validate a located scenario document and build the Scenario (load_scenario's body)."""
    from ..spec.load import _check_schema

    out = Collector(ScenarioError)
    if data.get("source") == "prove":
        out.error(data.at("source"), "this is a prove counterexample, not a simulation scenario",
                  "run it with replay (visors-logic sim replays it automatically)")
        out.raise_if_any()
    _check_schema(data, SCHEMA, out)
    out.raise_if_any()
    sc = Scenario(name=data["name"], file=file, duration_s=float(data["duration_s"]),
                  spacecraft={k: dict(v) for k, v in data["spacecraft"].items()},
                  description=data.get("description", ""), outcome=data.get("outcome", ""),
                  fmeca=data.get("fmeca", ""), spec=data.get("spec"), seed=int(data.get("seed", 1)),
                  dynamics=data.get("dynamics", "truth"), record_step_s=float(data.get("record_step_s", 10.0)),
                  orbit=dict(data.get("orbit", {})), link=dict(data.get("link", {})), gnc=dict(data.get("gnc", {})),
                  timers=dict(data.get("timers", {})),
                  expect=data.get("expect", {}) or {}, raw=data)
    if "ballistic_m2_kg" in data:
        sc.ballistic.update(data["ballistic_m2_kg"])
    if "formation" in data:
        sc.formation = dict(data["formation"])
    roles = {m: sc.spacecraft[m].get("role", "passive") for m in ("dsc", "osc")}
    form = sc.formation
    if form.get("relative_orbit") == "custom" and "roe_m" not in form:
        out.error(data["formation"].at("relative_orbit"), "a custom relative orbit needs roe_m",
                  "add 'roe_m: [da, dlambda, dex, dey, dix, diy]' in metres")
    if "roe_m" in form and form.get("relative_orbit") != "custom":
        out.error(data["formation"].key_at("roe_m"), "roe_m is used only with relative_orbit: custom",
                  "set 'relative_orbit: custom' or remove roe_m")
    for key, hint in LEGACY_GNC.items():
        if key in sc.gnc:
            out.error(data["gnc"].key_at(key), f"gnc.{key} is a setting of the old navigation stand-in "
                      "that the simulation no longer reads", hint)
    for i, f in enumerate(data.get("faults", []) or []):
        where = data["faults"].at(i)
        for key, kinds in FAULT_FIELDS.items():
            if key in f and f["what"] not in kinds:
                out.error(f.key_at(key), f"{key!r} has no effect on a {f['what']} fault",
                          f"remove it (it applies only to {', '.join(kinds)})")
        members = _resolve(f["spacecraft"], roles)
        if not members:
            out.error(f.at("spacecraft"), f"no spacecraft has the initial role {f['spacecraft']!r}",
                      "name the spacecraft (dsc or osc) or fix the initial roles")
        if f["at_s"] > sc.duration_s:
            out.error(f.at("at_s"), f"fault at {f['at_s']} s is after the end of the run ({sc.duration_s} s)",
                      "move it earlier or lengthen duration_s")
        if f["what"] == "isl_outage" and f["spacecraft"] != "both":
            out.error(f.at("spacecraft"), "isl_outage is a blackout of the whole link",
                      "write 'spacecraft: both' (for a one-sided failure use isl_hw)")
        for m in members:
            sc.faults.append(Fault(f["what"], m, float(f["at_s"]), f.get("duration_s"),
                                   f.get("signature", "overcurrent"),
                                   f.get("bus_event", "bus_fault"), float(f.get("warning_s", 300.0)),
                                   bool(f.get("persistent", False)), float(f.get("value", 3600.0))))
            if f["what"] == "isl_outage":
                break
        del where
    for i, g in enumerate(data.get("ground", []) or []):
        if g["kind"] not in ("commissioned",) and "name" not in g:
            out.error(data["ground"].at(i), f"a ground command of kind {g['kind']!r} needs a name",
                      "add 'name: ...' (a trigger, role or subsystem)")
            continue
        for m in _resolve(g["spacecraft"], roles):
            sc.ground.append(Ground(float(g["at_s"]), m, g["kind"], g.get("name", ""), int(g.get("epoch", 0))))
    exp = sc.expect
    if "delta_v_budget" in exp and "delta_v_max_mm_s" in exp:
        out.error(data["expect"].key_at("delta_v_max_mm_s"), "give either delta_v_budget or delta_v_max_mm_s",
                  "keep one of the two")
    if spec is not None and "link" in data:
        _check_link(data, sc, spec, out)
    if spec is not None:
        _check_names(data, spec, out)
        if not out:
            _check_initial_roles(data, spec, out)
    out.raise_if_any()
    return sc


def _check_link(data: Node, sc: Scenario, spec, out: Collector) -> None:
    """The link misbehaviour a scenario asks for must be one the spec's link allows."""
    from .link import LINK_MISBEHAVIOUR, LinkConfig, refusals

    link = sc.link
    outages = [(f.at_s, f.end_s) for f in sc.faults if f.what == "isl_outage"]
    config = LinkConfig(float(link.get("latency_s", 1.0)), float(link.get("loss_probability", 0.0)), outages,
                        **{k: float(v) for k, v in link.items() if k in LINK_MISBEHAVIOUR})
    node = data["link"]
    for key, reason in refusals(config, spec.link, spec.fd_period_s):
        out.error(node.key_at(key) if key in node else node.loc, reason,
                  f"remove link.{key}, or allow it in the spec's assumptions.yaml link section")


def _check_initial_roles(data: Node, spec, out: Collector) -> None:
    """The starting roles must be a pair the members' regimes allow (the spec's rules: e.g. both
    active only in the ground-controlled regime). Defaults as the engine applies them."""
    cfg = data["spacecraft"]
    members = ("dsc", "osc")
    running = {m: bool(cfg[m].get("app_running", cfg[m].get("bus", spec.bus.hosts_software)
                                  == spec.bus.hosts_software)) for m in members}
    passive = next((r.id for r in spec.roles if not r.maneuvers), "passive")
    roles = {m: cfg[m].get("role", passive) if running[m] else passive for m in members}
    regimes = {m: cfg[m].get("regime", "autonomous_nominal") for m in members}
    for m in members:
        bus = cfg[m].get("bus", spec.bus.hosts_software)
        if cfg[m].get("app_running") is True and bus != spec.bus.hosts_software:
            out.error(cfg[m].at("app_running"), f"{m}: the payload app cannot run in bus state "
                      f"{bus!r}: it runs only in {spec.bus.hosts_software!r}",
                      f"set app_running: false, or bus: {spec.bus.hosts_software}")
    by_id = {r.id: r for r in spec.regimes}
    for m, other in (("dsc", "osc"), ("osc", "dsc")):
        regime = by_id.get(regimes[m])
        if regime is None or not running[m]:
            continue
        pair = (roles[m], roles[other])
        if pair not in regime.allowed_roles:
            allowed = ", ".join(f"({a}, {b})" for a, b in sorted(regime.allowed_roles))
            node = cfg[m]
            where = node.at("role") if "role" in node else node.at("regime") if "regime" in node else node.loc
            out.error(where, f"{m} starts as {roles[m]} with {other} {roles[other]} in regime "
                      f"{regime.id!r}, which allows only (this, other) = {allowed}",
                      "change one member's role, or start in a regime that allows this pair "
                      "(both active only where the spec allows it, e.g. ground_controlled)")
            return


def check_trace(data: Node, spec) -> None:
    """Validate a replayed trace (``source: prove`` or ``fuzz``) against ``spec``: every id it
    names (members, modes, roles, regimes, bus states, statuses, triggers, ground commands)
    must exist; raise a located :class:`ScenarioError` listing every unknown one."""
    import difflib

    out = Collector(ScenarioError)

    def one_of(node, key, options, what):
        if not isinstance(node, Node) or key not in node or node[key] is None:
            return
        value = node[key]
        if value not in options:
            close = difflib.get_close_matches(str(value), [str(o) for o in options], n=1)
            hint = (f"did you mean {close[0]!r}? " if close else "") + \
                f"use one of {', '.join(map(str, options))}"
            out.error(node.at(key), f"unknown {what} {value!r} (spec {spec.name!r})", hint)

    for key in ("initial", "replay", "expected_trace"):
        if key not in data:
            out.error(data.loc, f"the trace has no {key!r}", "regenerate it with visors-logic prove "
                      "--save-counterexamples (or fuzz --save)")
        elif not isinstance(data[key], Seq):
            out.error(data.at(key), f"{key!r} must be a list", "regenerate the trace")
    out.raise_if_any()
    buses = tuple(s.id for s in spec.bus.states)
    statuses = tuple(s.id for s in spec.statuses)
    events = tuple(t.id for t in spec.triggers if t.source != "ground")
    bus_events = tuple(sorted({t.trigger for t in spec.bus.transitions if t.kind != "command"}))
    grounds = {
        "mode": tuple(t.id for t in spec.triggers if t.source == "ground"),
        "regime": tuple(sorted({t.trigger for t in spec.regime_transitions if t.kind == "command"})),
        "role": spec.role_ids,
        "power_on": tuple(spec.fault_response.l1.subsystems),
        "bus": tuple(sorted({t.trigger for t in spec.bus.transitions if t.kind == "command"})),
    }

    def member(node, ids):
        if not isinstance(node, Node):
            out.error(getattr(node, "loc", data.loc), "a member state must be a mapping",
                      "regenerate the trace")
            return
        one_of(node, "id", ids, "spacecraft")
        one_of(node, "bus", buses, "bus state")
        one_of(node, "mode", spec.mode_ids, "mode")
        one_of(node, "role", spec.role_ids, "role")
        one_of(node, "regime", spec.regime_ids, "regime")
        if "epoch" in node and (not isinstance(node["epoch"], int) or isinstance(node["epoch"], bool)
                                or node["epoch"] < 0):
            out.error(node.at("epoch"), f"epoch {node['epoch']!r} is not a whole number >= 0",
                      "write a whole number")

    ids = tuple(s.id for s in spec.spacecraft)
    for m in data["initial"]:
        member(m, ids)
    for e in data["replay"]:
        if not isinstance(e, Node):
            out.error(getattr(e, "loc", data.loc), "a replay step must be a mapping", "regenerate the trace")
            continue
        one_of(e, "id", ids, "spacecraft")
        t = e.get("t")
        if not isinstance(t, (int, float)) or isinstance(t, bool) or t < 0:
            out.error(e.at("t") if "t" in e else e.loc, f"replay step time {t!r} is not a number >= 0",
                      "write the step number as 't: N'")
        for i, name in enumerate(e.get("unhealthy") or ()):
            if name not in statuses:
                close = difflib.get_close_matches(str(name), statuses, n=1)
                out.error(e["unhealthy"].at(i), f"unknown status {name!r} (spec {spec.name!r})",
                          (f"did you mean {close[0]!r}? " if close else "") + "use a status of the spec")
        one_of(e, "event", events, "on-board event")
        one_of(e, "bus_event", bus_events, "bus event")
        ground = e.get("ground")
        if ground and ground != "commissioned":
            kind, _, arg = str(ground).partition("__")
            if kind not in grounds:
                out.error(e.at("ground"), f"unknown ground command {ground!r}",
                          f"write KIND__NAME with KIND one of {', '.join(grounds)}, or commissioned")
            elif arg not in grounds[kind]:
                close = difflib.get_close_matches(arg, grounds[kind], n=1)
                out.error(e.at("ground"), f"unknown {kind} command {arg!r} (spec {spec.name!r})",
                          (f"did you mean {close[0]!r}? " if close else "")
                          + f"use one of {', '.join(grounds[kind])}")
    for step in data["expected_trace"]:
        for m in (step.get("members") or ()) if isinstance(step, Node) else ():
            member(m, ids)
    out.raise_if_any()


def _check_names(data: Node, spec, out: Collector) -> None:
    import difflib

    def one_of(node: Node, key: str, options, what: str):
        if key in node and node[key] not in options:
            close = difflib.get_close_matches(str(node[key]), list(options), n=1)
            hint = (f"did you mean {close[0]!r}? " if close else "") + f"use one of {', '.join(options)}"
            out.error(node.at(key), f"unknown {what} {node[key]!r} (spec {spec.name!r})", hint)

    buses = spec.bus.state_ids if hasattr(spec.bus, "state_ids") else tuple(s.id for s in spec.bus.states)
    for m in ("dsc", "osc"):
        st = data["spacecraft"][m]
        one_of(st, "role", spec.role_ids, "role")
        one_of(st, "mode", spec.mode_ids, "mode")
        one_of(st, "regime", spec.regime_ids, "regime")
        one_of(st, "bus", buses, "bus state")
        one_of(st, "transfer_target", ("science", "standby"), "transfer target")
    for fin in (data.get("expect", {}) or {}).get("final", {}).values():
        one_of(fin, "role", spec.role_ids, "role")
        one_of(fin, "mode", spec.mode_ids, "mode")
        one_of(fin, "regime", spec.regime_ids, "regime")
        one_of(fin, "bus", buses, "bus state")
    names = {
        "mode": tuple(t.id for t in spec.triggers if t.source == "ground"),
        "regime": tuple(sorted({t.trigger for t in spec.regime_transitions if t.kind == "command"})),
        "role": spec.role_ids,
        "power_on": tuple(spec.fault_response.l1.subsystems),
        "bus": tuple(sorted({t.trigger for t in spec.bus.transitions if t.kind == "command"})),
    }
    for g in data.get("ground", []) or []:
        if g["kind"] in names:
            one_of(g, "name", names[g["kind"]], f"{g['kind']} command")


def is_counterexample(path: str | Path) -> bool:
    """A step-by-step trace saved by ``prove --save-counterexamples`` or ``fuzz --save``."""
    data = read_document(Path(path))
    return data.get("source") in ("prove", "fuzz")


def delta_v_budget_mm_s(items: dict) -> float:
    """Sum of ConOps Table 4 allocations (with their contingency) for the given quantities."""
    return sum(DELTA_V_TABLE4[k][0] * (1.0 + DELTA_V_TABLE4[k][1]) * float(v) for k, v in items.items())
