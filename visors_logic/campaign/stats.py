"""Campaign statistics: outcome rates with Wilson intervals, histograms, ``summary.json``.

The Wilson score interval (Wilson 1927; Brown, Cai & DasGupta 2001 recommend it over the
normal "Wald" interval for proportions near 0 or 1 and small n -- the usual case of a failure
rate) for k successes in n trials at z = 1.96 (95 %):

    centre = (k + z^2/2) / (n + z^2),  half = z sqrt(k (n - k) / n + z^2 / 4) / (n + z^2)

It never leaves [0, 1], and for k = 0 its upper end is about 3.84 / (n + 3.84) (close to the
"rule of three", 3 / n).
"""
from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np

from .outcome import CLASSES

Z95 = 1.959963984540054


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a proportion k / n (n = 0: the whole [0, 1])."""
    if n <= 0:
        return 0.0, 1.0
    z2 = z * z
    centre = (k + z2 / 2.0) / (n + z2)
    half = z * math.sqrt(k * (n - k) / n + z2 / 4.0) / (n + z2)
    return max(0.0, centre - half), min(1.0, centre + half)


def histogram(values: list[float], bins: int = 20) -> dict[str, list]:
    vals = np.asarray([v for v in values if math.isfinite(v)], float)
    if vals.size == 0:
        return {"edges": [], "counts": []}
    counts, edges = np.histogram(vals, bins=bins)
    return {"edges": [float(e) for e in edges], "counts": [int(c) for c in counts]}


def summarize(records: list[dict], runs_total: int, campaign) -> dict[str, Any]:
    """What ``DIR/summary.json`` holds (a fleet campaign's: fleet.summarize)."""
    if getattr(campaign, "kind", "visors") == "fleet":
        from . import fleet
        return fleet.summarize(records, runs_total, campaign)
    n = len(records)
    outcomes = Counter(r["outcome"] for r in records)
    flags = Counter(f for r in records for f in r["flags"])
    ok = [r for r in records if r["outcome"] != "crashed"]
    rates = {}
    for c in CLASSES:
        k = outcomes.get(c, 0)
        lo, hi = wilson(k, n)
        rates[c] = {"count": k, "rate": k / n if n else 0.0, "wilson95": [lo, hi]}
    by_fault: dict[str, Counter] = {}
    for r in records:
        by_fault.setdefault(r["fault_class"], Counter())[r["outcome"]] += 1
    # worst first: by outcome class (both active, both maneuvering, below 5 m, ...), then separation
    worst = sorted(ok, key=lambda r: (CLASSES.index(r["outcome"]), r["min_rn_separation_m"]))[:10]
    failing = [r for r in records if r["outcome"] != "passed"]
    return {
        "campaign": campaign.name, "kind": "visors", "file": campaign.file, "seed": campaign.seed,
        "spec": str(campaign.spec_dir),
        "runs_total": runs_total, "runs_done": n,
        "outcomes": {c: outcomes.get(c, 0) for c in CLASSES},
        "flags": {c: flags.get(c, 0) for c in CLASSES if c != "passed"},
        "rates": rates,
        "cam_count_distribution": {str(k): v for k, v in sorted(Counter(r["cams"] for r in ok).items())},
        "outcome_by_fault_class": {fc: dict(c) for fc, c in sorted(by_fault.items())},
        "min_rn_separation_m": histogram([r["min_rn_separation_m"] for r in ok]),
        "delta_v_mm_s": histogram([r["delta_v_mm_s"] for r in ok]),
        "worst_runs": [{"index": r["index"], "seed": r["seed"], "campaign_seed": campaign.seed,
                        "outcome": r["outcome"], "fault_class": r["fault_class"],
                        "min_rn_separation_m": r["min_rn_separation_m"], "cams": r["cams"],
                        "delta_v_mm_s": r["delta_v_mm_s"], "replay": f"runs/{r['index']}.yaml"} for r in worst],
        "failing_runs": [r["index"] for r in failing],
        "simulated_pair_days": sum(r.get("simulated_s", 0.0) for r in records) / 86400.0,
        "wall_s_total_in_workers": sum(r.get("wall_s", 0.0) for r in records),
    }
