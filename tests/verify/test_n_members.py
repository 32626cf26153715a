"""Formations of N members (issue 12, items 1-2): specs, the per-pair role protocol, proofs.

What is held here comes from the papers, not from the code under test:

* [FM] Table 2 principle 5: "Only a currently active spacecraft can delegate its role to a
  currently passive spacecraft ... This mechanism prevents too many spacecraft maneuvering
  concurrently". So with at most K roles assigned by the ground, never more than K members
  are active in autonomy (true, must come out proved) - and "fewer than K" or "this member is
  never active" are false (the ground assigns K roles; handovers move them) and must come out
  violated, with a counterexample.
* [FM] Figure 6: every member keeps the latest diagnosis of each remote, so any two members
  form a pair the L2 table can act on: a handover between two reflectors (no hub involved)
  must be reachable.
* [FM] "The active spacecraft must demote its role to passive before promoting the remote":
  a passive member promoting itself on its own row (``recv_switch: self_promote``) breaks the
  bound with three members too.
"""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from visors_logic.errors import SpecError
from visors_logic.spec.load import load_spec
from visors_logic.verify.formation import FormationModel
from visors_logic.verify.prove import Options, Prover, select

from spec_helpers import copy_spec_dir

REPO = Path(__file__).resolve().parents[2]
HUB3 = REPO / "spec" / "hub3"
HUB4 = REPO / "spec" / "hub4"
VISORS = REPO / "spec" / "visors"
CONOPS = REPO / "spec" / "visors_conops2022"


def _copy(tmp_path: Path, source: Path, name: str = "spec") -> Path:
    return copy_spec_dir(source, tmp_path / name)


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text, (old, path)
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def _with_properties(spec: Path, entries) -> Path:
    doc = yaml.safe_load((spec / "properties.yaml").read_text())
    for ident, kind, text in entries:
        doc["properties"].append({"id": ident, "text": f"deliberately {ident}", kind: text})
    (spec / "properties.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))
    return spec


def _refusal(spec: Path) -> str:
    """The located errors load_spec gives ``spec`` (it must refuse it)."""
    with pytest.raises(SpecError) as exc:
        load_spec(spec)
    return str(exc.value)


def _line(path: Path, needle: str) -> int:
    for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if needle in line:
            return i
    raise AssertionError(needle)


# ---------------------------------------------------------------- specs

def test_the_hub_specs_declare_their_members_and_bound():
    three, four, visors = load_spec(HUB3), load_spec(HUB4), load_spec(VISORS)
    assert [s.id for s in three.spacecraft] == ["hub", "r1", "r2"]
    assert [s.id for s in four.spacecraft] == ["hub", "r1", "r2", "r3"]
    assert (three.role_switch.max_active, four.role_switch.max_active) == (1, 2)
    # spec/visors declares no max_active: one active member, as [FM] principle 5 says
    assert visors.role_switch.max_active == 1 and len(visors.spacecraft) == 2
    # a combination is every order of the members: 3 orders of (active, passive, passive)
    nominal = {r.id: r for r in three.regimes}["autonomous_nominal"]
    assert nominal.allowed_roles == {("active", "passive", "passive"), ("passive", "active", "passive"),
                                     ("passive", "passive", "active")}


def test_max_active_must_bound_something(tmp_path):
    spec = _copy(tmp_path, HUB3)
    _edit(spec / "roles.yaml", "  max_active: 1", "  max_active: 3")
    text = _refusal(spec)
    assert f"roles.yaml:{_line(spec / 'roles.yaml', 'max_active: 3')}" in text
    assert "at most 2" in text


def test_allowed_roles_give_one_role_per_spacecraft(tmp_path):
    spec = _copy(tmp_path, HUB3)
    _edit(spec / "regimes.yaml", "    allowed_roles: [[active, passive, passive]]",
          "    allowed_roles: [[active, passive]]")
    text = _refusal(spec)
    assert "2 roles for 3 spacecraft" in text
    assert f"regimes.yaml:{_line(spec / 'regimes.yaml', 'allowed_roles: [[active, passive]]')}" in text


def test_the_two_member_auto_switch_is_refused_with_three_members(tmp_path):
    spec = _copy(tmp_path, CONOPS)
    mission = (spec / "mission.yaml").read_text()
    last = [line for line in mission.splitlines() if line.strip().startswith("- {id: osc")][0]
    _edit(spec / "mission.yaml", last, last + "\n  - {id: third}")
    text = _refusal(spec)
    assert "auto_switch is the two-spacecraft chief auto-switch" in text
    # located at the auto_switch block (its mapping starts on the line after the key)
    assert f"fault_response.yaml:{_line(spec / 'fault_response.yaml', 'auto_switch:') + 1}:" in text


def test_member_ids_may_not_shadow_the_formation_observables(tmp_path):
    spec = _copy(tmp_path, HUB3)
    _edit(spec / "mission.yaml", "{id: r2,", "{id: formation,")
    assert "'formation' is reserved" in _refusal(spec)


def test_the_link_has_a_channel_per_ordered_pair():
    m = FormationModel(load_spec(HUB4))
    assert sorted(m.directions) == sorted((x, y) for x in range(4) for y in range(4) if x != y)
    assert all(len(m.into(y)) == 3 for y in range(4))
    assert m.remotes[2] == (0, 1, 3)


# ---------------------------------------------------------------- proofs

@pytest.mark.slow
def test_hub3_proves_the_bound_and_refutes_false_properties(tmp_path):
    spec = _with_properties(_copy(tmp_path, HUB3), [
        # the ground's K roles exist in autonomy: "no member active" is false
        ("false.no_active_in_autonomy", "always", "formation.autonomous > 0 implies formation.active == 0"),
        # roles are interchangeable: the hub can be the active member
        ("false.hub_never_active", "always", "hub.role != 'active'"),
        # a handover between the two reflectors: nothing from the hub in flight to r2, so a
        # promotion of r2 in autonomy can only be r1's handover
        ("false.no_reflector_handover", "step",
         "(r2.role == 'passive' and r2.autonomous and link.hub_to_r2.in_flight == 0"
         " and r2.ground_command == 'none') implies next(r2.role) != 'active'"),
    ])
    prover = Prover(load_spec(spec), Options(assumption_checks=False, vacuity=False, bmc_depth=8))
    results = {r.name: r for r in prover.run(select(None, prover.catalogue))}
    for name in ("formation.at_most_max_active", "formation.never_two_maneuvering",
                 "regimes.offnominal_roles", "modes.single_cam_per_episode"):
        assert results[name].status == "proved", results[name]
    for name in ("false.no_active_in_autonomy", "false.hub_never_active", "false.no_reflector_handover"):
        assert results[name].status == "violated", results[name]
    # the reflector handover's counterexample: r2 takes r1's handover on the r1 -> r2 direction
    cex = results["false.no_reflector_handover"].counterexample
    assert cex["members"] == ["hub", "r1", "r2"]
    k = cex["failing_step"]
    assert {m["id"]: m["role"] for m in cex["steps"][k + 1]["members"]}["r2"] == "active"
    [r2_in] = [e for e in cex["steps"][k]["inputs"] if e["id"] == "r2"]
    assert {d["from"] for d in r2_in["delivered"]} == {"r1"}
    # each step lists every direction once, named by sender and receiver
    assert {(lk["from"], lk["to"]) for lk in cex["steps"][0]["links"]} == {
        (a, b) for a in ("hub", "r1", "r2") for b in ("hub", "r1", "r2") if a != b}


@pytest.mark.slow
def test_hub4_allows_two_active_and_no_more(tmp_path):
    spec = _with_properties(_copy(tmp_path, HUB4), [
        ("false.one_active_in_autonomy", "always", "formation.autonomous > 0 implies formation.active <= 1"),
    ])
    prover = Prover(load_spec(spec), Options(assumption_checks=False, vacuity=False, bmc_depth=4))
    results = {r.name: r for r in prover.run(select(["formation", "false"], prover.catalogue))}
    assert results["formation.at_most_max_active"].status == "proved", results["formation.at_most_max_active"]
    assert results["false.one_active_in_autonomy"].status == "violated"


# ---------------------------------------------------------------- the runtime, per pair

def _healthy(spec) -> dict[str, bool]:
    return {s.id: s.polarity == "working" for s in spec.statuses}


def test_a_handover_goes_to_the_pair_the_fr_call_was_about():
    """[FM] Figure 13 row 11101--: the active member's maneuver planning fails while its peer's
    works: the active sends the switch. With three members it goes to that peer only."""
    from visors_logic.runtime.messages import RoleSwitchCommand
    from visors_logic.runtime.state import StepInputs
    from visors_logic.runtime.step import Runtime

    spec = load_spec(HUB3)
    rt = Runtime(spec)
    base = rt.initial_state().evolve(bus=spec.bus.hosts_software, app_running=True, mode="science",
                                     regime="autonomous_nominal", commissioned=True, epoch=4)
    r1 = base.evolve(role="active")
    statuses = _healthy(spec)
    statuses["maneuver_planning_local"] = False  # r1's own planning fails; r2's (remote) works
    r1_after, out = rt.step(r1, StepInputs(statuses, diagnosis_changed=True, peer="r2"), sender="r1")
    [msg] = [m for m in out.messages if isinstance(m, RoleSwitchCommand)]
    assert (msg.sender, msg.to, msg.epoch) == ("r1", "r2", 5)
    assert r1_after.role == "passive"  # demoted before promoting (principle 5)
    # the addressee accepts it; the third member ignores a handover that is not its own
    hub_after, _ = rt.step(base, StepInputs(_healthy(spec), inbox=(msg,)), sender="hub")
    r2_after, _ = rt.step(base, StepInputs(_healthy(spec), inbox=(msg,)), sender="r2")
    assert (hub_after.role, hub_after.epoch) == ("passive", 4)
    assert (r2_after.role, r2_after.epoch) == ("active", 5)


# ---------------------------------------------------------------- symmetry reduction

def _kept(spec_dir: Path, symmetry: bool) -> set[str]:
    from visors_logic.verify import engine

    old = engine.SYMMETRY
    engine.SYMMETRY = symmetry
    try:
        prover = Prover(load_spec(spec_dir), Options(assumption_checks=False, vacuity=False))
        return set(prover.houdini(prover.model.assumption_ids).kept)
    finally:
        engine.SYMMETRY = old


@pytest.mark.parametrize("spec_dir", [VISORS, CONOPS, pytest.param(HUB3, marks=pytest.mark.slow)],
                         ids=lambda p: p.name)
def test_symmetry_reduction_keeps_the_same_lemmas(spec_dir):
    """Houdini over orbits of identical members keeps what plain Houdini keeps (it may keep
    more - its candidate set is closed under the permutations - but on these specs it is the
    same set), with fewer queries."""
    assert _kept(spec_dir, True) == _kept(spec_dir, False)


@pytest.mark.parametrize("symmetry", [True, False])
def test_an_asymmetric_property_is_proved_or_refuted_alike(tmp_path, symmetry):
    """A property about one member is not its own image: the reduction adds its images (the
    same property of the other member) to the premise, and the verdicts do not change."""
    from visors_logic.verify import engine

    spec = _with_properties(_copy(tmp_path, VISORS), [
        ("asym.dsc_single_cam", "always", "dsc.cams <= 1"),         # true: one CAM per episode
        ("asym.dsc_never_active", "always", "dsc.role != 'active'"),  # false: the ground sets roles
    ])
    old = engine.SYMMETRY
    engine.SYMMETRY = symmetry
    try:
        prover = Prover(load_spec(spec), Options(assumption_checks=False, vacuity=False, bmc_depth=4))
        results = {r.name: r for r in prover.run(select(["asym"], prover.catalogue))}
        h = prover.houdini(prover.model.assumption_ids)
    finally:
        engine.SYMMETRY = old
    assert results["asym.dsc_single_cam"].status == "proved"
    assert results["asym.dsc_never_active"].status == "violated"
    # the image of the true one (osc's) joins the premise only under the reduction
    assert bool(h.images) == symmetry


@pytest.mark.slow
@pytest.mark.parametrize("old,new", [
    # [FM] principle 5: a passive member promotes only on the active one's handover; one that
    # promotes on its own table row while the remote has not demoted makes two active
    ("  recv_switch: on_command", "  recv_switch: self_promote"),
    # a handover sent to every remote: two passive members that both accept it both promote
    # (principle 5 moves one role to one spacecraft); with two members it is the same protocol
    ("  handover: addressed", "  handover: broadcast"),
], ids=["self_promote", "broadcast"])
def test_a_design_that_puts_two_roles_in_play_with_three_members(tmp_path, old, new):
    spec = _copy(tmp_path, HUB3)
    _edit(spec / "roles.yaml", old, new)
    prover = Prover(load_spec(spec), Options(engines=(), assumption_checks=False, vacuity=False, bmc_depth=6))
    [result] = prover.run(select(["formation.at_most_max_active"], prover.catalogue))
    assert result.status == "violated", result
    final = result.counterexample["steps"][-1]["members"]
    assert sum(m["role"] == "active" for m in final) == 2


def test_a_broadcast_handover_is_the_same_protocol_for_two_members(tmp_path):
    spec = _copy(tmp_path, VISORS)
    _edit(spec / "roles.yaml", "  demote_before_promote: true", "  demote_before_promote: true\n  handover: broadcast")
    prover = Prover(load_spec(spec), Options(assumption_checks=False, vacuity=False))
    [result] = prover.run(select(["formation.never_both_active"], prover.catalogue))
    assert result.status == "proved", result


def test_three_agents_hand_the_role_to_one_healthy_member():
    """Three agents over a perfect link: the active reflector's guidance stops planning ([FM]
    Figure 13 row 11101--: the active member that lost a capability its peer has sends the
    switch). The role goes to one healthy member; never two active; the third stays passive."""
    from visors_logic.runtime.agent import Agent
    from visors_logic.runtime.step import Runtime

    spec = load_spec(HUB3)
    rt = Runtime(spec)
    ids = [s.id for s in spec.spacecraft]
    base = rt.initial_state().evolve(bus=spec.bus.hosts_software, app_running=True, mode="science",
                                     regime="autonomous_nominal", commissioned=True, epoch=4)
    agents = {x: Agent(rt, x, base.evolve(role="active" if x == "r1" else "passive")) for x in ids}
    pending: dict[str, list] = {x: [] for x in ids}
    for t in range(200):
        outs = {x: agents[x].tick(float(t), {"planner_ok": not (x == "r1" and t >= 10)}, inbox=pending[x])
                for x in ids}
        pending = {x: [m for y in ids if y != x for m in outs[y].messages] for x in ids}
        assert sum(a.state.role == "active" for a in agents.values()) <= 1, t
    roles = {x: a.state.role for x, a in agents.items()}
    # r1's pairs are (hub, r2) in mission order; its first changed pair sends the handover
    assert roles == {"hub": "active", "r1": "passive", "r2": "passive"}
    assert agents["hub"].state.epoch == 5 and agents["r2"].state.epoch == 4
    assert {a.state.regime for a in agents.values()} >= {"autonomous_offnominal"}


def test_handovers_from_two_senders_in_one_cycle_do_not_depend_on_their_order():
    """With more than two members role messages of one cycle come from several senders in an
    order no member controls; the member takes the freshest, whatever the order."""
    from visors_logic.runtime.messages import RoleSwitchCommand
    from visors_logic.runtime.state import StepInputs
    from visors_logic.runtime.step import Runtime

    spec = load_spec(HUB3)
    rt = Runtime(spec)
    r2 = rt.initial_state().evolve(bus=spec.bus.hosts_software, app_running=True, mode="science",
                                   regime="autonomous_offnominal", commissioned=True, epoch=4)
    older, newer = RoleSwitchCommand("hub", 5, to="r2"), RoleSwitchCommand("r1", 7, to="r2")
    one, _ = rt.step(r2, StepInputs(_healthy(spec), inbox=(older, newer)), sender="r2")
    other, _ = rt.step(r2, StepInputs(_healthy(spec), inbox=(newer, older)), sender="r2")
    assert one == other
    assert (one.role, one.epoch) == ("active", 7)


# ---------------------------------------------------------------- extends

def test_a_spec_extends_another_ones_files(tmp_path):
    """spec/hub3 takes spec/visors's bus, modes, monitors and fault_response as they are."""
    three, visors = load_spec(HUB3), load_spec(VISORS)
    assert three.fault_response == visors.fault_response and three.monitors == visors.monitors
    assert three.mode_transitions == visors.mode_transitions and three.bus == visors.bus
    # a kind both extended and present here: a located error
    spec = _copy(tmp_path, HUB3)
    (spec / "bus.yaml").write_text((VISORS / "bus.yaml").read_text())
    text = _refusal(spec)
    assert "bus is both extended and in this directory" in text
    assert f"mission.yaml:{_line(spec / 'mission.yaml', 'files: [bus')}" in text


def test_an_extended_spec_must_be_valid_and_must_not_extend_in_turn(tmp_path):
    base = _copy(tmp_path, HUB3, "base")  # itself extends spec/visors
    spec = _copy(tmp_path, HUB3, "top")
    _edit(spec / "mission.yaml", f"spec: {(HUB3 / '../visors').resolve()}", f"spec: {base}")
    text = _refusal(spec)
    assert "is not valid" in text and "extends another one in turn" in text
