"""Benchmark: 24 h of the two-spacecraft formation with both agents at 1 Hz (target <= 10 s),
against a bare propagation of the same pair over the same day, and the per-call cost of
Agent.tick. Run: .venv/bin/python benchmarks/bench_sim.py"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from visors_logic.runtime.agent import Agent
from visors_logic.sim.engine import Simulation
from visors_logic.sim.scenario import load_scenario
from visors_logic.spec.load import load_spec

ROOT = Path(__file__).resolve().parents[1]
DAY = 86400.0


def main() -> None:
    spec = load_spec(ROOT / "spec/visors")
    sc = load_scenario(ROOT / "scenarios/visors/nominal_campaign.yaml", spec)
    sc.duration_s = DAY
    sim = Simulation(sc, spec)
    t0 = time.perf_counter()
    result = sim.run()
    wall = time.perf_counter() - t0
    # bare propagation of the same pair: truth model (J2 + drag, RK4 10 s, 1 s output) and the
    # fast ROE plant sampled at the same record times
    from visors_logic.sim.plant import TruthPlant, RoePlant
    t0 = time.perf_counter()
    tp = TruthPlant(sim.chief, sim.targets["standby"], (0.0088, 0.0099), chunk_s=DAY)
    tp.states(DAY - 1)
    truth = time.perf_counter() - t0
    t0 = time.perf_counter()
    rp = RoePlant(sim.chief, sim.targets["standby"], (0.0088, 0.0099))
    rp.history(np.arange(0, DAY + 1, 10.0))
    roe = time.perf_counter() - t0
    # Agent.tick per-call cost (two healthy agents exchanging state of health)
    a, b = Agent(spec, "dsc"), Agent(spec, "osc")
    for ag, role in ((a, "active"), (b, "passive")):
        ag.state = ag.runtime.initial_state().evolve(bus=spec.bus.hosts_software, app_running=True, mode="science",
                                                     role=role, regime="autonomous_nominal", commissioned=True)
    ia, ib, n = (), (), 20000
    t0 = time.perf_counter()
    for k in range(n):
        oa = a.tick(float(k), None, ib)
        ob = b.tick(float(k), None, ia)
        ia, ib = oa.messages, ob.messages
    tick = (time.perf_counter() - t0) / (2 * n)
    print(f"24 h closed loop (2 agents at 1 Hz, ROE plant, GNC, link): {wall:.2f} s wall "
          f"({sum(len(v) for v in result.dv_log.values())} burns, {sum(result.risk_evaluations.values())} GNC-046 evaluations)")
    print(f"bare truth propagation of the pair, 24 h (RK4 10 s, 1 s output): {truth:.2f} s")
    print(f"bare ROE plant history, 24 h at 10 s: {roe:.3f} s")
    print(f"ratio closed loop / bare truth propagation: {wall / truth:.1f}x")
    print(f"Agent.tick: {tick * 1e6:.1f} us per call -> {2 * DAY * tick:.2f} s of the 24 h run "
          f"({100 * 2 * DAY * tick / wall:.0f} %)")


if __name__ == "__main__":
    main()
