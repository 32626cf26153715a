"""A finished run as a record: its outcome class, the measures the statistics read, objectives.

Outcome classes, the first that applies (``flags`` lists all that apply):

=====================  ==================================================================
both_active            both members active at once in an autonomous regime ([FM] principle:
                       one active member at a time outside ground control)
both_maneuvering       both members maneuvering at once
separation_below_5m    the minimum RN separation went below 5 m (the formation's collision
                       threshold of the campaign statistics)
failed_expectation     some expectation of the (base) scenario failed
passed                 every expectation held
crashed                the simulation raised (a bug; the record holds the error)
=====================  ==================================================================

Objectives (what ``falsify`` minimises; lower = closer to a violation):

* ``min_rn_separation_m``, ``min_3d_separation_m``, ``final_min_rn_m``: the run's separations;
* ``both_active_margin_s``: STL-style robustness of "never both active" for a spec with the
  [CONOPS] chief auto-switch: minus the seconds both were active when that happened, else the
  time the longest auto-switch buffer still had to run when it was cancelled (buffer length
  minus how long the buffer condition held). It is continuous in the fault timings where
  "both active" is a yes/no, which is what a search needs.
"""
from __future__ import annotations

import math
from typing import Any

SEPARATION_FLOOR_M = 5.0
CLASSES = ("both_active", "both_maneuvering", "separation_below_5m", "failed_expectation", "passed", "crashed")
OBJECTIVES = ("min_rn_separation_m", "min_3d_separation_m", "final_min_rn_m", "both_active_margin_s")


def fault_class(sc: dict) -> str:
    """The kinds of fault a run injects, each with the member's initial role ('none' if none)."""
    roles = {m: (sc.get("spacecraft", {}).get(m) or {}).get("role", "passive") for m in ("dsc", "osc")}
    kinds = set()
    for f in sc.get("faults") or []:
        who = f.get("spacecraft")
        if f.get("what") == "isl_outage" or who == "both":
            kinds.add(f"{f['what']}@both")
        else:
            kinds.add(f"{f['what']}@{roles.get(who, who)}")
    return "+".join(sorted(kinds)) or "none"


def longest_buffer_s(events: list, end_s: float) -> float:
    """The longest time an auto-switch buffer ran (from the runtime's log lines)."""
    start: dict[str, float] = {}
    best = 0.0
    for t, member, text in events:
        if text == "auto-switch buffer starts":
            start[member] = t
        elif text in ("auto-switch buffer cancelled",) or text.startswith("auto-switch: promoted"):
            if member in start:
                best = max(best, t - start.pop(member))
    for t0 in start.values():
        best = max(best, end_s - t0)
    return best


def record(result, checks, index: int, sc: dict, params: dict, buffer_s: float | None) -> dict[str, Any]:
    """The stored record of one finished run."""
    import numpy as np

    from ..sim.results import final_min_rn, min_3d_separation

    min_rn = float(np.min(result.rn_sep))
    dv = {m: round(v * 1e3, 4) for m, v in result.dv_total.items()}
    flags = []
    if result.both_active_autonomous_s > 0:
        flags.append("both_active")
    if result.both_maneuvering_s > 0:
        flags.append("both_maneuvering")
    if min_rn < SEPARATION_FLOOR_M:
        flags.append("separation_below_5m")
    failed = [c.name for c in checks if not c.passed]
    if failed:
        flags.append("failed_expectation")
    buffer = longest_buffer_s(result.events, result.scenario.duration_s)
    if result.both_active_autonomous_s > 0:
        margin = -float(result.both_active_autonomous_s)
    elif buffer_s is not None:
        margin = float(buffer_s - buffer)
    else:
        margin = math.inf
    return {
        "index": index, "name": sc["name"], "seed": sc["seed"], "fault_class": fault_class(sc),
        "outcome": flags[0] if flags else "passed", "flags": flags, "failed_checks": failed,
        "min_rn_separation_m": min_rn, "min_3d_separation_m": min_3d_separation(result),
        "final_min_rn_m": final_min_rn(result),
        "cams": int(sum(result.cams.values())), "cams_by_member": dict(result.cams),
        "delta_v_mm_s": round(sum(dv.values()), 4), "delta_v_by_member_mm_s": dv,
        "both_active_s": float(result.both_active_s),
        "both_active_autonomous_s": float(result.both_active_autonomous_s),
        "both_maneuvering_s": float(result.both_maneuvering_s), "role_switches": int(result.role_switches),
        "l2_rows_fired": sorted({r for rows in result.l2_rows.values() for r in rows}),
        "longest_buffer_s": buffer, "both_active_margin_s": margin,
        "final": result.final, "wall_s": round(float(result.wall_s), 4),
        "simulated_s": float(result.scenario.duration_s), "params": params,
    }


def crashed(index: int, sc: dict, params: dict, error: BaseException) -> dict[str, Any]:
    return {"index": index, "name": sc.get("name"), "seed": sc.get("seed"), "fault_class": fault_class(sc),
            "outcome": "crashed", "flags": ["crashed"], "failed_checks": [],
            "error": f"{type(error).__name__}: {error}", "params": params,
            "simulated_s": float(sc.get("duration_s", 0.0)), "wall_s": 0.0}


def objective(rec: dict, name: str) -> float:
    """The value of objective ``name`` for a record (a crashed run counts as -inf: worst)."""
    if rec["outcome"] == "crashed":
        return -math.inf
    return float(rec[name])
