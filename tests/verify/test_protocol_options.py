"""The role-switch protocol and the link are spec data: a test per option value.

For each option of ``roles.yaml`` ``role_switch`` (epochs, recv_switch, demote_before_promote,
accept_when, role_on_boot, regime_on_boot) and of ``assumptions.yaml`` ``link`` (capacity,
drop, delay, duplicate, reorder): the runtime behaves as the value says, the formation model
(the same member encoding over Z3, and its channel) does too, and the fuzzer's link, the
simulated ISL and the generated code honour it. The conformance check (runtime == encoding,
exhaustively over the control state) is run for every option value in
``test_conformance_for_every_option_value``.
"""
from __future__ import annotations

import dataclasses
import importlib.util
import json
import shutil

import numpy as np
import pytest
import z3

from visors_logic import load_spec
from visors_logic.runtime.messages import RoleSwitchCommand
from visors_logic.runtime.state import GroundCommand, StepInputs
from visors_logic.runtime.step import Runtime
from visors_logic.spec import expr as E
from visors_logic.spec import ir
from visors_logic.verify.conformance import check_conformance, with_role_switch
from visors_logic.verify.formation import FormationModel

ONLY_DROP = ir.Link(capacity=2, drop=True, delay=False, duplicate=False, reorder=False)


def with_link(spec: ir.Spec, **changes) -> ir.Spec:
    return dataclasses.replace(spec, link=dataclasses.replace(spec.link, **changes))


def healthy(spec) -> dict:
    return {s.id: s.polarity == "working" for s in spec.statuses}


def l2(spec, bits: str) -> dict:
    d = healthy(spec)
    d.update({name: c == "1" for name, c in zip(spec.fault_response.l2.inputs, bits)})
    return d


def member(rt: Runtime, role: str, regime: str = "autonomous_nominal", epoch: int = 1, **kw):
    base = rt.initial_state()
    return base.evolve(bus=rt.spec.bus.hosts_software, app_running=True, mode="standby", role=role,
                       regime=regime, epoch=epoch, **kw)


# ---------------------------------------------------------------- runtime, per option value

@pytest.mark.parametrize("epochs", [True, False])
def test_runtime_epochs(visors_spec, epochs):
    rt = Runtime(with_role_switch(visors_spec, epochs=epochs))
    s = member(rt, "passive", epoch=3)
    stale = RoleSwitchCommand("osc", 2)  # older than the receiver's epoch
    after, _ = rt.step(s, StepInputs(healthy(visors_spec), inbox=(stale,)), "dsc")
    assert after.role == ("passive" if epochs else "active")
    assert after.epoch == 3
    # The sender: with epochs the handover carries epoch + 1, without it no epoch changes.
    a = member(rt, "active", epoch=3)
    after, out = rt.step(a, StepInputs(l2(visors_spec, "1110111"), diagnosis_changed=True), "dsc")
    sent = [m for m in out.messages if isinstance(m, RoleSwitchCommand)]
    assert after.role == "passive" and len(sent) == 1
    assert sent[0].epoch == after.epoch == (4 if epochs else 3)
    # A ground role assignment moves the epoch only with epochs.
    g, _ = rt.step(member(rt, "passive", regime="ground_controlled", epoch=3),
                   StepInputs(healthy(visors_spec), ground=(GroundCommand("role", "active", 9),)), "dsc")
    assert g.epoch == (9 if epochs else 3)


@pytest.mark.parametrize("recv_switch", ["on_command", "self_promote"])
def test_runtime_recv_switch(visors_spec, recv_switch):
    """Row 11110--: the remote's planning fails; the passive's own row says recv_switch."""
    rt = Runtime(with_role_switch(visors_spec, recv_switch=recv_switch))
    s = member(rt, "passive")
    d = l2(visors_spec, "1111011")
    decision = rt.responder.decide(d, "passive", "autonomous_nominal", s.subsystem_on, s.power_cycles, -1,
                                   rt.guard_env(s, d))
    assert decision.role_response == "recv_switch"
    after, out = rt.step(s, StepInputs(d, diagnosis_changed=True), "dsc")
    assert after.role == ("active" if recv_switch == "self_promote" else "passive")
    assert after.epoch == (2 if recv_switch == "self_promote" else 1)
    assert not [m for m in out.messages if isinstance(m, RoleSwitchCommand)]
    # self-promotion still obeys accept_when: a passive that cannot plan does not promote.
    sick = dict(d, maneuver_planning_local=False)
    after, _ = rt.step(s, StepInputs(sick, diagnosis_changed=True), "dsc")
    assert after.role == "passive"


@pytest.mark.parametrize("demote_first", [True, False])
def test_runtime_demote_before_promote(visors_spec, demote_first):
    """Row 11101--: the active's planning fails, it hands over (send_switch)."""
    rt = Runtime(with_role_switch(visors_spec, demote_before_promote=demote_first))
    a = member(rt, "active")
    after, out = rt.step(a, StepInputs(l2(visors_spec, "1110111"), diagnosis_changed=True), "dsc")
    assert [m.epoch for m in out.messages if isinstance(m, RoleSwitchCommand)] == [2]
    if demote_first:
        assert (after.role, after.demote_pending) == ("passive", False)
    else:
        assert (after.role, after.demote_pending) == ("active", True)
        nxt, _ = rt.step(after, StepInputs(l2(visors_spec, "1110111")), "dsc")
        assert (nxt.role, nxt.demote_pending) == ("passive", False)


@pytest.mark.parametrize("accept", ["visors", "true"])
def test_runtime_accept_when(visors_spec, accept):
    spec = visors_spec if accept == "visors" else with_role_switch(visors_spec, accept_when=E.Const(True),
                                                                  accept_when_text="true")
    rt = Runtime(spec)
    s = member(rt, "passive", regime="ground_controlled")
    after, _ = rt.step(s, StepInputs(healthy(spec), inbox=(RoleSwitchCommand("osc", 5),)), "dsc")
    # The VISORS guard refuses a handover in the ground-controlled regime; 'true' accepts it.
    assert after.role == ("passive" if accept == "visors" else "active")


@pytest.mark.parametrize("role_on_boot,regime_on_boot", [("passive", "ground_controlled"),
                                                          ("active", "autonomous_nominal")])
def test_runtime_boot(visors_spec, role_on_boot, regime_on_boot):
    rt = Runtime(with_role_switch(visors_spec, role_on_boot=role_on_boot, regime_on_boot=regime_on_boot))
    down = rt.initial_state().evolve(bus="sun_point", app_running=False)
    up, _ = rt.step(down, StepInputs(healthy(visors_spec), ground=(GroundCommand("bus", "cmd_enter_frp"),)), "dsc")
    assert up.app_running and (up.role, up.regime) == (role_on_boot, regime_on_boot)


# ---------------------------------------------------------------- model = runtime, per option value

OPTION_VALUES = [
    {}, {"epochs": False}, {"recv_switch": "self_promote"}, {"demote_before_promote": False},
    {"accept_when": E.Const(True), "accept_when_text": "true"}, {"role_on_boot": "active"},
    {"regime_on_boot": "autonomous_nominal"},
]


@pytest.mark.parametrize("changes", OPTION_VALUES, ids=lambda c: ",".join(f"{k}={v}" for k, v in c.items()
                                                                          if k != "accept_when") or "visors")
def test_conformance_for_every_option_value(visors_spec, changes):
    """Every 397th control state, all inputs (the slow test below: every 61st)."""
    checked, mismatches = check_conformance(with_role_switch(visors_spec, **changes), limit=5, stride=397)
    assert checked > 1000
    assert not mismatches, "\n".join(str(m) for m in mismatches)


@pytest.mark.slow
@pytest.mark.parametrize("changes", OPTION_VALUES[1:], ids=lambda c: next(iter(c)))
def test_conformance_for_every_option_value_dense(visors_spec, changes):
    checked, mismatches = check_conformance(with_role_switch(visors_spec, **changes), limit=5, stride=61)
    assert checked > 8_000
    assert not mismatches, "\n".join(str(m) for m in mismatches)


@pytest.mark.parametrize("changes", OPTION_VALUES[1:], ids=lambda c: next(iter(c)))
def test_every_option_value_changes_the_model_and_the_runtime(visors_spec, changes):
    """Not vacuous: the runtime with the option against the encoding without it differ (and the
    other way round), so both read the option."""
    spec = with_role_switch(visors_spec, **changes)
    for runtime_spec, model_spec in ((spec, visors_spec), (visors_spec, spec)):
        _, mismatches = check_conformance(runtime_spec, limit=1, stride=31, model_spec=model_spec)
        assert mismatches, changes


# ---------------------------------------------------------------- the formation model

def reachable(spec: ir.Spec, goal, depth: int) -> bool:
    """BMC: can ``goal(model, frame)`` hold within ``depth`` steps, under all assumptions?"""
    m = FormationModel(spec)
    s = z3.Solver()
    frames = [m.frame(0)]
    s.add(m.init(frames[0]))
    for i in range(depth):
        f = frames[-1]
        m.add_inputs(f, i)
        g = m.frame(i + 1)
        s.add(m.trans(f, g)[0])
        s.add(*m.assumptions(f).values())
        frames.append(g)
    s.add(z3.Or(*[goal(m, f) for f in frames]))
    return s.check() == z3.sat


def both_active_in_autonomy(m, f):
    return z3.And(m.too_many_active(f), m.any_autonomous(f))


def test_model_epochs_false_with_a_duplicating_link_finds_both_active(visors_spec):
    assert reachable(with_role_switch(visors_spec, epochs=False), both_active_in_autonomy, 6)


def test_model_epochs_false_with_a_link_that_only_drops_is_safe_to_depth_6(visors_spec):
    spec = dataclasses.replace(with_role_switch(visors_spec, epochs=False), link=ONLY_DROP)
    assert not reachable(spec, both_active_in_autonomy, 6)


def test_model_epochs_true_with_a_duplicating_link_is_safe_to_depth_6(visors_spec):
    assert not reachable(visors_spec, both_active_in_autonomy, 6)


def test_model_self_promote_finds_both_active(visors_spec):
    assert reachable(with_role_switch(visors_spec, recv_switch="self_promote"), both_active_in_autonomy, 3)


@pytest.mark.parametrize("demote_first", [True, False])
def test_model_demote_before_promote_orders_the_handover(visors_spec, demote_first):
    """promote-before-demote is a real ordering difference in the model: a state with an active
    member whose own fresh handover is in flight exists only with demote_before_promote: false."""
    def active_with_handover_in_flight(m, f):
        a = m.enc.role_c(m.enc.active)
        return z3.Or(*[z3.And(f.members[x]["role"] == a, valid, epoch > f.members[1 - x]["epoch"])
                       for x in (0, 1) for valid, epoch, _ in f.channels[x]])
    spec = with_role_switch(visors_spec, demote_before_promote=demote_first)
    assert reachable(spec, active_with_handover_in_flight, 4) == (not demote_first)


@pytest.mark.parametrize("flag,valid,deliver,stay", [
    ("drop", True, False, False),       # lost
    ("delay", True, False, True),       # kept, not delivered
    ("duplicate", True, True, True),    # delivered and kept
])
@pytest.mark.parametrize("allowed", [True, False])
def test_model_link_flags_constrain_the_channel(visors_spec, flag, valid, deliver, stay, allowed):
    m = FormationModel(with_link(visors_spec, **{flag: allowed}))
    f = m.frame(0)
    m.add_inputs(f, 0)
    link = f.link[0]
    s = z3.Solver()
    s.add(*m.link_constraints(f.channels[0], link, z3.BoolVal(False)))
    (v0, _, _), (v1, _, _) = f.channels[0]
    s.add(v0 == valid, link["deliver"][0] == deliver, link["stay"][0] == stay, z3.Not(v1))
    assert (s.check() == z3.sat) == allowed


@pytest.mark.parametrize("allowed", [True, False])
def test_model_link_reorder(visors_spec, allowed):
    m = FormationModel(with_link(visors_spec, reorder=allowed))
    f = m.frame(0)
    m.add_inputs(f, 0)
    link = f.link[0]
    (v0, _, _), (v1, _, _) = f.channels[0]
    # the older message (slot 0) is delayed while the newer (slot 1) is delivered
    s = z3.Solver()
    s.add(*m.link_constraints(f.channels[0], link, z3.BoolVal(False)))
    s.add(v0, v1, z3.Not(link["deliver"][0]), link["stay"][0], link["deliver"][1], z3.Not(link["stay"][1]))
    assert (s.check() == z3.sat) == allowed
    # a new message placed below a kept one overtakes it
    s = z3.Solver()
    s.add(*m.link_constraints(f.channels[0], link, z3.BoolVal(True)))
    s.add(z3.Not(v0), v1, link["stay"][1], link["slot"] == 0)
    assert (s.check() == z3.sat) == allowed


@pytest.mark.parametrize("capacity", [1, 3])
def test_link_capacity_is_the_model_bound_and_the_prove_default(visors_spec, repo, tmp_path, capacity):
    assert FormationModel(with_link(visors_spec, capacity=capacity)).bound == capacity
    spec_dir = tmp_path / "spec"
    shutil.copytree(repo / "spec" / "visors", spec_dir)
    p = spec_dir / "assumptions.yaml"
    p.write_text(p.read_text(encoding="utf-8").replace("  capacity: 2\n", f"  capacity: {capacity}\n"),
                 encoding="utf-8")
    assert load_spec(spec_dir).link.capacity == capacity
    from visors_logic.cli import main

    out = tmp_path / "r.json"
    main(["prove", str(spec_dir), "--only", "l2.complete", "--format", "json", "--out", str(out)])
    assert json.loads(out.read_text())["options"]["bound"] == capacity


def test_loader_reads_the_options(repo):
    d = repo / "verification" / "designs"
    rs = load_spec(d / "promote_before_demote").role_switch
    assert rs.demote_before_promote is False and rs.epochs and rs.recv_switch == "on_command"
    assert load_spec(d / "recv_switch_self_promote").role_switch.recv_switch == "self_promote"
    spec = load_spec(d / "no_epochs_dropping_link")
    assert spec.role_switch.epochs is False
    assert (spec.link.capacity, spec.link.behaviours) == (2, ("drop",))
    visors = load_spec(repo / "spec" / "visors")
    assert visors.link.behaviours == ("drop", "delay", "duplicate", "reorder")
    assert (visors.role_switch.epochs, visors.role_switch.recv_switch,
            visors.role_switch.demote_before_promote) == (True, "on_command", True)


# ---------------------------------------------------------------- fuzz link and sim link

def test_fuzz_link_offers_only_the_allowed_behaviours(visors_spec):
    from visors_logic.fuzz.harness import Link, World, allowed_behaviours

    assert allowed_behaviours(visors_spec.link) == ("deliver", "drop", "delay", "duplicate", "reorder")
    spec = dataclasses.replace(visors_spec, link=ONLY_DROP)
    world = World(spec)
    assert world.behaviours == ("deliver", "drop")
    assert world.links["dsc"].role_bound == 2
    with pytest.raises(ValueError, match="not allowed"):
        world.set_link("dsc", "duplicate")
    assert World(with_link(visors_spec, capacity=3)).links["osc"].role_bound == 3
    # A link that may not drop never loses a control message to a full link.
    link = Link(2, 4, ir.Link(capacity=2, drop=False))
    link.behaviour = "delay"
    link.push(RoleSwitchCommand("dsc", 1))
    got = link.transfer()
    link.push(RoleSwitchCommand("dsc", 2))
    got += link.transfer()
    assert [m.epoch for m in got] == [1] and link.lost == 0
    link.behaviour = "deliver"
    assert [m.epoch for m in link.transfer()] == [2]


def test_sim_link_honours_the_spec(visors_spec):
    from visors_logic.sim.link import Link, LinkConfig, LinkConfigError

    rng = np.random.default_rng(0)
    with pytest.raises(LinkConfigError, match="may not delay"):
        Link(LinkConfig(latency_s=3.0), ("dsc", "osc"), rng, allowed=ONLY_DROP)
    with pytest.raises(LinkConfigError, match="neither|do neither"):
        Link(LinkConfig(loss_probability=0.5), ("dsc", "osc"), rng,
             allowed=ir.Link(drop=False, delay=False))
    # may not drop, may delay: a message sent into a blackout arrives after it, not lost
    link = Link(LinkConfig(outages=[(0.0, 5.0)]), ("dsc", "osc"), rng, allowed=ir.Link(drop=False))
    link.send(1.0, "dsc", "osc", [RoleSwitchCommand("dsc", 1)], True)
    assert [link.receive(t, "osc", True) for t in (2.0, 3.0, 4.0)] == [[], [], []]
    assert [m.epoch for m in link.receive(5.0, "osc", True)] == [1]
    assert link.lost["dsc"] == 0
    # may drop: the same message is lost; and a role message beyond the capacity is lost
    link = Link(LinkConfig(outages=[(0.0, 5.0)]), ("dsc", "osc"), rng, allowed=ir.Link())
    link.send(1.0, "dsc", "osc", [RoleSwitchCommand("dsc", 1)], True)
    assert link.lost["dsc"] == 1
    link = Link(LinkConfig(latency_s=5.0), ("dsc", "osc"), rng, allowed=ir.Link(capacity=1))
    link.send(1.0, "dsc", "osc", [RoleSwitchCommand("dsc", 1), RoleSwitchCommand("dsc", 2)], True)
    assert link.lost["dsc"] == 1


# ---------------------------------------------------------------- generated code

@pytest.mark.parametrize("changes", [{}, {"epochs": False}, {"recv_switch": "self_promote"}],
                         ids=["visors", "epochs=False", "self_promote"])
def test_generated_python_honours_the_protocol(visors_spec, tmp_path, changes):
    from visors_logic.codegen.generate import generate

    spec = with_role_switch(visors_spec, **changes)
    if getattr(spec, "properties", None):
        spec = dataclasses.replace(spec, properties=())  # not a code generator feature
    generate(spec, tmp_path, backends=("python",), svg=False)
    path = next(tmp_path.rglob("*_tables.py"))
    mod_spec = importlib.util.spec_from_file_location(f"gen_{abs(hash(str(changes)))}", path)
    gen = importlib.util.module_from_spec(mod_spec)
    mod_spec.loader.exec_module(gen)
    rt = Runtime(spec)
    st = healthy(spec)
    variables = rt.variables_initial
    for regime in spec.regime_ids:
        for role in spec.role_ids:
            env = rt.modes.env("standby", role, regime, variables, st)
            allowed = bool(rt.accept_guard(env))
            for msg, own in ((1, 0), (0, 0), (0, 1)):
                want = (msg > own or not spec.role_switch.epochs) and allowed
                assert gen.role_switch_accepted(msg, own, "standby", role, regime, variables, st) == want
            want = spec.role_switch.recv_switch == "self_promote" and role == "passive" and allowed
            assert gen.recv_switch_promotes("recv_switch", "standby", role, regime, variables, st) == want
    assert (gen.ROLE_SWITCH_EPOCHS, gen.RECV_SWITCH, gen.DEMOTE_BEFORE_PROMOTE) == (
        spec.role_switch.epochs, spec.role_switch.recv_switch, spec.role_switch.demote_before_promote)


def test_loader_refuses_an_initial_epoch_without_epochs(repo, tmp_path):
    from visors_logic.spec.errors import SpecError

    spec_dir = tmp_path / "spec"
    shutil.copytree(repo / "verification" / "designs" / "no_epochs_dropping_link", spec_dir)
    p = spec_dir / "roles.yaml"
    text = p.read_text(encoding="utf-8").replace("  epoch_initial: 0\n", "  epoch_initial: 3\n")
    p.write_text(text, encoding="utf-8")
    with pytest.raises(SpecError) as info:
        load_spec(spec_dir)
    line = text.splitlines().index("  epoch_initial: 3") + 1
    rendered = info.value.render()
    assert f"roles.yaml:{line}:" in rendered and "epochs: false" in rendered
    assert "fix: set epoch_initial: 0, or epochs: true" in rendered


@pytest.mark.parametrize("changes", [{"epochs": False}, {"recv_switch": "self_promote"}],
                         ids=["epochs=False", "self_promote"])
def test_generated_c_honours_the_protocol(visors_spec, tmp_path, changes):
    import ctypes

    from tests.codegen.helpers import CLib, compile_c, header_defines
    from visors_logic.codegen.generate import generate
    from visors_logic.codegen.model import ROLE_RESPONSES, Model

    if not shutil.which("gcc"):
        pytest.skip("gcc is not installed")
    spec = with_role_switch(visors_spec, **changes)
    if getattr(spec, "properties", None):
        spec = dataclasses.replace(spec, properties=())
    generate(spec, tmp_path / "gen", backends=("c",), svg=False)
    source = next((tmp_path / "gen").rglob("*.c"))
    defines = header_defines(next((tmp_path / "gen").rglob("*.h")).read_text())
    assert defines["VISORS_ROLE_SWITCH_EPOCHS"] == int(spec.role_switch.epochs)
    assert defines["VISORS_RECV_SWITCH_SELF_PROMOTE"] == int(spec.role_switch.recv_switch == "self_promote")
    model = Model(spec)
    c = CLib(compile_c([source], tmp_path / "lib.so"), model)
    promotes = c.lib.visors_recv_switch_promotes
    promotes.restype = ctypes.c_bool
    rt = Runtime(spec)
    st = healthy(spec)
    variables = rt.variables_initial
    for regime in spec.regime_ids:
        for role in spec.role_ids:
            allowed = bool(rt.accept_guard(rt.modes.env("standby", role, regime, variables, st)))
            for msg, own in ((1, 0), (0, 1)):
                want = (msg > own or not spec.role_switch.epochs) and allowed
                assert c.role_accepted(msg, own, "standby", role, regime, variables, st) == want
            c.encode_vars(variables)
            c.set_statuses(st)
            got = promotes(ctypes.c_uint8(ROLE_RESPONSES.index("recv_switch")), ctypes.c_uint8(c.mode_index["standby"]),
                           ctypes.c_uint8(c.role_index[role]), ctypes.c_uint8(c.regime_index[regime]),
                           c.vars, c.statuses)
            assert got == (spec.role_switch.recv_switch == "self_promote" and role == "passive" and allowed)


@pytest.mark.slow
@pytest.mark.parametrize("design", ["no_epochs_duplicating_link", "recv_switch_self_promote"])
def test_design_counterexample_replays_on_the_runtime(repo, design):
    """prove's both-active counterexample of each unsafe design is a real behaviour of the
    runtime: Runtime.step driven by its inputs ends with both members active."""
    from visors_logic.verify.prove import Options, Prover, select
    from visors_logic.verify.replay import replay

    spec = load_spec(repo / "verification" / "designs" / design)
    prover = Prover(spec, Options(assumption_checks=False))
    (r,) = prover.run(select(["formation.never_both_active"], prover.catalogue))
    assert r.status == "violated", (r.status, r.method)
    rep = replay(spec, r.counterexample)
    assert rep.reproduced, rep.mismatches
    last = rep.states[r.counterexample["failing_step"]]
    assert [s.role for s in last] == ["active", "active"]
