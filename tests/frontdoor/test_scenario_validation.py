"""Scenarios and replayed traces are validated as strictly as specs (issue 14, item 4): every
problem located (file:line:column) with a fix, ``sim`` exits 2 before running anything."""
from __future__ import annotations

import pytest

from visors_logic import load_spec
from visors_logic.errors import MissingFile, ScenarioError, SpecError
from visors_logic.sim.command import resolve_spec
from visors_logic.sim.scenario import check_trace, load_scenario, read_document

from .conftest import REPO, VISORS, line_of

BASE = """kind: scenario
name: probe
duration_s: 100
spacecraft:
  dsc: {role: passive, mode: standby, regime: autonomous_nominal}
  osc: {role: active, mode: standby, regime: autonomous_nominal}
"""


@pytest.fixture(scope="module")
def spec():
    return load_spec(VISORS)


def write(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def refused(path, spec, needle):
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, spec)
    text = info.value.render()
    line = line_of(path, needle)
    assert f"{path}:{line}:" in text and "fix:" in text and "in scenario" in text, text
    return text


@pytest.mark.parametrize("field", ["at_s: .nan", "at_s: .inf", "duration_s: .nan", "value: -.inf"])
def test_non_finite_fault_numbers(tmp_path, spec, field):
    fault = {"at_s: .nan": "{what: prop_hw, spacecraft: dsc, at_s: .nan}",
             "at_s: .inf": "{what: prop_hw, spacecraft: dsc, at_s: .inf}",
             "duration_s: .nan": "{what: prop_hw, spacecraft: dsc, at_s: 5, duration_s: .nan}",
             "value: -.inf": "{what: collision_risk_forced, spacecraft: dsc, at_s: 5, value: -.inf}"}[field]
    path = write(tmp_path, BASE + f"faults:\n  - {fault}\n")
    text = refused(path, spec, fault)
    assert "not a finite number" in text


def test_non_finite_duration(tmp_path, spec):
    path = write(tmp_path, BASE.replace("duration_s: 100", "duration_s: .inf"))
    assert "not a finite number" in refused(path, spec, "duration_s")


def test_both_active_outside_the_ground_regime(tmp_path, spec):
    path = write(tmp_path, BASE.replace("dsc: {role: passive", "dsc: {role: active"))
    text = refused(path, spec, "dsc: {role: active")
    assert "autonomous_nominal" in text and "(active, passive)" in text


def test_both_active_in_the_ground_regime_is_allowed(tmp_path, spec):
    text = BASE.replace("dsc: {role: passive", "dsc: {role: active").replace(
        "autonomous_nominal", "ground_controlled")
    assert load_scenario(write(tmp_path, text), spec).name == "probe"


def test_role_switches_lots_gets_a_precise_message(tmp_path, spec):
    path = write(tmp_path, BASE + "expect:\n  role_switches: lots\n")
    text = refused(path, spec, "role_switches")
    assert "not valid under any of the given schemas" not in text
    assert "role_switches must be a whole number >= 0 or a mapping with keys min, max, not text" in text


def test_role_switches_bad_bound_points_into_the_mapping(tmp_path, spec):
    path = write(tmp_path, BASE + "expect:\n  role_switches: {min: x}\n")
    text = refused(path, spec, "role_switches")
    assert "role_switches.min must be an integer" in text


def test_missing_scenario_is_bad_input(tmp_path):
    with pytest.raises(MissingFile):
        read_document(tmp_path / "nope.yaml")


# ---------------------------------------------------------------- replayed traces


# the members' state at step 0, one flow mapping a line as `prove` writes them ({{ }}: TRACE is formatted)
DSC_0 = ("{{id: dsc, bus: fine_reference_point, app_running: true, mode: standby, role: passive, "
         "regime: ground_controlled, epoch: 0}}")
OSC_0 = ("{{id: osc, bus: fine_reference_point, app_running: true, mode: standby, role: active, "
         "regime: ground_controlled, epoch: 0}}")
TRACE = "\n".join([
    "kind: scenario",
    "name: cex_probe",
    "source: prove",
    "spec: {spec}",
    "property: formation.never_both_active",
    "initial:",
    "- " + DSC_0,
    "- " + OSC_0,
    "replay:",
    "- {{t: 0.0, id: dsc, ground: mode__cmd_mode_science, unhealthy: [isl_connected], event: orbit_reached}}",
    "expected_trace:",
    "- step: 0",
    "  members:",
    "  - " + DSC_0,
    "  - " + OSC_0,
]) + "\n"


def test_a_valid_trace_replays(tmp_path, cli):
    path = write(tmp_path, TRACE.format(spec=VISORS))
    r = cli("sim", path)
    assert r.code == 0, r


@pytest.mark.parametrize("old,new,message", [
    ("mode: standby, role: passive, regime: ground_controlled, epoch: 0}}\n- {{id: osc",
     "mode: stndby, role: passive, regime: ground_controlled, epoch: 0}}\n- {{id: osc",
     "unknown mode 'stndby'"),
    ("unhealthy: [isl_connected]", "unhealthy: [isl_conected]", "unknown status 'isl_conected'"),
    ("ground: mode__cmd_mode_science", "ground: mode__cmd_mode_sience", "unknown mode command 'cmd_mode_sience'"),
    ("ground: mode__cmd_mode_science", "ground: warp__drive", "unknown ground command 'warp__drive'"),
    ("event: orbit_reached", "event: warp_engaged", "unknown on-board event 'warp_engaged'"),
    ("{{t: 0.0, id: dsc,", "{{t: 0.0, id: xsc,", "unknown spacecraft 'xsc'"),
    ("{{t: 0.0, id: dsc,", "{{t: .nan, id: dsc,", "not a finite number"),
])
def test_unknown_ids_in_a_replayed_trace_are_located(tmp_path, cli, old, new, message):
    path = write(tmp_path, TRACE.replace(old, new).format(spec=VISORS))
    r = cli("sim", path)
    assert r.code == 2, r
    needle = {"unknown mode 'stndby'": "stndby", "unknown spacecraft 'xsc'": "xsc",
              "not a finite number": ".nan"}.get(message, new)
    line = line_of(path, needle)
    assert f"{path}:{line}:" in r.err and message in r.err and "fix:" in r.err, r
    if "nan" not in new:
        with pytest.raises(ScenarioError):
            check_trace(read_document(path), load_spec(VISORS))


# ---------------------------------------------------------------- paths


def test_scenario_spec_is_resolved_against_the_scenario_not_the_cwd(tmp_path, monkeypatch, cli):
    import shutil

    shutil.copytree(VISORS, tmp_path / "spec_here")
    (tmp_path / "scen").mkdir()
    path = write(tmp_path / "scen", TRACE.format(spec="../spec_here"))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # ../spec_here from here does not exist
    assert resolve_spec(path, "../spec_here") == path.parent / "../spec_here"
    r = cli("sim", path)
    assert r.code == 0 and "warning" not in r.err, r


def test_default_spec_is_the_nearest_spec_visors_above_the_scenario(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no spec/visors here
    scenario = REPO / "scenarios" / "visors" / "nominal_campaign.yaml"
    assert resolve_spec(scenario, None).resolve() == VISORS.resolve()


def test_declared_spec_that_does_not_exist_is_missing_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = write(tmp_path, BASE + "spec: ../no_such_spec\n")
    with pytest.raises(MissingFile) as info:
        resolve_spec(path, "../no_such_spec")
    assert "relative to the scenario" in info.value.render()


def test_sim_missing_scenario_exits_2(tmp_path, cli):
    r = cli("sim", tmp_path / "missing.yaml")
    assert r.code == 2 and "not found" in r.err and "Traceback" not in r.err, r


def test_scenario_errors_are_still_spec_errors(tmp_path, spec):
    """Code that caught SpecError for scenarios keeps working."""
    path = write(tmp_path, BASE + "durration: 5\n")
    with pytest.raises(SpecError):
        load_scenario(path, spec)


def test_app_running_outside_the_hosting_bus_state(tmp_path, spec):
    path = write(tmp_path, BASE.replace("dsc: {role: passive,",
                                        "dsc: {bus: sun_point, app_running: true, role: passive,"))
    assert "runs only in" in refused(path, spec, "app_running: true")


def test_sim_reports_every_invalid_scenario_at_once(tmp_path, cli):
    (tmp_path / "d.yaml").mkdir()
    bad = write(tmp_path, BASE.replace("duration_s: 100", "duration_s: .nan") + f"spec: {VISORS}\n", "bad.yaml")
    r = cli("sim", tmp_path / "missing.yaml", tmp_path / "d.yaml", bad)
    assert r.code == 2, r
    assert "missing.yaml: error: file not found" in r.err and "d.yaml: error: is a directory" in r.err
    assert f"{bad}:3:" in r.err and "3 errors in scenarios" in r.err, r


@pytest.mark.parametrize("text,needle", [
    ("gnc: {risk_grid_s: 1.0e-9}\n", "risk_grid_s"),
    ("gnc: {transfer_orbits: 0}\n", "transfer_orbits"),
    ("orbit: {eccentricity: 1.5}\n", "eccentricity"),
])
def test_parameters_that_would_hang_or_crash_the_simulation(tmp_path, spec, text, needle):
    path = write(tmp_path, BASE + text)
    refused(path, spec, needle)


def test_sim_check_validates_without_running(tmp_path, cli):
    shipped = sorted((REPO / "scenarios" / "visors").glob("*.yaml"))
    r = cli("sim", "--check", *shipped)
    assert r.code == 0, r
    assert r.out.count("is valid") == len(shipped)
    bad = write(tmp_path, BASE.replace("duration_s: 100", "duration_s: -1") + f"spec: {VISORS}\n")
    r = cli("sim", "--check", bad)
    assert r.code == 2 and f"{bad}:3:" in r.err, r
    assert not (tmp_path / "sim-results").exists()
