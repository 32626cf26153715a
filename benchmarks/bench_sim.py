"""Benchmark (ISSUE 10 Measures): a 24 h two-agent closed loop (the nominal campaign: standby,
transfer, science, transfer back) with event stepping, against the same run ticked at 1 Hz and
against a bare 1 s-step RK4 of one pair with J2 (+ drag), all in the same process; on the ROE
plant and on the truth plant. Targets: ROE plant <= 1x the bare RK4, truth plant <= 2x.

Ratios are of CPU time (time.process_time), each the best of ``--repeat`` interleaved runs, so
other processes on a shared machine move them little (wall time is printed too).

Where the time goes (24 h, ROE plant; measured 2026-12-24 on the 2-core shared box, see the
"by part" lines this prints, benchmarks/results/sim.txt): the agents tick 28 times in the whole
day (the 1 Hz run: 172,802), so Agent.tick is ~1 %; what is left is the GNC the simulation flies
for the agents. The navigation Kalman filter (~2,400 measurement updates, one a minute per
member) is compiled (kalman_jit.py), and a skip's measurement-only slots -- the plant's truth,
the epoch's model, the updates, GNC-046's regrown test and the Transfer checks -- run in one
compiled call each (~23 %); guidance re-plans (~16 %), GNC-046's 24 h look-ahead (328
evaluations, ~13 %: a closed-form clearance settles almost all of them without the 2,881-point
grid), the records and the event stepper's bookkeeping share the rest. On the truth plant add
the ECI RK4 (10 s nodes) and the osculating -> mean conversion of the nodes the filters measure
(per chunk, vectorised), ~45 %.

Run: .venv/bin/python benchmarks/bench_sim.py [--quick] [--repeat N]
"""
from __future__ import annotations

import argparse
import functools
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from visors_logic.sim import gnc as G
from visors_logic.sim.elements import deputy_state_from_roe, kepler_to_state
from visors_logic.sim.engine import Simulation
from visors_logic.sim.plant import chief_from_config
from visors_logic.sim.scenario import load_scenario
from visors_logic.sim.truth import ForceModel, propagate
from visors_logic.spec.load import load_spec

ROOT = Path(__file__).resolve().parents[1]
DAY = 86400.0


def closed_loop(spec, dynamics: str, event_stepping: bool, duration: float):
    """(CPU s, wall s, simulation, result) of one run of the nominal campaign."""
    sc = load_scenario(ROOT / "scenarios/visors/nominal_campaign.yaml", spec)
    sc.duration_s, sc.dynamics = duration, dynamics
    sim = Simulation(sc, spec, event_stepping=event_stepping)
    c0, w0 = time.process_time(), time.perf_counter()
    result = sim.run()
    return time.process_time() - c0, time.perf_counter() - w0, sim, result


def bare_rk4(duration: float) -> tuple[float, float]:
    """(CPU s, wall s): one pair, RK4 at 1 s with J2 and drag, no output interpolation."""
    c = chief_from_config(600e3, None)
    w = np.arctan2(c.e_y, c.e_x)
    chief = kepler_to_state(c.a_m, c.eccentricity, c.i_rad, c.raan_rad, w, c.u_rad - w)
    states = np.array([chief, deputy_state_from_roe(chief, G.standby_roe(c.a_m))])
    c0, w0 = time.process_time(), time.perf_counter()
    propagate(states, [0.0088, 0.0099], duration, step_s=1.0, force=ForceModel())
    return time.process_time() - c0, time.perf_counter() - w0


def by_part(spec, dynamics: str, duration: float) -> tuple[float, dict[str, float]]:
    """Wall time of one event-stepped run and of its main parts (outermost calls only)."""
    from visors_logic.runtime import agent as agent_mod
    from visors_logic.sim import engine as E
    from visors_logic.sim import events as EV
    from visors_logic.sim import plant as P

    parts: dict[str, float] = defaultdict(float)
    inside = [0]
    patched = []

    def wrap(owner, name: str, label: str) -> None:
        f = getattr(owner, name)
        patched.append((owner, name, f))

        @functools.wraps(f)
        def timed(*a, **k):
            if inside[0]:
                return f(*a, **k)
            inside[0] += 1
            t0 = time.perf_counter()
            try:
                return f(*a, **k)
            finally:
                parts[label] += time.perf_counter() - t0
                inside[0] -= 1
        setattr(owner, name, timed)

    for owner, name, label in (
            (G.CollisionRiskService, "evaluate", "GNC-046 evaluations"),
            (G, "measure", "navigation measurement updates"),
            (EV.EventStepper, "_fly_batch", "compiled navigation slots (kalman_jit.flyer)"),
            (G.Navigation, "update", "navigation measurement updates"),
            (G.Navigation, "predict", "navigation predictions (GNC queries)"),
            (P.RoePlant, "mean_roe", "plant queries (measurements, models)"),
            (P.RoePlant, "model_at", "plant queries (measurements, models)"),
            (P.TruthPlant, "mean_roe", "plant queries (measurements, models)"),
            (P.TruthPlant, "model_at", "plant queries (measurements, models)"),
            (E.Simulation, "_guide", "guidance (re-plans, burns)"),
            (E.Simulation, "_gnc_events", "GNC events (orbit_reached checks)"),
            (EV.EventStepper, "quiet_until", "event stepper: next event"),
            (EV.EventStepper, "_fast_forward", "event stepper: fast-forwards"),
            (P.RoePlant, "history", "plant history (records)"),
            (P.TruthPlant, "history", "plant history (records)"),
            (agent_mod.Agent, "tick", "Agent.tick")):
        wrap(owner, name, label)
    try:
        _, wall, sim, _ = closed_loop(spec, dynamics, True, duration)
    finally:
        for owner, name, f in reversed(patched):
            setattr(owner, name, f)
    return wall, dict(parts)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="6 h instead of 24 h")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved repetitions (best of)")
    args = ap.parse_args()
    duration = DAY / 4 if args.quick else DAY
    spec = load_spec(ROOT / "spec/visors")
    rk4: list[tuple[float, float]] = []
    runs: dict[str, list] = {"roe": [], "truth": []}
    for _ in range(max(1, args.repeat)):
        rk4.append(bare_rk4(duration))
        for dynamics in runs:
            runs[dynamics].append(closed_loop(spec, dynamics, True, duration))
    rk_cpu, rk_wall = min(c for c, _ in rk4), min(w for _, w in rk4)
    print(f"bare RK4 of one pair, 1 s step, J2 + drag, {duration / 3600:.0f} h: {rk_cpu:.2f} s CPU "
          f"({rk_wall:.2f} s wall), best of {len(rk4)}")
    for dynamics, target in (("roe", 1.0), ("truth", 2.0)):
        cpu = min(r[0] for r in runs[dynamics])
        wall = min(r[1] for r in runs[dynamics])
        _, _, se, re_ = runs[dynamics][0]
        c1, w1, s1, r1 = closed_loop(spec, dynamics, False, duration)
        same = (r1.events == re_.events and r1.timeline == re_.timeline and np.array_equal(r1.rtn, re_.rtn)
                and np.array_equal(r1.sigma, re_.sigma))
        print(f"{dynamics:5s} plant: event-stepped {cpu:.2f} s CPU ({wall:.2f} s wall, {se.ticks} agent ticks) = "
              f"{cpu / rk_cpu:.2f}x the bare RK4 (target <= {target:.0f}x); 1 Hz {c1:.2f} s CPU "
              f"({s1.ticks} ticks): speed-up {c1 / cpu:.1f}x; identical: {same}; "
              f"{sum(len(v) for v in re_.dv_log.values())} burns, {sum(re_.risk_evaluations.values())} "
              "GNC-046 evaluations")
    for dynamics in ("roe", "truth"):
        wall, parts = by_part(spec, dynamics, duration)
        print(f"where the event-stepped {dynamics} run's time goes ({wall:.2f} s wall, timed):")
        for label, t in sorted(parts.items(), key=lambda kv: -kv[1]):
            print(f"  {label:40s} {t:6.2f} s  {100 * t / wall:4.0f} %")
        rest = wall - sum(parts.values())
        print(f"  {'the rest (engine loop, integrator, ...)':40s} {rest:6.2f} s  {100 * rest / wall:4.0f} %")


if __name__ == "__main__":
    main()
