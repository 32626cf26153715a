"""Helpers shared by the spec/runtime tests (not a test module).

Facts from the papers are written here by hand, from the paper text, never read from the spec
or the code under test:

* [FM] Table 4 lists the statuses (subsystem statuses: Prop/ISL/Science Instr. x HW/SW error;
  formation statuses in the order of the Figure 13 inputs);
* [FM] Figure 13 is the L2 table.
"""
from __future__ import annotations

import shutil
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
VISORS = REPO / "spec" / "visors"

# [FM] Figure 13, input columns in the printed order: FSW App Local, ISL with Remote,
# FSW App Remote, Maneuver Planning Local, Maneuver Planning Remote, Maneuver Execution Local,
# Maneuver Execution Remote. (The spec's identifiers for these statuses.)
FIG13_INPUTS = (
    "fsw_app_local", "isl_connected", "fsw_app_remote",
    "maneuver_planning_local", "maneuver_planning_remote",
    "maneuver_execution_local", "maneuver_execution_remote",
)

# [FM] Figure 13, copied row by row from the paper (1 working, 0 not, - irrelevant):
# inputs | Role Response (If Active) | Role Response (If Passive) | Mode Response
FIG13_TEXT = """
0------ SendSwitch NoSwitch   Revert to Standby
10----- NoSwitch   NoSwitch   Revert to Standby
110---- NoSwitch   RecvSwitch Revert to Standby
11100-- NoSwitch   NoSwitch   Switch to Safe
11110-- NoSwitch   RecvSwitch No mode switch
11101-- SendSwitch NoSwitch   No mode switch
1111100 NoSwitch   NoSwitch   Switch to Safe
1111110 NoSwitch   RecvSwitch No mode switch
1111101 SendSwitch NoSwitch   No mode switch
1111111 NoSwitch   NoSwitch   No mode switch
"""

ROLE_NAMES = {"SendSwitch": "send_switch", "RecvSwitch": "recv_switch", "NoSwitch": "no_switch"}
MODE_NAMES = {"Revert to Standby": "revert_to_standby", "Switch to Safe": "switch_to_safe",
              "No mode switch": "no_mode_switch"}


def fig13_rows():
    """[(pattern, active response, passive response, mode response)] in the paper's order."""
    rows = []
    for line in FIG13_TEXT.strip().splitlines():
        pattern, active, passive, *mode = line.split()
        rows.append((pattern, ROLE_NAMES[active], ROLE_NAMES[passive], MODE_NAMES[" ".join(mode)]))
    return rows


def fig13_lookup(bits):
    """First row of Figure 13 whose every 0/1 matches ``bits`` (a tuple of 7 bools)."""
    for pattern, active, passive, mode in fig13_rows():
        if all(c == "-" or (c == "1") == b for c, b in zip(pattern, bits)):
            return pattern, active, passive, mode
    return None


# [FM] Table 4: subsystem statuses (true = the error is present) ...
SUBSYSTEM_ERRORS = ("prop_hw_error", "prop_sw_error", "isl_hw_error", "isl_sw_error",
                    "science_hw_error", "science_sw_error")
# ... and the L3 input "imminent collision / passive safety violation" ([FM] Figure 11/12).
COLLISION_RISK = "collision_risk"


def healthy_statuses():
    """Everything working, no subsystem error, no collision risk."""
    statuses = {name: True for name in FIG13_INPUTS}
    statuses.update({name: False for name in SUBSYSTEM_ERRORS})
    statuses[COLLISION_RISK] = False
    return statuses


def copy_spec(dst: Path) -> Path:
    """A private copy of spec/visors at ``dst`` (which must not exist yet)."""
    shutil.copytree(VISORS, dst)
    return dst


def patch(spec_dir: Path, file: str, find: str, replace: str) -> None:
    """Replace the single occurrence of ``find`` in ``spec_dir/file``."""
    path = spec_dir / file
    text = path.read_text(encoding="utf-8")
    count = text.count(find)
    assert count == 1, f"{file}: {find!r} occurs {count} times, the patch needs exactly one"
    path.write_text(text.replace(find, replace), encoding="utf-8")


def nominal_telemetry(spec) -> dict:
    """Every channel at the nominal value the spec declares."""
    return {c.id: c.nominal for c in spec.channels}


class ParseCache:
    """Make load_spec reuse the YAML parse of spec files whose text is unchanged.

    Parsing YAML (pure-Python PyYAML) is most of load_spec's time, and the broken-spec and fuzz
    tests load hundreds of copies of spec/visors that differ in one file. Files whose text equals
    the original spec/visors file are parsed once per path and their trees reused (the loader
    only reads them); every other file goes through the real parser. Use it with spec copies
    that are rebuilt at one fixed path, so cached locations name the right file.
    """

    def __init__(self):
        import visors_logic.spec.load as load_module
        from visors_logic.spec.yamlsource import load_yaml

        self._module = load_module
        self._real = load_yaml
        self._original = {p.name: p.read_text(encoding="utf-8") for p in VISORS.glob("*.yaml")}
        self._cache: dict = {}

    def _load(self, text, file):
        if self._original.get(Path(file).name) == text:
            key = (file, text)
            if key not in self._cache:
                self._cache[key] = self._real(text, file)
            return self._cache[key]
        return self._real(text, file)

    def __enter__(self):
        self._module.load_yaml = self._load
        return self

    def __exit__(self, *exc):
        self._module.load_yaml = self._real
        return False


def fresh_copy(path: Path) -> Path:
    """(Re)create a copy of spec/visors at exactly ``path``."""
    if path.exists():
        shutil.rmtree(path)
    shutil.copytree(VISORS, path)
    return path


def spec_with_properties(dst: Path, entries, link: dict | None = None) -> Path:
    """A copy of spec/visors at ``dst`` whose properties.yaml also holds ``entries``, each
    ``(id, kind, expression)`` with kind ``always`` or ``step``; ``link`` overrides options of
    assumptions.yaml's ``link`` (e.g. ``{"duplicate": False}``)."""
    import yaml

    spec = fresh_copy(dst)
    doc = yaml.safe_load((spec / "properties.yaml").read_text())
    for ident, kind, text in entries:
        doc["properties"].append({"id": ident, "text": f"deliberately {ident.split('.')[0]}", kind: text})
    (spec / "properties.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    if link is not None:
        text = (spec / "assumptions.yaml").read_text()
        for k, v in link.items():
            text = text.replace(f"  {k}: true", f"  {k}: {'true' if v else 'false'}")
        (spec / "assumptions.yaml").write_text(text)
    return spec


def copy_spec_dir(source: Path, dest: Path) -> Path:
    """A copy of the spec directory ``source`` at ``dest`` that still finds the spec it extends
    (mission.yaml ``extends.spec`` made absolute: a relative one would point next to ``dest``)."""
    import yaml

    shutil.copytree(source, dest)
    mission = dest / "mission.yaml"
    doc = yaml.safe_load(mission.read_text(encoding="utf-8"))
    ext = doc.get("extends")
    if ext and not Path(ext["spec"]).is_absolute():
        text = mission.read_text(encoding="utf-8")
        base = (source / ext["spec"]).resolve()
        mission.write_text(text.replace(f"spec: {ext['spec']}", f"spec: {base}", 1), encoding="utf-8")
    return dest
