"""Channels beyond the bound: why the formation verdicts do not depend on the link's capacity.

The formation model holds at most ``capacity`` role messages per direction. The argument that
the verdicts of properties over the members' states are the same for every capacity >= 1:

1. a stale message (epoch not above the receiver's) is a no-op in the runtime's step: the same
   next state and outputs as not delivering it (checked below on random states and inputs);
2. outside the ground regime at most one role "token" exists - an active member or a fresh
   message in flight (``formation.tokens_within_max_active_outside_ground``, a lemma the proof keeps), and in
   the ground regime no member accepts a role message (``accept_when``);
3. so a channel's extra slots can only hold stale messages, which the environment may as well
   drop (the link may drop), and a capacity-c run projects onto a capacity-1 run with the same
   member states; conversely capacity 1 is a restriction of capacity c.

Proved outright for capacities 1..4 below, with the same inductive argument (lemma set) each.
"""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from visors_logic.runtime.messages import RoleSwitchCommand
from visors_logic.runtime.state import StepInputs
from visors_logic.verify.prove import Options, Prover, select

FORMATION = ["formation", "regimes.offnominal_roles", "modes.single_cam_per_episode"]


@pytest.mark.parametrize("capacity", [1, 2, 3, 4])
def test_formation_properties_proved_for_each_capacity(visors_spec, capacity):
    prover = Prover(visors_spec, Options(bound=capacity, assumption_checks=False, vacuity=False,
                                         engines=("houdini",)))
    results = prover.run(select(FORMATION, prover.catalogue))
    assert all(r.status == "proved" and r.depth is None for r in results), \
        [(r.name, r.status) for r in results]
    kept = set(prover.houdini(prover.model.assumption_ids).kept)
    assert "formation.tokens_within_max_active_outside_ground" in kept  # step 2 of the argument
    base = Prover(visors_spec, Options(bound=1, assumption_checks=False))
    assert kept == set(base.houdini(base.model.assumption_ids).kept)  # one argument for all c


def _states(spec, runtime):
    return st.builds(
        lambda role, mode, regime, epoch, st_: (runtime.initial_state().evolve(
            bus=spec.bus.hosts_software, app_running=True, role=role, mode=mode, regime=regime,
            epoch=epoch), st_),
        st.sampled_from(spec.role_ids), st.sampled_from(spec.mode_ids), st.sampled_from(spec.regime_ids),
        st.integers(0, 5), st.dictionaries(st.sampled_from([s.id for s in spec.statuses]), st.booleans()))


def test_a_stale_message_is_a_no_op(visors_spec, runtime):
    healthy = {s.id: s.polarity == "working" for s in visors_spec.statuses}

    @settings(max_examples=300, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(_states(visors_spec, runtime), st.integers(0, 5), st.booleans())
    def check(case, stale_by, changed):
        state, flips = case
        statuses = {**healthy, **flips}
        msg = RoleSwitchCommand("osc", max(0, state.epoch - stale_by))
        without = runtime.step(state, StepInputs(statuses, changed), "dsc")
        with_ = runtime.step(state, StepInputs(statuses, changed, inbox=(msg,)), "dsc")
        assert with_[0] == without[0]
        assert with_[1].messages == without[1].messages and with_[1].decision == without[1].decision
    check()
