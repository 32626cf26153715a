"""Backend: F Prime (F´) parameters - FPP declarations and a ``fprime-prm-write`` JSON file.

[FM] Fault Response Implementation: "the FD and FR logic was built around FPrime parameters ...
The FD channel monitors are stored in a group of parallel arrays - each one containing a
vertical column from Table 3 - for each telemetry channel name/ID, combination, logical
comparison, persistence value, and subsystem/formation status"; the L2 table of Figure 13 "is
also stored as parallel array FPrime parameters".

Outputs (under ``fprime/``):

* ``<Module>FaultManagement.fpp`` - enums for the table vocabularies, one FPP ``array`` type per
  column shape, and two passive components whose ``param`` specifiers carry the spec's values
  as defaults: ``FaultDetection`` (FD monitor columns) and ``FaultResponse`` (L1, L2, L3);
* ``<Deployment>Topology.fpp`` - an example deployment topology with one instance of each
  component, so ``fpp-to-dict`` makes the F´ JSON dictionary the parameter tools read;
* ``FrameworkStubs.fpp`` - the few F´ framework definitions (``Fw`` ports and types, framework
  type aliases) the model uses, for checking it outside an F´ project; an F´ build uses the
  framework's own and leaves this file out;
* ``<name>_params.json`` - the same values in the shape ``fprime-prm-write`` reads:
  ``{deployment.instance: {parameter: value}}``, arrays as JSON lists, enum constants as strings
  (fprime-gds ``fprime-prm-write`` "JSON file reference");
* ``PARAMETERS.md`` - how each parameter maps to the spec.

Checked by the real tools (tests/codegen/test_fprime_tools.py): ``fpp-check`` accepts the three
FPP files, ``fpp-to-dict`` makes a dictionary from them, and ``fprime-prm-write dat`` /
``fprime-prm-decode`` round-trip the JSON through a PrmDb ``.dat`` file unchanged. Integer
types are those of the C structs in ``c/`` (enums ``U8`` = ``uint8_t``, priorities ``I32`` =
``int32_t``, ``L1_POWER_CYCLE_LIMIT`` and row numbers ``U8`` = ``uint8_t``, ``F64`` = ``double``).

FPP syntax used (FPP spec): ``array A = [n] T default [...]``, ``enum E: U8 { ... } default X``,
``param NAME: T default expr``, special ports for parameters and commands.
"""
from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from .model import (
    ACTIONS,
    COMBINES,
    COMPARE_NAMES,
    COMPARES,
    GATES,
    L2_CELL_NAMES,
    L2_CELLS,
    LEVELS,
    MODE_RESPONSES,
    ROLE_RESPONSES,
    CodegenError,
    Model,
    camel,
    float_text,
    upper,
)

FD_COMPONENT = "FaultDetection"
FR_COMPONENT = "FaultResponse"
FD_INSTANCE = "faultDetection"
FR_INSTANCE = "faultResponse"
FD_BASE_ID = 0x1000  # base ids of the instances in the example topology
FR_BASE_ID = 0x2000
FRAMEWORK_RELPATH = "fprime/FrameworkStubs.fpp"

# FPP reserved words (FPP spec, "Lexical Elements"): a deployment may not be named one.
FPP_KEYWORDS = frozenset("""
    F32 F64 I16 I32 I64 I8 U16 U32 U64 U8 action active activity always array assert async at
    base block bool change choice command component connections constant container cpu default
    deployment diagnostic dictionary do drop else enter entry enum event exit external false
    fatal format get group guard guarded health high hook id if import include initial input
    instance interface internal locate low machine match module omit on opcode orange output
    packet packets param passive phase port priority private product queue queued record recv
    red ref reg request resp save serial set severity signal size stack state string struct
    sync telemetry text throttle time topology true type unmatched update warning with yellow
""".split())


def default_deployment(model: Model) -> str:
    """The module and deployment topology of the example topology (``generate --fprime-deployment``)."""
    return f"{camel(model.name)}Deployment"


def deployment_problem(name: str) -> str | None:
    """Why ``name`` cannot name an FPP deployment, or None."""
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        return (f"F´ deployment name {name!r} is not an FPP identifier (letters, digits and _, "
                "not starting with a digit)")
    if name in FPP_KEYWORDS:
        return f"F´ deployment name {name!r} is an FPP keyword; pick another name"
    return None


def relpaths(model: Model) -> tuple[str, str, str]:
    module = camel(model.name)
    return (f"fprime/{module}FaultManagement.fpp", f"fprime/{model.name}_params.json",
            "fprime/PARAMETERS.md")


def topology_relpath(deployment: str) -> str:
    return f"fprime/{deployment}Topology.fpp"


@dataclass(frozen=True)
class Param:
    component: str
    name: str
    type: str            # FPP type name
    element: str         # element kind: enum name, 'F64', 'U8', 'I32'
    value: Any           # list for arrays, scalar otherwise (JSON form: enum constants as names)
    source: str          # where the value comes from in the spec
    meaning: str
    c_field: str = ""    # where the C keeps it: '<struct>.<field>' of c/<name>_logic.h, or 'arg:<name>'

    @property
    def is_array(self) -> bool:
        return isinstance(self.value, list)


class _Params:
    def __init__(self, model: Model):
        self.m = model
        m = model
        fr = m.fr
        self.enums: list[tuple[str, str, Sequence[str], str]] = [
            # (name, representation, constants, annotation)
            ("Status", "U8", [upper(s) for s in m.statuses], "A status diagnosed by FD (monitors.yaml statuses)"),
            ("Signal", "U8", [upper(s) for s in m.signals],
             "What an FD row reads: a telemetry channel, or a status diagnosed earlier in the cycle"),
            ("Combine", "U8", [upper(c) for c in COMBINES], "How an FD row joins the other rows of its status"),
            ("Compare", "U8", [COMPARE_NAMES[c] for c in COMPARES], "FD logical comparison (==, !=, <, <=, >, >=)"),
            ("L2Cell", "U8", [L2_CELL_NAMES[c] for c in L2_CELLS],
             "One cell of an L2 input column: 0, 1 or - ([FM] Figure 13)"),
            ("RoleResponse", "U8", [upper(r) for r in ROLE_RESPONSES], "L2 role response"),
            ("ModeResponse", "U8", [upper(r) for r in MODE_RESPONSES], "L2 / L3 mode response"),
            ("Subsystem", "U8", [upper(s) for s in m.subsystems], "Subsystem an L1 rule acts on"),
            ("L1Action", "U8", [upper(a) for a in ACTIONS], "L1 action (NONE is never in a table)"),
            ("Level", "U8", [upper(lv) for lv in LEVELS], "A response level (NONE is never in a table)"),
            ("Gate", "U8", [upper(g) for g in GATES],
             "Off-nominal gate: AT_LEAST priority >= the episode's, HIGHER strictly greater"),
        ]
        n_fd, n_l1, n_l2 = len(m.fd_rows), len(fr.l1.rules), len(fr.l2.rows)
        self.constants = [("FD_ROWS", n_fd, "rows of the FD monitor table (one per condition)"),
                          ("L1_RULES", n_l1, "L1 rules"), ("L2_ROWS", n_l2, "rows of the L2 table"),
                          ("FR_LEVELS", 3, "response levels in the deconfliction order")]
        self.arrays = [
            # (name, size constant, element type, annotation)
            ("FdSignalColumn", "FD_ROWS", "Signal", "FD column: telemetry channel name/ID"),
            ("FdCombineColumn", "FD_ROWS", "Combine", "FD column: combination"),
            ("FdCompareColumn", "FD_ROWS", "Compare", "FD column: logical comparison"),
            ("FdValueColumn", "FD_ROWS", "F64", "FD column: threshold or persistence (F64)"),
            ("FdStatusColumn", "FD_ROWS", "Status", "FD column: subsystem/formation status"),
            ("L1StatusColumn", "L1_RULES", "Status", "L1 column: status"),
            ("L1SubsystemColumn", "L1_RULES", "Subsystem", "L1 column: subsystem"),
            ("L1ActionColumn", "L1_RULES", "L1Action", "L1 column: action"),
            ("L2CellColumn", "L2_ROWS", "L2Cell", "L2 input column (one formation status)"),
            ("L2RoleColumn", "L2_ROWS", "RoleResponse", "L2 output column: role response"),
            ("L2ModeColumn", "L2_ROWS", "ModeResponse", "L2 output column: mode response"),
            ("L2PriorityColumn", "L2_ROWS", "I32", "L2 column: priority of each row's response"),
            ("L2RowNumberColumn", "L2_ROWS", "U8", "L2 column: row number as printed"),
            ("LevelOrder", "FR_LEVELS", "Level", "Deconfliction order of the response levels, highest first"),
        ]
        self.params: list[Param] = []
        rows = m.fd_rows
        add = self.params.append
        D, R = FD_COMPONENT, FR_COMPONENT
        add(Param(D, "FD_CHANNEL", "FdSignalColumn", "Signal", [upper(r.condition.channel) for r in rows],
                  "monitors.yaml monitors[].conditions[].channel", "Telemetry channel (or status) each row compares"))
        add(Param(D, "FD_COMBINATION", "FdCombineColumn", "Combine", [upper(r.combine) for r in rows],
                  "monitors.yaml monitors[].combine (repeated on each row, as in Table 3)",
                  "OR / AND: how the rows of one status combine"))
        add(Param(D, "FD_COMPARISON", "FdCompareColumn", "Compare",
                  [COMPARE_NAMES[r.condition.compare] for r in rows],
                  "monitors.yaml monitors[].conditions[].compare", "Logical comparison"))
        add(Param(D, "FD_THRESHOLD", "FdValueColumn", "F64", [r.threshold for r in rows],
                  "monitors.yaml monitors[].conditions[].value (true/false as 1.0/0.0)",
                  "Threshold the live value is compared with"))
        add(Param(D, "FD_PERSISTENCE_S", "FdValueColumn", "F64",
                  [float(r.condition.persistence_s) for r in rows],
                  "monitors.yaml monitors[].conditions[].persistence_s",
                  "Seconds the comparison must hold continuously (0: at once)"))
        add(Param(D, "FD_STATUS", "FdStatusColumn", "Status", [upper(r.status) for r in rows],
                  "monitors.yaml monitors[].status",
                  "Status whose fault the row diagnoses (a 'working' status is set false)"))
        add(Param(D, "FD_PERIOD_S", "F64", "F64", float(m.spec.fd_period_s), "mission.yaml fd_period_s",
                  "FD sample period (persistence counts samples of this period)"))
        add(Param(R, "FR_ORDER", "LevelOrder", "Level", [upper(lv) for lv in fr.order],
                  "fault_response.yaml order", "Deconfliction order, highest first; one level per call"))
        add(Param(R, "FR_OFFNOMINAL_GATE", "Gate", "Gate", upper(fr.offnominal_gate),
                  "fault_response.yaml offnominal_gate", "Priority gate in the off-nominal regime"))
        add(Param(R, "L3_STATUS", "Status", "Status", upper(fr.l3.status), "fault_response.yaml l3.status",
                  "Status that triggers the L3 escape logic"))
        add(Param(R, "L3_IF_ACTIVE", "ModeResponse", "ModeResponse", upper(fr.l3.if_active),
                  "fault_response.yaml l3.if_active", "L3 mode response of the active member"))
        add(Param(R, "L3_IF_PASSIVE", "ModeResponse", "ModeResponse", upper(fr.l3.if_passive),
                  "fault_response.yaml l3.if_passive", "L3 mode response of the passive member"))
        add(Param(R, "L3_PRIORITY", "I32", "I32", fr.l3.priority, "fault_response.yaml l3.priority",
                  "Priority of an L3 response"))
        add(Param(R, "L1_STATUS", "L1StatusColumn", "Status", [upper(r.status) for r in fr.l1.rules],
                  "fault_response.yaml l1.rules[].status", "Subsystem error status of each L1 rule"))
        add(Param(R, "L1_SUBSYSTEM", "L1SubsystemColumn", "Subsystem", [upper(r.subsystem) for r in fr.l1.rules],
                  "fault_response.yaml l1.rules[].subsystem", "Subsystem the rule acts on"))
        add(Param(R, "L1_ACTION", "L1ActionColumn", "L1Action", [upper(r.action) for r in fr.l1.rules],
                  "fault_response.yaml l1.rules[].action", "TURN_OFF (HW error) or POWER_CYCLE (SW error)"))
        add(Param(R, "L1_POWER_CYCLE_LIMIT", "U8", "U8", fr.l1.power_cycle_limit,
                  "fault_response.yaml l1.power_cycle_limit",
                  "Power cycles per subsystem per off-nominal episode"))
        add(Param(R, "L1_PRIORITY", "I32", "I32", fr.l1.priority, "fault_response.yaml l1.priority",
                  "Priority of an L1 response"))
        for i, name in enumerate(fr.l2.inputs):
            add(Param(R, f"L2_{upper(name)}", "L2CellColumn", "L2Cell",
                      [L2_CELL_NAMES[r.pattern[i]] for r in fr.l2.rows],
                      f"fault_response.yaml l2_table.rows[].when, character {i + 1}",
                      f"L2 input column {i + 1}: {name} (1 working, 0 not, - irrelevant)"))
        add(Param(R, "L2_ROLE_IF_ACTIVE", "L2RoleColumn", "RoleResponse",
                  [upper(r.if_active) for r in fr.l2.rows], "fault_response.yaml l2_table.rows[].if_active",
                  "Role response (if active)"))
        add(Param(R, "L2_ROLE_IF_PASSIVE", "L2RoleColumn", "RoleResponse",
                  [upper(r.if_passive) for r in fr.l2.rows], "fault_response.yaml l2_table.rows[].if_passive",
                  "Role response (if passive)"))
        add(Param(R, "L2_MODE_RESPONSE", "L2ModeColumn", "ModeResponse", [upper(r.mode) for r in fr.l2.rows],
                  "fault_response.yaml l2_table.rows[].mode", "Mode response"))
        add(Param(R, "L2_PRIORITY", "L2PriorityColumn", "I32", [r.priority for r in fr.l2.rows],
                  "fault_response.yaml l2_table.rows[].priority", "Priority of each row's response"))
        add(Param(R, "L2_ROW_NUMBER", "L2RowNumberColumn", "U8", [r.index for r in fr.l2.rows],
                  "position of the row in fault_response.yaml (as printed in [FM] Figure 13)",
                  "Row number reported in decisions"))
        self.params = [dataclasses.replace(q, c_field=C_FIELDS.get(q.name, "fr_tables_t.l2_in"))
                       for q in self.params]


# Where the C backend keeps each parameter (the component copies the value there unchanged).
C_FIELDS = {
    "FD_CHANNEL": "fd_table_t.signal", "FD_COMBINATION": "fd_table_t.combine",
    "FD_COMPARISON": "fd_table_t.compare", "FD_THRESHOLD": "fd_table_t.threshold",
    "FD_PERSISTENCE_S": "fd_table_t.persistence_s", "FD_STATUS": "fd_table_t.status",
    "FD_PERIOD_S": "arg:period_s", "FR_ORDER": "fr_tables_t.order", "FR_OFFNOMINAL_GATE": "fr_tables_t.gate",
    "L3_STATUS": "fr_tables_t.l3_status", "L3_IF_ACTIVE": "fr_tables_t.l3_if_active",
    "L3_IF_PASSIVE": "fr_tables_t.l3_if_passive", "L3_PRIORITY": "fr_tables_t.l3_priority",
    "L1_STATUS": "fr_tables_t.l1_status", "L1_SUBSYSTEM": "fr_tables_t.l1_subsystem",
    "L1_ACTION": "fr_tables_t.l1_action", "L1_POWER_CYCLE_LIMIT": "fr_tables_t.l1_power_cycle_limit",
    "L1_PRIORITY": "fr_tables_t.l1_priority", "L2_ROLE_IF_ACTIVE": "fr_tables_t.l2_if_active",
    "L2_ROLE_IF_PASSIVE": "fr_tables_t.l2_if_passive", "L2_MODE_RESPONSE": "fr_tables_t.l2_mode",
    "L2_PRIORITY": "fr_tables_t.l2_priority", "L2_ROW_NUMBER": "fr_tables_t.l2_row_number",
}


def generate(model: Model, deployment: str | None = None) -> dict[str, str]:
    """The F´ artifacts; ``deployment`` names the example topology (its module and deployment
    topology), which prefixes every instance in the JSON (default :func:`default_deployment`)."""
    from .c99 import feature_problems

    deployment = deployment or default_deployment(model)
    problems = model.vocabulary_problems() + feature_problems(model) + model.fd_table_problems()
    bad_name = deployment_problem(deployment)
    if bad_name:
        problems.append(bad_name)
    fr = model.fr
    for what, value, lo, hi, fpp_type in (
            ("l3.priority", fr.l3.priority, -2 ** 31, 2 ** 31 - 1, "I32"),
            ("l1.priority", fr.l1.priority, -2 ** 31, 2 ** 31 - 1, "I32"),
            ("l1.power_cycle_limit", fr.l1.power_cycle_limit, 0, 255, "U8"),
            *((f"L2 row {r.index} priority", r.priority, -2 ** 31, 2 ** 31 - 1, "I32") for r in fr.l2.rows),
            *((f"L2 row number {r.index}", r.index, 0, 255, "U8") for r in fr.l2.rows)):
        if not lo <= value <= hi:
            problems.append(f"{what} = {value} does not fit the {fpp_type} parameter (the C field's type)")
    for what, n in (("FD rows", len(model.fd_rows)), ("L1 rules", len(fr.l1.rules)), ("L2 rows", len(fr.l2.rows))):
        if n == 0:
            problems.append(f"no {what}: FPP arrays need at least one element")
    if len(model.signals) > 255 or len(model.statuses) > 255:
        problems.append("more than 255 signals or statuses: the FPP enums are U8")
    if problems:
        raise CodegenError("fprime", problems)
    p = _Params(model)
    fpp, js, md = relpaths(model)
    top = topology_relpath(deployment)
    return {fpp: _fpp(model, p), js: _json(p, deployment), md: _markdown(model, p, fpp, js, top, deployment),
            top: _topology(model, deployment), FRAMEWORK_RELPATH: FRAMEWORK_FPP}


def _fpp_value(param: Param, value: Any) -> str:
    if param.element == "F64":
        return float_text(value)
    if param.element in ("U8", "I32"):
        return str(int(value))
    return f"{param.element}.{value}"


def _fpp(model: Model, p: _Params) -> str:
    module = camel(model.name)
    L: list[str] = []
    L += [f"# {module}FaultManagement.fpp - F Prime parameters of the fault management of spec '{model.name}'."]
    L += [f"# {line}" for line in model.header_lines()]
    L += ["#",
          "# The FD monitor table ([FM] Table 3) and the FR tables (L1 rules, the L2 table of [FM]",
          "# Figure 13, L3) as parallel-array parameters, one array per column, so the ground can",
          "# retune thresholds and change responses by command ([FM] Fault Response Implementation).",
          "# Enum values equal the C constants of c/ (same numbering), so a component copies its",
          "# parameter values into the C table structs without translation. See PARAMETERS.md.",
          "", f"module {module} {{", ""]
    L.append("  # ---------------------------------------------------------------- vocabularies")
    L.append("")
    for name, rep, constants, note in p.enums:
        L.append(f"  @ {note}")
        L.append(f"  enum {name}: {rep} {{")
        for i, c in enumerate(constants):
            L.append(f"    {c} = {i}")
        L.append("  }")
        L.append("")
    L.append("  # ---------------------------------------------------------------- table shapes")
    L.append("")
    for name, value, note in p.constants:
        L.append(f"  @ Number of {note}")
        L.append(f"  constant {name} = {value}")
        L.append("")
    for name, size, elem, note in p.arrays:
        L.append(f"  @ {note}")
        L.append(f"  array {name} = [{size}] {elem}")
        L.append("")
    for comp, title in ((FD_COMPONENT,
                         "Fault detection: the monitor table, one parallel array per column of [FM] Table 3"),
                        (FR_COMPONENT,
                         "Fault response: L1 rules, the L2 table ([FM] Figure 13) and L3, as parallel arrays")):
        L += [f"  @ {title}", f"  passive component {comp} {{", "",
              "    # ---------------------------------------------------------------- parameters", ""]
        for param in p.params:
            if param.component != comp:
                continue
            if param.is_array:
                default = "[" + ", ".join(_fpp_value(param, v) for v in param.value) + "]"
            else:
                default = _fpp_value(param, param.value)
            L.append(f"    @ {param.meaning}")
            L.append(f"    @ from {param.source}")
            L.append(f"    param {param.name}: {param.type} \\")
            L.append(f"      default {default}")
            L.append("")
        L += ["    # ---------------------------------------------------------------- framework ports", "",
              "    @ Port for receiving commands (parameter set/save)", "    command recv port cmdIn", "",
              "    @ Port for sending command registrations", "    command reg port cmdRegOut", "",
              "    @ Port for sending command responses", "    command resp port cmdResponseOut", "",
              "    @ Port for getting parameter values", "    param get port prmGetOut", "",
              "    @ Port for setting parameter values", "    param set port prmSetOut", "",
              "  }", ""]
    L.append("}")
    return "\n".join(L) + "\n"


def instance_names(deployment: str) -> tuple[str, str]:
    """The fully qualified FD and FR instance names, as fpp-to-dict writes them in the dictionary."""
    return f"{deployment}.{FD_INSTANCE}", f"{deployment}.{FR_INSTANCE}"


def _json(p: _Params, deployment: str) -> str:
    fd_name, fr_name = instance_names(deployment)
    data: dict[str, dict[str, Any]] = {fd_name: {}, fr_name: {}}
    for param in p.params:
        instance = fd_name if param.component == FD_COMPONENT else fr_name
        data[instance][param.name] = param.value
    # Standard JSON; one parameter per line, each array on its line (diffable, deterministic).
    lines = ["{"]
    for k, (instance, params) in enumerate(data.items()):
        lines.append(f"  {json.dumps(instance)}: {{")
        for i, (name, value) in enumerate(params.items()):
            comma = "," if i < len(params) - 1 else ""
            lines.append(f"    {json.dumps(name)}: {json.dumps(value)}{comma}")
        lines.append("  }" + ("," if k < len(data) - 1 else ""))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _markdown(model: Model, p: _Params, fpp: str, js: str, top: str, deployment: str) -> str:
    module = camel(model.name)
    fd_name, fr_name = instance_names(deployment)
    files = " ".join(f"`{name.split('/')[-1]}`" for name in (FRAMEWORK_RELPATH, fpp, top))
    L = [f"# F´ parameters of spec `{model.name}`", ""]
    L += [f"> {line}" for line in model.header_lines()]
    L += ["",
          f"- `{fpp.split('/')[-1]}`: FPP enums, one `array` type per column shape, and the passive "
          f"components `{module}.{FD_COMPONENT}` and `{module}.{FR_COMPONENT}` whose `param` "
          "defaults are the spec's values.",
          f"- `{top.split('/')[-1]}`: an example deployment topology `{deployment}` with the instances "
          f"`{fd_name}` and `{fr_name}` (name it with `visors-logic generate --fprime-deployment NAME`).",
          f"- `{FRAMEWORK_RELPATH.split('/')[-1]}`: NOT part of the model - minimal stand-ins of the F´ "
          "framework definitions the model uses (the `Fw` ports of commands and parameters, the "
          "framework type aliases), for checking these files outside an F´ project. Inside an F´ "
          "project leave it out: the framework's own definitions replace it.",
          f"- `{js.split('/')[-1]}`: the same values for `fprime-prm-write` "
          "(`{deployment.instance: {parameter: value}}`; arrays as lists, enum constants as names), "
          "the instances named as in the dictionary of the example topology.",
          "",
          "Check and use them with the F´ tools (`pip install -e '.[fprime]'`):",
          "",
          "```sh",
          f"fpp-check {files}",
          f"fpp-to-dict {files}   # writes {deployment}TopologyDictionary.json",
          f"fprime-prm-write dat {js.split('/')[-1]} --dictionary {deployment}TopologyDictionary.json "
          f"-o {model.name}_params.dat",
          f"fprime-prm-decode {model.name}_params.dat --dictionary {deployment}TopologyDictionary.json",
          "```",
          "",
          "In your own deployment, instantiate the two components there and regenerate with "
          "`--fprime-deployment <your deployment module>` (or rename the JSON's instance keys to the "
          "instances of your dictionary).",
          "",
          "The paper stores \"the FD channel monitors ... in a group of parallel arrays - each one "
          "containing a vertical column from Table 3\" and the L2 table \"as parallel array FPrime "
          "parameters\" ([FM] Fault Response Implementation). Row *k* of every array of one table "
          "is one row of that table. Enum constants are numbered like the C constants in `c/`.",
          "",
          "Notes:",
          "",
          "- The arrays have exactly the spec's number of rows (`FD_ROWS`, `L1_RULES`, `L2_ROWS`): "
          "values can be changed in flight, the number of rows only by regenerating.",
          "- FD rows of one status are adjacent and in diagnosis order; a row may read a status "
          "(`FD_CHANNEL` = a status) diagnosed by an earlier row. Booleans are compared as 0.0/1.0.",
          "- `fprime-prm-write dat` writes every parameter of the JSON, zeros and empty values "
          "included (fprime-gds 4.4; the tests write the `.dat` and decode it back equal).",
          f"- In `{module}.{FR_COMPONENT}` the parameters fill a `{model.name}_fr_tables_t` (C types as "
          f"the FPP types). When it accepts new values (`{model.name}_fr_tables_valid`), "
          f"`{model.name}_fr_prepare` derives the prepared tables it passes to "
          f"`{model.name}_fr_decide_prepared` on every FR call: the decision of `{model.name}_fr_decide` "
          "on the tables, in about half its time.",
          ""]
    for comp in (FD_COMPONENT, FR_COMPONENT):
        L += [f"## `{module}.{comp}`", "", "| parameter | FPP type | default | spec source | meaning |",
              "|---|---|---|---|---|"]
        for param in p.params:
            if param.component != comp:
                continue
            if param.is_array:
                shown = ", ".join(_short(v) for v in param.value)
                shown = f"[{shown}]"
            else:
                shown = _short(param.value)
            L.append(f"| `{param.name}` | `{param.type}` | `{shown}` | {param.source} | {param.meaning} |")
        L.append("")
    L += ["## Rows", "", "Row *k* (0-based) of the `FD_*` arrays is one condition of one monitor:", "",
          "| row | status | channel | comparison | threshold | persistence [s] | spec |",
          "|---|---|---|---|---|---|---|"]
    for k, row in enumerate(model.fd_rows):
        c = row.condition
        L.append(f"| {k} | `{row.status}` | `{c.channel}` | `{c.compare}` | {_short(row.threshold)} | "
                 f"{_short(float(c.persistence_s))} | {_where(c.loc)} {c.cite.replace('|', chr(92) + '|')} |")
    L += ["", "Row *k* of the `L2_*` arrays is row `L2_ROW_NUMBER[k]` of the table ([FM] Figure 13); "
          "row *k* of the `L1_*` arrays is L1 rule *k*:", "",
          "| row | pattern | if active | if passive | mode | priority | spec |", "|---|---|---|---|---|---|---|"]
    for k, r in enumerate(model.fr.l2.rows):
        L.append(f"| {k} | `{r.pattern}` | `{r.if_active}` | `{r.if_passive}` | `{r.mode}` | {r.priority} | "
                 f"{_where(r.loc)} |")
    L.append("")
    L += ["## Enums", "", "| enum | constants (value) |", "|---|---|"]
    for name, rep, constants, _note in p.enums:
        listing = ", ".join(f"`{c}` ({i})" for i, c in enumerate(constants))
        L.append(f"| `{name}: {rep}` | {listing} |")
    L.append("")
    return "\n".join(L)


def _topology(model: Model, deployment: str) -> str:
    module = camel(model.name)
    L = [f"# {deployment}Topology.fpp - an example F Prime deployment of the fault management of spec "
         f"'{model.name}'."]
    L += [f"# {line}" for line in model.header_lines()]
    L += ["#",
          "# One instance of each component, so `fpp-to-dict` makes the JSON dictionary that",
          "# `fprime-prm-write` reads the parameter ids and types from. In a flight deployment the",
          "# instances join the deployment's topology (with a PrmDb and a command dispatcher wired to",
          "# their special ports); see PARAMETERS.md.",
          "",
          f"module {deployment} {{",
          "",
          "  @ Fault detection: the FD monitor table ([FM] Table 3) as parameters",
          f"  instance {FD_INSTANCE}: {module}.{FD_COMPONENT} base id {FD_BASE_ID:#06x}",
          "",
          "  @ Fault response: the L1 rules, the L2 table ([FM] Figure 13) and L3 as parameters",
          f"  instance {FR_INSTANCE}: {module}.{FR_COMPONENT} base id {FR_BASE_ID:#06x}",
          "",
          "  @ The example deployment",
          f"  deployment topology {deployment} {{",
          "",
          f"    instance {FD_INSTANCE}",
          f"    instance {FR_INSTANCE}",
          "",
          "  }",
          "",
          "}"]
    return "\n".join(L) + "\n"


# Minimal stand-ins of the F´ framework definitions the generated model uses (not generated from
# the spec). The signatures are those of F´ (Fw/Cmd/Cmd.fpp, Fw/Prm/Prm.fpp, config/FpConfig.fpp,
# config/DpCfg.fpp): fpp-check needs the ports of the special command and parameter ports, and
# fpp-to-dict the framework types and constants a dictionary names. The widths of the aliases are
# checked against what fprime-gds reads from a dictionary (tests/codegen/test_fprime_tools.py).
FRAMEWORK_FPP = """\
# FrameworkStubs.fpp - NOT PART OF THE GENERATED MODEL: minimal stand-ins of F Prime framework
# definitions, so the generated FPP can be checked (fpp-check) and turned into a dictionary
# (fpp-to-dict) outside an F Prime project. Inside an F Prime project leave this file out: the
# framework's own Fw and config definitions (same names, same signatures) replace it.
# Written by visors-logic; the same for every spec.

# ---------------------------------------------------------------- framework type aliases (config/FpConfig.fpp)

@ The type of ids of commands, channels, events, parameters and data products
type FwIdType = U32
type FwOpcodeType = FwIdType
type FwChanIdType = FwIdType
type FwEventIdType = FwIdType
type FwPrmIdType = FwIdType
type FwDpIdType = FwIdType
type FwDpPriorityType = U32
type FwPacketDescriptorType = U16
type FwSizeType = U64
type FwSizeStoreType = U16
type FwTimeBaseStoreType = U16
type FwTimeContextStoreType = U8
type FwTlmPacketizeIdType = U16

@ The size of a fixed-length string
constant FW_FIXED_LENGTH_STRING_SIZE = 256

module Fw {

  # -------------------------------------------------------------- types

  @ Serialized command arguments (a C++ class in F Prime)
  type CmdArgBuffer

  @ A serialized parameter value (a C++ class in F Prime)
  type ParamBuffer

  @ The response to a command
  enum CmdResponse {
    OK = 0
    INVALID_OPCODE = 1
    VALIDATION_ERROR = 2
    FORMAT_ERROR = 3
    EXECUTION_ERROR = 4
    BUSY = 5
  }

  @ The validity of a parameter value
  enum ParamValid {
    UNINIT = 0
    VALID = 1
    INVALID = 2
    DEFAULT = 3
  }

  @ The state of a data product (config/DpCfg.fpp; named by every dictionary)
  enum DpState: U8 {
    UNTRANSMITTED = 0
    PARTIAL = 1
    TRANSMITTED = 2
  } default UNTRANSMITTED

  module DpCfg {

    @ The size of the user data of a data product container
    constant CONTAINER_USER_DATA_SIZE = 32

    @ Processing types of a data product
    enum ProcType: U8 {
      PROC_TYPE_ZERO = 0x01
      PROC_TYPE_ONE = 0x02
      PROC_TYPE_TWO = 0x04
    }

  }

  # -------------------------------------------------------------- ports

  @ Port for sending a command to a component
  port Cmd(
            opCode: FwOpcodeType @< Command opcode
            cmdSeq: U32 @< Command sequence number
            ref args: CmdArgBuffer @< Buffer containing the arguments
          )

  @ Port for registering a command
  port CmdReg(
               opCode: FwOpcodeType @< Command opcode
             )

  @ Port for sending a command response
  port CmdResponse(
                    opCode: FwOpcodeType @< Command opcode
                    cmdSeq: U32 @< Command sequence number
                    $response: CmdResponse @< The command response
                  )

  @ Port for getting a parameter value
  port PrmGet(
               $id: FwPrmIdType @< Parameter id
               ref val: ParamBuffer @< Buffer holding the serialized value
             ) -> ParamValid

  @ Port for setting a parameter value
  port PrmSet(
               $id: FwPrmIdType @< Parameter id
               ref val: ParamBuffer @< Buffer holding the serialized value
             )

}
"""


def _where(loc) -> str:
    """The spec file name only: outputs must not depend on where the spec lives, and a comment
    added to the YAML (which moves lines, not meaning) must not make them stale."""
    if not loc.file or loc.file.startswith("<"):
        return ""
    return f"`{loc.file.replace(chr(92), '/').rsplit('/', 1)[-1]}`"


def _short(value: Any) -> str:
    if isinstance(value, float):
        return float_text(value)
    return str(value)
