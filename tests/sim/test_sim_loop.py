"""Closed-loop simulation: scenario validation, FMECA scenarios, prove-counterexample replay, CLI."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from visors_logic.cli import main
from visors_logic.sim import gnc as G
from visors_logic.sim.engine import run_scenario
from visors_logic.sim.plant import RoePlant, chief_from_config
from visors_logic.sim.replay import replay
from visors_logic.sim.results import evaluate
from visors_logic.sim.scenario import load_scenario
from visors_logic.spec.errors import SpecError
from visors_logic.spec.load import load_spec

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "scenarios" / "visors"
SPEC_DIR = ROOT / "spec" / "visors"
FAST = ["fm04_isl_fault_active", "fm05_isl_fault_passive", "fm13_sudden_frp_exit_active", "conops1_xlink_fault",
        "conops2_xlink_fault", "conops3_xlink_fault", "shutdown_notice_handover", "collision_risk_cam",
        "planner_fail_active", "fsw_assert_passive", "bus_exit_warning_active", "adcs_pointing_active"]


@pytest.fixture(scope="module")
def spec():
    return load_spec(SPEC_DIR)


@pytest.mark.parametrize("dynamics", ["truth", "roe"])
@pytest.mark.parametrize("name", FAST)
def test_fmeca_scenario_meets_expectations(spec, name, dynamics):
    # every scenario passes on both plants (truth is the default the scenarios are judged on)
    result = run_scenario(load_scenario(SCEN / f"{name}.yaml", spec), spec, dynamics=dynamics)
    failed = [f"{c.name}: {c.detail}" for c in evaluate(result) if not c.passed]
    assert not failed
    assert result.both_maneuvering_s == 0


@pytest.mark.slow
@pytest.mark.parametrize("dynamics", ["truth", "roe"])
def test_nominal_campaign(spec, dynamics):
    result = run_scenario(load_scenario(SCEN / "nominal_campaign.yaml", spec), spec, dynamics=dynamics)
    failed = [f"{c.name}: {c.detail}" for c in evaluate(result) if not c.passed]
    assert not failed
    # honest timing margin: back in Standby well before the end (ISSUE 10: 80 s on ROE, missed on truth)
    back = [t for t, _, text in result.events if "transfer -> standby (orbit_reached)" in text]
    assert back and result.scenario.duration_s - back[0] > 1800.0


def test_transfer_plan_reaches_science_within_table4_cost():
    c = chief_from_config(600e3, None)
    p = RoePlant(c, G.standby_roe(c.a_m), (0.0088, 0.0099))
    m = p.model_at(0.0)
    period = 2 * np.pi / m.factors.arg_latitude_rate
    burns, _ = G.plan_to(m, 0.0, p.roe(0.0), G.science_roe(c.a_m), 5 * period, 120.0, 1.0, "transfer")
    for b in burns:
        p.impulse(b.t, 1, b.dv)
    err = (p.roe(5 * period) - G.science_roe(c.a_m)) * c.a_m
    assert np.max(np.abs(err)) < 0.1
    assert sum(np.linalg.norm(b.dv) for b in burns) <= 0.330  # Table 4: 300 mm/s + 10 %


def test_cam_restores_safe_separation():
    c = chief_from_config(600e3, None)
    a = c.a_m
    bad = G.ei_roe(6.0, 6.0, 0.3, a)
    p = RoePlant(c, bad, (0.0088, 0.0088))
    burn = G.plan_cam(p.model_at(0.0), 0.0, p.roe(0.0), 0.05, 1.0)
    assert np.linalg.norm(burn.dv) <= G.ESCAPE_BUDGET_M_S
    p.impulse(burn.t, 1, burn.dv)
    # honest metric (da and drift included; see tests/sim/test_cam.py for the sweeps)
    from visors_logic.sim.safety import min_separation
    assert min_separation(p.model_at(burn.t), p.roe(burn.t), 86400.0)[1] >= 5.0


def test_collision_risk_service_sees_growth():
    c = chief_from_config(600e3, None)
    m = RoePlant(c, G.science_roe(c.a_m), (0.0088, 0.0099)).model_at(0.0)
    cov = np.diag((np.array([0.1, 2, 1, 1, 1, 1]) * 0.05 / c.a_m) ** 2)
    assert G.time_to_risk(m, G.science_roe(c.a_m), cov, 0.0, G.RiskConfig()) is None
    t = G.time_to_risk(m, G.science_roe(c.a_m), cov, 1e-3, G.RiskConfig())
    assert t is not None and 3000 < t < 6000  # 20 m - 3 (0.05 + 1e-3 t) = 5 m near t = 5000 s


def _write(tmp_path, text: str) -> Path:
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    return path


BASE = """kind: scenario
name: bad
duration_s: 100
spacecraft:
  dsc: {role: passive, mode: science, regime: autonomous_nominal}
  osc: {role: active, mode: science, regime: autonomous_nominal}
"""


def test_unknown_fault_kind_is_located(tmp_path, spec):
    path = _write(tmp_path, BASE + "faults:\n  - {what: isl_hardware, spacecraft: osc, at_s: 10}\n")
    with pytest.raises(SpecError) as err:
        load_scenario(path, spec)
    text = err.value.render()
    assert f"{path}:8:" in text and "isl_hardware" in text and "fix:" in text


def test_unknown_mode_is_located_with_suggestion(tmp_path, spec):
    path = _write(tmp_path, BASE.replace("osc: {role: active, mode: science", "osc: {role: active, mode: sciense"))
    with pytest.raises(SpecError) as err:
        load_scenario(path, spec)
    text = err.value.render()
    assert f"{path}:6:" in text and "did you mean 'science'" in text


def test_fault_after_end_and_bad_outage_are_errors(tmp_path, spec):
    path = _write(tmp_path, BASE + "faults:\n  - {what: isl_outage, spacecraft: osc, at_s: 500}\n")
    with pytest.raises(SpecError) as err:
        load_scenario(path, spec)
    assert len(err.value.diagnostics) == 2


def test_unknown_key_is_located(tmp_path, spec):
    path = _write(tmp_path, BASE + "durration: 5\n")
    with pytest.raises(SpecError) as err:
        load_scenario(path, spec)
    assert f"{path}:7:1" in err.value.render()


def test_legacy_and_inapplicable_settings_are_located_errors(tmp_path, spec):
    # ISSUE 10 item 3: a setting the simulation would not read is an error, never silently ignored
    path = _write(tmp_path, BASE + "gnc: {nav_growth_m_per_s: 0.01}\n"
                  "faults:\n  - {what: prop_hw, spacecraft: osc, at_s: 10, persistent: true}\n")
    with pytest.raises(SpecError) as err:
        load_scenario(path, spec)
    text = err.value.render()
    assert f"{path}:7:" in text and "nav_growth_m_per_s" in text and "nav_accel_noise" in text
    assert f"{path}:9:" in text and "'persistent' has no effect on a prop_hw fault" in text


def test_every_gnc_setting_reaches_the_engine(spec):
    """Each gnc key the schema accepts (legacy ones aside) changes a configuration the engine uses."""
    import dataclasses

    from visors_logic.sim.engine import Simulation
    from visors_logic.sim.scenario import LEGACY_GNC, SCHEMA

    base = load_scenario(SCEN / "fm04_isl_fault_active.yaml", spec)
    for key in set(SCHEMA["properties"]["gnc"]["properties"]) - set(LEGACY_GNC):
        value = 7 if key.endswith("orbits") else 7.25
        sim = Simulation(dataclasses.replace(base, gnc={key: value}), spec)
        configs = [dataclasses.asdict(c) for c in (sim.gcfg, sim.ncfg, sim.rcfg)]
        assert any(value in c.values() for c in configs), key


@pytest.fixture(scope="module")
def counterexample(tmp_path_factory):
    """A flawed spec (boot active + autonomous) and its never_both_active counterexample."""
    work = tmp_path_factory.mktemp("flaw")
    flawed = work / "spec"
    shutil.copytree(SPEC_DIR, flawed)
    roles = flawed / "roles.yaml"
    text = roles.read_text(encoding="utf-8")
    text = text.replace("role_on_boot: passive", "role_on_boot: active").replace(
        "regime_on_boot: ground_controlled", "regime_on_boot: autonomous_nominal")
    roles.write_text(text, encoding="utf-8")
    out = work / "cex"
    proc = subprocess.run([sys.executable, "-m", "visors_logic", "prove", str(flawed), "--save-counterexamples",
                           str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 1, proc.stderr
    path = out / "cex_formation_never_both_active.yaml"
    assert path.exists()
    return flawed, path


@pytest.mark.slow
def test_replay_of_prove_counterexample_reproduces_both_active(counterexample):
    flawed, path = counterexample
    r = replay(path, load_spec(flawed))
    assert r["reproduced"], r["mismatches"]
    assert r["both_active_at_end"]


@pytest.mark.slow
def test_cli_replays_counterexample(counterexample, capsys):
    flawed, path = counterexample
    assert main(["sim", str(path), "--spec", str(flawed)]) == 0
    assert "reproduces the proof's trace" in capsys.readouterr().out


def test_cli_exit_codes_and_json(tmp_path, capsys):
    out = tmp_path / "r.json"
    rc = main(["sim", str(SCEN / "fm13_sudden_frp_exit_active.yaml"), "--out", str(out),
               "--spec", str(SPEC_DIR), "--plot", str(tmp_path / "plots")])
    assert rc == 0
    assert len(list((tmp_path / "plots").glob("*.png"))) == 4
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert doc["passed"] and doc["checks"] and {"dsc", "osc"} <= set(doc["final"])
    arrays = np.load(out.with_suffix(".npz"))
    assert arrays["rn_sep_m"].shape == arrays["times_s"].shape
    # a failing expectation -> 1
    text = (SCEN / "fm13_sudden_frp_exit_active.yaml").read_text(encoding="utf-8").replace(
        "role_switches: 1", "role_switches: 0")
    failing = tmp_path / "failing.yaml"
    failing.write_text(text, encoding="utf-8")
    assert main(["sim", str(failing), "--out", str(tmp_path / "f.json"), "--spec", str(SPEC_DIR)]) == 1
    # an invalid scenario -> 2, located on stderr
    bad = _write(tmp_path, BASE + "faults:\n  - {what: nope, spacecraft: osc, at_s: 1}\n")
    capsys.readouterr()
    assert main(["sim", str(bad), "--spec", str(SPEC_DIR)]) == 2
    assert f"{bad}:8:" in capsys.readouterr().err


def test_cli_json_stdout(tmp_path, capsys):
    rc = main(["sim", str(SCEN / "collision_risk_cam.yaml"), "--json", "--out", str(tmp_path / "c.json"),
               "--spec", str(SPEC_DIR)])
    text = capsys.readouterr().out
    doc = json.loads(text)  # stdout holds only the JSON (the PASS/FAIL lines go to stderr)
    assert rc == 0 and doc["passed"] and doc["scenarios"][0]["cams"]["osc"] == 1


def test_handover_with_truth_dynamics(spec):
    sc = load_scenario(SCEN / "shutdown_notice_handover.yaml", spec)
    sc.dynamics = "truth"
    result = run_scenario(sc, spec)
    failed = [f"{c.name}: {c.detail}" for c in evaluate(result) if not c.passed]
    assert not failed
