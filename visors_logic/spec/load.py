"""Front end: read a spec directory, validate it, and build the IR.

Loading happens in three passes, each reporting every problem it finds:

1. YAML syntax (:mod:`.yamlsource`), with positions;
2. structure against the JSON Schemas (:mod:`.schema`);
3. meaning: names that must exist, unique ids, expressions that parse and type-check, L2
   patterns that fit the inputs, guards on the same (mode, trigger) that can never both hold,
   FMECA RPNs that equal severity x likelihood x observability.

Only a spec that passes all three becomes a :class:`~visors_logic.spec.ir.Spec`.
"""
from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import jsonschema

from . import expr as E
from . import ir
from .errors import Collector, Location, SpecError
from .guards import find_overlaps, symbols_for
from .observables import RESERVED_MEMBER_IDS
from .schema import OPTIONAL_KINDS, REQUIRED_KINDS, SCHEMAS
from .yamlsource import Node, Seq, check_path, load_yaml, nonfinite, read_text_file

# [FM] Operating Regimes: in the off-nominal regime a later fault gets a response only "if it is
# considered a 'higher priority' fault" (strictly higher); fault_response.yaml may choose 'at_least'.
OFFNOMINAL_GATE_DEFAULT = "higher"


def load_spec(path: str | Path) -> ir.Spec:
    """Load and validate the spec in directory ``path``; raise :class:`SpecError` if it is invalid."""
    root = Path(path)
    docs = _read_files(root)
    spec = _Builder(root, docs).build()
    from .lint import backend_errors  # ids the runtime, proofs and simulation rely on

    problems = backend_errors(spec)
    if problems:
        raise SpecError(problems)
    return spec


# ------------------------------------------------------------------ pass 1 and 2

def _read_files(root: Path, extending: bool = False) -> dict[str, tuple[str, Node]]:
    """kind -> (file name, document). Raises with every syntax and schema error. ``extending``:
    ``root`` is a spec another one extends (read as it is; it may not extend one itself)."""
    check_path(root, "spec", "directory")  # missing, a file, a symlink loop: each its own message
    # Every *.yaml entry is read, so a directory or a broken link named like a spec file is
    # reported rather than skipped; hidden files (editor locks, .#x.yaml) are not spec files.
    files = sorted(p for p in root.iterdir()
                   if p.suffix in (".yaml", ".yml") and not p.name.startswith("."))
    out = Collector()
    if not files:
        out.error(Location(str(root)), "no *.yaml files in the spec directory",
                  f"a spec needs the files of kind {', '.join(REQUIRED_KINDS)}")
        out.raise_if_any()
    docs: dict[str, tuple[str, Node]] = {}
    unreadable: set[str] = set()  # stems of files already reported as unreadable
    for path in files:
        name = str(path)
        try:
            text = read_text_file(path, "spec")  # bounded size; accurate file problems
            data = load_yaml(text, name)  # bounded depth and alias expansion
        except SpecError as exc:
            out.diagnostics.extend(exc.diagnostics)
            unreadable.add(path.stem)
            continue
        kind = _file_kind(data, name, out)
        if kind is None:
            unreadable.add(path.stem)
            continue
        if kind in docs:
            out.error(data.at("kind"), f"a second file of kind {kind!r} (first: {docs[kind][0]})",
                      "merge the two files or change one file's kind")
            continue
        before = len(out.diagnostics)
        _check_numbers(data, out)
        _check_schema(data, SCHEMAS[kind], out)
        if len(out.diagnostics) == before:
            docs[kind] = (name, data)
        else:
            docs[kind] = (name, None)  # type: ignore[assignment]  # present but broken
    mission = docs.get("mission", (None, None))[1]
    claimed: set[str] = set()  # kinds mission.yaml takes from the spec it extends
    if mission is not None and "extends" in mission:
        if extending:
            out.error(mission.at("extends"), "an extended spec extends another one in turn",
                      "extend the spec it extends directly")
            out.raise_if_any()
        claimed = set(mission["extends"]["files"])
        _extend(root, mission, docs, out)
    for kind in REQUIRED_KINDS:
        # <kind>.yaml exists but could not be read: that error is already reported, and
        # "no file of kind ..., add <kind>.yaml" would tell the user to create a file they have.
        if kind not in docs and kind not in unreadable and kind not in claimed:
            out.error(Location(str(root)), f"no file of kind {kind!r}",
                      f"add {kind}.yaml starting with 'kind: {kind}'")
    out.raise_if_any()
    return docs


def _extend(root: Path, mission: Node, docs: dict[str, tuple[str, Node]], out: Collector) -> None:
    """mission.yaml ``extends: {spec: DIR, files: [kinds]}``: those kinds come from the spec in
    DIR (relative to this one), read and validated there, so their errors name its files."""
    ext = mission["extends"]
    base = (root / ext["spec"]).resolve()
    if base == root.resolve():
        out.error(ext.at("spec"), "a spec cannot extend itself", "name another spec directory")
        return
    try:
        inherited = _read_files(base, extending=True)
    except SpecError as exc:
        out.error(ext.at("spec"), f"the extended spec {ext['spec']!r} ({base}) is not valid: "
                  f"{len(exc.diagnostics)} problem(s), the first: {exc.diagnostics[0].message}",
                  f"run visors-logic check {base}")
        return
    for i, kind in enumerate(ext["files"]):
        if kind in docs:
            out.error(ext["files"].at(i), f"{kind} is both extended and in this directory ({docs[kind][0]})",
                      f"remove {kind!r} from extends.files or the file here")
        elif kind not in inherited:
            out.error(ext["files"].at(i), f"the extended spec {ext['spec']!r} has no file of kind {kind!r}",
                      "list only kinds it has")
        else:
            docs[kind] = inherited[kind]


# The generated C holds these fields in the types named (visors_logic/codegen/c99.py): a value
# outside the range would be truncated on board while the proofs and the runtime use it whole.
INT_RANGES = {
    "priority": (0, 2**31 - 1, "int32_t"),
    "power_cycle_limit": (0, 255, "uint8_t"),
    "epoch_initial": (0, 2**62, "int64_t (with room to count up)"),
}
INT32 = (-(2**31), 2**31 - 1)
# Every other number is a C double: integers are exact up to 2^53.
EXACT_IN_DOUBLE = 2**53


def _check_numbers(data: Node, out: Collector) -> None:
    """Numbers the backends cannot hold: NaN and infinities anywhere, and integers outside the
    range of the C type that stores them (the schema's 'number' accepts both)."""
    for loc, value, where in nonfinite(data):
        out.error(loc, f"{where} is {value!r}, not a finite number",
                  "write a finite number: thresholds, durations and persistences must be finite")
    stack: list[Any] = [data]
    seen: set[int] = set()
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        items = (node.items() if isinstance(node, Node) else enumerate(node)
                 if isinstance(node, Seq) else ())
        for key, value in items:
            if isinstance(value, (Node, Seq)):
                stack.append(value)
            if not isinstance(value, int) or isinstance(value, bool):
                continue
            lo, hi, ctype = INT_RANGES.get(key if isinstance(key, str) else "",
                                           (-EXACT_IN_DOUBLE, EXACT_IN_DOUBLE, "double"))
            if isinstance(node, Node) and key == "initial" and node.get("type") == "int":
                lo, hi, ctype = (*INT32, "int32_t")
            if not lo <= value <= hi:
                name = key if isinstance(node, Node) else f"item {key}"
                out.error(node.at(key), f"{name} = {value} does not fit the generated code's "
                          f"{ctype} ({lo} .. {hi})",
                          f"use a value from {lo} to {hi}")


def _check_constants(tree: E.Expr) -> None:
    """Numbers in an expression must be finite and exact in a C double (1e999 parses as inf)."""
    import dataclasses
    import math

    stack: list[Any] = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, E.Const) and isinstance(node.value, (int, float)) \
                and not isinstance(node.value, bool):
            v = node.value
            if isinstance(v, float) and not math.isfinite(v):
                raise E.ExprError(f"the number here is {v!r}, not finite", node.pos,
                                  "write a finite number")
            if isinstance(v, int) and abs(v) > EXACT_IN_DOUBLE:
                raise E.ExprError(f"{v} is beyond what the generated code holds exactly (2^53)",
                                  node.pos, "use a smaller number")
        elif dataclasses.is_dataclass(node):
            for f in dataclasses.fields(node):
                value = getattr(node, f.name)
                if isinstance(value, (list, tuple)):
                    stack.extend(x for x in value if dataclasses.is_dataclass(x))
                elif dataclasses.is_dataclass(value):
                    stack.append(value)


def _file_kind(data: Any, name: str, out: Collector) -> str | None:
    if not isinstance(data, Node):
        out.error(getattr(data, "loc", Location(name, 1, 1)), "a spec file must be a YAML mapping",
                  "start the file with 'kind: <kind>' and key: value lines")
        return None
    kind = data.get("kind")
    known = (*REQUIRED_KINDS, *OPTIONAL_KINDS)
    if kind not in known:
        where = data.at("kind") if "kind" in data else data.loc
        out.error(where, f"unknown or missing file kind {kind!r}",
                  f"set 'kind:' to one of {', '.join(known)}" + _suggest(kind, known))
        return None
    return kind


def _check_schema(data: Node, schema: dict[str, Any], out: Collector) -> None:
    validator = jsonschema.Draft202012Validator(schema)
    for error in sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.absolute_path))):
        for loc, message, hint in _describe(error, data):
            out.error(loc, message, hint)


def locate(data: Any, path: Iterable[Any]) -> Location:
    node = data
    loc = getattr(data, "loc", Location("<spec>"))
    for step in path:
        if isinstance(node, Node) and step in node:
            loc = node.at(step)
            node = node[step]
        elif isinstance(node, Seq) and isinstance(step, int) and step < len(node):
            loc = node.at(step)
            node = node[step]
        else:
            break
    return loc


def path_text(path: Iterable[Any]) -> str:
    text = ""
    for step in path:
        text += f"[{step}]" if isinstance(step, int) else (f".{step}" if text else str(step))
    return text or "the file"


def _describe(error: jsonschema.ValidationError, data: Node):
    path = list(error.absolute_path)
    where = path_text(path)
    schema = error.schema
    if error.validator == "additionalProperties" and isinstance(error.instance, Node):
        allowed = list(schema.get("properties", {}))
        for key in error.instance:
            if key not in allowed:
                yield (error.instance.key_at(key), f"unknown key {key!r} in {where}",
                       "remove it" + _suggest(key, allowed) + f"; allowed keys: {', '.join(allowed)}")
        return
    loc = locate(data, path)
    if error.validator == "required":
        missing = error.message.split("'")[1] if "'" in error.message else "?"
        yield (loc, f"{where} is missing the required key {missing!r}", f"add '{missing}: ...'")
    elif error.validator == "enum":
        options = [str(o) for o in error.validator_value]
        yield (loc, f"{where}: {error.instance!r} is not allowed",
               f"use one of {', '.join(options)}" + _suggest(error.instance, options))
    elif error.validator == "const":
        yield (loc, f"{where} must be {error.validator_value!r}", f"write {error.validator_value!r}")
    elif error.validator == "type":
        want = error.validator_value
        want = " or ".join(want) if isinstance(want, list) else want
        yield (loc, f"{where} must be {_article(want)}, not {_yaml_type(error.instance)}",
               f"write {_article(want)} here" + (" (quote text that YAML reads as another type)"
                                                   if want == "string" else ""))
    elif error.validator == "pattern":
        if "when" in path:
            hint = "use only 1 (working), 0 (not working) and - (irrelevant)"
        else:
            hint = "use lower_snake_case: a letter, then letters, digits or '_'"
        yield (loc, f"{where}: {error.instance!r} has the wrong form", hint)
    elif error.validator in ("minItems", "maxItems"):
        yield (loc, f"{where}: {error.message}", "adjust the number of items")
    elif error.validator in ("minimum", "maximum", "exclusiveMinimum"):
        yield (loc, f"{where}: {error.message}", "use a value within the allowed range")
    elif error.validator == "uniqueItems":
        yield (loc, f"{where} lists an item twice", "list each item once")
    elif error.validator in ("oneOf", "anyOf"):
        # An alternative of the right type explains best what is wrong (e.g. a count below 0);
        # when none has the value's type, say which shapes are accepted.
        typed = [e for e in error.context if e.validator != "type" or e.relative_path]
        if typed:
            yield from _describe(jsonschema.exceptions.best_match(typed), data)
            return
        shapes = [_shape(alt) for alt in error.validator_value]
        yield (loc, f"{where} must be {' or '.join(shapes)}, not {_yaml_type(error.instance)}",
               f"write {shapes[0]}" + (f", or {', or '.join(shapes[1:])}" if len(shapes) > 1 else ""))
    else:
        yield (loc, f"{where}: {error.message}", "see the schema in spec/schema/")


def _shape(schema: dict) -> str:
    """A schema alternative in words: 'a whole number >= 0', 'a mapping with keys min, max'."""
    t = schema.get("type")
    if "enum" in schema:
        return "one of " + ", ".join(map(str, schema["enum"]))
    if "const" in schema:
        return repr(schema["const"])
    if t == "integer":
        low = schema.get("minimum")
        return "a whole number" + (f" >= {low}" if low is not None else "")
    if t == "number":
        low = schema.get("minimum")
        return "a number" + (f" >= {low}" if low is not None else "")
    if t == "object":
        keys = list(schema.get("properties", {}))
        return "a mapping" + (f" with keys {', '.join(keys)}" if keys else "")
    if t == "array":
        return "a list"
    if isinstance(t, list):
        return " or ".join(_article(x) for x in t)
    return _article(t) if isinstance(t, str) else "a value of the schema"


def _article(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word


def _yaml_type(value: Any) -> str:
    if value is None:
        return "empty (null)"
    return {bool: "a boolean", int: "an integer", float: "a number", str: "text",
            Node: "a mapping", Seq: "a list", dict: "a mapping", list: "a list"}.get(type(value), type(value).__name__)


def _suggest(word: Any, options: Iterable[str]) -> str:
    if not isinstance(word, str):
        return ""
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


# ------------------------------------------------------------------ pass 3

class _Builder:
    """Checks meaning across files and assembles the IR (one method per file kind)."""

    def __init__(self, root: Path, docs: dict[str, tuple[str, Node]]):
        self.root = root
        self.docs = {k: v[1] for k, v in docs.items()}
        self.out = Collector()
        self.subsystems: tuple[ir.Subsystem, ...] = ()

    def resets(self, doc: Node, variable_ids: list[str]) -> None:
        """``reset_on_entry`` names the power-cycle counters, the episode priority or a mode
        variable (the schema cannot know the spec's variables)."""
        from .vocabulary import REGIME_RESETS
        known = [*REGIME_RESETS, *variable_ids]
        for r in doc["regimes"]:
            items = r.get("reset_on_entry", Seq(r.loc))
            for i, item in enumerate(items):
                if item not in known:
                    self.out.error(items.at(i), f"regime {r['id']!r} resets {item!r}, which is neither "
                                   f"{' nor '.join(REGIME_RESETS)} nor a mode variable",
                                   f"use one of {', '.join(known)}" + _suggest(item, known))

    def mirrors(self, items: Seq, statuses: dict[str, Node]) -> None:
        """``mirror:`` pairs two distinct formation statuses, consistently in both directions."""
        pair: dict[str, str] = {}
        for s in items:
            if "mirror" not in s:
                continue
            other = s["mirror"]
            if not self.ref(s, "mirror", statuses, "status"):
                continue
            if other == s["id"] or s["group"] != "formation" or statuses[other]["group"] != "formation":
                self.out.error(s.at("mirror"), f"mirror of {s['id']!r} must be another formation status",
                               "pair a *local* formation status with its *remote* counterpart")
                continue
            for a, b in ((s["id"], other), (other, s["id"])):
                if pair.get(a, b) != b:
                    self.out.error(s.at("mirror"), f"status {a!r} is mirrored by both {pair[a]!r} and "
                                   f"{b!r}", "give each status one mirror")
                pair.setdefault(a, b)

    # -- helpers
    def meanings(self, items: Seq, what: str) -> None:
        """A meaning names one id: two ids of a kind may not declare the same meaning."""
        seen: dict[str, Node] = {}
        for item in items:
            word = item.get("meaning")
            if word is None:
                continue
            if word in seen:
                self.out.error(item.at("meaning"), f"{what}s {seen[word]['id']!r} (line "
                               f"{seen[word].at('meaning').line}) and {item['id']!r} both have "
                               f"meaning {word!r}", f"give meaning {word!r} to one {what} only")
            else:
                seen[word] = item

    def unique(self, items: Seq, what: str, key: str = "id") -> dict[str, Node]:
        seen: dict[str, Node] = {}
        for item in items:
            ident = item[key]
            if ident in seen:
                self.out.error(item.at(key), f"duplicate {what} id {ident!r} "
                               f"(first at line {seen[ident].at(key).line})",
                               "give each one a distinct id")
            else:
                seen[ident] = item
        return seen

    def ref(self, node: Node, key: str, known: Iterable[str], what: str, value: Any = None) -> bool:
        value = node[key] if value is None else value
        known = list(known)
        if value in known:
            return True
        self.out.error(node.at(key), f"unknown {what} {value!r}",
                       f"use one of {', '.join(known)}" + _suggest(value, known))
        return False

    def expression(self, node: Node, key: str, symbols: Mapping[str, E.Type],
                   want: E.Type = E.BOOL) -> E.Expr | None:
        text = node[key]
        loc = node.at(key)
        try:
            tree = E.parse(text)
            _check_constants(tree)
            got = E.typecheck(tree, symbols)
            if got != want:
                raise E.ExprError(f"the expression is {got}, a {want} is needed", 0,
                                  "compare it, e.g. 'x > 0'")
            return tree
        except E.ExprError as exc:
            # The scalar starts at loc; a quoted scalar's text starts one column later.
            col = loc.column + exc.pos + (1 if _quoted(text, loc, self) else 0)
            self.out.error(Location(loc.file, loc.line, col),
                           f"in expression {text!r}: {exc.message}", exc.hint or "fix the expression")
            return None

    # -- the whole spec
    def build(self) -> ir.Spec:
        mission = self.docs["mission"]
        spacecraft = self.spacecraft(mission)
        bus = self.bus(self.docs["bus"])
        roles, role_ids = self.roles(self.docs["roles"])
        regimes, regime_initial, regime_transitions = self.regimes(self.docs["regimes"], role_ids,
                                                                   len(spacecraft))
        regime_ids = [r.id for r in regimes]
        modes_doc = self.docs["modes"]
        mode_ids = [m["id"] for m in modes_doc["modes"]]
        channels, statuses, monitors = self.monitors(self.docs["monitors"])
        status_ids = {s.id: s for s in statuses}
        variables = self.variables(modes_doc)
        self.resets(self.docs["regimes"], [v.id for v in variables])
        guard_symbols = symbols_for(variables, role_ids, regime_ids, mode_ids, [s.id for s in statuses])
        role_switch = self.role_switch(self.docs["roles"], role_ids, regime_ids, guard_symbols,
                                       len(spacecraft))
        modes, triggers, transitions = self.modes(modes_doc, variables, regime_ids, guard_symbols)
        fault_response = self.fault_response(self.docs["fault_response"], status_ids, mode_ids,
                                             guard_symbols, modes_doc, role_ids, len(spacecraft))
        exclusion = self.exclusion(self.docs["roles"], status_ids, monitors, channels)
        fmeca = self.fmeca(self.docs.get("fmeca"))
        assumptions = self.assumptions(self.docs.get("assumptions"))
        link = self.link(self.docs.get("assumptions"))
        self.out.raise_if_any()
        properties = self.properties(self.docs.get("properties"), spacecraft, bus, roles, regimes,
                                     modes, variables, statuses, triggers)
        self.out.raise_if_any()
        return ir.Spec(
            name=mission["name"], title=mission.get("title", mission["name"]), source=str(self.root),
            spacecraft=spacecraft, fd_period_s=float(mission.get("fd_period_s", 1.0)),
            bus=bus, roles=roles, role_switch=role_switch,
            regimes=regimes, regime_initial=regime_initial, regime_transitions=regime_transitions,
            modes=modes, mode_initial=modes_doc["initial"],
            boot_default_mode=modes_doc.get("boot_default_after_commissioning", modes_doc["initial"]),
            variables=variables, triggers=triggers, mode_transitions=transitions,
            channels=channels, statuses=statuses, monitors=monitors,
            fault_response=fault_response, fmeca=fmeca, assumptions=assumptions, link=link,
            properties=properties, subsystems=self.subsystems, exclusion=exclusion,
        )

    def spacecraft(self, doc: Node) -> tuple[ir.Spacecraft, ...]:
        self.unique(doc["spacecraft"], "spacecraft")
        for s in doc["spacecraft"]:
            if s["id"] in RESERVED_MEMBER_IDS:
                self.out.error(s.at("id"), f"spacecraft id {s['id']!r} is reserved: properties read "
                               f"'{s['id']}.…' as the formation's own observables",
                               "choose another id")
        return tuple(ir.Spacecraft(s["id"], s.get("title", s["id"])) for s in doc["spacecraft"])

    # -- bus
    def bus(self, doc: Node) -> ir.Bus:
        states = self.unique(doc["states"], "bus state")
        self.ref(doc, "initial", states, "bus state")
        self.ref(doc, "hosts_software", states, "bus state")
        self.unique(doc["transitions"], "bus transition")
        self.one_edge_per_trigger(doc["transitions"], "bus transitions")
        transitions = []
        for t in doc["transitions"]:
            self.ref(t, "from", states, "bus state")
            self.ref(t, "to", states, "bus state")
            self.command_naming(t)
            transitions.append(ir.BusTransition(t["id"], t["from"], t["to"], t["trigger"], t["kind"],
                                                tuple(float(w) for w in t.get("warning_s", ())), t.loc))
        return ir.Bus(tuple(ir.BusState(s["id"], s.get("title", s["id"]), s.loc) for s in doc["states"]),
                      doc["initial"], doc["hosts_software"], tuple(transitions))

    def one_edge_per_trigger(self, transitions: Seq, what: str) -> None:
        """A (source, trigger) pair may have one edge only: bus and regime edges carry no guards."""
        seen: dict[tuple[str, str], Node] = {}
        for t in transitions:
            key = (t["from"], t["trigger"])
            if key in seen:
                self.out.error(t.at("trigger"), f"{what} {t['id']!r} and {seen[key]['id']!r} both leave "
                               f"{key[0]!r} on {key[1]!r} (line {seen[key].loc.line})",
                               "give each trigger one target from a state")
            else:
                seen[key] = t

    def command_naming(self, t: Node) -> None:
        """Command triggers are named cmd_*, on-board ones are not: a reader sees who acts."""
        is_cmd = t["trigger"].startswith("cmd_")
        if (t["kind"] == "command") != is_cmd:
            want = "a ground command trigger named cmd_..." if t["kind"] == "command" else \
                "an on-board trigger (names starting cmd_ are ground commands)"
            self.out.error(t.at("trigger"), f"transition {t['id']!r} is {t['kind']} but its trigger "
                           f"{t['trigger']!r} does not say so", f"use {want}, or fix 'kind'")

    # -- roles and regimes
    def roles(self, doc: Node) -> tuple[tuple[ir.Role, ...], list[str]]:
        roles = self.unique(doc["roles"], "role")
        maneuvering = [r for r in doc["roles"] if r["maneuvers"]]
        if len(doc["roles"]) != 2 or len(maneuvering) != 1:
            self.out.error(doc.at("roles"), "roles must be exactly one maneuvering (active) and one "
                           "non-maneuvering (passive) role",
                           "declare two roles, one with 'maneuvers: true' and one with 'maneuvers: false'")
        return (tuple(ir.Role(r["id"], bool(r["maneuvers"]), r.get("title", r["id"]), r.loc)
                      for r in doc["roles"]), list(roles))

    def exclusion(self, doc: Node, statuses: Mapping[str, ir.Status], monitors, channels) -> ir.Exclusion | None:
        """roles.yaml ``exclusion`` (:class:`ir.Exclusion`): a status diagnosed from the remote."""
        ex = doc.get("exclusion")
        if not isinstance(ex, Node) or not self.ref(ex, "status", statuses, "status"):
            return None
        remote = _remote_statuses(monitors, channels)
        if ex["status"] not in remote:
            self.out.error(ex.at("status"), f"status {ex['status']!r} is diagnosed from this member's own "
                           "telemetry only: it is the same for every remote and cannot single one out",
                           "name a status whose monitor reads a channel with 'source: remote': "
                           + ", ".join(sorted(remote)))
            return None
        return ir.Exclusion(ex["status"], ex["cite"], ex.loc)

    def role_switch(self, doc: Node, role_ids, regime_ids, symbols, members: int = 2) -> ir.RoleSwitch:
        rs = doc["role_switch"]
        max_active = int(rs.get("max_active", 1))
        if max_active >= members:
            self.out.error(rs.at("max_active"), f"max_active: {max_active} with {members} spacecraft "
                           "bounds nothing", f"declare at most {members - 1} (mission.yaml lists "
                           f"{members} spacecraft)")
        self.ref(rs, "role_on_boot", role_ids, "role")
        self.ref(rs, "regime_on_boot", regime_ids, "regime")
        guard = self.expression(rs, "accept_when", symbols)
        if not rs["epochs"] and rs["epoch_initial"] != 0:
            self.out.error(rs.at("epoch_initial"), "epoch_initial is set but role messages carry no "
                           "epoch (epochs: false)", "set epoch_initial: 0, or epochs: true")
        # demote_before_promote: false is a design the proofs can compare (principle 5 of [FM]
        # Table 2 asks for true); the sender then demotes itself one step after the handover.
        return ir.RoleSwitch(bool(rs["demote_before_promote"]), int(rs["epoch_initial"]),
                             guard or E.Const(False), rs["accept_when"], rs["role_on_boot"],
                             rs["regime_on_boot"], rs.loc, epochs=bool(rs["epochs"]),
                             recv_switch=rs["recv_switch"], max_active=max_active,
                             handover=rs.get("handover", "addressed"))

    def regimes(self, doc: Node, role_ids, members: int = 2):
        regimes = self.unique(doc["regimes"], "regime")
        self.ref(doc, "initial", regimes, "regime")
        out = []
        for r in doc["regimes"]:
            pairs: set[tuple[str, ...]] = set()
            for i, pair in enumerate(r["allowed_roles"]):
                for role in pair:
                    if role not in role_ids:
                        self.out.error(r["allowed_roles"].at(i), f"unknown role {role!r}",
                                       f"use {', '.join(role_ids)}" + _suggest(role, role_ids))
                if len(pair) != members:
                    self.out.error(r["allowed_roles"].at(i), f"{len(pair)} roles for {members} spacecraft",
                                   f"give one role per spacecraft of mission.yaml ({members})")
                if members > 2:
                    # A combination: the members run identical code, so every order is allowed
                    # (its distinct orders: N! permutations of a 16-member list would not end).
                    pairs.update(_orders(tuple(pair)))
                else:
                    pairs.add(tuple(pair))
            for a, b in sorted(p for p in pairs if len(p) == 2):
                if (b, a) not in pairs:
                    self.out.error(r.at("allowed_roles"), f"regime {r['id']!r} allows ({a}, {b}) but "
                                   f"not ({b}, {a})", "role pairs are (this member, other member): "
                                   "list both orders, the members run identical code")
            out.append(ir.Regime(r["id"], r.get("title", r["id"]), frozenset(pairs),
                                 bool(r["autonomous_transitions"]), bool(r["fault_response"]),
                                 tuple(r.get("reset_on_entry", ())), r.loc))
        self.unique(doc["transitions"], "regime transition")
        self.one_edge_per_trigger(doc["transitions"], "regime transitions")
        transitions = []
        for t in doc["transitions"]:
            self.ref(t, "from", regimes, "regime")
            self.ref(t, "to", regimes, "regime")
            self.command_naming(t)
            transitions.append(ir.RegimeTransition(t["id"], t["from"], t["to"], t["trigger"], t["kind"], t.loc))
        return tuple(out), doc["initial"], tuple(transitions)

    # -- modes
    def variables(self, doc: Node) -> tuple[ir.Variable, ...]:
        self.unique(doc.get("variables", Seq(doc.loc)), "variable")
        out = []
        for v in doc.get("variables", ()):
            if v["type"] == "enum":
                values = v.get("values")
                if not values:
                    self.out.error(v.loc, f"enum variable {v['id']!r} has no values",
                                   "add 'values: [a, b, ...]'")
                    continue
                t = E.enum(*values)
                ok = v["initial"] in values
            elif v["type"] == "bool":
                t, ok = E.BOOL, isinstance(v["initial"], bool)
            else:
                t, ok = E.INT, isinstance(v["initial"], int) and not isinstance(v["initial"], bool)
            if not ok:
                self.out.error(v.at("initial"), f"initial value {v['initial']!r} is not a {t}",
                               "give an initial value of the variable's type")
            out.append(ir.Variable(v["id"], t, v["initial"], v.loc, v.get("meaning", "")))
        self.meanings(doc.get("variables", Seq(doc.loc)), "variable")
        mode_ids = [m["id"] for m in doc["modes"]]
        for v in doc.get("variables", ()):
            if v.get("meaning") == "transfer_target" and (
                    v["type"] != "enum" or any(x not in mode_ids for x in v.get("values", ()))):
                self.out.error(v.at("meaning"), f"variable {v['id']!r} has meaning transfer_target, "
                               "so its values must be mode ids (the mode a Transfer heads for)",
                               "make it 'type: enum' with values among " + ", ".join(mode_ids))
        return tuple(out)

    def modes(self, doc: Node, variables, regime_ids, symbols):
        modes = self.unique(doc["modes"], "mode")
        self.ref(doc, "initial", modes, "mode")
        if "boot_default_after_commissioning" in doc:
            self.ref(doc, "boot_default_after_commissioning", modes, "mode")
        triggers = self.unique(doc["triggers"], "trigger")
        for t in doc["triggers"]:
            if (t["source"] == "ground") != t["id"].startswith("cmd_"):
                self.out.error(t.at("id"), f"trigger {t['id']!r} has source {t['source']!r}",
                               "name ground command triggers cmd_... and on-board triggers otherwise")
        var_types = {v.id: v.type for v in variables}
        self.unique(doc["transitions"], "mode transition")
        transitions = []
        for t in doc["transitions"]:
            built = self.mode_transition(t, modes, triggers, var_types, regime_ids, symbols)
            if built:
                transitions.append(built)
        if doc.get("command_any_to_any"):
            transitions.extend(self.any_to_any(doc, list(modes), set(triggers)))
        self.check_overlaps(transitions, symbols)
        self.meanings(doc["modes"], "mode")
        for t in doc["triggers"]:
            if "meaning" in t and t["source"] != "autonomous":
                self.out.error(t.at("meaning"), f"trigger {t['id']!r} is a ground command; only "
                               "on-board triggers have a meaning (a mode response or a GNC event)",
                               "remove 'meaning', or make it an on-board trigger (source: autonomous)")
        self.meanings(doc["triggers"], "trigger")
        out_modes = tuple(ir.Mode(m["id"], m.get("title", m["id"]), bool(m["nominal"]),
                                  bool(m["maneuvers"]), m.loc, m.get("meaning", ""))
                          for m in doc["modes"])
        out_triggers = tuple(ir.Trigger(t["id"], t["source"], t.get("title", t["id"]), t.loc,
                                        t.get("meaning", ""))
                             for t in doc["triggers"])
        # One generated trigger per target mode (every target, the first mode included: the
        # ground may command any mode from any mode).
        generated = tuple({t.trigger: ir.Trigger(t.trigger, "ground", f"Ground: set mode {t.target}", t.loc)
                           for t in transitions if t.generated}.values())
        return out_modes, out_triggers + generated, tuple(transitions)

    def mode_transition(self, t: Node, modes, triggers, var_types, regime_ids, symbols):
        ok = self.ref(t, "from", modes, "mode") & self.ref(t, "to", modes, "mode")
        if not self.ref(t, "trigger", triggers, "trigger"):
            return None
        source = triggers[t["trigger"]]["source"]
        want_kind = "command" if source == "ground" else "autonomous"
        if t["kind"] != want_kind:
            self.out.error(t.at("kind"), f"transition {t['id']!r} is {t['kind']} but trigger "
                           f"{t['trigger']!r} comes from the {source}", f"set 'kind: {want_kind}'")
            ok = False
        regimes = t.get("regimes", Seq(t.loc))
        for i, r in enumerate(regimes):
            if r not in regime_ids:
                self.out.error(regimes.at(i), f"unknown regime {r!r}",
                               f"use one of {', '.join(regime_ids)}" + _suggest(r, regime_ids))
                ok = False
        if t["kind"] == "command" and regimes:
            self.out.error(t.at("regimes"), "a command transition applies in every regime",
                           "remove 'regimes' (the ground can command in any regime)")
            ok = False
        if t["kind"] == "autonomous" and not regimes:
            self.out.error(t.at("kind"), f"autonomous transition {t['id']!r} names no regime",
                           "add 'regimes: [...]' listing where it may fire")
            ok = False
        guard = None
        if "guard" in t:
            guard = self.expression(t, "guard", symbols)
            ok = ok and guard is not None
        sets = []
        for var, value in t.get("sets", {}).items():
            if var not in var_types:
                self.out.error(t["sets"].key_at(var), f"unknown variable {var!r}",
                               f"declare it under 'variables' or use one of {', '.join(var_types)}"
                               + _suggest(var, var_types))
                ok = False
            elif not _fits(value, var_types[var]):
                self.out.error(t["sets"].at(var), f"{value!r} is not a value of {var} ({var_types[var]})",
                               "assign a value of the variable's type")
                ok = False
            elif var_types[var] == E.INT and not INT32[0] <= value <= INT32[1]:
                self.out.error(t["sets"].at(var), f"{var} = {value} does not fit the generated code's "
                               f"int32_t ({INT32[0]} .. {INT32[1]})", "assign a smaller value")
                ok = False
            else:
                sets.append((var, value))
        if not ok:
            return None
        return ir.ModeTransition(t["id"], t["from"], t["to"], t["trigger"], t["kind"], guard,
                                 t.get("guard", ""), tuple(sorted(sets)), frozenset(regimes),
                                 t.get("cite", ""), False, t.loc)

    def any_to_any(self, doc: Node, mode_ids: list[str], trigger_ids: set[str]):
        loc = doc.at("command_any_to_any")
        out = []
        for target in mode_ids:
            trig = f"cmd_mode_{target}"
            if trig in trigger_ids:
                self.out.error(loc, f"trigger {trig!r} is generated by command_any_to_any",
                               "rename the declared trigger")
            for source in mode_ids:
                if source != target:
                    out.append(ir.ModeTransition(f"cmd_{source}_to_{target}", source, target, trig,
                                                 "command", None, "", (), frozenset(),
                                                 "[CONOPS] 'it is always possible to command a "
                                                 "transition between any two modes'", True, loc))
        return out

    def check_overlaps(self, transitions, symbols) -> None:
        for a, b, witness in find_overlaps(transitions, symbols):
            shown = ", ".join(f"{k}={v}" for k, v in witness.items()) or "always"
            self.out.error(b.loc, f"transitions {a.id!r} ({a.loc}) and {b.id!r} ({b.loc}) from "
                           f"{a.source!r} on {a.trigger!r} can both be enabled ({shown})",
                           "make their guards exclusive, e.g. add 'and not (...)' to one")

    # -- fault detection
    def monitors(self, doc: Node):
        channels = self.unique(doc["channels"], "channel")
        statuses = self.unique(doc["statuses"], "status")
        for ident in set(channels) & set(statuses):
            self.out.error(statuses[ident].at("id"), f"{ident!r} is both a channel and a status",
                           "rename one of them")
        out_channels = []
        for c in doc["channels"]:
            t = {"bool": E.BOOL, "int": E.INT, "float": E.FLOAT}[c["type"]]
            if not _fits(c["nominal"], t):
                self.out.error(c.at("nominal"), f"nominal value {c['nominal']!r} is not a {t}",
                               "give a nominal value of the channel's type")
            nominal = float(c["nominal"]) if t == E.FLOAT and _fits(c["nominal"], t) else c["nominal"]
            out_channels.append(ir.Channel(c["id"], t, c.get("unit", ""), c["source"], nominal,
                                           c.get("title", c["id"]), c.loc, c.get("meaning", "")))
        self.meanings(doc["channels"], "channel")
        self.meanings(doc["statuses"], "status")
        declared = self.unique(doc["subsystems"], "subsystem") if "subsystems" in doc else None
        if declared is not None:
            self.meanings(doc["subsystems"], "subsystem")
        out_statuses = []
        for s in doc["statuses"]:
            if s["group"] == "subsystem" and ("subsystem" not in s or "error" not in s):
                self.out.error(s.loc, f"subsystem status {s['id']!r} needs 'subsystem' and 'error'",
                               "add e.g. 'subsystem: prop, error: hw'")
            elif declared is not None and "subsystem" in s:
                self.ref(s, "subsystem", declared, "subsystem (declare it under 'subsystems')")
            out_statuses.append(ir.Status(s["id"], s["group"], s["polarity"], s.get("title", s["id"]),
                                          s.get("subsystem", ""), s.get("error", ""), s.loc,
                                          s.get("meaning", ""), s.get("mirror", "")))
        self.mirrors(doc["statuses"], statuses)
        if declared is not None:
            self.subsystems = tuple(ir.Subsystem(n["id"], n.get("title", n["id"]), n.loc,
                                                 n.get("meaning", "")) for n in doc["subsystems"])
        else:  # the subsystems the subsystem statuses name, in first-seen order
            seen: dict[str, ir.Subsystem] = {}
            for s in doc["statuses"]:
                if s.get("subsystem") and s["subsystem"] not in seen:
                    seen[s["subsystem"]] = ir.Subsystem(s["subsystem"], s["subsystem"], s.at("subsystem"))
            self.subsystems = tuple(seen.values())
        symbols: dict[str, E.Type] = {c.id: c.type for c in out_channels}
        symbols.update({s: E.BOOL for s in statuses})
        monitored: dict[str, Node] = {}
        monitors = []
        for m in doc["monitors"]:
            if not self.ref(m, "status", statuses, "status"):
                continue
            if m["status"] in monitored:
                self.out.error(m.at("status"), f"status {m['status']!r} is diagnosed twice "
                               f"(first at line {monitored[m['status']].at('status').line})",
                               "merge the conditions into one monitor")
                continue
            monitored[m["status"]] = m
            conds = [self.condition(c, symbols, channels) for c in m["conditions"]]
            if all(conds):
                monitors.append(ir.Monitor(m["status"], m["combine"], tuple(c for c in conds if c is not None), m.loc))
        for ident, s in statuses.items():
            if ident not in monitored:
                self.out.error(s.at("id"), f"status {ident!r} has no monitor, so it can never be "
                               "diagnosed", "add a monitor for it under 'monitors'")
        ordered = self.order_monitors(monitors, statuses)
        return tuple(out_channels), tuple(out_statuses), ordered

    def condition(self, c: Node, symbols, channels) -> ir.Condition | None:
        has_row = any(k in c for k in ("channel", "compare", "value"))
        if has_row == ("when" in c):
            self.out.error(c.loc, "a condition is either 'channel'/'compare'/'value' (a Table 3 row) "
                           "or 'when' (an expression)", "keep one of the two forms")
            return None
        persistence = float(c["persistence_s"])
        if "when" in c:
            tree = self.expression(c, "when", symbols)
            if tree is None:
                return None
            return ir.Condition(tree, c["when"], persistence, cite=c.get("cite", ""), loc=c.loc)
        missing = [k for k in ("channel", "compare", "value") if k not in c]
        if missing:
            self.out.error(c.loc, f"condition is missing {', '.join(missing)}",
                           "a Table 3 row needs channel, compare and value")
            return None
        if not self.ref(c, "channel", symbols, "channel or status"):
            return None
        ctype = symbols[c["channel"]]
        value = c["value"]
        if ctype == E.BOOL and (not isinstance(value, bool) or c["compare"] not in ("==", "!=")):
            self.out.error(c.at("value"), f"{c['channel']!r} is boolean: compare it with '==' to true or false",
                           "write compare: '==', value: true (or false)")
            return None
        if ctype.numeric and not _fits(value, E.FLOAT):
            self.out.error(c.at("value"), f"{c['channel']!r} is a number; {value!r} is not",
                           "write a numeric threshold")
            return None
        tree = E.Compare(c["compare"], E.Var(c["channel"]), E.Const(value))
        return ir.Condition(tree, E.render(tree), persistence, c["channel"], c["compare"], value,
                            c.get("cite", ""), c.loc)

    def order_monitors(self, monitors, statuses) -> tuple[ir.Monitor, ...]:
        """Order monitors so a status is diagnosed before any monitor that reads it; reject cycles."""
        by_status = {m.status: m for m in monitors}
        deps = {m.status: {n for c in m.conditions for n in E.names(c.expr) if n in statuses}
                for m in monitors}
        ordered: list[ir.Monitor] = []
        state: dict[str, int] = {}

        def visit(s: str, chain: list[str]) -> None:
            if state.get(s) == 2 or s not in by_status:
                return
            if state.get(s) == 1:
                cycle = " -> ".join(chain[chain.index(s):] + [s])
                self.out.error(by_status[s].loc, f"monitors depend on each other in a cycle: {cycle}",
                               "break the cycle: a status cannot depend on itself")
                return
            state[s] = 1
            for d in sorted(deps[s]):
                visit(d, chain + [s])
            state[s] = 2
            ordered.append(by_status[s])

        for m in monitors:
            visit(m.status, [])
        return tuple(ordered)

    # -- fault response
    def fault_response(self, doc: Node, statuses: dict[str, ir.Status], mode_ids, symbols=None,
                       modes_doc=None, role_ids=(), members: int = 2) -> ir.FaultResponse:
        l3 = doc["l3"]
        override = None
        if "active_override" in l3:
            override = self.expression(l3["active_override"], "when", symbols or {})
        on_board = [t["id"] for t in (modes_doc or {}).get("triggers", ()) if t["source"] == "autonomous"]
        auto_switch = holding = None
        if "auto_switch" in doc:
            a = doc["auto_switch"]
            if members != 2:
                # [CONOPS] the chief promotes itself and flags "the other": a two-member protocol.
                self.out.error(doc.at("auto_switch"), f"auto_switch is the two-spacecraft chief "
                               f"auto-switch of [CONOPS]; this mission has {members} spacecraft",
                               "remove auto_switch: with more members only a handover from an "
                               "active member promotes (roles.yaml role_switch)")
            self.ref(a, "role", role_ids, "role")
            self.ref(a, "buffer_event", on_board, "on-board trigger (declare it in modes.yaml triggers)")
            when = self.expression(a, "when", symbols or {})
            auto_switch = ir.AutoSwitch(a["role"], when or E.Const(False), a["when"], a["buffer_event"], a.loc)
        if "holding" in doc:
            h = doc["holding"]
            self.ref(h, "event", on_board, "on-board trigger (declare it in modes.yaml triggers)")
            holding = ir.Holding(h["event"], h.loc)
        if self.ref(l3, "status", statuses, "status") and statuses[l3["status"]].polarity != "fault":
            self.out.error(l3.at("status"), "the L3 status must be a fault status (true = risk)",
                           "use a status with polarity: fault")
        l1 = doc["l1"]
        rules = []
        self.unique(l1["rules"], "L1 rule", key="status")
        for r in l1["rules"]:
            if not self.ref(r, "status", statuses, "status"):
                continue
            s = statuses[r["status"]]
            if s.group != "subsystem":
                self.out.error(r.at("status"), f"L1 acts on subsystem statuses; {s.id!r} is a {s.group} status",
                               "L1 rules name a subsystem HW/SW error")
            elif s.subsystem != r["subsystem"]:
                self.out.error(r.at("subsystem"), f"{s.id!r} belongs to subsystem {s.subsystem!r}",
                               f"write subsystem: {s.subsystem}")
            rules.append(ir.L1Rule(r["status"], r["subsystem"], r["action"], r.loc))
        table = doc["l2_table"]
        inputs = table["inputs"]
        seen = set()
        for i, name in enumerate(inputs):
            if name not in statuses:
                self.out.error(inputs.at(i), f"unknown status {name!r}",
                               "the L2 inputs are formation statuses" + _suggest(name, statuses))
            elif statuses[name].polarity != "working" or statuses[name].group != "formation":
                self.out.error(inputs.at(i), f"L2 input {name!r} must be a formation status with "
                               "polarity: working (1 = working)", "use a formation status")
            if name in seen:
                self.out.error(inputs.at(i), f"L2 input {name!r} listed twice", "list each input once")
            seen.add(name)
        rows = []
        for i, row in enumerate(table["rows"], start=1):
            pattern = row["when"]
            if len(pattern) != len(inputs):
                self.out.error(row.at("when"), f"L2 row {i} pattern {pattern!r} has {len(pattern)} "
                               f"characters for {len(inputs)} inputs",
                               f"write one of 1/0/- per input: {', '.join(inputs)}")
                continue
            rows.append(ir.L2Row(i, pattern, row["if_active"], row["if_passive"], row["mode"],
                                 int(row["priority"]), row.loc))
        return ir.FaultResponse(
            tuple(doc["order"]), doc.get("offnominal_gate", OFFNOMINAL_GATE_DEFAULT),
            ir.L1(int(l1["power_cycle_limit"]), int(l1["priority"]), tuple(rules)),
            ir.L2Table(tuple(inputs), tuple(rows), table.loc),
            ir.L3(l3["status"], l3["if_active"], l3["if_passive"], int(l3["priority"]), l3.loc,
                  override, l3.get("active_override", {}).get("when", ""),
                  l3.get("active_override", {}).get("response", "switch_to_safe")),
            auto_switch, holding)

    # -- FMECA and assumptions
    def fmeca(self, doc: Node | None) -> tuple[ir.FmecaMatrix, ...]:
        if doc is None:
            return ()
        self.unique(doc["matrices"], "FMECA matrix")
        out = []
        for m in doc["matrices"]:
            self.unique(m["scenarios"], "FMECA scenario")
            scenarios = []
            for s in m["scenarios"]:
                product = s["severity"] * s["likelihood"] * s["observability"]
                if product != s["rpn"]:
                    self.out.error(s.at("rpn"), f"scenario {s['id']}: RPN {s['rpn']} is not severity x "
                                   f"likelihood x observability = {product}",
                                   f"write rpn: {product}, or correct the ratings")
                faults: tuple[ir.FmecaFault, ...] | None = None
                if s["faults"] is not None:
                    listed = []
                    for f in s["faults"]:
                        self.ref(f, "function", m["functions"], "function")
                        self.ref(f, "member", [*m["members"], "either"], "member")
                        listed.append(ir.FmecaFault(f["function"], f["member"], f["onset"], f.get("cause", "")))
                    faults = tuple(listed)
                scenarios.append(ir.FmecaScenario(str(s["id"]), s["severity"], s["likelihood"],
                                                  s["observability"], s["rpn"], faults,
                                                  s.get("stated", ""), s.loc))
            out.append(ir.FmecaMatrix(m["id"], m.get("cite", ""), tuple(m["functions"]),
                                      tuple(m["members"]), tuple(scenarios)))
        return tuple(out)

    def assumptions(self, doc: Node | None) -> tuple[ir.Assumption, ...]:
        if doc is None:
            return ()
        self.unique(doc["assumptions"], "assumption")
        return tuple(ir.Assumption(a["id"], " ".join(a["text"].split()), a.get("cite", ""), a.loc)
                     for a in doc["assumptions"])

    def link(self, doc: Node | None) -> ir.Link:
        """The ISL's allowed misbehaviour; without a ``link`` section, all of it, capacity 2."""
        if doc is None or "link" not in doc:
            return ir.Link()
        n = doc["link"]
        return ir.Link(int(n["capacity"]), bool(n["drop"]), bool(n["delay"]), bool(n["duplicate"]),
                       bool(n["reorder"]), doc.at("link"))

    def properties(self, doc: Node | None, spacecraft, bus, roles, regimes, modes, variables=(), statuses=(),
                   triggers=()
                   ) -> tuple[ir.PropertyDef, ...]:
        """properties.yaml: each entry one ``always`` or ``step`` expression over the
        formation's observables (:mod:`.observables`), type-checked like every guard."""
        if doc is None:
            return ()
        from . import observables
        self.unique(doc["properties"], "property")
        view = observables.Vocabulary(tuple(s.id for s in spacecraft), tuple(r.id for r in roles),
                                      tuple(m.id for m in modes), tuple(r.id for r in regimes),
                                      bus.state_ids, tuple((v.id, v.type) for v in variables),
                                      tuple(st.id for st in statuses),
                                      tuple(t.id for t in triggers if t.source == "autonomous"))
        for clash in observables.reserved_clashes(view):
            self.out.error(doc.at("properties"), f"the id {clash!r} (a mode variable or status) is also "
                           "the name of a member observable, so '<member>." + clash + "' would be ambiguous",
                           "rename the variable or status")
        out = []
        for p in doc["properties"]:
            if p["id"] in observables.BUILT_IN_PROPERTIES:
                self.out.error(p.at("id"), f"property {p['id']!r} is built in (visors-logic prove --list)",
                               "choose another id; a built-in property is always checked")
                continue
            kinds = [k for k in ("always", "step") if k in p]
            if len(kinds) != 1:
                self.out.error(p.at("id"), f"property {p['id']!r} needs exactly one of 'always' and "
                               f"'step' (it has {' and '.join(kinds) or 'neither'})",
                               "write 'always: EXPR' for an invariant or 'step: EXPR' for every step")
                continue
            kind = kinds[0]
            if kind == "always":
                try:
                    tree = E.parse(p[kind])
                except E.ExprError:
                    tree = None
                if tree is not None and observables.uses_next(tree):
                    self.out.error(p.at(kind), f"property {p['id']!r}: next() reads the state after a "
                                   "step, which an 'always' property does not have",
                                   "make it a 'step' property, or remove next()")
                    continue
            tree = self.expression(p, kind, observables.symbols_for(kind, view))
            if tree is not None:
                out.append(ir.PropertyDef(p["id"], " ".join(p["text"].split()), p.get("cite", ""),
                                          kind, tree, p[kind], p.loc))
        return tuple(out)


def _remote_statuses(monitors, channels) -> set[str]:
    """The statuses diagnosed (directly, or through a status they read) from a ``source: remote``
    channel: one per pair in a formation of more than two."""
    read: dict[str, set[str]] = {}
    for m in monitors:
        for c in m.conditions:
            read.setdefault(m.status, set()).update({c.channel} if c.channel else E.names(c.expr))
    remote = {c.id for c in channels if c.source == "remote"}
    found: set[str] = set()
    while True:
        more = {s for s, names in read.items() if s not in found and names & (remote | found)}
        if not more:
            return found
        found |= more


def _orders(roles: tuple[str, ...]) -> set[tuple[str, ...]]:
    """The distinct orders of a multiset of roles (as ``set(itertools.permutations(roles))``,
    without enumerating the N! permutations: C(N, k) orders for k of one role and N - k of another)."""
    if len(roles) <= 1:
        return {roles}
    out: set[tuple[str, ...]] = set()
    for first in set(roles):
        rest = list(roles)
        rest.remove(first)
        out.update((first, *tail) for tail in _orders(tuple(rest)))
    return out


def _fits(value: Any, t: E.Type) -> bool:
    if t == E.BOOL:
        return isinstance(value, bool)
    if t == E.INT:
        return isinstance(value, int) and not isinstance(value, bool)
    if t == E.FLOAT:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if t.kind == "enum":
        return value in t.values
    return False


def _quoted(text: str, loc: Location, builder: _Builder) -> bool:
    """Whether the scalar at ``loc`` is written quoted (its text then starts one column later)."""
    try:
        line = Path(loc.file).read_text(encoding="utf-8").splitlines()[loc.line - 1]
    except (OSError, IndexError):
        return False
    return line[loc.column - 1:loc.column] in ("'", '"')
