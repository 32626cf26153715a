"""spec.facts: the ids' meanings and the derived regime/mode classes, and how a spec declares them.

Expected values are written here from the papers ([CONOPS] Mission Modes: Standby, Transfer,
Science are the nominal modes, Safe and Escape the off-nominal ones, Safe never maneuvers;
[FM] Operating Regimes / Figure 9: ground-controlled, autonomous nominal, autonomous
off-nominal; a fault takes autonomous nominal to autonomous off-nominal; [FM] Table 4 "FSW App
Running (Local)") and the spec/visors ids, never read back from the code under test.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from visors_logic import load_spec
from visors_logic.spec import lint
from visors_logic.spec.errors import SpecError

REPO = Path(__file__).resolve().parent.parent
VISORS = REPO / "spec" / "visors"
CONOPS = REPO / "spec" / "visors_conops2022"


def copy(tmp_path: Path, source: Path = VISORS) -> Path:
    dest = tmp_path / "spec"
    shutil.copytree(source, dest)
    return dest


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, old
    path.write_text(text.replace(old, new))


def errors_of(spec: Path) -> str:
    with pytest.raises(SpecError) as exc:
        load_spec(spec)
    return str(exc.value)


@pytest.mark.parametrize("source", [VISORS, CONOPS])
def test_the_shipped_specs_facts(source):
    f = load_spec(source).facts
    assert dict(f.mode) == {m: m for m in ("standby", "transfer", "science", "safe", "escape")}
    assert dict(f.mode_response_trigger) == {"switch_to_safe": "fr_switch_to_safe",
                                             "revert_to_standby": "fr_revert_to_standby",
                                             "escape": "fr_escape"}
    assert dict(f.gnc_event) == {e: e for e in ("orbit_reached", "campaign_complete", "cam_complete")}
    assert f.app_status == "fsw_app_local"
    assert f.link_subsystem == "isl"
    assert f.nominal_regime == "autonomous_nominal"
    assert f.offnominal_regimes == ("autonomous_offnominal",)
    assert set(f.fr_regimes) == set(f.autonomous_regimes) == {"autonomous_nominal", "autonomous_offnominal"}
    assert f.ground_regimes == ("ground_controlled",)
    assert set(f.nominal_modes) == {"standby", "transfer", "science"}
    assert set(f.maneuvering_modes) == {"standby", "transfer", "science", "escape"}
    assert (f.active_role, f.passive_role) == ("active", "passive")
    assert f.implicit == ()  # every meaning is declared
    assert not [w for w in lint.warnings(load_spec(source)) if "only because of its id" in w.message]


def test_facts_are_computed_once_and_frozen():
    spec = load_spec(VISORS)
    assert spec.facts is spec.facts
    with pytest.raises(TypeError):
        spec.facts.mode["safe"] = "standby"  # type: ignore[index]


def test_a_renamed_mode_keeps_its_meaning(tmp_path):
    spec = copy(tmp_path)
    for path in spec.glob("*.yaml"):
        text = path.read_text()
        import re
        path.write_text(re.sub(r"(?<!meaning: )\bsafe\b", "safehold", text))
    f = load_spec(spec).facts
    assert f.mode["safe"] == "safehold" and f.safe_mode == "safehold"


def test_a_missing_app_meaning_is_a_located_error_with_the_fix(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "monitors.yaml", 'title: "FSW App Running (Local)", meaning: app,',
         'title: "FSW App Running (Local)",')
    text = errors_of(spec)
    assert "no status has meaning 'app'" in text and f"{spec / 'monitors.yaml'}:" in text
    assert "meaning: app" in text


def test_a_missing_mode_response_trigger_is_a_located_error(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "modes.yaml", 'title: "FR: mode response Revert to Standby", meaning: revert_to_standby}',
         'title: "FR: mode response Revert to Standby"}')
    text = errors_of(spec)
    assert "no trigger has meaning 'revert_to_standby'" in text and f"{spec / 'modes.yaml'}:" in text


def test_two_ids_with_one_meaning_are_refused_at_the_second(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "modes.yaml", "    meaning: standby  #", "    meaning: safe  #")
    text = errors_of(spec)
    assert "both have meaning 'safe'" in text and f"{spec / 'modes.yaml'}:" in text


def test_a_meaning_on_a_ground_trigger_is_refused(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "modes.yaml", 'title: "Ground: exit Science mode early"}',
         'title: "Ground: exit Science mode early", meaning: cam_complete}')
    assert "only on-board triggers have a meaning" in errors_of(spec)


def test_the_app_status_must_read_true_as_running(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "monitors.yaml", 'title: "Collision risk (passive safety violation)"}',
         'title: "Collision risk (passive safety violation)", meaning: app}')
    edit(spec / "monitors.yaml", 'title: "FSW App Running (Local)", meaning: app,',
         'title: "FSW App Running (Local)",')
    assert "polarity 'fault'" in errors_of(spec)


def test_a_link_channel_of_the_wrong_type_is_refused(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "monitors.yaml", "meaning: remote_shutdown}", "}")
    edit(spec / "monitors.yaml", 'title: "Time since last message from remote", meaning: since_remote}',
         'title: "Time since last message from remote", meaning: remote_shutdown}')
    text = errors_of(spec)
    assert "telemetry database writes as a bool" in text


def test_a_status_naming_an_undeclared_subsystem_is_refused(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "monitors.yaml", '  - {id: science, title: "Science instrument"}\n', "")
    text = errors_of(spec)
    assert "unknown subsystem (declare it under 'subsystems') 'science'" in text


def test_without_a_subsystems_list_there_is_no_link_subsystem(tmp_path):
    spec = copy(tmp_path)
    text = (spec / "monitors.yaml").read_text()
    start = text.index("subsystems:\n")
    end = text.index("statuses:\n")
    (spec / "monitors.yaml").write_text(text[:start] + text[end:])
    loaded = load_spec(spec)
    assert [s.id for s in loaded.subsystems] == ["prop", "isl", "science"]  # from the statuses
    assert loaded.facts.link_subsystem is None


def test_a_mode_named_by_its_meaning_has_it_implicitly_and_check_warns(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "modes.yaml", "    meaning: escape  #", "    #")
    loaded = load_spec(spec)
    assert loaded.facts.mode["escape"] == "escape"
    warned = [w for w in lint.warnings(loaded) if "only because of its id" in w.message]
    assert len(warned) == 1 and "mode 'escape'" in warned[0].message
    assert warned[0].location.file.endswith("modes.yaml") and warned[0].location.line > 0
    assert "meaning: escape" in warned[0].hint


def test_a_declared_meaning_wins_over_an_id_that_is_the_word(tmp_path):
    spec = copy(tmp_path)
    # the mode 'escape' loses its declaration, and 'safe' is declared to be Escape (nonsense,
    # but it shows the rule): no implicit meaning where one is declared
    edit(spec / "modes.yaml", "    meaning: escape  #", "    #")
    edit(spec / "modes.yaml", "    meaning: safe  #", "    meaning: escape  #")
    edit(spec / "modes.yaml", "    meaning: standby  #", "    meaning: safe  #")
    edit(spec / "modes.yaml", "  - id: preliminary_operations\n",
         "  - id: preliminary_operations\n    meaning: standby\n")
    f = load_spec(spec).facts
    assert f.mode["escape"] == "safe" and f.mode["safe"] == "standby"
    assert f.implicit == ()


def test_the_mirror_pairs_local_and_remote_statuses():
    # [FM] Table 4: FSW App / Maneuver Planning / Maneuver Execution, each (Local) and (Remote);
    # ISL Connected is one status both members read alike.
    f = load_spec(VISORS).facts
    pairs = {("fsw_app_local", "fsw_app_remote"), ("maneuver_planning_local", "maneuver_planning_remote"),
             ("maneuver_execution_local", "maneuver_execution_remote")}
    assert dict(f.mirror) == {**{a: b for a, b in pairs}, **{b: a for a, b in pairs}}
    assert "isl_connected" not in f.mirror


def test_without_mirror_declarations_statuses_pair_by_name_and_check_warns(tmp_path):
    spec = copy(tmp_path)
    text = (spec / "monitors.yaml").read_text()
    import re
    (spec / "monitors.yaml").write_text(re.sub(r", mirror: [a-z_]+", "", text))
    loaded = load_spec(spec)
    assert loaded.facts.mirror["fsw_app_local"] == "fsw_app_remote"
    warned = [w for w in lint.warnings(loaded) if "only because of their ids" in w.message]
    assert len(warned) == 3 and all("mirror:" in w.hint for w in warned)


def test_a_mirror_must_be_another_formation_status(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "monitors.yaml", "mirror: fsw_app_remote}", "mirror: collision_risk}")
    assert "must be another formation status" in errors_of(spec)


def test_reset_on_entry_names_any_mode_variable(tmp_path):
    # [FM]: the power-cycle counters reset on entry to ground-controlled; the spec's DECISION
    # resets its CAM flag there too - whatever the spec calls that variable.
    spec = copy(tmp_path)
    for name in ("modes.yaml", "regimes.yaml", "properties.yaml"):
        path = spec / name
        path.write_text(path.read_text().replace("cam_done", "cam_flown"))
    loaded = load_spec(spec)
    assert "cam_flown" in loaded.regime["ground_controlled"].reset_on_entry


def test_reset_on_entry_of_an_unknown_name_is_a_located_error(tmp_path):
    spec = copy(tmp_path)
    edit(spec / "regimes.yaml", "reset_on_entry: [power_cycle_counters, cam_done, episode_priority]",
         "reset_on_entry: [power_cycle_counters, cam_dne, episode_priority]")
    text = errors_of(spec)
    assert "resets 'cam_dne'" in text and f"{spec / 'regimes.yaml'}:" in text and "cam_done" in text


def test_the_transfer_target_variable_holds_mode_ids(tmp_path):
    # [CONOPS]: a Transfer heads for Science, or back to Standby
    assert dict(load_spec(VISORS).facts.variable) == {"transfer_target": "transfer_target"}
    spec = copy(tmp_path)
    edit(spec / "modes.yaml", "values: [science, standby], initial: science, meaning: transfer_target",
         "values: [science, elsewhere], initial: science, meaning: transfer_target")
    assert "its values must be mode ids" in errors_of(spec)
