"""The runtime's L2 decision equals [FM] Figure 13 for every input combination and both roles.

The expected answers come from the table as printed in the paper (tests/spec_helpers.py), read
with the paper's rule "The row which has all matching binary values will be selected". The
runtime's compiled lookup is never consulted for the expectation.
"""
from __future__ import annotations

import itertools
import json

import pytest

from visors_logic import Runtime
from visors_logic.cli import main as cli_main

from spec_helpers import COLLISION_RISK, FIG13_INPUTS, SUBSYSTEM_ERRORS, fig13_lookup, fig13_rows, healthy_statuses

ALL_BITS = list(itertools.product((False, True), repeat=7))
AUTONOMOUS = ("autonomous_nominal", "autonomous_offnominal")
ROLES = ("active", "passive")


def statuses_for(bits):
    statuses = healthy_statuses()
    statuses.update(zip(FIG13_INPUTS, bits))
    return statuses


def no_power_cycles(runtime):
    n = len(runtime.subsystems)
    return (True,) * n, (0,) * n


def test_paper_table_is_complete_and_rows_are_exclusive():
    """Sanity of the transcription: the paper's 10 rows cover 128 inputs with no overlap."""
    rows = fig13_rows()
    assert len(rows) == 10
    for bits in ALL_BITS:
        matching = [p for p, *_ in rows
                    if all(c == "-" or (c == "1") == b for c, b in zip(p, bits))]
        assert len(matching) == 1, (bits, matching)


def test_status_vocabulary_matches_paper_table_4(visors_spec):
    ids = {s.id for s in visors_spec.statuses}
    assert ids == set(FIG13_INPUTS) | set(SUBSYSTEM_ERRORS) | {COLLISION_RISK}


def test_l2_inputs_are_in_figure_13_order(visors_spec):
    assert tuple(visors_spec.fault_response.l2.inputs) == FIG13_INPUTS


@pytest.mark.parametrize("regime", AUTONOMOUS)
@pytest.mark.parametrize("role", ROLES)
def test_decide_equals_figure_13_for_all_128_inputs(runtime, role, regime):
    on, cycles = no_power_cycles(runtime)
    mismatches = []
    for bits in ALL_BITS:
        pattern, if_active, if_passive, mode = fig13_lookup(bits)
        d = runtime.responder.decide(statuses_for(bits), role, regime, on, cycles, -1)
        text = "".join("1" if b else "0" for b in bits)
        if all(bits):
            if d.level is not None:
                mismatches.append((text, "all working must give no decision", d))
            continue
        want_role = if_active if role == "active" else if_passive
        got = (d.level, d.role_response, d.mode_response, d.subsystem_action)
        want = ("L2", want_role, mode, None)
        if got != want:
            mismatches.append((text, pattern, want, got))
    assert not mismatches, mismatches


@pytest.mark.parametrize("role", ROLES)
def test_candidate_equals_figure_13(runtime, role):
    on, cycles = no_power_cycles(runtime)
    for bits in ALL_BITS:
        _, if_active, if_passive, mode = fig13_lookup(bits)
        d = runtime.responder.candidate(statuses_for(bits), role, on, cycles)
        if all(bits):
            assert d.level is None
        else:
            assert (d.level, d.role_response, d.mode_response) == (
                "L2", if_active if role == "active" else if_passive, mode), bits


def test_all_working_gives_no_decision(runtime):
    on, cycles = no_power_cycles(runtime)
    for role in ROLES:
        for regime in AUTONOMOUS:
            d = runtime.responder.decide(healthy_statuses(), role, regime, on, cycles, -1)
            assert d.level is None
            assert d.role_response == "no_switch" and d.mode_response == "no_mode_switch"


def test_no_l2_decision_in_ground_controlled(runtime):
    """[FM] Operating Regimes: ground-controlled means no autonomous response at all."""
    on, cycles = no_power_cycles(runtime)
    for role in ROLES:
        for bits in ALL_BITS:
            d = runtime.responder.decide(statuses_for(bits), role, "ground_controlled", on, cycles, -1)
            assert d.level is None, bits


def test_mirrored_views_are_congruent():
    """[FM] Figure 7 text: with mirrored statuses both members choose a congruent role response
    (no switch, or a send/receive pair) and the same outcome. Checked on the paper's table for
    every connected situation (both apps running, link up) - the precondition the paper states."""
    for bits in ALL_BITS:
        if not (bits[0] and bits[1] and bits[2]):
            continue
        mirror = (bits[2], bits[1], bits[0], bits[4], bits[3], bits[6], bits[5])
        _, a_active, _, a_mode = fig13_lookup(bits)
        _, _, b_passive, b_mode = fig13_lookup(mirror)
        assert a_mode == b_mode
        assert (a_active, b_passive) in {("no_switch", "no_switch"), ("send_switch", "recv_switch")}


def test_runtime_is_congruent_for_mirrored_views(runtime):
    on, cycles = no_power_cycles(runtime)
    for bits in ALL_BITS:
        if not (bits[0] and bits[1] and bits[2]) or all(bits):
            continue
        mirror = (bits[2], bits[1], bits[0], bits[4], bits[3], bits[6], bits[5])
        a = runtime.responder.decide(statuses_for(bits), "active", "autonomous_nominal", on, cycles, -1)
        b = runtime.responder.decide(statuses_for(mirror), "passive", "autonomous_nominal", on, cycles, -1)
        assert a.mode_response == b.mode_response
        assert (a.role_response, b.role_response) in {("no_switch", "no_switch"),
                                                      ("send_switch", "recv_switch")}


def test_l2_follows_an_edited_table(tmp_path):
    """The runtime reads the table from the spec (a ground-reconfigurable parameter, [FM]):
    editing row 4's mode response changes the decision for exactly the inputs of row 4."""
    from visors_logic import load_spec

    from spec_helpers import copy_spec, patch

    d = copy_spec(tmp_path / "spec")
    row4 = '{when: "11100--", if_active: no_switch, if_passive: no_switch, mode: '
    patch(d, "fault_response.yaml", row4 + "switch_to_safe", row4 + "revert_to_standby")
    rt = Runtime(load_spec(d))
    on, cycles = no_power_cycles(rt)
    for bits in ALL_BITS:
        pattern, if_active, _, mode = fig13_lookup(bits)
        dec = rt.responder.decide(statuses_for(bits), "active", "autonomous_nominal", on, cycles, -1)
        if pattern == "11100--":
            assert dec.mode_response == "revert_to_standby"
        elif not all(bits):
            assert dec.mode_response == mode


# ------------------------------------------------------------------ the `decide` CLI

def run_decide(capsys, repo, *args):
    code = cli_main(["decide", str(repo / "spec" / "visors"), *args])
    out = capsys.readouterr()
    return code, out.out, out.err


CLI_ROWS = [
    # (role, statuses given, paper row)
    ("active", {"fsw_app_local": 0}, "0------"),
    ("passive", {"isl_connected": 0}, "10-----"),
    ("passive", {"fsw_app_remote": 0}, "110----"),
    ("active", {"maneuver_planning_local": 0, "maneuver_planning_remote": 0}, "11100--"),
    ("passive", {"maneuver_planning_remote": 0}, "11110--"),
    ("active", {"maneuver_planning_local": 0}, "11101--"),
    ("active", {"maneuver_execution_local": 0, "maneuver_execution_remote": 0}, "1111100"),
    ("passive", {"maneuver_execution_remote": 0}, "1111110"),
    ("active", {"maneuver_execution_local": 0}, "1111101"),
]


@pytest.mark.parametrize("role,given,row", CLI_ROWS)
def test_cli_decide_json_rows(capsys, repo, role, given, row):
    args = ["--role", role, "--mode", "science", "--regime", "autonomous_nominal", "--json"]
    for name, value in given.items():
        args += ["--status", f"{name}={value}"]
    code, out, err = run_decide(capsys, repo, *args)
    assert code == 0, err
    result = json.loads(out)
    assert {"level", "role_response", "mode_response", "subsystem_action"} <= set(result)
    # statuses not given default to working:
    bits = tuple(given.get(name, 1) == 1 for name in FIG13_INPUTS)
    pattern, if_active, if_passive, mode = fig13_lookup(bits)
    assert pattern == row
    assert result["level"] == "L2"
    assert result["role_response"] == (if_active if role == "active" else if_passive)
    assert result["mode_response"] == mode
    assert result["subsystem_action"] is None


def test_cli_decide_all_defaults_is_no_decision(capsys, repo):
    code, out, err = run_decide(capsys, repo, "--role", "active", "--mode", "standby",
                                "--regime", "autonomous_nominal", "--json")
    assert code == 0, err
    result = json.loads(out)
    assert result["level"] == "none"  # the word the text output prints (issue 14), not null
    assert result["role_response"] == "no_switch"
    assert result["mode_response"] == "no_mode_switch"
    assert result["subsystem_action"] is None


def test_cli_decide_collision_risk_is_l3(capsys, repo):
    code, out, _ = run_decide(capsys, repo, "--role", "active", "--mode", "science",
                              "--regime", "autonomous_nominal", "--collision-risk",
                              "--status", "isl_connected=0", "--json")
    assert code == 0
    result = json.loads(out)
    assert result["level"] == "L3"          # L3 first, whatever L2 would say
    assert result["mode_response"] == "escape"


def test_cli_decide_subsystem_error_is_l1(capsys, repo):
    code, out, _ = run_decide(capsys, repo, "--role", "passive", "--mode", "science",
                              "--regime", "autonomous_nominal", "--status", "prop_hw_error=1",
                              "--json")
    assert code == 0
    result = json.loads(out)
    assert result["level"] == "L1"
    assert result["subsystem_action"] == {"subsystem": "prop", "action": "turn_off"}


def test_cli_decide_text_output(capsys, repo):
    code, out, _ = run_decide(capsys, repo, "--role", "passive", "--mode", "science",
                              "--regime", "autonomous_nominal", "--status", "fsw_app_remote=0")
    assert code == 0
    assert "recv_switch" in out and "revert_to_standby" in out


@pytest.mark.parametrize("args,needle", [
    (["--role", "chief", "--mode", "science", "--regime", "autonomous_nominal"], "unknown role 'chief'"),
    (["--role", "active", "--mode", "scince", "--regime", "autonomous_nominal"], "unknown mode 'scince'"),
    (["--role", "active", "--mode", "science", "--regime", "autonomous"], "unknown regime 'autonomous'"),
    (["--role", "active", "--mode", "science", "--regime", "autonomous_nominal",
      "--status", "isl_conected=0"], "unknown status 'isl_conected'"),
    (["--role", "active", "--mode", "science", "--regime", "autonomous_nominal",
      "--status", "isl_connected=2"], "must be 0 or 1"),
    (["--role", "active", "--mode", "science", "--regime", "autonomous_nominal",
      "--status", "isl_connected"], "not NAME=VALUE"),
])
def test_cli_decide_rejects_bad_values(capsys, repo, args, needle):
    code, out, err = run_decide(capsys, repo, *args, "--json")
    assert code == 2
    assert needle in err
    assert "Traceback" not in err
    assert out == ""


def test_cli_decide_did_you_mean(capsys, repo):
    code, _, err = run_decide(capsys, repo, "--role", "activ", "--mode", "science",
                              "--regime", "autonomous_nominal")
    assert code == 2 and "did you mean 'active'" in err


@pytest.mark.parametrize("where", ["first", "last"])
def test_first_matching_row_wins(tmp_path, where):
    """The table is read top-down: the first row whose bits all match is selected ([FM]:
    "The row which has all matching binary values will be selected"). An extra overlapping
    row added first takes over its inputs; added last it never matches first."""
    from visors_logic import load_spec

    from spec_helpers import copy_spec, patch

    extra = '    - {when: "11-----", if_active: no_switch, if_passive: no_switch, mode: switch_to_safe, priority: 90}\n'
    d = copy_spec(tmp_path / "spec")
    first_row = '    - {when: "0------",'
    last_row = '    - {when: "1111111",'
    if where == "first":
        patch(d, "fault_response.yaml", first_row, extra + first_row)
    else:
        text = (d / "fault_response.yaml").read_text()
        start = text.index(last_row)
        end = text.index("\n", start) + 1
        (d / "fault_response.yaml").write_text(text[:end] + extra + text[end:])
    rt = Runtime(load_spec(d))
    on, cycles = no_power_cycles(rt)
    for bits in ALL_BITS:
        dec = rt.responder.decide(statuses_for(bits), "active", "autonomous_nominal", on, cycles, -1)
        if all(bits):
            assert dec.level is None          # no formation fault, whatever the rows say
        elif where == "first" and bits[0] and bits[1]:
            assert (dec.level, dec.mode_response) == ("L2", "switch_to_safe"), bits
        else:
            assert dec.mode_response == fig13_lookup(bits)[3], bits


def test_cli_decide_power_cycle_budget(capsys, repo):
    """L1: a SW error is power cycled while cycles are left; with the budget used up the
    response escalates past L1 (here: nothing else is wrong, so no decision)."""
    from visors_logic import load_spec

    limit = load_spec(repo / "spec" / "visors").fault_response.l1.power_cycle_limit
    base = ["--role", "active", "--mode", "science", "--regime", "autonomous_offnominal",
            "--status", "prop_sw_error=1", "--json"]
    code, out, _ = run_decide(capsys, repo, *base, "--power-cycles", f"prop={limit - 1}")
    assert code == 0 and json.loads(out)["subsystem_action"] == {"subsystem": "prop", "action": "power_cycle"}
    code, out, _ = run_decide(capsys, repo, *base, "--power-cycles", f"prop={limit}")
    assert code == 0 and json.loads(out)["level"] == "none"
    code, out, err = run_decide(capsys, repo, *base, "--power-cycles", "prop=many")
    assert code == 2 and "whole number" in err
    code, out, err = run_decide(capsys, repo, *base, "--off", "warp_drive")
    assert code == 2 and "unknown subsystem 'warp_drive'" in err


def test_cli_decide_offnominal_gate(capsys, repo):
    """Off-nominal: a new fault gets a response only if it ranks high enough for the episode."""
    base = ["--role", "active", "--mode", "science", "--regime", "autonomous_offnominal",
            "--status", "maneuver_execution_local=0", "--json"]
    code, out, _ = run_decide(capsys, repo, *base, "--episode-priority", "1000")
    result = json.loads(out)
    assert code == 0 and result["level"] == "none" and result["gated"] is True
    code, out, _ = run_decide(capsys, repo, *base)
    assert json.loads(out)["level"] == "L2"


@pytest.mark.parametrize("spec_dir", ["visors", "visors_conops2022"])
def test_straight_line_candidate_equals_the_loop(repo, spec_dir):
    """The generated FR function (FaultResponder.candidate) returns the same Decision object as
    the loop over the levels (candidate_loop) on every L2 input x every L1/L3 status
    combination x role, with subsystems on/off and power cycles below/at the limit."""
    from visors_logic.spec.load import load_spec

    spec = load_spec(repo / "spec" / spec_dir)
    fr = Runtime(spec).responder
    l2, l1 = list(fr.l2_inputs), sorted({r.status for r in spec.fault_response.l1.rules} | {fr.l3_status})
    healthy = {s.id: s.polarity == "working" for s in spec.statuses}
    n_sub = len(spec.fault_response.l1.subsystems)
    limit = spec.fault_response.l1.power_cycle_limit
    checked = 0
    for bits in itertools.product((False, True), repeat=len(l2)):
        for faults in itertools.chain([()], itertools.combinations(l1, 1), itertools.combinations(l1, 2)):
            statuses = dict(healthy, **dict(zip(l2, bits)), **{f: True for f in faults})
            for role in spec.role_ids:
                for on, cycles in (((True,) * n_sub, (0,) * n_sub), ((False,) * n_sub, (limit,) * n_sub),
                                   ((True,) * n_sub, (limit,) * n_sub)):
                    env = dict(statuses, role=role, mode="science", regime="autonomous_nominal")
                    assert fr.candidate(statuses, role, on, cycles, env) is \
                        fr.candidate_loop(statuses, role, on, cycles, env), (bits, faults, role, on, cycles)
                    checked += 1
    assert checked > 10_000
