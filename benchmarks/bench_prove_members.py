"""Proof time against the number of members N (issue 12, item 2).

Run:  python benchmarks/bench_prove_members.py [--repeats 1] [--json FILE]

Specs, all sharing one member logic (FD, FR, modes, bus of spec/visors) and measured in the same
run: spec/visors (N = 2, max_active 1), spec/hub3 (N = 3, max_active 1), spec/hub4 (N = 4,
max_active 2). For each:

* ``houdini``  -- the largest inductive subset of the lemma candidates and invariant
                  properties (the step that proves the formation bound): wall and CPU seconds,
                  candidates, lemmas kept, solver queries;
* ``bound``    -- the formation bound property alone through ``Prover.run`` (Houdini included,
                  assumption checks and non-vacuity off): the "never more than K active" proof;
* ``core``     -- every property of the spec the same way (assumption checks off);
* ``x_n2``     -- CPU time / the N = 2 figure of the same case in this run (so the ratios do not
                  depend on the machine's load).

With ``--no-symmetry`` Houdini checks every candidate (no reduction over identical members);
the default reports both and ``x_symmetry`` = CPU with / CPU without.

The model grows with N as N member steps plus N(N-1) channels of ``capacity`` slots; the lemma
templates grow the same way (per member and per direction). No times are asserted anywhere.
"""
from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from visors_logic.spec.load import load_spec  # noqa: E402
from visors_logic.verify import engine, lemmas  # noqa: E402
from visors_logic.verify.formation import FormationModel  # noqa: E402
from visors_logic.verify.prove import Options, Prover, select  # noqa: E402

SPECS = {2: REPO / "spec" / "visors", 3: REPO / "spec" / "hub3", 4: REPO / "spec" / "hub4"}
BOUND = {2: "formation.never_both_active", 3: "formation.at_most_max_active", 4: "formation.at_most_max_active"}
RESULTS = REPO / "benchmarks" / "results" / "prove_members.json"


def synthesized(n: int, where: Path) -> Path:
    """spec/hub3 with ``n`` members (a hub and n-1 reflectors), max_active 1, and its formation
    properties only: for N beyond the shipped specs (``--members 5``)."""
    import shutil

    import yaml

    dest = where / f"hub{n}"
    shutil.copytree(SPECS[3], dest)
    mission = yaml.safe_load((dest / "mission.yaml").read_text())
    mission["extends"]["spec"] = str((SPECS[3] / mission["extends"]["spec"]).resolve())
    mission["name"] = f"hub{n}"
    mission["spacecraft"] = [{"id": "hub"}] + [{"id": f"r{i}"} for i in range(1, n)]
    (dest / "mission.yaml").write_text(yaml.safe_dump(mission, sort_keys=False))
    regimes = yaml.safe_load((dest / "regimes.yaml").read_text())
    for r in regimes["regimes"]:
        r["allowed_roles"] = [["active"] * k + ["passive"] * (n - k) for k in range(n + 1)
                              if r["id"] == "ground_controlled" or k <= 1]
        if r["id"] == "autonomous_nominal":
            r["allowed_roles"] = [["active"] + ["passive"] * (n - 1)]
    (dest / "regimes.yaml").write_text(yaml.safe_dump(regimes, sort_keys=False))
    props = yaml.safe_load((dest / "properties.yaml").read_text())
    props["properties"] = [p for p in props["properties"] if p["id"].startswith("formation.")]
    (dest / "properties.yaml").write_text(yaml.safe_dump(props, sort_keys=False))
    return dest


def _timed(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def measure(n: int, symmetry: bool) -> dict:
    if n not in SPECS:
        import tempfile

        SPECS[n] = synthesized(n, Path(tempfile.mkdtemp()))
        BOUND[n] = "formation.at_most_max_active"
    spec = load_spec(SPECS[n])
    engine.SYMMETRY = symmetry
    model = FormationModel(spec)
    prover = Prover(spec, Options(assumption_checks=False, vacuity=False))
    cands = {**lemmas.candidates(model), **prover.property_candidates}
    h, hw, hc = _timed(lambda: engine.houdini(model, cands, model.assumption_ids))
    bound, bw, bc = _timed(lambda: Prover(spec, Options(assumption_checks=False, vacuity=False)).run(
        select([BOUND[n]], prover.catalogue)))
    core, cw, cc = _timed(lambda: Prover(spec, Options(assumption_checks=False, vacuity=False)).run(
        select(None, prover.catalogue)))
    name = str(SPECS[n].relative_to(REPO)) if SPECS[n].is_relative_to(REPO) else f"spec/hub3 with {n} members"
    return {"spec": name, "members": n, "max_active": spec.role_switch.max_active,
            "channels": len(model.directions), "slots": len(model.directions) * model.bound,
            "houdini": {"wall_s": round(hw, 2), "cpu_s": round(hc, 2), "candidates": len(cands),
                        "kept": len(h.kept), "queries": h.queries},
            "bound": {"property": BOUND[n], "verdict": bound[0].status, "method": bound[0].method,
                      "wall_s": round(bw, 2), "cpu_s": round(bc, 2)},
            "core": {"properties": len(core), "proved": sum(r.status == "proved" for r in core),
                     "wall_s": round(cw, 2), "cpu_s": round(cc, 2)}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--no-symmetry", action="store_true", help="only without symmetry reduction")
    ap.add_argument("--members", type=int, nargs="*", default=[2, 3, 4])
    ap.add_argument("--json", type=Path, default=RESULTS)
    args = ap.parse_args()
    modes = [False] if args.no_symmetry else [True, False]
    runs: dict[str, dict[int, dict]] = {}
    for sym in modes:
        key = "symmetry" if sym else "no_symmetry"
        runs[key] = {}
        for n in args.members:
            reps = [measure(n, sym) for _ in range(args.repeats)]
            best = min(reps, key=lambda r: r["core"]["cpu_s"])
            for case in ("houdini", "bound", "core"):
                best[case]["cpu_s_median"] = round(statistics.median(r[case]["cpu_s"] for r in reps), 2)
            runs[key][n] = best
    engine.SYMMETRY = True
    for by_n in runs.values():
        base = by_n.get(2)
        for r in by_n.values():
            for case in ("houdini", "bound", "core"):
                if base:
                    r[case]["x_n2"] = round(r[case]["cpu_s"] / max(base[case]["cpu_s"], 1e-9), 2)
    if len(runs) == 2:
        for n, r in runs["symmetry"].items():
            other = runs["no_symmetry"][n]
            for case in ("houdini", "bound", "core"):
                r[case]["x_symmetry"] = round(r[case]["cpu_s"] / max(other[case]["cpu_s"], 1e-9), 2)
    print(f"{'run':12} {'N':>2} {'K':>2} {'slots':>5} {'cands':>5} {'kept':>4} {'queries':>7} "
          f"{'houdini s':>9} {'bound s':>8} {'core s':>7} {'core x N2':>9}")
    for key, by_n in runs.items():
        for n, r in by_n.items():
            h, b, c = r["houdini"], r["bound"], r["core"]
            print(f"{key:12} {n:>2} {r['max_active']:>2} {r['slots']:>5} {h['candidates']:>5} {h['kept']:>4} "
                  f"{h['queries']:>7} {h['cpu_s']:>9.1f} {b['cpu_s']:>8.1f} {c['cpu_s']:>7.1f} "
                  f"{c.get('x_n2', float('nan')):>9.2f}   {b['verdict']} {c['proved']}/{c['properties']}")
    out = {"benchmark": "prove_members", "machine": {"python": platform.python_version(),
                                                      "platform": platform.platform()},
           "note": "CPU seconds; x_n2 = CPU / the N=2 figure of the same run", "runs": runs}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
