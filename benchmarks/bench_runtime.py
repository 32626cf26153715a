"""Runtime benchmarks: one FR decision, one mode transition, and loading the VISORS spec.

Run: ``python benchmarks/bench_runtime.py``. Prints medians and ratios against baselines
measured in the same run: a plain dict-based transition (the floor for any table lookup in
Python) and a guarded ``transitions`` trigger (what the library itself costs per event).
Targets (issue: foundation): FR decision median <= 5 us, load+validate <= 0.5 s; (issue 8: one
semantics) FR decision <= 1 us, Agent.tick <= 10 us with the runtime an instantiation of the one
step definition; the step on a changed diagnosis is reported beside them.
"""
from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from transitions import Machine  # noqa: E402

from visors_logic import PayloadStateMachine, Runtime, load_spec  # noqa: E402


def per_call(fn, n: int, repeats: int = 7) -> float:
    """Median seconds per call over ``repeats`` batches of ``n`` calls."""
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t0) / n)
    return statistics.median(samples)


def main() -> None:
    spec_dir = ROOT / "spec" / "visors"
    loads = []
    for _ in range(5):
        t0 = time.perf_counter()
        spec = load_spec(spec_dir)
        loads.append(time.perf_counter() - t0)
    runtime = Runtime(spec)
    fr = runtime.responder
    healthy = {s.id: s.polarity == "working" for s in spec.statuses}
    fault = dict(healthy, maneuver_planning_remote=False)  # L2 row 5
    on, cycles = runtime.initial_state().subsystem_on, runtime.initial_state().power_cycles

    decide = per_call(lambda: fr.decide(fault, "passive", "autonomous_nominal", on, cycles, -1), 200_000)
    decide_healthy = per_call(lambda: fr.decide(healthy, "active", "autonomous_offnominal", on, cycles, 40), 200_000)
    table = runtime.modes
    fire = per_call(lambda: table.fire("science", ("science", False), "fr_switch_to_safe", "autonomous",
                                       "active", "autonomous_nominal", healthy), 100_000)

    # Baselines in the same run.
    edges = {("science", "fault"): "safe"}
    dict_transition = per_call(lambda: edges.get(("science", "fault")), 1_000_000)

    class Model:
        pass

    model = Model()
    machine = Machine(model=model, states=["science", "safe"], initial="science", auto_transitions=False)
    machine.add_transition("fault", "science", "safe", conditions=[lambda: True])
    machine.add_transition("back", "safe", "science")

    def guarded():
        model.fault()
        model.back()

    transitions_trigger = per_call(guarded, 20_000) / 2
    psm = PayloadStateMachine(spec, mode="science", regime="autonomous_nominal")

    def psm_fire():
        psm.fire("fr_switch_to_safe", "autonomous")
        psm.fire("cmd_mode_science", "ground")

    psm_trigger = per_call(psm_fire, 5_000) / 2

    # The one step definition (semantics/member.py) as the runtime: its FR decision (memoised),
    # a whole step on a changed diagnosis, a quiet cycle, and a quiet Agent.tick at 1 Hz.
    from visors_logic import Agent
    from visors_logic.runtime.state import StepInputs

    member = runtime.member
    s0 = runtime.to_model(runtime.initial_state())
    definition_decide = per_call(lambda: member.decide(fault, "passive", "autonomous_nominal", list(on),
                                                       list(cycles), -1, fault), 200_000)
    up = runtime.initial_state()
    if not up.app_running:
        up = runtime.boot(up.evolve(bus=spec.bus.hosts_software))
    up = up.evolve(regime="autonomous_nominal")
    changed = StepInputs(fault, diagnosis_changed=True)
    step_changed = per_call(lambda: runtime.step(up, changed, "dsc"), 20_000)
    quiet = StepInputs(healthy)
    step_quiet = per_call(lambda: runtime.step(up, quiet, "dsc"), 200_000)
    agent = Agent(runtime, spec.spacecraft[0].id, state=up)
    clock = iter(range(10**9))
    tick_quiet = per_call(lambda: agent.tick(float(next(clock))), 50_000)
    del s0
    results = {
        "definition_fr_decide_us": definition_decide * 1e6,
        "runtime_step_changed_diagnosis_us": step_changed * 1e6,
        "runtime_step_quiet_us": step_quiet * 1e6,
        "agent_tick_quiet_us": tick_quiet * 1e6,
        "fr_decide_us": decide * 1e6,
        "fr_decide_no_fault_us": decide_healthy * 1e6,
        "mode_fire_us": fire * 1e6,
        "psm_transitions_fire_us": psm_trigger * 1e6,
        "baseline_dict_transition_us": dict_transition * 1e6,
        "baseline_transitions_guarded_trigger_us": transitions_trigger * 1e6,
        "fr_decide_vs_dict": decide / dict_transition,
        "fr_decide_vs_transitions_trigger": decide / transitions_trigger,
        "load_spec_s": statistics.median(loads),
    }
    for k, v in results.items():
        print(f"{k:42} {v:10.3f}")
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "runtime.json").write_text(json.dumps({k: round(v, 4) for k, v in results.items()}, indent=2) + "\n")


if __name__ == "__main__":
    main()
