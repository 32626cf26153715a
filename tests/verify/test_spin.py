"""Three engines, one restricted formation: Z3 (the prover's engines), SPIN (on the Promela the
formation model is translated to) and an explicit-state BFS of the runtime's own
``Runtime.step`` must give the same verdict for every property (issue 9, item 5).

Deliberately false properties (written in a spec copy's ``properties.yaml``) must come out
violated by all three, true ones proved by all three. The restriction is small (a handful of
input choices, epochs and CAM counters <= 1, one slot per link direction) so the whole state
space is searched in seconds; it still launches both members, assigns roles, starts autonomy,
loses the link, hands roles over and flies a CAM (the false properties below show each one
is reached).

SPIN must be installed (``apt-get install spin``); in CI (``CI`` set) a missing SPIN fails.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from visors_logic.spec.load import load_spec
from visors_logic.verify.abstraction import Abstraction, RestrictedModel, default_abstraction
from visors_logic.verify.explicit import Explorer
from visors_logic.verify.spin import CrossCheck, cross_check, parse_pan, spin_required

from spec_helpers import spec_with_properties

# The mission ids below are test data (the backends name none).
INPUTS = ("bus:deployed", "ground:bus__cmd_enter_frp", "ground:mode__cmd_mode_escape",
          "ground:mode__cmd_start_campaign", "ground:role__active", "ground:role__passive",
          "ground:regime__cmd_regime_autonomous_nominal", "diagnosis:healthy",
          "diagnosis:fsw_app_local", "diagnosis:isl_connected", "diagnosis:collision_risk",
          "event:cam_complete")
SMALL = Abstraction(inputs=INPUTS)

FALSE = [
    ("false.user_cam", "always", "dsc.mode != 'escape'"),
    ("false.not_running", "always", "not dsc.running"),
    ("false.no_message", "always", "link.dsc_to_osc.in_flight == 0"),
    ("false.epoch_changes", "step", "next(dsc.epoch) == dsc.epoch"),
    ("false.no_autonomy", "always", "not (dsc.autonomous and osc.autonomous)"),
]
TRUE = [
    ("true.epoch_nonnegative", "always", "dsc.epoch >= 0 and osc.epoch >= 0"),
    ("true.stopped_is_passive", "always", "dsc.running or dsc.role == 'passive'"),
    ("true.step_epoch_monotone", "step", "next(dsc.epoch) >= dsc.epoch"),
]


def _spec_with(tmp: Path, repo: Path, entries) -> Path:
    return spec_with_properties(tmp / "spec", [e[:3] for e in entries])


@pytest.fixture(scope="module")
def spec_dir(tmp_path_factory, repo):
    return _spec_with(tmp_path_factory.mktemp("spin"), repo, FALSE + TRUE)


@pytest.fixture(scope="module")
def spec(spec_dir):
    return load_spec(spec_dir)


@pytest.fixture(scope="module")
def checked(spec) -> CrossCheck:
    spin_required()
    return cross_check(spec, SMALL)


@pytest.fixture(scope="module")
def explored(spec):
    return Explorer(spec, SMALL).explore(spec.properties, max_states=100_000)


def test_spin_search_is_complete(checked):
    s = checked.spin
    assert s.complete, s.problem
    assert s.states > 100 and s.transitions > s.states


def test_z3_and_spin_agree_on_every_property(checked):
    bad = [r for r in checked.rows if not r["agree"]]
    assert not bad, bad
    assert checked.ok
    # every built-in formation property and every properties.yaml entry is expressible
    assert not checked.not_expressible
    assert len(checked.rows) >= 20


@pytest.mark.parametrize("name", [e[0] for e in FALSE])
def test_false_property_violated_by_all_three(checked, explored, name):
    row = next(r for r in checked.rows if r["name"] == name)
    assert row["z3"] == "violated" and row["spin"] == "violated", row
    assert explored.verdicts[name] == "violated"
    # BFS finds a shortest violation: its depth is BMC's shortest counterexample
    assert explored.depth_of[name] == row["z3_depth"]


@pytest.mark.parametrize("name", [e[0] for e in TRUE] + ["formation.never_both_active",
                                                           "regimes.offnominal_roles",
                                                           "modes.single_cam_per_episode"])
def test_true_property_proved_by_all_three(checked, explored, name):
    row = next(r for r in checked.rows if r["name"] == name)
    assert row["z3"] == "proved" and row["spin"] == "proved", row
    assert explored.verdicts[name] == "proved"


def test_runtime_exploration_visits_the_states_spin_stores(checked, explored):
    # The same restricted system, searched over the runtime's own step: the same reachable
    # states (SPIN also stores its one state before the initial invariant check).
    assert explored.complete
    assert explored.states + 1 == checked.spin.states


def test_disagreement_fails(checked):
    rows = [dict(r) for r in checked.rows]
    rows[0]["spin"], rows[0]["agree"] = "violated", False
    bad = CrossCheck(checked.spec, checked.abstraction, rows, {}, checked.spin, 0.0, 0.0)
    assert not bad.ok and "DISAGREE" in bad.text()


def test_cli_cross_check(spec_dir, capsys):
    spin_required()
    from visors_logic.cli import main
    code = main(["prove", str(spec_dir), "--cross-check", "spin", "--cross-check-inputs", ",".join(INPUTS),
                 "--only", "false.user_cam", "true.epoch_nonnegative"])
    out = capsys.readouterr().out
    assert code == 0, out  # the engines agree (one property violated, one proved)
    assert "search complete" in out and "2 agree, 0 disagree" in out


def test_incomplete_search_is_no_verdict():
    out = "error: max search depth too small\nFull statespace search for:\n"
    run = parse_pan(out, {"p": "vl_p_p"})
    assert not run.complete and run.verdicts == {"p": "incomplete"}
    run = parse_pan("pan:1: assertion violated vl_p_p (at depth 3)\n", {"p": "vl_p_p", "q": "vl_p_q"})
    assert run.verdicts == {"p": "violated", "q": "incomplete"}


def test_promela_is_deterministic_and_names_no_temp_twice(repo):
    from visors_logic.codegen.promela import formation_promela
    from visors_logic.verify.properties import catalogue
    spec = load_spec(repo / "spec" / "visors")
    a = formation_promela(RestrictedModel(spec, default_abstraction(spec)), catalogue(spec), "x").text
    b = formation_promela(RestrictedModel(spec, default_abstraction(spec)), catalogue(spec), "x").text
    assert a == b
    assigned = [ln.split("=")[0].strip() for ln in a.splitlines() if ln.strip().startswith("vl_t[")]
    assert len(assigned) == len(set(assigned))  # SSA: each temporary assigned once


def test_generate_promela_backend(repo, tmp_path):
    from visors_logic.cli import main
    assert main(["generate", str(repo / "spec" / "visors"), "--out", str(tmp_path), "--backend", "promela",
                 "--no-svg", "--quiet"]) == 0
    text = (tmp_path / "promela" / "formation.pml").read_text()
    assert "active proctype formation()" in text and "assert(vl_p_formation_never_both_active)" in text


@pytest.mark.slow
def test_three_engines_agree_with_the_spec_link_capacity(spec):
    """Two slots per direction (the spec's link capacity: reordering possible): ~1 min."""
    spin_required()
    import dataclasses
    a = dataclasses.replace(SMALL, bound=spec.link.capacity)
    cc = cross_check(spec, a)
    assert cc.spin.complete and cc.ok, [r for r in cc.rows if not r["agree"]]
    r = Explorer(spec, a).explore(spec.properties, max_states=100_000)
    assert r.complete and r.states + 1 == cc.spin.states
    by = {row["name"]: row for row in cc.rows}
    for p in spec.properties:
        assert r.verdicts[p.id] == by[p.id]["z3"] == by[p.id]["spin"], p.id
