"""Benchmark: campaign throughput in pair-days per wall second (a pair-day = one 24 h two-agent
run with the logic in the loop), as a ratio to the plain single-scenario sim of one pair-day in
the same process and run (so the ratios are immune to machine-load drift between runs).

Measured, all on scenarios/campaigns/visors_pair_day.yaml (24 h nominal science campaign with a
random FMECA fault, blackouts, bus-exit warnings; ROE plant, event stepping):

* baseline: the same runs as plain single-scenario sims one after another (``load_scenario`` +
  ``run_scenario`` + expectations: what ``visors-logic sim`` does per scenario), no store;
* ``visors-logic campaign`` with 1 worker (in process), 2 local worker processes, and a Dask
  ``LocalCluster`` of 2 worker processes: runs per second and pair-days per second over the
  runs loop (the SQLite commits included), and the extrapolated wall time of 1,000 pair-days
  (the issue's target: <= 120 s on this 2-core machine), and the CPU seconds per pair-day
  (this process and its reaped workers), which depends less than wall time on what else runs on
  the machine (not free of it: a busy sibling core moves it by 10-20 % between runs), with the
  wall time 1,000 pair-days would take on that many free cores (CPU per pair-day x 1,000 /
  workers: the figure to compare with the target when other work shares the machine);
* the store's overhead per run: one committed transaction of a typical record;
* the campaign's own work inside a run's task (executor.run_task: building the scenario from
  the sampled mapping, the results' evaluation and the record), CPU seconds per run besides
  ``run_scenario`` itself, measured around it in this process.

Run: .venv/bin/python benchmarks/bench_campaign.py [--runs N] [--json FILE]
"""
from __future__ import annotations

import argparse
import json
import sqlite3
import tempfile
import time
from pathlib import Path

import _campaign_bench as bench  # benchmarks/ is on sys.path when a benchmark is run as a script

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "scenarios" / "campaigns" / "visors_pair_day.yaml"
DAY = 86400.0


def baseline(campaign, runs: int) -> tuple[float, float, float]:
    """Wall seconds of the campaign's first ``runs`` runs as plain sims, one after another
    (scenario file, load, run, evaluate: what ``visors-logic sim`` does), their pair-days and CPU
    seconds."""
    from visors_logic.sim import results as R
    from visors_logic.sim.engine import run_scenario
    from visors_logic.sim.scenario import load_scenario
    from visors_logic.spec.load import load_spec

    spec = load_spec(campaign.spec_dir)

    def simulate(where: Path) -> float:
        sc = load_scenario(where, spec)
        R.evaluate(run_scenario(sc, spec))
        return sc.duration_s / DAY

    return bench.baseline(campaign, runs, simulate)


def campaign_run(runs: int, config: bench.Configuration) -> tuple[dict, float]:
    """The campaign's figures in ``config`` and its CPU seconds."""
    m = bench.measure(CAMPAIGN, runs, config)
    loop = m.wall_s_runs
    days = m.summary["simulated_pair_days"]
    return {"runs": runs, "wall_s_runs": round(loop, 3), "wall_s_command": round(m.wall_s_command, 3),
            "runs_per_s": round(runs / loop, 4), "pair_days_per_s": round(days / loop, 4),
            "extrapolated_1000_pair_days_s": round(1000 * loop / days, 1), "outcomes": m.summary["outcomes"]}, m.cpu_s


def store_overhead(n: int = 300) -> float:
    """Seconds per committed run (a typical record, WAL, one transaction each)."""
    from visors_logic.campaign.store import Store

    rec = {"index": 0, "outcome": "passed", "flags": [], "params": {f"p{i}": 0.5 for i in range(20)},
           "final": {"dsc": {"mode": "standby"}, "osc": {"mode": "standby"}}, "min_rn_separation_m": 19.4,
           "l2_rows_fired": ["l2.row2"], "cams": 0, "delta_v_mm_s": 600.0}
    with tempfile.TemporaryDirectory() as tmp:
        store = Store(Path(tmp), "bench", n, resume=False)
        t0 = time.perf_counter()
        for i in range(n):
            store.add({**rec, "index": i})
        dt = (time.perf_counter() - t0) / n
        store.close()
        assert sqlite3.connect(Path(tmp) / "results.sqlite").execute("SELECT COUNT(*) FROM runs").fetchone()[0] == n
    return dt


def task_overhead(campaign, runs: int) -> tuple[float, float]:
    """(CPU s per run of run_task, of which outside run_scenario) over the first ``runs`` runs
    (after one warm-up run: imports, the compiled filter's first call)."""
    from visors_logic.campaign import executor
    from visors_logic.campaign.command import _jsonable
    from visors_logic.campaign.sampling import latent, scenario, values
    from visors_logic.sim import engine

    def task(i: int):
        u = latent(campaign, i)
        return (str(campaign.spec_dir), scenario(campaign, u, i), i,
                {k: _jsonable(v) for k, v in values(campaign, u).items()})

    executor.run_task(task(0))
    inner = [0.0]
    original = engine.run_scenario

    def timed(*a, **k):
        c0 = time.process_time()
        try:
            return original(*a, **k)
        finally:
            inner[0] += time.process_time() - c0

    engine.run_scenario = timed  # run_task imports it from engine at each call
    try:
        c0 = time.process_time()
        for i in range(runs):
            executor.run_task(task(i))
        total = time.process_time() - c0
    finally:
        engine.run_scenario = original
    return total / runs, (total - inner[0]) / runs


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=8, help="pair-days per configuration (default 8)")
    ap.add_argument("--json", type=Path, default=None, help="also write the figures here")
    args = ap.parse_args()
    from visors_logic.campaign.model import load_campaign

    campaign = load_campaign(CAMPAIGN)
    base_s, base_days, base_cpu = baseline(campaign, args.runs)
    base_rate = base_days / base_s
    print(f"baseline: the same {args.runs} runs as plain sims, one after another: {base_s / base_days:.2f} s "
          f"per pair-day ({base_rate:.3f} pair-days/s)")
    print(f"  CPU {base_cpu / base_days:.2f} s per pair-day; load average {bench.load_average()}")
    figures: dict = {"baseline_sim_s_per_pair_day": round(base_s / base_days, 3),
                     "baseline_cpu_s_per_pair_day": round(base_cpu / base_days, 3), "configurations": {}}
    for config in bench.configurations():
        label, workers = config.label, config.workers
        r, cpu = campaign_run(args.runs, config)
        r["ratio_to_plain_sim"] = round(r["pair_days_per_s"] / base_rate, 3)
        r["cpu_s_per_pair_day"] = round(cpu / args.runs, 3)
        r["cpu_ratio_to_plain_sim"] = round((base_cpu / base_days) / (cpu / args.runs), 3)
        # what 1,000 pair-days would take if the workers had their cores to themselves (the CPU
        # per pair-day shared by the workers; the command's fixed costs -- validation, pool or
        # cluster start-up, report -- spread over these runs only, so pessimistic): independent
        # of other load on the machine
        r["extrapolated_1000_pair_days_s_from_cpu"] = round(1000 * (cpu / args.runs) / workers, 1)
        r["load_average"] = bench.load_average()
        figures["configurations"][label] = r
        print(f"{label}: {r['runs']} pair-days in {r['wall_s_runs']:.1f} s (command {r['wall_s_command']:.1f} s): "
              f"{r['runs_per_s']:.3f} runs/s, {r['pair_days_per_s']:.3f} pair-days/s = "
              f"{r['ratio_to_plain_sim']:.2f} x the plain sim; 1,000 pair-days ~ "
              f"{r['extrapolated_1000_pair_days_s']:.0f} s (target 120 s); CPU {r['cpu_s_per_pair_day']:.2f} s per "
              f"pair-day = {r['cpu_ratio_to_plain_sim']:.2f} x the plain sim's efficiency (1,000 pair-days on "
              f"{workers} free core(s) ~ {r['extrapolated_1000_pair_days_s_from_cpu']:.0f} s); "
              f"load {r['load_average']}")
    per_run = store_overhead()
    figures["store_overhead_s_per_run"] = per_run
    figures["store_overhead_fraction_of_a_pair_day"] = round(per_run / (base_s / base_days), 6)
    print(f"store: {1e3 * per_run:.2f} ms per committed run "
          f"({100 * per_run / (base_s / base_days):.3f} % of one pair-day's simulation)")
    n = min(args.runs, 16)
    per_task, outside = task_overhead(campaign, n)
    figures["task_cpu_s_per_run"] = round(per_task, 4)
    figures["task_cpu_s_per_run_besides_run_scenario"] = round(outside, 4)
    print(f"run_task: {per_task:.3f} s CPU per run over {n} runs, {1e3 * outside:.1f} ms of it besides "
          "run_scenario (the scenario built from the mapping, evaluation, record)")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2), encoding="utf-8")


if __name__ == "__main__":
    main()
