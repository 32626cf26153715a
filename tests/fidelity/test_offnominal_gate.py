"""Issue 15.2: the off-nominal gate answers only a "higher priority" fault (strictly higher).

[FM] Operating Regimes: "Once handled, if another anomaly occurs while still in this regime,
the fault detection and response logic will only prescribe a response to it if it is considered
a 'higher priority' fault. This is done to ensure that responses executed for low level faults
do not jeopardize the effectiveness of previous collision avoiding responses."
[FM] Fault Response Implementation: "L3 faults ... are always handled separately and with first
priority" (so L3 is never gated).

``SCENARIOS`` is the comparison of verification/README.md: a first fault answered in the
autonomous nominal regime (which starts the off-nominal episode), then a second one.
"""
from __future__ import annotations

import dataclasses
import textwrap

import pytest

from visors_logic import Runtime, load_spec
from visors_logic.spec.load import OFFNOMINAL_GATE_DEFAULT

from .conftest import REPO
from .helpers import healthy, step

# name: (first fault, second fault, answered under higher, answered under at_least)
SCENARIOS = {
    "L2 row 2 then row 3 (80, 80)": ({"isl_connected": False}, {"fsw_app_remote": False}, False, True),
    "L1 prop SW then L1 ISL HW (20, 20)": ({"prop_sw_error": True}, {"isl_hw_error": True}, False, True),
    "L1 prop SW error again after recovery (20, 20)": ({"prop_sw_error": True}, {"prop_sw_error": True}, False, True),
    "L2 row 4 then row 2 (70, 80)": ({"maneuver_planning_local": False, "maneuver_planning_remote": False},
                                     {"isl_connected": False}, True, True),
    "L1 prop SW then L2 row 9 (20, 40)": ({"prop_sw_error": True}, {"maneuver_execution_remote": False}, True, True),
    "L2 row 2 then row 5 (80, 60)": ({"isl_connected": False}, {"maneuver_planning_local": False}, False, False),
    "L3 then L1 (100, 20)": ({"collision_risk": True}, {"prop_hw_error": True}, False, False),
    "L3 then L3 again (100, 100)": ({"collision_risk": True}, {"collision_risk": True}, True, True),
}


def runtimes(spec):
    return {gate: Runtime(dataclasses.replace(spec, fault_response=dataclasses.replace(
        spec.fault_response, offnominal_gate=gate))) for gate in ("higher", "at_least")}


def second_answered(rt, first, second) -> bool:
    spec = rt.spec
    state = rt.initial_state()
    state = state.evolve(bus=spec.bus.hosts_software, app_running=True, mode="science",
                         regime="autonomous_nominal", role="active")
    state, out = step(rt, state, healthy(spec, **first), changed=True)
    assert out.decision.level is not None and state.regime == "autonomous_offnominal"
    state, _ = step(rt, state, healthy(spec), changed=True)      # the first fault clears
    state, out = step(rt, state, healthy(spec, **second), changed=True)
    return out.decision.level is not None


def test_higher_is_the_default_and_the_spec_value(visors_spec, conops2022_spec):
    """'only prescribe a response to it if it is considered a "higher priority" fault'."""
    assert OFFNOMINAL_GATE_DEFAULT == "higher"
    assert visors_spec.fault_response.offnominal_gate == "higher"
    assert conops2022_spec.fault_response.offnominal_gate == "higher"


def test_the_loader_defaults_to_higher(tmp_path):
    import shutil
    spec_dir = tmp_path / "visors"
    shutil.copytree(REPO / "spec" / "visors", spec_dir)
    fr = spec_dir / "fault_response.yaml"
    text = fr.read_text()
    assert "\noffnominal_gate: higher\n" in text
    fr.write_text(text.replace("\noffnominal_gate: higher\n", "\n"))
    assert load_spec(spec_dir).fault_response.offnominal_gate == "higher"
    fr.write_text(text.replace("\noffnominal_gate: higher\n", "\noffnominal_gate: at_least\n"))
    assert load_spec(spec_dir).fault_response.offnominal_gate == "at_least"


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_which_faults_go_unanswered(visors_spec, name):
    first, second, under_higher, under_at_least = SCENARIOS[name]
    rts = runtimes(visors_spec)
    assert second_answered(rts["higher"], first, second) is under_higher
    assert second_answered(rts["at_least"], first, second) is under_at_least


def test_l3_is_never_gated(visors_spec):
    """'L3 faults ... are always handled separately and with first priority': even at the
    episode's own priority (a passive member safed by a first collision risk that has since been
    handed the active role still flies its CAM on the next one)."""
    for rt in runtimes(visors_spec).values():
        state = rt.initial_state().evolve(bus="fine_reference_point", app_running=True, mode="safe",
                                          regime="autonomous_offnominal", role="active",
                                          episode_priority=visors_spec.fault_response.l3.priority)
        after, out = step(rt, state, healthy(visors_spec, collision_risk=True), changed=True)
        assert out.decision.level == "L3" and after.mode == "escape"


def test_generated_python_module_honours_the_gate(visors_spec, tmp_path):
    """The generated module (every backend reads offnominal_gate) against the runtime."""
    import importlib.util
    import sys

    from visors_logic.codegen import python_module
    from visors_logic.codegen.model import Model
    for gate, rt in runtimes(visors_spec).items():
        # (properties.yaml is for the prover, not for the generated tables)
        (text,) = python_module.generate(Model(dataclasses.replace(rt.spec, properties=()))).values()
        path = tmp_path / f"tables_{gate}.py"
        path.write_text(text)
        spec = importlib.util.spec_from_file_location(f"fidelity_tables_{gate}", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
        namespace = vars(module)
        assert namespace["OFFNOMINAL_GATE"] == gate
        for _, second, _, _ in SCENARIOS.values():
            for prio in (-1, 20, 60, 70, 80, 100):
                statuses = healthy(visors_spec, **second)
                on, cycles = (True,) * len(rt.subsystems), (0,) * len(rt.subsystems)
                want = rt.responder.decide(statuses, "active", "autonomous_offnominal", on, cycles, prio)
                got = namespace["decide"](statuses, "active", "autonomous_offnominal", on, cycles, prio)
                assert (got.level, got.gated) == (want.level, want.gated), (gate, second, prio)


def markdown_table(spec) -> str:
    """The README table (printed by ``python -m tests.fidelity.test_offnominal_gate``)."""
    rts = runtimes(spec)
    lines = ["| first fault, then | `higher` (default) | `at_least` |", "|---|---|---|"]
    for name, (first, second, _, _) in SCENARIOS.items():
        cells = ["answered" if second_answered(rts[g], first, second) else "**unanswered**"
                 for g in ("higher", "at_least")]
        lines.append(f"| {name} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(textwrap.dedent(markdown_table(load_spec(REPO / "spec" / "visors"))))
