"""Cost of the seed-002 fleet closed loop (issue 12 item 6): seconds per simulated hour.

Run:  python benchmarks/bench_fleet.py [--quick] [--out benchmarks/results/fleet.json]

For N = 2, 4, 8, 16 spacecraft in 3D about Sun-Earth/Moon L2 (CRTBP truth, Eq. 1 at order 6,
1 s RK4 ticks, 0.25 Hz AFF, every member's EIF, centre, controller and monitor in the loop,
round-robin schedules), the wall time of one simulated hour (``--quick``: a tenth of an hour,
scaled), and as the baseline measured in the same run the bare truth propagation of the same
N bodies over the same hour (the RK4 of Eq. 1 alone, the least of three thirds of an hour).
``ratio`` = closed loop / baseline; ``truth_share_inside_loop`` = the truth's share of the
closed loop's own wall time (a baseline immune to the load changing between measurements).
Also the cost of one filter update per member (predict, Eqs. 9-10, and one measurement,
Eqs. 11-12) of the single-member :class:`InformationFilter`, against N (single-threaded BLAS,
as in the loop, and with numpy's default threads), and the wall time of
the optimal {T, N} schedule search of one member (N = 8, 2D).

With the spec's Agents (issue 12 items 5-6; ``--no-spec`` skips it): the same closed loop
with every member hosting the runtime Agent of an N-member spec (spec/aff16's files with N
members, written to a temporary directory; spec/aff5 and spec/aff16 are two of them), ticked
at 1 Hz; ``spec_s_per_sim_hour``, ``ratio_spec_vs_bare`` (against the bare closed loop of the
same run) and ``agent_us_per_member_tick`` (the Agents' wall time inside the loop, bringing
the link's messages, divided by member-ticks; ``agent_cpu_us_per_member_tick_alone``: the
Agents and their link ticked alone, CPU time). CPU seconds (process time) beside the wall
seconds: the other sessions on the machine take wall time, not CPU.

The machine is shared: compare ratios within one run, not seconds across runs.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from visors_logic.fleet import aff, relative  # noqa: E402
from visors_logic.fleet.crtbp import Lissajous, Propagator  # noqa: E402
from visors_logic.fleet.filter import InformationFilter  # noqa: E402
from visors_logic.fleet.schedule import Problem, optimise  # noqa: E402
from visors_logic.fleet.sim import FleetConfig, _one_blas_thread, layout, run  # noqa: E402
from visors_logic.spec.load import load_spec  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def fleet_spec(n: int, where: Path):
    """spec/aff16 with ``n`` members (m1..mn, one active), loaded from a directory under ``where``."""
    src, d = REPO / "spec" / "aff16", where / f"aff{n}"
    d.mkdir()
    for f in src.glob("*.yaml"):
        text = f.read_text(encoding="utf-8")
        if f.name == "mission.yaml":
            members = "".join(f"  - {{id: m{i}, title: \"Member {i}\"}}\n" for i in range(1, n + 1))
            text = re.sub(r"spacecraft:\n(  - .*\n)+", "spacecraft:\n" + members, text)
            text = text.replace("name: aff16", f"name: aff{n}").replace("spec: ../visors",
                                                                        f"spec: {REPO / 'spec' / 'visors'}")
        if f.name == "regimes.yaml":
            one = ", ".join(["active"] + ["passive"] * (n - 1))
            both = f"[{one}], [passive, active]" if n == 2 else f"[{one}]"
            text = text.replace("[" + ", ".join(["active"] + ["passive"] * 15) + "]", both)
            text = text.replace(", ".join(["passive"] * 16), ", ".join(["passive"] * n))
        (d / f.name).write_text(text, encoding="utf-8")
    return load_spec(d)


def bare_truth(n: int, seconds: float) -> float:
    prop = Propagator()
    r0, v0 = Lissajous().state(0.0)
    r = r0 + layout(n, 3, 150.0, 1)
    v = np.tile(v0, (n, 1))
    extra = np.full((n, 3), 4e-7)
    t0 = time.perf_counter()
    for _ in range(int(seconds)):
        r, v = prop.step(r, v, 1.0, extra)
    return time.perf_counter() - t0


def filter_update_us(n: int, reps: int = 200) -> float:
    dim, n_remote = 3, n - 1
    a, _ = relative.stacked(n_remote, dim, 4.0)
    q = relative.process_cov(n_remote, dim, 4.0, 1.0, 4e-7)
    r = aff.noise_cov(dim)
    x0 = np.concatenate([np.r_[layout(n, 3, 150.0, 2)[j + 1] - layout(n, 3, 150.0, 2)[0], 0, 0, 0]
                         for j in range(n_remote)])
    p0 = np.kron(np.eye(n_remote), np.diag([0.05**2] * 3 + [1e-4**2] * 3))
    f = InformationFilter(a, q, r, dim, x0, p0)
    ctrl = np.zeros(len(x0))
    t0 = time.perf_counter()
    for k in range(reps):
        f.predict(ctrl)
        slot = k % n_remote
        f.update(slot, aff.h(f.x[slot * 6:slot * 6 + 3]))
    return (time.perf_counter() - t0) / reps * 1e6


def agents_alone_us(spec, n: int, ticks: int = 300) -> float:
    """CPU microseconds per member-tick of the N Agents and their link alone (FleetLogic ticked
    with every verdict OK, as in a healthy run), without the dynamics around them."""
    from visors_logic.fleet.logic import FleetLogic

    logic = FleetLogic(spec, n)
    logic.bring_up(0.0)
    ok = np.ones((n, n), dtype=bool)
    c0 = time.process_time()
    for k in range(1, ticks + 1):
        logic.tick(float(k), ok)
    return (time.process_time() - c0) / (ticks * n) * 1e6


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--no-spec", action="store_true", help="skip the runs with the spec's Agents")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_fleet_"))
    seconds = 360.0 if args.quick else 3600.0
    scale = 3600.0 / seconds
    out: dict = {"simulated_s": seconds, "cases": []}
    for n in (2, 4, 8, 16):
        cfg = FleetConfig(n=n, dim=3, dynamics="crtbp", duration_s=seconds, architecture="switched",
                          weighting="identity", schedule="round_robin", formation_radius_m=150.0, seed=n)
        t0, c0 = time.perf_counter(), time.process_time()
        res = run(cfg)
        loop = (time.perf_counter() - t0) * scale
        loop_cpu = (time.process_time() - c0) * scale
        with _one_blas_thread():  # min of 3 thirds: the least-disturbed estimate on a shared machine
            base = min(bare_truth(n, seconds / 3) for _ in range(3)) * 3 * scale
            upd = filter_update_us(n)
        upd_threads = filter_update_us(n, 50)
        case = {"n": n, "closed_loop_s_per_sim_hour": round(loop, 3), "bare_truth_s_per_sim_hour": round(base, 3),
                "ratio_closed_loop_vs_truth": round(loop / base, 2), "filter_update_us": round(upd, 1),
                "filter_update_us_default_blas_threads": round(upd_threads, 1),
                "truth_share_inside_loop": round(res.truth_wall_s / res.wall_s, 3),
                "rms_formation_error_m": round(res.rms_formation_error(), 3),
                "closed_loop_cpu_s_per_sim_hour": round(loop_cpu, 3)}
        if not args.no_spec:
            spec = fleet_spec(n, tmp)
            t0, c0 = time.perf_counter(), time.process_time()
            res_s = run(replace(cfg, spec=spec, response="spec"))
            wall = (time.perf_counter() - t0) * scale
            cpu = (time.process_time() - c0) * scale
            assert res_s.logic is not None and res_s.logic["diagnosis_changes"] == 0
            member_ticks = res_s.logic["agent_ticks"] * n
            case.update({"spec_s_per_sim_hour": round(wall, 3), "spec_cpu_s_per_sim_hour": round(cpu, 3),
                         "ratio_spec_vs_bare": round(wall / loop, 2),
                         "ratio_spec_vs_bare_cpu": round(cpu / loop_cpu, 2),
                         "agent_us_per_member_tick": round(res_s.logic_wall_s / member_ticks * 1e6, 1),
                         "agents_share_inside_spec_loop": round(res_s.logic_wall_s / res_s.wall_s, 3),
                         "agent_cpu_us_per_member_tick_alone": round(agents_alone_us(spec, n), 1)})
        out["cases"].append(case)
        print(json.dumps(case), flush=True)
    base_n = out["cases"][0]
    for c in out["cases"]:
        c["cost_vs_n2"] = round(c["closed_loop_s_per_sim_hour"] / base_n["closed_loop_s_per_sim_hour"], 2)
    dim, n_remote = 2, 7
    a, _ = relative.stacked(n_remote, dim, 4.0)
    q = relative.process_cov(n_remote, dim, 4.0, 1.0, 4e-7)
    refs = layout(8, 2, 100.0, 3)
    prob = Problem.from_geometry(refs[1:] - refs[0], a, q, aff.noise_cov(dim), "identity")
    t0 = time.perf_counter()
    with _one_blas_thread():
        res_s = optimise(prob, 14, 1, restarts=0)
    out["schedule_search_n8_T14_s"] = round(time.perf_counter() - t0, 2)
    out["schedule_search_evaluations"] = res_s.evaluations
    print(json.dumps({k: v for k, v in out.items() if k != "cases"}))
    if args.out:
        args.out.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
