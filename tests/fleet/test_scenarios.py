"""Fleet scenarios as data (scenarios/aff/): validation with located errors, the CLI, and the
noiseless-centre claim of [AFF] Section III.A in closed loop."""
from __future__ import annotations

from pathlib import Path

import pytest

from visors_logic.cli import main
from visors_logic.errors import ScenarioError
from visors_logic.fleet import scenario as fs
from visors_logic.fleet.sim import run

AFF = Path(__file__).resolve().parents[2] / "scenarios" / "aff"


def test_every_shipped_scenario_is_valid():
    files = sorted(AFF.glob("*.yaml"))
    assert len(files) >= 6
    for f in files:
        assert fs.is_fleet(f)
        fs.load(f)


def _write(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text(text, encoding="utf-8")
    return p


BASE = "kind: fleet\nname: t\nduration_s: 100\nspacecraft: 3\n"


@pytest.mark.parametrize("extra, line, words", [
    ("dim: 2\ndynamics: crtbp\n", 6, "three-dimensional"),
    ("faults:\n  - {member: 7, at_s: 5}\n", 6, "does not exist"),
    ("faults:\n  - {member: 1, at_s: 500}\n", 6, "after the end"),
    ("architecture: {period: 5, dwell: 2}\n", 5, "not a multiple"),
    ("architecture: {kind: fixed, sensors: 3}\n", 5, "3 sensors"),
    ("formation: {positions_m: [[0, 0], [10, 0]]}\n", 5, "2 positions for 3"),
    ("architecture: {colour: red}\n", 5, "unknown key 'colour'"),
    ("duration_s: .nan\n", 0, ""),
])
def test_bad_scenarios_are_located_errors(tmp_path, extra, line, words):
    text = BASE + extra
    if extra.startswith("duration_s"):
        text = BASE.replace("duration_s: 100\n", "") + extra
    with pytest.raises(ScenarioError) as info:
        fs.load(_write(tmp_path, text))
    diag = info.value.diagnostics[0]
    assert diag.location.line >= 1
    if line:
        assert diag.location.line == line, str(info.value)
    assert words in str(info.value)


def test_cli_fleet_and_sim_dispatch(tmp_path, capsys):
    good = str(AFF / "noiseless_centres.yaml")
    assert main(["fleet", "--check", good]) == 0
    assert main(["sim", "--check", good]) == 0  # sim hands kind: fleet to visors_logic.fleet
    bad = _write(tmp_path, BASE + "faults:\n  - {member: 9, at_s: 5}\n")
    assert main(["sim", str(bad)]) == 2
    assert "s.yaml:6" in capsys.readouterr().err


def test_noiseless_local_centres_coincide_in_closed_loop():
    # [AFF] Section III.A: noiseless sensors -> identical local centres, the centralised one.
    sc = fs.load(AFF / "noiseless_centres.yaml")
    sc.config.duration_s = 600.0
    res = run(sc.config)
    assert res.centre_spread.max() < 1e-4
    checks = fs.evaluate(sc, res)
    assert all(ok for _, ok, _ in checks)


def test_sixteen_spacecraft_at_l2_run_with_every_member_in_the_loop():
    # issue 12 item 6: the scenario's full hour is `visors-logic sim scenarios/aff/sixteen_l2_hour.yaml`
    # (seconds per simulated hour in benchmarks/bench_fleet.py); here its first 120 s.
    sc = fs.load(AFF / "sixteen_l2_hour.yaml")
    sc.config.duration_s = 120.0
    res = run(sc.config)
    assert res.config.n == 16 and res.config.dynamics == "crtbp"
    assert res.filter_updates == 16 * 30
    assert res.est_err.max() < 0.1  # AFF-filtered relative positions to centimetres
    assert res.formation_err.max() < 1.0
