"""Timing of ``visors-logic prove`` (visors_logic.verify).

Run:  python benchmarks/bench_prove.py [--bounds 1 2 3 4] [--repeats 3] [--big-repeats 1]

Cases, all on spec/visors and measured in the same run:

* ``prove_end_to_end``  -- ``python -m visors_logic prove spec/visors --format json`` as a
                           subprocess: interpreter start, imports, load, all properties with the
                           default options (assumption checks, non-vacuity and reachability
                           included). Target <= 10 s.
* ``load_spec``         -- load_spec(spec/visors) alone (front end, for reference).
* ``table_checks``      -- the table properties (l2.*, fd.*) through Prover.run on a loaded spec.
                           Target <= 1 s. This is the baseline of ``x_tables``.
* ``formation_bound_k`` -- the formation properties (invariants and step properties, default
                           Options, assumption checks included) with Options(bound=k), for each k
                           in --bounds; ``x_bound2`` = time / time at bound 2, ``x_tables`` =
                           time / table_checks.
* ``formation_bound_2_unshared`` -- the bound-2 formation proofs with every unrolling encoding
                           its own steps (``engine.SHARE_UNROLLINGS = False``): the baseline of
                           ``x_unshared`` (= unshared / shared).
* ``core_bound_k``      -- the same proofs with assumption_checks=False (Houdini, the inductive
                           checks and the unsat cores, without re-proving and BMC per dropped
                           assumption): how the proof itself grows with k. Cheap: median of
                           --repeats.

Cheap cases (table checks, load, core proofs) report the median of --repeats runs (default 3); the big ones
(end to end, formation) the median of --big-repeats runs (default 1). Prints a table and writes
benchmarks/results/prove.json. No times are asserted anywhere: this is a measurement.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from visors_logic.spec.load import load_spec  # noqa: E402
from visors_logic.verify import engine  # noqa: E402
from visors_logic.verify.properties import catalogue  # noqa: E402
from visors_logic.verify.prove import Options, Prover  # noqa: E402

SPEC = REPO / "spec" / "visors"
RESULTS = REPO / "benchmarks" / "results" / "prove.json"
TARGETS = {"prove_end_to_end": 10.0, "table_checks": 1.0}


def _median(xs):
    return statistics.median(xs) if xs else None


def _runs(fn, repeats):
    times, last = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        last = fn()
        times.append(time.perf_counter() - t0)
    return times, last


def end_to_end(repeats: int) -> dict:
    def once():
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "prove.json"
            proc = subprocess.run([sys.executable, "-m", "visors_logic", "prove", str(SPEC),
                                   "--format", "json", "--out", str(out)],
                                  cwd=REPO, capture_output=True, text=True)
            doc = json.loads(out.read_text()) if out.exists() else {}
            return proc.returncode, doc
    times, (code, doc) = _runs(once, repeats)
    summary = doc.get("summary", {})
    return {"seconds": _median(times), "runs": times, "exit_code": code,
            "summary": {k: summary.get(k) for k in ("proved", "violated", "bounded", "unknown")},
            "per_property": {p["name"]: p["seconds"] for p in doc.get("properties", [])}}


def load_only(repeats: int) -> dict:
    times, _ = _runs(lambda: load_spec(SPEC), repeats)
    return {"seconds": _median(times), "runs": times}


def tables(repeats: int) -> dict:
    spec = load_spec(SPEC)
    props = [p for p in catalogue(spec) if p.kind == "table"]

    def once():
        return Prover(spec, Options()).run(props)
    times, results = _runs(once, repeats)
    return {"seconds": _median(times), "runs": times, "properties": [p.name for p in props],
            "statuses": {r.name: r.status for r in results}}


def formation(bound: int, repeats: int, assumption_checks: bool = True) -> dict:
    spec = load_spec(SPEC)
    props = [p for p in catalogue(spec) if p.kind != "table"]
    last = {}

    def once():
        t0 = time.perf_counter()
        prover = Prover(spec, Options(bound=bound, assumption_checks=assumption_checks))
        build = time.perf_counter() - t0
        results = prover.run(props)
        h = prover.houdini(prover.model.assumption_ids)
        last.update(build=build, results=results, houdini=h)
    times, _ = _runs(once, repeats)
    results = last["results"]
    statuses = {}
    for r in results:
        statuses[r.status] = statuses.get(r.status, 0) + 1
    return {"bound": bound, "assumption_checks": assumption_checks, "seconds": _median(times), "runs": times,
            "model_build_seconds": last["build"],
            "houdini_seconds": last["houdini"].seconds, "houdini_queries": last["houdini"].queries,
            "lemmas_kept": len(last["houdini"].kept),
            "statuses": statuses,
            "per_property": {r.name: round(r.seconds, 3) for r in results},
            "not_proved": {r.name: r.status for r in results if r.status != "proved"}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bounds", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--repeats", type=int, default=3, help="runs of the cheap cases (median)")
    ap.add_argument("--big-repeats", type=int, default=1, help="runs of end-to-end and formation cases")
    ap.add_argument("--skip-end-to-end", action="store_true")
    ap.add_argument("--out", default=str(RESULTS))
    args = ap.parse_args(argv)

    load0 = os.getloadavg()
    t_all = time.perf_counter()
    cases: dict[str, dict] = {}
    if not args.skip_end_to_end:
        print("prove spec/visors end to end ...", file=sys.stderr, flush=True)
        cases["prove_end_to_end"] = end_to_end(args.big_repeats)
    print("load_spec ...", file=sys.stderr, flush=True)
    cases["load_spec"] = load_only(args.repeats)
    print("table checks ...", file=sys.stderr, flush=True)
    cases["table_checks"] = tables(args.repeats)
    for k in args.bounds:
        print(f"formation proofs, bound {k} ...", file=sys.stderr, flush=True)
        cases[f"formation_bound_{k}"] = formation(k, args.big_repeats)
    for k in args.bounds:
        print(f"formation proofs without assumption checks, bound {k} ...", file=sys.stderr, flush=True)
        cases[f"core_bound_{k}"] = formation(k, args.repeats, assumption_checks=False)
    # Baseline in the same run: every unrolling encodes its own steps (as before the engines
    # shared them); x_unshared on formation_bound_2 is the gain.
    print("formation proofs, bound 2, unshared unrollings (baseline) ...", file=sys.stderr, flush=True)
    engine.SHARE_UNROLLINGS = False
    try:
        cases["formation_bound_2_unshared"] = formation(2, args.big_repeats)
    finally:
        engine.SHARE_UNROLLINGS = True
    shared = cases.get("formation_bound_2", {}).get("seconds")
    if shared:
        cases["formation_bound_2"]["x_unshared"] = round(
            cases["formation_bound_2_unshared"]["seconds"] / shared, 2)

    base_tables = cases["table_checks"]["seconds"]
    for name, c in cases.items():
        c["x_tables"] = round(c["seconds"] / base_tables, 1) if base_tables else None
        for family in ("formation_bound_", "core_bound_"):
            if name.startswith(family) and not name.endswith("_unshared"):
                b2 = cases.get(f"{family}2", {}).get("seconds")
                c["x_bound2"] = round(c["seconds"] / b2, 2) if b2 else None
        if name in TARGETS:
            c["target_seconds"] = TARGETS[name]
            c["within_target"] = c["seconds"] <= TARGETS[name]

    doc = {"benchmark": "prove", "spec": "spec/visors",
           "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                       "platform": platform.platform(),
                       "loadavg_start": [round(x, 2) for x in load0],
                       "loadavg_end": [round(x, 2) for x in os.getloadavg()]},
           "repeats": {"cheap": args.repeats, "big": args.big_repeats},
           "total_seconds": round(time.perf_counter() - t_all, 1),
           "cases": cases}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1) + "\n")

    print(f"{'case':22s} {'seconds':>9s} {'runs':>5s} {'x tables':>9s} {'x bound 2':>10s}  notes")
    for name, c in cases.items():
        notes = []
        if "target_seconds" in c:
            notes.append(f"target <= {c['target_seconds']:g} s: {'ok' if c['within_target'] else 'MISSED'}")
        if "statuses" in c and "bound" in c:
            notes.append(", ".join(f"{n} {s}" for s, n in sorted(c["statuses"].items())))
            notes.append(f"houdini {c['houdini_seconds']:.2f} s, {c['lemmas_kept']} lemmas")
        if "x_unshared" in c:
            notes.append(f"unshared baseline x{c['x_unshared']:.2f} slower")
        if "summary" in c:
            notes.append(f"exit {c['exit_code']}, " + ", ".join(f"{v} {k}" for k, v in c["summary"].items() if v))
        xb = f"{c['x_bound2']:.2f}" if c.get("x_bound2") is not None else ""
        xt = f"{c['x_tables']:.1f}" if c.get("x_tables") is not None else ""
        print(f"{name:22s} {c['seconds']:9.3f} {len(c['runs']):5d} {xt:>9s} {xb:>10s}  {'; '.join(notes)}")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
