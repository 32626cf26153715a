"""The measurement loop shared by bench_campaign.py (VISORS pair-days) and bench_fleet_campaign.py
(the 16-spacecraft fleet): the campaign's first runs as plain sims one after another (the
baseline), then ``visors-logic campaign`` in each configuration (1 worker in process, 2 local
worker processes, a Dask ``LocalCluster`` of 2 worker processes when distributed is installed),
timed by wall clock and by the CPU seconds of this process and its reaped workers.

Each benchmark keeps its own figures (what a run is worth, which summary fields it reports); this
module only measures.
"""
from __future__ import annotations

import json
import resource
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any


def load_average() -> float:
    """The machine's one-minute load average."""
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def cpu_s() -> float:
    """CPU seconds of this process and of its finished (reaped) children: the campaign's workers
    once their pool or cluster has shut down. Less sensitive than wall time to other load on the
    machine (not immune: shared cores and caches slow each instruction)."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def baseline(campaign: Any, runs: int, simulate: Callable[[Path], float]) -> tuple[float, float, float]:
    """The campaign's first ``runs`` runs as plain sims, one after another: each run's scenario
    file written (not timed by the wall clock), then ``simulate(path)`` (load, run, evaluate: what
    ``visors-logic sim`` does per scenario) timed. Returns (wall seconds of the simulations, the
    sum of what ``simulate`` returned, CPU seconds of the whole loop, files included)."""
    from visors_logic.campaign.sampling import run_scenario_dict, scenario_yaml

    wall = total = 0.0
    c0 = cpu_s()
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(runs):
            where = Path(tmp) / f"run{i}.yaml"
            where.write_text(scenario_yaml(run_scenario_dict(campaign, i), campaign, where), encoding="utf-8")
            t0 = time.perf_counter()
            total += simulate(where)
            wall += time.perf_counter() - t0
    return wall, total, cpu_s() - c0


@dataclass(frozen=True)
class Configuration:
    label: str
    options: list[str]  # the campaign command's options; empty for the Dask cluster (its address added)
    workers: int
    dask: bool = False


def configurations() -> Iterator[Configuration]:
    """The configurations measured: 1 worker in process, 2 local processes, and a Dask
    LocalCluster of 2 worker processes if distributed is installed (else a note printed)."""
    yield Configuration("1 worker (in process)", ["--workers", "1"], 1)
    yield Configuration("2 local processes", ["--workers", "2"], 2)
    try:
        import distributed  # noqa: F401  (only whether it imports)
    except ImportError:
        print("distributed is not installed: no Dask figure")
        return
    yield Configuration("Dask LocalCluster, 2 worker processes", [], 2, dask=True)


@dataclass(frozen=True)
class Measured:
    summary: dict  # the campaign's summary.json
    wall_s_runs: float  # the runs loop (summary's wall_s_this_invocation, SQLite commits included)
    wall_s_command: float  # the whole command
    cpu_s: float  # this process and its reaped workers; for Dask, the cluster's start-up and shut-down included


def _campaign(campaign_file: Path, runs: int, options: list[str]) -> tuple[dict, float]:
    from visors_logic.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        t0 = time.perf_counter()
        main(["-q", "campaign", str(campaign_file), "--out", str(out), "--runs", str(runs), *options])
        total = time.perf_counter() - t0
        summary = json.loads((out / "summary.json").read_text())
    return summary, total


def measure(campaign_file: Path, runs: int, config: Configuration) -> Measured:
    """``visors-logic campaign campaign_file --runs runs`` in ``config``, into a temporary directory."""
    c0 = cpu_s()
    if config.dask:
        from distributed import LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster:
            summary, total = _campaign(campaign_file, runs, [*config.options, "--scheduler", cluster.scheduler_address])
    else:
        summary, total = _campaign(campaign_file, runs, config.options)
    cpu = cpu_s() - c0
    return Measured(summary, summary["wall_s_this_invocation"], total, cpu)
