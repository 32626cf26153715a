"""JSON Schemas of the spec files, one per ``kind``.

These are the structural rules (which keys, which types, which fixed vocabularies); the loader
checks meaning (names that must exist, patterns that must fit the table) afterwards. The same
schemas are written to ``spec/schema/`` by ``visors-logic schema`` so editors validate a spec as
it is typed; a test keeps those files identical to this module.
"""
from __future__ import annotations

import json
from typing import Any

from . import vocabulary as V

DRAFT = "https://json-schema.org/draft/2020-12/schema"
ID = {"type": "string", "pattern": "^[a-z][a-z0-9_]*$"}
TEXT = {"type": "string"}
CITE = {"type": "string", "description": "Paper and figure/table this entry encodes."}
ID_LIST = {"type": "array", "items": ID}
KIND = {"type": "string", "enum": ["autonomous", "command"]}
NUMBER = {"type": "number"}
SCALAR = {"type": ["boolean", "number", "string"]}


def meaning(words: tuple[str, ...], what: str) -> dict[str, Any]:
    """A ``meaning:`` key: which of the backends' known things this id is (vocabulary.py)."""
    return {"type": "string", "enum": list(words),
            "description": f"What this {what} is to the backends (proofs, runtime, simulation)."}


def obj(properties: dict[str, Any], required: list[str], description: str = "") -> dict[str, Any]:
    schema: dict[str, Any] = {
        "type": "object",
        "properties": properties,
        "required": required,
        "additionalProperties": False,
    }
    if description:
        schema["description"] = description
    return schema


def array(items: dict[str, Any], min_items: int = 0) -> dict[str, Any]:
    schema: dict[str, Any] = {"type": "array", "items": items}
    if min_items:
        schema["minItems"] = min_items
    return schema


def _file(kind: str, properties: dict[str, Any], required: list[str], title: str) -> dict[str, Any]:
    schema = obj({"kind": {"const": kind}, **properties}, ["kind", *required])
    return {"$schema": DRAFT, "$id": f"visors-logic/{kind}.schema.json", "title": title, **schema}


MISSION = _file("mission", {
    "name": ID,
    "title": TEXT,
    "description": TEXT,
    "spacecraft": array(obj({"id": ID, "title": TEXT}, ["id"]), 2),
    "fd_period_s": {"type": "number", "exclusiveMinimum": 0},
    "references": array(obj({"id": {"type": "string"}, "title": TEXT}, ["id", "title"])),
    "extends": obj({
        "spec": {"type": "string", "description": "another spec directory, relative to this one"},
        "files": {"type": "array", "minItems": 1, "uniqueItems": True,
                  "items": {"type": "string", "enum": ["bus", "roles", "regimes", "modes", "monitors",
                                                       "fault_response", "fmeca", "assumptions", "properties"]},
                  "description": "the kinds of file taken from it (this directory must not have them)"},
    }, ["spec", "files"], "files of another spec this one uses as they are (the same member logic)"),
}, ["name", "spacecraft"], "Mission: name, spacecraft and references")

TRANSITION_BASE = {"id": ID, "from": ID, "to": ID, "trigger": ID, "kind": KIND, "cite": CITE}

BUS = _file("bus", {
    "states": array(obj({"id": ID, "title": TEXT}, ["id"]), 1),
    "initial": ID,
    "hosts_software": ID,
    "transitions": array(obj({
        **TRANSITION_BASE,
        "warning_s": array({"type": "number", "minimum": 0}),
    }, ["id", "from", "to", "trigger", "kind"])),
}, ["states", "initial", "hosts_software", "transitions"], "Spacecraft bus states")

ROLES = _file("roles", {
    "roles": array(obj({"id": ID, "maneuvers": {"type": "boolean"}, "title": TEXT},
                       ["id", "maneuvers"]), 2),
    "role_switch": obj({
        "epochs": {"type": "boolean", "description": "Whether role messages carry and check an epoch."},
        "recv_switch": {"type": "string", "enum": ["on_command", "self_promote"],
                        "description": "What the L2 table's RecvSwitch means for a passive member."},
        "demote_before_promote": {"type": "boolean"},
        "epoch_initial": {"type": "integer", "minimum": 0},
        "accept_when": {"type": "string", "description": "Guard expression for accepting a role-switch command."},
        "handover": {"type": "string", "enum": ["addressed", "broadcast"],
                     "description": "More than two members: a handover goes to the remote of the FR "
                                    "call's pair (addressed, default) or to every remote (broadcast)."},
        "max_active": {"type": "integer", "minimum": 1,
                       "description": "At most this many members hold the maneuvering role at once "
                                      "(default 1; fewer than the spacecraft)."},
        "role_on_boot": ID,
        "regime_on_boot": ID,
    }, ["epochs", "recv_switch", "demote_before_promote", "epoch_initial", "accept_when", "role_on_boot",
        "regime_on_boot"]),
    "exclusion": obj({"status": ID, "cite": CITE}, ["status", "cite"],
                     "A member leaves out of its virtual centre (seed 002) every remote whose per-pair "
                     "status is lost (a working status false, a fault status true)."),
}, ["roles", "role_switch"], "Formation roles and the role-switch protocol")

REGIMES = _file("regimes", {
    "regimes": array(obj({
        "id": ID,
        "title": TEXT,
        "allowed_roles": array({"type": "array", "items": ID, "minItems": 2,
                                "description": "one role per spacecraft: for two, (this member, other "
                                               "member) in both orders; for more, a combination in any "
                                               "order of the members"}, 1),
        "autonomous_transitions": {"type": "boolean"},
        "fault_response": {"type": "boolean"},
        "reset_on_entry": array({**ID, "description": "power_cycle_counters, episode_priority, or a mode "
                                                   "variable (set back to its initial value)"}),
    }, ["id", "allowed_roles", "autonomous_transitions", "fault_response"]), 1),
    "initial": ID,
    "transitions": array(obj(TRANSITION_BASE, ["id", "from", "to", "trigger", "kind"])),
}, ["regimes", "initial", "transitions"], "Operating regimes")

MODES = _file("modes", {
    "modes": array(obj({"id": ID, "title": TEXT, "nominal": {"type": "boolean"},
                        "maneuvers": {"type": "boolean"},
                        "meaning": meaning(V.MODE_MEANINGS, "mode")}, ["id", "nominal", "maneuvers"]), 1),
    "initial": ID,
    "boot_default_after_commissioning": ID,
    "variables": array(obj({
        "id": ID,
        "type": {"type": "string", "enum": ["bool", "int", "enum"]},
        "values": ID_LIST,
        "initial": SCALAR,
        "meaning": meaning(V.VARIABLE_MEANINGS, "mode variable"),
    }, ["id", "type", "initial"])),
    "triggers": array(obj({"id": ID, "source": {"type": "string", "enum": ["ground", "autonomous"]},
                           "title": TEXT, "meaning": meaning(V.TRIGGER_MEANINGS, "on-board trigger")},
                          ["id", "source"])),
    "command_any_to_any": {"type": "boolean"},
    "transitions": array(obj({
        **TRANSITION_BASE,
        "guard": {"type": "string"},
        "sets": {"type": "object", "additionalProperties": SCALAR},
        "regimes": ID_LIST,
    }, ["id", "from", "to", "trigger", "kind"])),
}, ["modes", "initial", "triggers", "transitions"], "Payload mission modes and their transitions")

CONDITION = obj({
    "channel": ID,
    "compare": {"type": "string", "enum": ["==", "!=", "<", "<=", ">", ">="]},
    "value": SCALAR,
    "when": {"type": "string", "description": "A general condition expression (instead of channel/compare/value)."},
    "persistence_s": {"type": "number", "minimum": 0},
    "cite": CITE,
}, ["persistence_s"])

MONITORS = _file("monitors", {
    "channels": array(obj({
        "id": ID,
        "type": {"type": "string", "enum": ["bool", "int", "float"]},
        "unit": TEXT,
        "source": {"type": "string", "enum": ["local", "remote"]},
        "nominal": SCALAR,
        "title": TEXT,
        "meaning": meaning(V.CHANNEL_MEANINGS, "channel"),
    }, ["id", "type", "source", "nominal"])),
    "subsystems": array(obj({"id": ID, "title": TEXT,
                             "meaning": meaning(V.SUBSYSTEM_MEANINGS, "subsystem")}, ["id"])),
    "statuses": array(obj({
        "id": ID,
        "group": {"type": "string", "enum": ["subsystem", "formation", "safety"]},
        "polarity": {"type": "string", "enum": ["fault", "working"]},
        "subsystem": ID,
        "error": {"type": "string", "enum": ["hw", "sw"]},
        "title": TEXT,
        "meaning": meaning(V.STATUS_MEANINGS, "status"),
        "mirror": {**ID, "description": "The formation status that is this one in the remote's view "
                   "(FSW App Local <-> FSW App Remote); a formation status without one is shared."},
    }, ["id", "group", "polarity"]), 1),
    "monitors": array(obj({
        "status": ID,
        "combine": {"type": "string", "enum": ["or", "and"]},
        "conditions": array(CONDITION, 1),
    }, ["status", "combine", "conditions"])),
}, ["channels", "statuses", "monitors"], "Fault detection: channels, statuses, monitors")

ROLE_RESPONSE = {"type": "string", "enum": list(V.ROLE_RESPONSES)}
MODE_RESPONSE = {"type": "string", "enum": list(V.L2_MODE_RESPONSES)}
L3_RESPONSE = {"type": "string", "enum": list(V.L3_RESPONSES)}
PRIORITY = {"type": "integer", "minimum": 0}

FAULT_RESPONSE = _file("fault_response", {
    "order": {"type": "array", "items": {"type": "string", "enum": list(V.RESPONSE_LEVELS)},
              "minItems": 3, "maxItems": 3, "uniqueItems": True},
    # [FM] Operating Regimes: a later fault gets a response only if it is a "higher priority"
    # fault; 'higher' (strictly) is the default, 'at_least' also answers equal priorities.
    "offnominal_gate": {"type": "string", "enum": ["at_least", "higher"], "default": "higher"},
    "l3": obj({"status": ID, "if_active": L3_RESPONSE, "if_passive": L3_RESPONSE,
               "priority": PRIORITY,
               "active_override": obj({"when": {"type": "string"}, "response": L3_RESPONSE},
                                      ["when", "response"])},
              ["status", "if_active", "if_passive", "priority"]),
    "auto_switch": obj({"role": ID, "when": {"type": "string"}, "buffer_event": ID},
                       ["role", "when", "buffer_event"],
                       "2022 ConOps chief auto-switch on link loss with collision risk"),
    "holding": obj({"event": ID}, ["event"], "2022 ConOps holding period before a response"),
    "l1": obj({
        "power_cycle_limit": {"type": "integer", "minimum": 0},
        "priority": PRIORITY,
        "rules": array(obj({"status": ID, "subsystem": ID,
                            "action": {"type": "string", "enum": list(V.L1_ACTIONS[1:])}},
                           ["status", "subsystem", "action"])),
    }, ["power_cycle_limit", "priority", "rules"]),
    "l2_table": obj({
        "inputs": array(ID, 1),
        "rows": array(obj({
            "when": {"type": "string", "pattern": "^[01-]+$"},
            "if_active": ROLE_RESPONSE,
            "if_passive": ROLE_RESPONSE,
            "mode": MODE_RESPONSE,
            "priority": PRIORITY,
        }, ["when", "if_active", "if_passive", "mode", "priority"]), 1),
    }, ["inputs", "rows"]),
}, ["order", "l3", "l1", "l2_table"], "Fault response: L1, L2 table, L3")

RATING = {"type": "integer", "minimum": 1, "maximum": 5}

FMECA = _file("fmeca", {
    "matrices": array(obj({
        "id": ID,
        "cite": CITE,
        "functions": ID_LIST,
        "members": ID_LIST,
        "scenarios": array(obj({
            "id": {"type": "string"},
            "severity": RATING,
            "likelihood": RATING,
            "observability": RATING,
            "rpn": {"type": "integer", "minimum": 1, "maximum": 125},
            "faults": {"type": ["array", "null"], "items": obj({
                "function": ID, "member": ID,
                "onset": {"type": "string", "enum": ["sudden", "warning", "unknown"]},
                "cause": ID}, ["function", "member", "onset"])},
            "stated": TEXT,
        }, ["id", "severity", "likelihood", "observability", "rpn", "faults"]), 1),
    }, ["id", "functions", "members", "scenarios"])),
}, ["matrices"], "FMECA matrices")

ASSUMPTIONS = _file("assumptions", {
    "assumptions": array(obj({"id": {"type": "string", "pattern": "^[a-z][a-z0-9_]*(\\.[a-z][a-z0-9_]*)*$"},
                              "text": TEXT, "cite": CITE}, ["id", "text"])),
    "link": obj({
        "capacity": {"type": "integer", "minimum": 1,
                     "description": "Role messages in flight per direction (prove's default --bound)."},
        "drop": {"type": "boolean"},
        "delay": {"type": "boolean"},
        "duplicate": {"type": "boolean"},
        "reorder": {"type": "boolean"},
        "cite": CITE,
    }, ["capacity", "drop", "delay", "duplicate", "reorder"],
        "What the inter-satellite link may do to role messages"),
}, ["assumptions"], "Environment assumptions the proofs may use")

PROPERTY_ID = {"type": "string", "pattern": "^[a-z][a-z0-9_]*(\\.[a-z][a-z0-9_]*)*$"}
PROPERTIES = _file("properties", {
    "properties": array(obj({
        "id": PROPERTY_ID, "text": TEXT, "cite": CITE,
        "always": {"type": "string", "description": "an invariant over the formation state"},
        "step": {"type": "string", "description": "a predicate of every step; next(x) reads x after it"},
    }, ["id", "text"])),
}, ["properties"], "The mission's principles as named properties prove and fuzz check")

SCHEMAS: dict[str, dict[str, Any]] = {
    "mission": MISSION, "bus": BUS, "roles": ROLES, "regimes": REGIMES, "modes": MODES,
    "monitors": MONITORS, "fault_response": FAULT_RESPONSE, "fmeca": FMECA,
    "assumptions": ASSUMPTIONS, "properties": PROPERTIES,
}
REQUIRED_KINDS = ("mission", "bus", "roles", "regimes", "modes", "monitors", "fault_response")
OPTIONAL_KINDS = ("fmeca", "assumptions", "properties")


def schema_text(kind: str) -> str:
    """The schema of ``kind`` as the JSON text shipped in ``spec/schema/``."""
    return json.dumps(SCHEMAS[kind], indent=2, sort_keys=True) + "\n"
