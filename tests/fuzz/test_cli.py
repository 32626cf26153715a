"""``visors-logic fuzz`` end to end: the VISORS spec survives a moderate campaign, dropping an
environment assumption or breaking the spec yields a short counterexample of the property that
depends on it, and the report, the saved scenario and the exit codes are as documented."""
from __future__ import annotations

import json

import pytest
import yaml

from visors_logic import load_spec
from visors_logic.cli import main
from visors_logic.fuzz import FuzzOptions, run_fuzz
from visors_logic.fuzz.shrink import replay_scenario

from .conftest import VISORS, broken_copy

# a generous shrink budget: shrinking reaches its fixpoint in about a second on an idle machine,
# and the budget only binds under load, where a smaller one made the length assertions flaky
FAST = ["--steps", "30", "--shrink-time", "60"]


def fuzz(capsys, *args):
    code = main(["fuzz", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def test_visors_spec_survives_a_moderate_campaign(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # hypothesis must not leave a .hypothesis directory behind
    code, out, err = fuzz(capsys, VISORS, "--examples", 60, "--seed", 0, *FAST)
    assert code == 0, out + err
    assert "no violation found" in out
    assert "formation.never_both_active" in out and "ground.no_roles_in_autonomy" in out
    assert not (tmp_path / ".hypothesis").exists()


def test_without_no_roles_in_autonomy_both_become_active(capsys, tmp_path):
    save = tmp_path / "cex.yaml"
    code, out, err = fuzz(capsys, VISORS, "--examples", 200, "--seed", 0, *FAST,
                          "--drop-assumption", "ground.no_roles_in_autonomy", "--json", "--save", save)
    assert code == 1, out + err
    doc = json.loads(out)
    # the JSON report
    for key in ("spec", "spec_dir", "seed", "options", "properties", "assumptions", "dropped", "result",
                "examples", "ticks", "seconds", "examples_per_s", "violation", "shrink", "trace"):
        assert key in doc, key
    assert doc["result"] == "violated" and doc["seed"] == 0
    assert doc["dropped"] == ["ground.no_roles_in_autonomy"]
    assert "ground.no_roles_in_autonomy" not in doc["assumptions"]
    v = doc["violation"]
    assert v["property"] == "formation.never_both_active"
    # shrunk: deploy, enter FRP, assign roles, start autonomy, then the ground's role command
    steps = doc["trace"]["steps"]
    assert len(steps) - 1 <= 8, len(steps)
    last = steps[v["failing_step"]]
    assert all(m["role"] == "active" for m in last["members"])
    before = steps[v["failing_step"] - 1]
    commands = [e["ground"] for e in before["inputs"] if e["ground"]]
    assert any(c.startswith("role__") for c in commands)
    assert any(m["regime"] != "ground_controlled" for m in before["members"])
    # the scenario: the shape verify.report.scenario writes, source fuzz, and it replays
    scenario = yaml.safe_load(save.read_text())
    for key in ("kind", "name", "description", "spec", "source", "property", "failing_step", "initial",
                "replay", "expected_trace"):
        assert key in scenario, key
    assert scenario["kind"] == "scenario" and scenario["source"] == "fuzz"
    assert scenario["property"] == "formation.never_both_active"
    assert set(scenario["initial"][0]) == {"id", "bus", "app_running", "mode", "role", "regime", "epoch"}
    world, violation = replay_scenario(load_spec(VISORS), scenario)
    assert violation is not None and violation.property == scenario["property"]
    assert violation.step == scenario["failing_step"]
    replayed = world.trace()["steps"]
    for want, got in zip(scenario["expected_trace"], replayed):
        assert want["members"] == [{k: m[k] for k in want["members"][0]} for m in got["members"]]
    # it also replays through the pure step function, as a prove counterexample does
    sim_replay = pytest.importorskip("visors_logic.sim.replay")
    r = sim_replay.replay(save, load_spec(VISORS))
    assert r["reproduced"], r["mismatches"]


def test_an_autonomous_bus_entry_into_frp_is_caught(capsys, tmp_path):
    """[FM] Figure 4: no autonomous transition into FRP. Let a recharged battery take the bus
    from Survival straight into FRP; the text report shows the shrunk trace as a step table."""
    spec_dir = broken_copy(tmp_path, "frp", "bus.yaml",
                           "{id: recharged, from: survival, to: sun_point,",
                           "{id: recharged, from: survival, to: fine_reference_point,")
    code, out, err = fuzz(capsys, spec_dir, "--examples", 150, "--seed", 3, *FAST, "--only", "bus")
    assert code == 1, out + err
    assert "VIOLATED bus.no_autonomous_into_frp" in out
    assert "properties: bus.no_autonomous_into_frp, runtime.no_crash" in out
    lines = out.splitlines()
    header = next(i for i, line in enumerate(lines) if line.startswith("step"))
    for column in ("member", "bus", "app", "mode", "role", "regime", "epoch", "inputs"):
        assert column in lines[header]
    rows = [line for line in lines[header + 2:] if line[:1].isdigit()]
    assert len(rows) <= 2 * 4            # launch -> low battery -> recharged into FRP
    assert "bus low_battery" in out and "bus recharged" in out
    assert "--seed 3" in out


def test_collision_risk_answered_below_l1_is_caught(capsys, tmp_path):
    """Deconflict L1 before L3: a collision risk that comes with a subsystem error is answered
    (or held back) at L1, and fr.l3_preempts must fail. (L3 itself is never gated, [FM] "L3
    faults ... are always handled separately and with first priority", so lowering its
    priority no longer breaks the property.)"""
    spec_dir = broken_copy(tmp_path, "l3", "fault_response.yaml",
                           "\norder: [L3, L1, L2]\n", "\norder: [L1, L3, L2]\n")
    code, out, err = fuzz(capsys, spec_dir, "--examples", 150, "--seed", 4, *FAST, "--json")
    assert code == 1, out + err
    doc = json.loads(out)
    assert doc["violation"]["property"] == "fr.l3_preempts"
    failing = doc["trace"]["steps"][doc["violation"]["failing_step"]]
    fr = [e["fr"] for e in failing["inputs"] if e["fr"]]
    assert fr and all(f["rule"].startswith("l1.") for f in fr)


@pytest.mark.slow
def test_a_mode_transition_out_of_safe_is_caught(capsys, tmp_path):
    """Safe may be left only by ground command or to Escape ([CONOPS]); make GNC's
    orbit_reached take Safe to Science and the fuzzer must say so."""
    spec_dir = broken_copy(tmp_path, "safe_exit", "modes.yaml",
                           "  - id: arrive_science\n    from: transfer", "  - id: arrive_science\n    from: safe")
    for seed in range(1, 5):
        code, out, err = fuzz(capsys, spec_dir, "--examples", 150, "--seed", seed, *FAST, "--json")
        if code == 1:
            break
    assert code == 1, out + err
    doc = json.loads(out)
    assert doc["violation"]["property"] == "modes.safe_exit_by_command_or_escape"
    assert len(doc["trace"]["steps"]) - 1 <= 10


@pytest.mark.slow
def test_without_autonomy_needs_one_active_both_become_active(capsys):
    for seed in (3, 1, 2):
        code, out, err = fuzz(capsys, VISORS, "--examples", 300, "--seed", seed, *FAST,
                              "--drop-assumption", "ground.autonomy_needs_one_active", "--json")
        if code == 1:
            break
    assert code == 1, out + err
    doc = json.loads(out)
    assert doc["violation"]["property"] == "formation.never_both_active"
    assert len(doc["trace"]["steps"]) - 1 <= 8


@pytest.mark.slow
def test_a_second_cam_per_episode_is_caught(capsys, tmp_path):
    """One CAM per episode ([FM]): drop the "not cam_done" guard of the Escape edge (Safe ->
    Escape, the only one: every autonomous Escape goes through Safe)."""
    spec_dir = broken_copy(tmp_path, "cam", "modes.yaml", 'guard: "not cam_done", ', "", count=1)
    for seed in range(1, 4):
        code, out, err = fuzz(capsys, spec_dir, "--examples", 300, "--seed", seed, *FAST, "--json")
        if code == 1:
            break
    assert code == 1, out + err
    assert json.loads(out)["violation"]["property"] == "modes.single_cam_per_episode"


def test_same_seed_same_campaign():
    spec = load_spec(VISORS)
    opts = FuzzOptions(examples=25, steps=30, seed=7)
    a, b = run_fuzz(spec, opts), run_fuzz(spec, opts)
    assert a.passed and b.passed
    assert (a.examples, a.ticks) == (b.examples, b.ticks)


def test_exit_codes_and_usage_errors(capsys, tmp_path):
    assert fuzz(capsys, tmp_path / "missing")[0] == 2
    code, _, err = fuzz(capsys, VISORS, "--drop-assumption", "ground.no_such_thing")
    assert code == 2 and "droppable" in err
    code, _, err = fuzz(capsys, VISORS, "--drop-assumption", "ground.both_active_far")
    assert code == 2 and "not enforced" in err
    code, _, err = fuzz(capsys, VISORS, "--only", "formation.nope")
    assert code == 2 and "unknown property" in err
    assert fuzz(capsys, VISORS, "--examples", 0)[0] == 2
    code, out, _ = fuzz(capsys, VISORS, "--list")
    assert code == 0 and "fr.l3_preempts" in out and "ground.role_epoch_fresh" in out


def test_a_runtime_exception_is_reported_as_a_violation(monkeypatch):
    """``Agent.tick`` raising is a finding too (runtime.no_crash), shrunk like the others."""
    from visors_logic.runtime.agent import Agent

    real = Agent.tick

    def tick(self, t, telemetry=None, inbox=(), events=(), ground=(), bus_event=None, bus_warning=False):
        if bus_event == "low_battery" and self.state.app_running:
            raise RuntimeError("injected: battery handler bug")
        return real(self, t, telemetry, inbox, events, ground, bus_event, bus_warning)

    monkeypatch.setattr(Agent, "tick", tick)
    result = run_fuzz(load_spec(VISORS), FuzzOptions(examples=150, steps=30, seed=0, shrink_seconds=60))
    assert result.violation is not None and result.violation.property == "runtime.no_crash"
    assert "injected: battery handler bug" in result.violation.message
    assert "RuntimeError" in result.detail
    steps = result.trace["steps"]
    assert any(e.get("bus_event") == "low_battery" for st in steps for e in st.get("inputs", []))
    assert len(steps) - 1 <= 4
