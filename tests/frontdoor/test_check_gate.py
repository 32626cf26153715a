"""``check`` is the gate (issue 14, item 2): what it accepts every other command handles without
an internal error, and what a later stage would reject or mis-handle it refuses first, located.

Errors (every command refuses them, exit 2): non-finite numbers, integers outside the range of
the generated C type, ids the backends rely on. Warnings (``--strict`` makes them errors):
overlapping L2 rows (with both rows' file:line), unreachable modes/regimes/bus states, monitor
conditions that can never fire.
"""
from __future__ import annotations

import json
import random
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from .conftest import VISORS, edit, line_of, spec_copy


def check_error(cli, spec: Path, *extra):
    r = cli("check", spec, *extra)
    assert r.code == 2, r
    assert "Traceback" not in r.err and "fix:" in r.err, r
    return r


# ---------------------------------------------------------------- errors at load


@pytest.mark.parametrize("old,new,file,message", [
    ("value: 50.0, persistence_s: 60", "value: .nan, persistence_s: 60", "monitors.yaml",
     "is nan, not a finite number"),
    ("value: 50.0, persistence_s: 60", "value: 50.0, persistence_s: .inf", "monitors.yaml",
     "is inf, not a finite number"),
    ("value: 50.0, persistence_s: 60", "value: -.inf, persistence_s: 60", "monitors.yaml",
     "is -inf, not a finite number"),
    ("  priority: 100\n", "  priority: 4294967296\n", "fault_response.yaml", "int32_t"),
    ("power_cycle_limit: 3", "power_cycle_limit: 256", "fault_response.yaml", "uint8_t"),
    ("value: 50.0, persistence_s: 60", "value: 18014398509481985, persistence_s: 60", "monitors.yaml", "double"),
    ('guard: "not cam_done", kind: autonomous, sets: {cam_done: true}',
     'guard: "not cam_done and 1e999 > 0", kind: autonomous, sets: {cam_done: true}', "modes.yaml", "not finite"),
])
def test_numbers_the_backends_cannot_hold_are_located_errors(tmp_path, cli, old, new, file, message):
    spec = spec_copy(tmp_path)
    edit(spec / file, old, new)
    line = line_of(spec / file, new.strip().split("\n")[0][:40])
    r = check_error(cli, spec)
    assert f"{spec / file}:{line}:" in r.err and message in r.err, r
    # and every other command refuses it the same way (exit 2, never 3)
    for argv in (["decide", spec, "--role", "active", "--mode", "science", "--regime", "autonomous_nominal"],
                 ["generate", spec, "--out", tmp_path / "g", "--backend", "python", "--no-svg"],
                 ["prove", spec, "--only", "l2.complete"]):
        other = cli(*argv)
        assert other.code == 2 and message in other.err, other


def test_int_mode_variable_initial_beyond_int32(tmp_path, cli):
    spec = spec_copy(tmp_path)
    edit(spec / "modes.yaml", "  - {id: cam_done, type: bool, initial: false}",
         "  - {id: cam_done, type: bool, initial: false}\n  - {id: big, type: int, initial: 3000000000}")
    r = check_error(cli, spec)
    assert "int32_t" in r.err and f"{spec / 'modes.yaml'}:" in r.err


@pytest.mark.parametrize("mode", ["safe", "science", "standby"])
def test_a_mode_without_the_meaning_the_backends_rely_on_is_refused(tmp_path, cli, mode):
    """Renamed everywhere and its ``meaning:`` line dropped: no mode is Safe (Science, ...)
    any more, which the proofs, the runtime and the simulation need."""
    spec = spec_copy(tmp_path)
    import re
    for path in spec.glob("*.yaml"):
        text = re.sub(rf"\n    meaning: {mode}\b[^\n]*", "", path.read_text())
        path.write_text(re.sub(rf"\b{mode}\b", f"{mode}_renamed", text))
    r = check_error(cli, spec)
    assert f"no mode has meaning {mode!r}" in r.err and f"{spec / 'modes.yaml'}:" in r.err, r
    assert f"meaning: {mode}" in r.err, r  # the fix says what to write
    prove = cli("prove", spec, "--only", "modes.safe_exit_by_command_or_escape")
    assert prove.code == 2, prove  # was an internal error (ValueError) before the gate


@pytest.mark.parametrize("mode", ["safe", "science", "standby"])
def test_a_renamed_mode_that_keeps_its_meaning_is_valid(tmp_path, cli, mode):
    spec = spec_copy(tmp_path)
    import re
    for path in spec.glob("*.yaml"):
        text = path.read_text()
        # every occurrence of the id, but not the meaning word after 'meaning:'
        path.write_text(re.sub(rf"(?<!meaning: )\b{mode}\b", f"{mode}_renamed", text))
    r = cli("check", spec)
    assert r.code == 0, r


# ---------------------------------------------------------------- warnings


def test_overlapping_l2_rows_are_reported_with_both_rows(tmp_path, cli):
    spec = spec_copy(tmp_path)
    fr = spec / "fault_response.yaml"
    edit(fr, '{when: "11100--"', '{when: "1110---"')
    first, later = line_of(fr, '"1110---"'), line_of(fr, '"11101--"')
    r = cli("check", spec)
    assert r.code == 0, r  # a warning: every backend takes the first matching row
    assert f"{fr}:{later}:" in r.err and f"{fr}:{first}:" in r.err and "warning:" in r.err, r
    assert "overlap on '11101--'" in r.err and "1 warning" in r.out
    strict = cli("check", spec, "--strict")
    assert strict.code == 2 and f"{fr}:{later}:" in strict.err and "error:" in strict.err, strict
    js = cli("check", spec, "--format", "json")
    doc = json.loads(js.out)
    assert js.code == 0 and doc["valid"] and not doc["errors"]
    w = [w for w in doc["warnings"] if "overlap" in w["message"]]
    assert w and w[0]["line"] == later and w[0]["file"] == str(fr) and w[0]["fix"]
    js = cli("check", spec, "--format", "json", "--strict")
    doc = json.loads(js.out)
    assert js.code == 2 and not doc["valid"] and doc["errors"][0]["severity"] == "error"


def test_unreachable_mode_and_regime(tmp_path, cli):
    spec = spec_copy(tmp_path)
    edit(spec / "modes.yaml", "command_any_to_any: true", "command_any_to_any: false")
    edit(spec / "modes.yaml", "modes:\n", "modes:\n  - {id: orphan, nominal: false, maneuvers: false}\n")
    edit(spec / "regimes.yaml", "  - id: autonomous_nominal\n",
         "  - id: limbo\n    allowed_roles: [[passive, passive]]\n    autonomous_transitions: false\n"
         "    fault_response: false\n    reset_on_entry: []\n  - id: autonomous_nominal\n")
    r = cli("check", spec)
    assert r.code == 0, r
    assert f"{spec / 'modes.yaml'}:{line_of(spec / 'modes.yaml', 'id: orphan')}:" in r.err
    assert "mode 'orphan' is unreachable" in r.err and "regime 'limbo' is unreachable" in r.err, r
    assert cli("check", spec, "--strict").code == 2


def test_monitor_condition_that_can_never_fire(tmp_path, cli):
    spec = spec_copy(tmp_path)
    mon = spec / "monitors.yaml"
    edit(mon, '{channel: prop_temperature_c, compare: ">", value: 50.0, persistence_s: 60, cite: "[FM] Table 3"}',
         '{when: "prop_temperature_c > 50.0 and prop_temperature_c < 40.0", persistence_s: 60}')
    r = cli("check", spec)
    assert r.code == 0, r
    assert f"{mon}:{line_of(mon, 'prop_temperature_c < 40.0')}:" in r.err and "can never be true" in r.err, r
    assert cli("check", spec, "--strict").code == 2


def test_the_shipped_specs_have_no_warnings(cli):
    for spec in (VISORS, VISORS.parent / "visors_conops2022"):
        r = cli("check", spec, "--strict")
        assert r.code == 0 and "warning" not in r.err, r


# ---------------------------------------------------------------- the gate, generated


ROLES_RESP = ["send_switch", "recv_switch", "no_switch"]
MODE_RESP = ["no_mode_switch", "switch_to_safe", "revert_to_standby"]


@st.composite
def spec_variants(draw):
    """Edits a user could make to the ground-reconfigurable tables and thresholds; many fail
    check (that is part of the test: then every command must exit 2 as well)."""
    edits = []
    n = draw(st.integers(1, 4))
    for _ in range(n):
        kind = draw(st.sampled_from(["cell", "role", "mode", "priority", "threshold", "persistence",
                                     "limit", "drop_row"]))
        row = draw(st.integers(0, 9))
        if kind == "cell":
            edits.append((kind, row, draw(st.integers(0, 6)), draw(st.sampled_from("01-"))))
        elif kind in ("role", "mode"):
            edits.append((kind, row, draw(st.sampled_from(["if_active", "if_passive"])),
                          draw(st.sampled_from(ROLES_RESP if kind == "role" else MODE_RESP))))
        elif kind == "priority":
            edits.append((kind, row, None, draw(st.one_of(st.integers(0, 200), st.integers(2**31 - 2, 2**32)))))
        elif kind in ("threshold", "persistence"):
            edits.append((kind, draw(st.integers(0, 3)), None,
                          draw(st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                                         st.floats(0, 1e6)))))
        elif kind == "limit":
            edits.append((kind, None, None, draw(st.integers(0, 300))))
        else:
            edits.append((kind, row, None, None))
    return edits


def apply_variant(spec: Path, edits) -> None:
    fr_path, mon_path = spec / "fault_response.yaml", spec / "monitors.yaml"
    fr = yaml.safe_load(fr_path.read_text())
    mon = yaml.safe_load(mon_path.read_text())
    rows = fr["l2_table"]["rows"]
    conditions = [c for m in mon["monitors"] for c in m["conditions"] if "value" in c
                  and isinstance(c["value"], float)]
    for kind, a, b, value in edits:
        if kind in ("cell", "role", "mode", "priority", "drop_row") and not rows:
            continue
        if kind == "cell":
            r = rows[a % len(rows)]
            r["when"] = r["when"][:b] + value + r["when"][b + 1:]
        elif kind == "role":
            rows[a % len(rows)][b] = value
        elif kind == "mode":
            rows[a % len(rows)]["mode"] = value
        elif kind == "priority":
            rows[a % len(rows)]["priority"] = value
        elif kind == "threshold" and conditions:
            conditions[a % len(conditions)]["value"] = value
        elif kind == "persistence" and conditions:
            conditions[a % len(conditions)]["persistence_s"] = value
        elif kind == "limit":
            fr["l1"]["power_cycle_limit"] = value
        elif kind == "drop_row" and len(rows) > 1:
            rows.pop(a % len(rows))
    fr_path.write_text(yaml.safe_dump(fr, sort_keys=False))
    mon_path.write_text(yaml.safe_dump(mon, sort_keys=False))


@settings(max_examples=25, deadline=None, derandomize=True, database=None,
          phases=[Phase.explicit, Phase.generate],  # a failure is printed as drawn: shrinking
          # a spec variant through four commands would take minutes
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(edits=spec_variants(), seed=st.integers(0, 2**16))
def test_whatever_passes_check_never_gives_an_internal_error(tmp_path_factory, cli, edits, seed):
    tmp = tmp_path_factory.mktemp("variant")
    spec = spec_copy(tmp)
    apply_variant(spec, edits)
    checked = cli("check", spec)
    assert checked.code in (0, 2), checked
    rng = random.Random(seed)
    runs = [
        ["decide", spec, "--role", rng.choice(["active", "passive"]),
         "--mode", rng.choice(["standby", "transfer", "science", "safe", "escape"]),
         "--regime", rng.choice(["autonomous_nominal", "autonomous_offnominal", "ground_controlled"]),
         *sum((["--status", f"{s}={rng.randint(0, 1)}"] for s in
               rng.sample(["fsw_app_local", "isl_connected", "fsw_app_remote", "maneuver_planning_local",
                           "maneuver_execution_remote", "prop_hw_error", "isl_sw_error"], 3)), []),
         "--json"],
        ["generate", spec, "--out", tmp / "gen", "--backend", "python", "--backend", "c", "--no-svg", "-q"],
        ["prove", spec, "--only", "l2", "fd", "--no-assumption-checks", "--format", "json"],
    ]
    for argv in runs:
        r = cli(*argv)
        assert r.code != 3, (edits, argv, r)
        if checked.code == 2:
            assert r.code == 2, (edits, argv, r)  # refused by every command, not only check
        elif argv[0] == "generate" and "note: generate --backend" in checked.err:
            assert r.code in (0, 2), (edits, argv, r)  # check said which backends refuse it
        else:
            assert r.code in (0, 1), (edits, argv, r)


@pytest.mark.slow
@settings(max_examples=2, deadline=None, derandomize=True, database=None,
          phases=[Phase.explicit, Phase.generate],
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(edits=spec_variants())
def test_formation_proofs_on_checked_variants_never_crash(tmp_path_factory, cli, edits):
    tmp = tmp_path_factory.mktemp("variant")
    spec = spec_copy(tmp)
    apply_variant(spec, edits)
    if cli("check", spec).code != 0:
        return
    r = cli("prove", spec, "--only", "formation.never_both_active", "fr.one_level_per_call",
            "--bmc-depth", "2", "--no-assumption-checks")
    assert r.code in (0, 1), (edits, r)


def test_an_l2_table_the_runtime_cannot_tabulate_is_refused_before_building_it(tmp_path, cli):
    import time

    spec = spec_copy(tmp_path)
    mon = yaml.safe_load((spec / "monitors.yaml").read_text())
    fr = yaml.safe_load((spec / "fault_response.yaml").read_text())
    extra = [f"extra_{i}" for i in range(20)]
    for name in extra:
        mon["statuses"].append({"id": name, "group": "formation", "polarity": "working"})
        mon["monitors"].append({"status": name, "combine": "or",
                                "conditions": [{"when": "prop_temperature_c > 1000.0", "persistence_s": 0}]})
    fr["l2_table"]["inputs"] += extra
    for row in fr["l2_table"]["rows"]:
        row["when"] += "-" * len(extra)
    (spec / "monitors.yaml").write_text(yaml.safe_dump(mon, sort_keys=False))
    (spec / "fault_response.yaml").write_text(yaml.safe_dump(fr, sort_keys=False))
    start = time.perf_counter()
    r = check_error(cli, spec)
    assert time.perf_counter() - start < 10
    assert "27 inputs" in r.err and f"{spec / 'fault_response.yaml'}:" in r.err, r
    r = cli("decide", spec, "--role", "active", "--mode", "science", "--regime", "autonomous_nominal")
    assert r.code == 2, r


@pytest.mark.parametrize("edits", [
    [("cell", 0, 0, "1")],  # rows overlap: check warns, the runtime takes the first
    [("drop_row", 3, None, None), ("mode", 5, None, "switch_to_safe")],  # incomplete table
    [("role", 1, "if_passive", "send_switch")],  # ill-formed roles
    [("threshold", 0, None, 0.0), ("persistence", 1, None, 0.0), ("limit", None, None, 0)],
    [("priority", 2, None, 2**31 - 1)],
])
def test_fuzz_on_checked_variants_never_crashes(tmp_path, cli, monkeypatch, edits):
    """fuzz runs hypothesis itself, so it cannot run inside the @given test above."""
    monkeypatch.chdir(tmp_path)
    spec = spec_copy(tmp_path)
    apply_variant(spec, edits)
    assert cli("check", spec).code == 0
    r = cli("fuzz", spec, "--examples", "3", "--steps", "8", "--seed", "1", "--shrink-time", "1")
    assert r.code in (0, 1), (edits, r)


def test_int_mode_variable_assigned_beyond_int32(tmp_path, cli):
    spec = spec_copy(tmp_path)
    edit(spec / "modes.yaml", "  - {id: cam_done, type: bool, initial: false}",
         "  - {id: cam_done, type: bool, initial: false}\n  - {id: big, type: int, initial: 0}")
    edit(spec / "modes.yaml", "sets: {cam_done: true}", "sets: {cam_done: true, big: 3000000000}")
    r = check_error(cli, spec)
    assert "big = 3000000000 does not fit the generated code's int32_t" in r.err, r
    assert f"{spec / 'modes.yaml'}:{line_of(spec / 'modes.yaml', 'big: 3000000000')}:" in r.err
