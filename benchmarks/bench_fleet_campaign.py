"""Benchmark: fleet campaign throughput (issue 12 item 6): runs per second of the 16-spacecraft,
one-simulated-hour campaign (scenarios/campaigns/aff_sixteen.yaml: 3D CRTBP at L2, every
member's AFF, filter, centre, controller and monitor in the loop), as a ratio to the plain
fleet sim of the same runs in the same process and run (immune to load drift between runs).

Measured:

* baseline: the campaign's first runs as plain fleet sims, one after another (the run's scenario
  file, ``fleet.scenario.load``, ``fleet.sim.run``, the expectations: what ``visors-logic sim``
  does per fleet scenario), no store;
* ``visors-logic campaign`` with 1 worker (in process), 2 local worker processes, and a Dask
  ``LocalCluster`` of 2 worker processes: runs per second over the runs loop (the SQLite
  commits included), the ratio to the baseline, and the CPU seconds per run (this process and
  its reaped workers), whose ratio to the baseline's does not depend on other load.

Run: .venv/bin/python benchmarks/bench_fleet_campaign.py [--runs N] [--baseline-runs M] [--json FILE]
(default: 4 runs per configuration, 2 baseline runs, benchmarks/results/fleet_campaign.json).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
from pathlib import Path

import _campaign_bench as bench  # benchmarks/ is on sys.path when a benchmark is run as a script

ROOT = Path(__file__).resolve().parents[1]
CAMPAIGN = ROOT / "scenarios" / "campaigns" / "aff_sixteen.yaml"
RESULT = ROOT / "benchmarks" / "results" / "fleet_campaign.json"


def baseline(campaign, runs: int) -> tuple[float, float]:
    """Wall and CPU seconds of the campaign's first ``runs`` runs as plain fleet sims."""
    from visors_logic.fleet.scenario import evaluate, load
    from visors_logic.fleet.sim import run

    def simulate(where: Path) -> float:
        sc = load(where)
        evaluate(sc, run(sc.config))
        return 1.0

    wall, _runs, cpu = bench.baseline(campaign, runs, simulate)
    return wall, cpu


def campaign_run(runs: int, config: bench.Configuration) -> tuple[dict, float]:
    """The campaign's figures in ``config`` and its CPU seconds."""
    m = bench.measure(CAMPAIGN, runs, config)
    loop, summary = m.wall_s_runs, m.summary
    return {"runs": runs, "wall_s_runs": round(loop, 3), "wall_s_command": round(m.wall_s_command, 3),
            "runs_per_s": round(runs / loop, 5), "s_per_run": round(loop / runs, 2),
            "outcomes": {k: v for k, v in summary["outcomes"].items() if v},
            "rms_formation_error_m_median": summary["fleet"]["rms_formation_error_m"]["median"],
            "false_alarms": summary["fleet"]["false_alarms"]}, m.cpu_s


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=4, help="runs per configuration (default 4)")
    ap.add_argument("--baseline-runs", type=int, default=2, help="plain sims for the baseline (default 2)")
    ap.add_argument("--json", type=Path, default=RESULT, help=f"write the figures here (default {RESULT})")
    args = ap.parse_args()
    from visors_logic.campaign.model import load_campaign

    campaign = load_campaign(CAMPAIGN)
    load0 = bench.load_average()
    base_s, base_cpu = baseline(campaign, args.baseline_runs)
    base_rate = args.baseline_runs / base_s
    print(f"baseline: {args.baseline_runs} plain fleet sims (16 spacecraft, 1 h): {base_s / args.baseline_runs:.1f} s "
          f"per run ({base_rate:.4f} runs/s), CPU {base_cpu / args.baseline_runs:.1f} s per run; load {load0}")
    figures: dict = {
        "campaign": str(CAMPAIGN.relative_to(ROOT)), "when_utc": datetime.datetime.now(datetime.UTC).isoformat(
            timespec="seconds"), "cores": os.cpu_count(),
        "baseline": {"runs": args.baseline_runs, "s_per_run": round(base_s / args.baseline_runs, 2),
                     "runs_per_s": round(base_rate, 5), "cpu_s_per_run": round(base_cpu / args.baseline_runs, 2),
                     "load_average_before": load0},
        "configurations": {}}
    for config in bench.configurations():
        label = config.label
        r, cpu = campaign_run(args.runs, config)
        r["ratio_to_plain_sim"] = round(r["runs_per_s"] / base_rate, 3)
        r["cpu_s_per_run"] = round(cpu / args.runs, 2)
        r["cpu_ratio_to_plain_sim"] = round((base_cpu / args.baseline_runs) / (cpu / args.runs), 3)
        r["load_average_after"] = bench.load_average()
        figures["configurations"][label] = r
        print(f"{label}: {r['runs']} runs in {r['wall_s_runs']:.1f} s (command {r['wall_s_command']:.1f} s): "
              f"{r['runs_per_s']:.4f} runs/s = {r['ratio_to_plain_sim']:.2f} x the plain sim; CPU "
              f"{r['cpu_s_per_run']:.1f} s per run ({r['cpu_ratio_to_plain_sim']:.2f} x the plain sim's efficiency); "
              f"outcomes {r['outcomes']}; load {r['load_average_after']}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(figures, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
