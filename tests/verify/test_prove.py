"""visors-logic prove on the VISORS spec and on a spec with a real safety flaw."""
import json
import shutil
import xml.etree.ElementTree as ET

import pytest
import yaml

from visors_logic.cli import main

NAMES = {"l2.complete", "l2.deterministic", "l2.role_wellformed", "l2.congruent",
         "formation.never_both_active", "formation.never_both_maneuvering",
         "modes.safe_exit_by_command_or_escape", "modes.single_cam_per_episode",
         "modes.no_autonomous_in_ground_regime", "bus.no_autonomous_into_frp", "fr.one_level_per_call",
         "fr.l3_preempts", "fr.power_cycle_bounded", "regimes.offnominal_roles",
         "modes.cam_flown_when_needed", "modes.safe_response_executed", "modes.escape_returns_to_safe",
         "modes.science_only_from_transfer", "fr.no_handover_without_link"}


@pytest.fixture(scope="module")
def visors_report(tmp_path_factory, repo):
    out = tmp_path_factory.mktemp("prove") / "visors.json"
    code = main([str(repo / "spec" / "visors"), "--format", "json", "--out", str(out)][:0] +
                ["prove", str(repo / "spec" / "visors"), "--format", "json", "--out", str(out)])
    return code, json.loads(out.read_text())


def test_visors_all_proved(visors_report):
    code, doc = visors_report
    assert code == 0
    by_name = {p["name"]: p for p in doc["properties"]}
    assert NAMES <= set(by_name)
    for p in doc["properties"]:
        assert p["status"] == "proved", p
        assert {"name", "status", "method", "depth", "seconds", "assumptions", "counterexample"} <= set(p)
    assert doc["summary"]["proved"] == len(doc["properties"])


def test_formation_proofs_are_for_all_depths(visors_report):
    _, doc = visors_report
    p = {p["name"]: p for p in doc["properties"]}["formation.never_both_active"]
    assert "induction" in p["method"] and p["depth"] is None


def test_needed_assumptions_have_counterexamples(visors_report):
    _, doc = visors_report
    p = {p["name"]: p for p in doc["properties"]}["formation.never_both_active"]
    assert p["assumptions"], "the formation proof must name the ground assumptions it used"
    for check in p["assumption_checks"]:
        if check["dropped"] in p["assumptions"]:
            assert check["result"] == "violated"
            last = check["counterexample"]["steps"][-1]["members"]
            assert all(m["role"] == "active" for m in last)


def flawed_spec(tmp_path, repo):
    """Reboot straight into autonomy as active: the classic 'resume the old role' bug."""
    spec = tmp_path / "flawed"
    shutil.copytree(repo / "spec" / "visors", spec)
    roles = spec / "roles.yaml"
    text = roles.read_text().replace("role_on_boot: passive", "role_on_boot: active")
    text = text.replace("regime_on_boot: ground_controlled", "regime_on_boot: autonomous_nominal")
    roles.write_text(text)
    return spec


def test_flawed_spec_gives_a_counterexample(tmp_path, repo, capsys):
    spec = flawed_spec(tmp_path, repo)
    cex_dir = tmp_path / "cex"
    code = main(["prove", str(spec), "--only", "formation.never_both_active", "--format", "json",
                 "--save-counterexamples", str(cex_dir)])
    doc = json.loads(capsys.readouterr().out)
    assert code == 1
    prop = doc["properties"][0]
    assert prop["status"] == "violated" and prop["method"] == "bmc"
    steps = prop["counterexample"]["steps"]
    final = steps[prop["counterexample"]["failing_step"]]["members"]
    assert [m["role"] for m in final] == ["active", "active"]
    scenario = yaml.safe_load(next(cex_dir.glob("*.yaml")).read_text())
    assert scenario["kind"] == "scenario" and scenario["property"] == "formation.never_both_active"
    assert scenario["replay"]


def test_text_report_shows_the_step_table(tmp_path, repo, capsys):
    spec = flawed_spec(tmp_path, repo)
    code = main(["prove", str(spec), "--only", "formation.never_both_active"])
    out = capsys.readouterr().out
    assert code == 1
    assert "VIOLATED" in out and "step" in out and "regime" in out and "in flight" in out


def test_junit(tmp_path, repo):
    out = tmp_path / "r.xml"
    assert main(["prove", str(repo / "spec" / "visors"), "--only", "l2", "--format", "junit",
                 "--out", str(out)]) == 0
    root = ET.parse(out).getroot()  # <testsuites> holding one <testsuite> (visors_logic/junit.py)
    suite = root.find("testsuite")
    assert root.tag == "testsuites" and suite is not None
    assert suite.get("failures") == "0" and int(suite.get("tests")) == 4


def test_exit_codes(tmp_path, repo, capsys):
    assert main(["prove", str(tmp_path / "missing")]) == 2
    assert main(["prove", str(repo / "spec" / "visors"), "--only", "no.such.property"]) == 2
    assert "unknown property" in capsys.readouterr().err


def mutated(tmp_path, repo, file, old, new):
    spec = tmp_path / "m"
    shutil.copytree(repo / "spec" / "visors", spec)
    path = spec / file
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return spec


@pytest.mark.parametrize("file,old,new,prop", [
    # A GNC event that leads into Escape is a second, uncounted CAM per episode.
    ("modes.yaml", "  - id: arrive_science\n    from: transfer\n    to: science",
     "  - id: arrive_science\n    from: transfer\n    to: escape", "modes.single_cam_per_episode"),
    # Safe -> Escape on a Switch to Safe response: a CAM without any collision risk.
    ("modes.yaml", "{id: escape_from_safe, from: safe, to: escape, trigger: fr_escape,",
     "{id: escape_from_safe, from: safe, to: escape, trigger: fr_switch_to_safe,",
     "modes.safe_exit_by_command_or_escape"),
    # Revert to Standby that lands in Science: moving closer while handling a fault.
    ("modes.yaml", "  - id: arrive_standby\n    from: transfer\n    to: standby",
     "  - id: arrive_standby\n    from: transfer\n    to: science", "modes.science_only_from_transfer"),
    # The L3 escape no longer reachable (Escape is entered only from Safe, and Safe -> Escape
    # now stays in Safe): collision risk without a CAM.
    ("modes.yaml", "{id: escape_from_safe, from: safe, to: escape,",
     "{id: escape_from_safe, from: safe, to: safe,", "modes.cam_flown_when_needed"),
    # Switch to Safe from Standby that stays in Standby: a fault answered without the response.
    ("modes.yaml", "{id: safe_from_standby, from: standby, to: safe, trigger: fr_switch_to_safe,",
     "{id: safe_from_standby, from: standby, to: standby, trigger: fr_switch_to_safe,",
     "modes.safe_response_executed"),
    # L1 deconflicted before L3: a collision risk with a subsystem error answered at L1.
    ("fault_response.yaml", "order: [L3, L1, L2]", "order: [L1, L3, L2]", "fr.l3_preempts"),
    # Row 2 (link lost) hands over the role: principle 2.
    ("fault_response.yaml", '{when: "10-----", if_active: no_switch,',
     '{when: "10-----", if_active: send_switch,', "fr.no_handover_without_link"),
])
def test_unsafe_edits_are_caught(tmp_path, repo, capsys, file, old, new, prop):
    spec = mutated(tmp_path, repo, file, old, new)
    code = main(["prove", str(spec), "--only", prop, "--no-assumption-checks", "--format", "json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 1
    assert doc["properties"][0]["status"] == "violated", doc["properties"][0]


def test_a_level_that_answers_another_level_s_response_is_caught(repo, monkeypatch):
    """fr.one_level_per_call through the prover (no spec edit can break it: the schema keeps
    each response to its level), so the definition's L1 is made to switch roles too."""
    from visors_logic import load_spec
    from visors_logic.semantics.member import MemberEncoding
    from visors_logic.verify.prove import Prover, select

    real = MemberEncoding._level

    def sloppy(self, level, *args, **kw):
        dec, applies = real(self, level, *args, **kw)
        if level == "L1":
            dec = dict(dec, role_resp=self.ops.ite(applies, self.rresp("send_switch"), dec["role_resp"]))
        return dec, applies

    monkeypatch.setattr(MemberEncoding, "_level", sloppy)
    spec = load_spec(repo / "spec" / "visors")
    prover = Prover(spec)
    results = prover.run(select(["fr.one_level_per_call"], prover.catalogue))
    assert [r.status for r in results] == ["violated"], results
