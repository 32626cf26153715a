"""fuzz and prove share a property's definition (ISSUE 8 item 5): fr.power_cycle_bounded is
one function (verify.properties) that prove evaluates on Z3 frames and the fuzzer on the
running agents' states.

[FM] Fault Response Implementation: "a subsystem is never power cycled more than a few times";
the limit is fault_response.yaml ``power_cycle_limit``.
"""
from __future__ import annotations

import z3

from visors_logic.fuzz.harness import World
from visors_logic.fuzz.properties import Checker, catalogue, select
from visors_logic.verify.formation import FormationModel
from visors_logic.verify.properties import BY_NAME as PROVE


def _world(spec):
    w = World(spec)
    w.checker = Checker(spec, w.runtime, select(["fr.power_cycle_bounded"], spec))
    return w


def test_the_fuzzer_flags_a_count_over_the_limit_by_prove_s_definition(spec):
    limit = spec.fault_response.l1.power_cycle_limit
    n = len(spec.fault_response.l1.subsystems)
    w = _world(spec)
    assert not w.checker.check_state(w)
    x = w.ids[0]
    w.agents[x].state = w.state(x).evolve(power_cycles=(limit,) * n)
    assert not w.checker.check_state(w)            # at the limit: allowed
    w.agents[x].state = w.state(x).evolve(power_cycles=(limit + 1,) + (0,) * (n - 1))
    found = w.checker.check_state(w)
    assert [v.property for v in found] == ["fr.power_cycle_bounded"]
    assert f"limit {limit}" in found[0].message


def test_prove_evaluates_the_same_function_on_z3_frames(spec):
    M = FormationModel(spec)
    f = M.frame(0)
    term = PROVE["fr.power_cycle_bounded"].invariant(M, f)
    limit = spec.fault_response.l1.power_cycle_limit
    s = z3.Solver()
    s.add(f.members[0]["cycles"][0] == limit + 1, term)
    assert s.check() == z3.unsat
    s = z3.Solver()
    s.add(*[c == limit for m in f.members for c in m["cycles"]], term)
    assert s.check() == z3.sat


def test_the_fuzz_catalogue_names_it_once(spec):
    names = [p.name for p in catalogue(spec)]
    assert names.count("fr.power_cycle_bounded") == 1


# ---------------------------------------------------------------- the step built-ins

def _risk_world(spec, names):
    from visors_logic.fuzz.machine import bring_up
    from visors_logic.verify.formation import ENV_ASSUMPTIONS

    w = World(spec)
    w.checker = Checker(spec, w.runtime, select(names, spec))
    bring_up(w, "autonomous", w.ids[0], tuple(ENV_ASSUMPTIONS))
    return w


def _violations(w, ticks: int) -> list[str]:
    found = []
    for _ in range(ticks):
        found += [v.property for v in w.advance(1) or []]
    return found


def test_every_step_built_in_is_prove_s_function(spec):
    from visors_logic.fuzz.properties import STEP_BUILT_INS
    assert set(STEP_BUILT_INS) == {p.name for p in PROVE.values() if p.kind == "step" and p.step is not None}
    names = [p.name for p in catalogue(spec)]
    assert all(names.count(n) == 1 for n in STEP_BUILT_INS)


def test_a_refused_cam_is_caught_by_prove_s_definition(spec, monkeypatch):
    """[FM] L3: an active member at collision risk flies the CAM. A runtime whose Escape
    response does nothing breaks modes.cam_flown_when_needed, and the fuzzer says so by
    prove's own function on the runtime's step."""
    from visors_logic.semantics import member

    names = ["modes.cam_flown_when_needed"]
    clean = _risk_world(spec, names)
    x = clean.ids[0]
    clean.queue_telemetry(x, "gnc_time_to_risk_s", 60.0)
    assert _violations(clean, 3) == [] and clean.state(x).mode == spec.facts.mode["escape"]

    monkeypatch.setattr(member.MemberEncoding, "_escape", lambda self, s, cond, statuses: s)
    broken = _risk_world(spec, names)
    broken.queue_telemetry(x, "gnc_time_to_risk_s", 60.0)
    assert "modes.cam_flown_when_needed" in _violations(broken, 3)


def test_a_response_at_the_wrong_level_is_caught_by_prove_s_definition(spec, monkeypatch):
    """[FM] Figure 12: one level per call; an L3 answer that also switches roles breaks
    fr.one_level_per_call."""
    from visors_logic.semantics import member

    real = member.MemberEncoding._fields

    def sloppy(self, decision):
        fields = real(self, decision)
        if fields["level"] == "L3":
            fields = dict(fields, role_resp="send_switch")
        return fields

    monkeypatch.setattr(member.MemberEncoding, "_fields", sloppy)
    w = _risk_world(spec, ["fr.one_level_per_call"])
    w.queue_telemetry(w.ids[0], "gnc_time_to_risk_s", 60.0)
    assert "fr.one_level_per_call" in _violations(w, 3)
