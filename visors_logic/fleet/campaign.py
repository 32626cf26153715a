"""A small seeded Monte Carlo of the correction monitor (issue 12 item 5).

:func:`fault_campaign` runs one short simulation per seed, each with one member (chosen by the
seed) that stops correcting at ``fault_at_s`` (``kind`` = ``no_correction``: the fault [AFF]
Section III.C calls undetectable; or ``stuck_thrusters``), and optionally the same seeds
without the fault. It reports the detection latency (first alarm by any healthy observer on
the faulty member, minus the fault time), the fraction detected within the run, and the
false alarms: healthy members flagged, per member-hour of healthy operation (faulty and
fault-free runs both count). Every run is deterministic for its seed.

For more than a handful of runs use a campaign file instead (``kind: campaign`` with a fleet
``base:``, e.g. scenarios/campaigns/aff_correction_monitor.yaml): ``visors-logic campaign``
runs it on local processes or a Dask cluster, resumably, with the same statistics per run
seed derived from (campaign, seed, index), Wilson and Poisson intervals, outcome classes and
an HTML report (visors_logic/campaign/fleet.py). This function stays as the in-process loop
the monitor tests use.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .sim import Fault, FleetConfig, run


def fault_campaign(base: FleetConfig, seeds: list[int], fault_at_s: float = 600.0, kind: str = "no_correction",
                   clean_runs: bool = True) -> dict:
    latencies: list[float] = []
    missed = 0
    false_alarms = 0
    healthy_hours = 0.0
    breaks = 0
    for seed in seeds:
        member = seed % base.n
        cases = [[Fault(member, fault_at_s, kind)]] + ([[]] if clean_runs else [])
        for faults in cases:
            cfg = replace(base, seed=seed, faults=faults, name=f"mc_{seed}")
            res = run(cfg)
            s = res.summary()
            false_alarms += s["false_alarms"]
            healthy_hours += (base.n - len(faults)) * base.duration_s / 3600.0
            breaks += not math.isnan(s["formation_break_s"])
            for f in s["faults"]:
                if math.isnan(f["first_alarm_s"]):
                    missed += 1
                else:
                    latencies.append(f["first_alarm_s"] - f["at_s"])
    lat = np.array(latencies)
    return {
        "runs": len(seeds) * (2 if clean_runs else 1), "faulty_runs": len(seeds), "kind": kind,
        "run_hours": base.duration_s / 3600.0, "n": base.n,
        "detected": len(latencies), "missed": missed,
        "latency_s_median": float(np.median(lat)) if len(lat) else math.nan,
        "latency_s_min": float(lat.min()) if len(lat) else math.nan,
        "latency_s_max": float(lat.max()) if len(lat) else math.nan,
        "false_alarms": false_alarms, "healthy_member_hours": healthy_hours,
        "false_alarms_per_member_hour": false_alarms / healthy_hours if healthy_hours else math.nan,
        "formation_breaks": breaks,
    }
