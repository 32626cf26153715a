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
