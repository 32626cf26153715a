"""The transitions-based PayloadStateMachine behaves exactly like ModeTable.fire.

Exhaustive over the finite control state: every mode x regime x role x valuation of the mode
variables x trigger x origin. Also: overlapping guards on one (source, trigger) are refused by
the loader (located, naming both transitions) and by the PSM builder.
"""
from __future__ import annotations

import dataclasses
import itertools
import re

import pytest

from visors_logic import PayloadStateMachine, SpecError, load_spec
from visors_logic.runtime.psm import PSMBuildError

from spec_helpers import copy_spec, healthy_statuses, patch

STATUSES = healthy_statuses()


def valuations(spec):
    domains = [(False, True) if v.type.kind == "bool" else v.type.values for v in spec.variables]
    assert all(domains)
    return list(itertools.product(*domains))


def test_psm_agrees_with_mode_table_exhaustively(visors_spec, runtime):
    spec = visors_spec
    var_ids = [v.id for v in spec.variables]
    triggers = [t.id for t in spec.triggers]
    checked = moved = 0
    for mode, regime, role, values in itertools.product(spec.mode_ids, spec.regime_ids,
                                                        spec.role_ids, valuations(spec)):
        # One machine per control state; put back into that state before every trigger
        # (building a fresh machine for each of the ~4600 cases gives the same answers, slower).
        psm = PayloadStateMachine(spec, mode=mode, regime=regime, role=role,
                                  variables=dict(zip(var_ids, values)))
        for trigger, origin in itertools.product(triggers, ("ground", "autonomous")):
            want_mode, want_vars, taken = runtime.modes.fire(mode, values, trigger, origin, role,
                                                             regime, STATUSES)
            psm.mode_machine.set_state(mode, model=psm.mode_model)
            psm.variables.update(zip(var_ids, values))
            assert psm.mode == mode
            fired = psm.fire(trigger, origin, STATUSES)
            got_vars = tuple(psm.variables[v] for v in var_ids)
            assert (psm.mode, got_vars) == (want_mode, want_vars), (
                mode, regime, role, values, trigger, origin)
            assert fired == (taken is not None), (mode, regime, role, values, trigger, origin)
            assert (psm.regime, psm.role) == (regime, role)   # a mode trigger moves only the mode
            checked += 1
            moved += taken is not None
    # the enumeration really covered the space and exercised both outcomes
    assert checked == (len(spec.mode_ids) * len(spec.regime_ids) * len(spec.role_ids)
                       * len(valuations(spec)) * len(triggers) * 2)
    assert 0 < moved < checked


@pytest.mark.parametrize("trigger,origin", [("orbit_reached", "autonomous"), ("fr_escape", "autonomous"),
                                            ("cmd_mode_safe", "ground"), ("cmd_mode_preliminary_operations", "ground")])
def test_fresh_machines_agree_on_sample(visors_spec, runtime, trigger, origin):
    """The same comparison with a freshly built machine per case, on every control state."""
    var_ids = [v.id for v in visors_spec.variables]
    for mode, regime, role, values in itertools.product(visors_spec.mode_ids, visors_spec.regime_ids,
                                                        visors_spec.role_ids, valuations(visors_spec)):
        want_mode, want_vars, _ = runtime.modes.fire(mode, values, trigger, origin, role, regime, STATUSES)
        psm = PayloadStateMachine(visors_spec, mode=mode, regime=regime, role=role,
                                  variables=dict(zip(var_ids, values)))
        psm.fire(trigger, origin, STATUSES)
        assert (psm.mode, tuple(psm.variables[v] for v in var_ids)) == (want_mode, want_vars)


def test_psm_sequence_follows_nominal_flow(visors_spec):
    psm = PayloadStateMachine(visors_spec, mode="standby", regime="autonomous_nominal", role="active")
    assert psm.fire("cmd_start_campaign", "ground", STATUSES)
    assert psm.fire("orbit_reached", "autonomous", STATUSES) and psm.mode == "science"
    assert psm.fire("campaign_complete", "autonomous", STATUSES) and psm.mode == "transfer"
    assert psm.variables["transfer_target"] == "standby"
    assert psm.fire("orbit_reached", "autonomous", STATUSES) and psm.mode == "standby"
    assert not psm.fire("orbit_reached", "autonomous", STATUSES)


def test_psm_has_no_auto_transitions(visors_spec):
    """auto_transitions=False: no to_<state>() shortcut that would bypass the guards."""
    psm = PayloadStateMachine(visors_spec, mode="safe")
    assert not hasattr(psm.mode_model, "to_standby")


def test_psm_regime_and_role_machines(visors_spec):
    psm = PayloadStateMachine(visors_spec, regime="ground_controlled", role="active")
    assert psm.fire_regime("cmd_regime_autonomous_nominal") and psm.regime == "autonomous_nominal"
    assert psm.fire_regime("fault_response") and psm.regime == "autonomous_offnominal"
    assert not psm.fire_regime("cmd_regime_autonomous_nominal")
    assert psm.fire_regime("cmd_regime_ground_controlled") and psm.regime == "ground_controlled"
    assert psm.role_model.trigger("demote") and psm.role == "passive"
    assert not psm.role_model.trigger("demote")


def test_psm_unknown_trigger(visors_spec):
    with pytest.raises(KeyError):
        PayloadStateMachine(visors_spec).fire("cmd_warp", "ground")


# ------------------------------------------------------------------ overlapping guards

def line_of(path, needle):
    lines = path.read_text(encoding="utf-8").splitlines()
    hits = [i + 1 for i, line in enumerate(lines) if needle in line]
    assert len(hits) == 1, (needle, hits)
    return hits[0]


def test_overlapping_guards_are_rejected_at_load(tmp_path):
    d = copy_spec(tmp_path / "spec")
    patch(d, "modes.yaml", "    guard: \"transfer_target == 'standby'\"",
          "    guard: \"transfer_target == 'standby' or cam_done\"")
    with pytest.raises(SpecError) as info:
        load_spec(d)
    modes = d / "modes.yaml"
    science_line = line_of(modes, "- id: arrive_science")
    standby_line = line_of(modes, "- id: arrive_standby")
    overlap = [x for x in info.value.diagnostics if "arrive_science" in x.message]
    assert len(overlap) == 1, info.value.render()
    diag = overlap[0]
    assert "arrive_standby" in diag.message
    assert diag.location.file == str(modes)
    assert diag.location.line in (science_line, standby_line)
    # both transitions are named with file:line
    assert f"{modes}:{science_line}:" in diag.message and f"{modes}:{standby_line}:" in diag.message
    # the witness shows when both hold, and the hint says how to fix it
    assert "cam_done=True" in diag.message and "transfer_target=science" in diag.message
    assert diag.hint


def test_exclusive_guards_with_shared_names_load(tmp_path):
    """Guards that read the same names but are exclusive are fine (the check is not syntactic)."""
    d = copy_spec(tmp_path / "spec")
    patch(d, "modes.yaml", "    guard: \"transfer_target == 'standby'\"",
          "    guard: \"transfer_target != 'science' and (cam_done or not cam_done)\"")
    load_spec(d)


def test_overlap_in_disjoint_regimes_is_allowed(tmp_path):
    """Two autonomous edges that never share a regime never compete."""
    d = copy_spec(tmp_path / "spec")
    patch(d, "modes.yaml", "    guard: \"transfer_target == 'standby'\"\n    kind: autonomous\n"
          "    # DECISION: also in the off-nominal regime, so that a Revert to Standby response finishes.\n"
          "    regimes: [autonomous_nominal, autonomous_offnominal]",
          "    guard: \"transfer_target == 'standby' or cam_done\"\n    kind: autonomous\n"
          "    regimes: [autonomous_offnominal]")
    load_spec(d)


def test_psm_refuses_overlapping_ir(visors_spec):
    original = next(t for t in visors_spec.mode_transitions if t.id == "arrive_science")
    clash = dataclasses.replace(original, id="arrive_science_again", target="safe")
    bad = dataclasses.replace(visors_spec, mode_transitions=visors_spec.mode_transitions + (clash,))
    with pytest.raises(PSMBuildError) as info:
        PayloadStateMachine(bad)
    assert "arrive_science" in str(info.value) and "arrive_science_again" in str(info.value)


def test_psm_refuses_unguarded_duplicate_edge(visors_spec):
    original = next(t for t in visors_spec.mode_transitions if t.id == "cam_done_to_safe")
    clash = dataclasses.replace(original, id="cam_done_to_standby", target="standby")
    bad = dataclasses.replace(visors_spec, mode_transitions=(clash,) + visors_spec.mode_transitions)
    with pytest.raises(PSMBuildError, match=re.escape("cam_done_to_standby")):
        PayloadStateMachine(bad)


def test_psm_builds_from_the_real_spec(visors_spec):
    PayloadStateMachine(visors_spec)
