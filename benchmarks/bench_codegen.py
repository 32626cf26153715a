#!/usr/bin/env python3
"""Benchmark the generated code and the generator (run: python benchmarks/bench_codegen.py).

Prints, each measured in this run next to its baseline:

* generated Python ``decide()`` per call vs the runtime's ``FaultResponder.decide`` (target
  <= 2 us per call);
* generated C ``<spec>_fr_decide_prepared()`` (the decision on tables prepared once by
  ``<spec>_fr_prepare``) and ``<spec>_fr_decide()`` (on the tables themselves) per call, timed by
  a loop inside C (``-O2``), vs an empty call through a function pointer in the same loop
  (target median <= 20 ns per call); ``--baseline-c DIR`` times the C of another version in DIR
  in the same run, the binaries alternating;
* ``visors-logic generate spec/visors`` wall time including SVG rendering, vs
  ``visors-logic check spec/visors`` (target <= 5 s).

No assertions: the numbers are for people. Requires gcc for the C part and Graphviz dot for SVG.
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from visors_logic import load_spec  # noqa: E402
from visors_logic.codegen import c99, python_module  # noqa: E402
from visors_logic.codegen.model import Model  # noqa: E402
from visors_logic.runtime.response import FaultResponder  # noqa: E402


def _inputs(model: Model, n: int, seed: int = 1) -> list[tuple]:
    """FR calls as FD would make them: any L2 input, sparse subsystem errors, some collision risk."""
    rng = random.Random(seed)
    nsub = len(model.subsystems)
    out = []
    inputs = model.fr.l2.inputs
    for k in range(n):
        st = {s.id: s.polarity == "working" for s in model.spec.statuses}
        index = k % (1 << len(inputs))
        for i, name in enumerate(inputs):
            st[name] = bool(index >> (len(inputs) - 1 - i) & 1)
        for r in model.fr.l1.rules:
            if rng.random() < 0.05:
                st[r.status] = True
        st[model.fr.l3.status] = rng.random() < 0.05
        out.append((st, rng.choice(model.roles), rng.choice(model.fr_regimes),
                    tuple(rng.random() < 0.9 for _ in range(nsub)),
                    tuple(rng.randint(0, model.fr.l1.power_cycle_limit) for _ in range(nsub)),
                    rng.choice((-1, 40, 80))))
    return out


def _per_call(fn, inputs, repeats: int) -> float:
    """Median over ``repeats`` of (loop time / calls), in seconds."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for args in inputs:
            fn(*args)
        times.append((time.perf_counter() - t0) / len(inputs))
    return statistics.median(times)


def bench_python(spec, model: Model, tmp: Path, repeats: int) -> tuple[float, float]:
    path = tmp / "bench_tables.py"
    path.write_text(python_module.generate(model)[python_module.relpath(model)])
    mod_spec = importlib.util.spec_from_file_location("bench_tables", path)
    mod = importlib.util.module_from_spec(mod_spec)
    mod_spec.loader.exec_module(mod)
    inputs = _inputs(model, 4096)
    baseline = _per_call(FaultResponder(spec).decide, inputs, repeats)
    generated = _per_call(mod.decide, inputs, repeats)
    return generated, baseline


C_BENCH = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "HEADER"

#define N_INPUTS 4096
#define REPEATS REPS

static bool st[N_INPUTS][P_N_STATUSES];
static uint8_t role[N_INPUTS], regime[N_INPUTS];
static bool on[N_INPUTS][P_N_SUBSYSTEMS];
static uint8_t cycles[N_INPUTS][P_N_SUBSYSTEMS];
static int32_t ep[N_INPUTS];
static double per[REPEATS];
static long sink;

static uint32_t lcg(uint32_t *s) { *s = *s * 1664525u + 1013904223u; return *s >> 8; }

static void empty(const PFX_fr_tables_t *t, const bool *s, uint8_t r, uint8_t g, const bool *o,
                  const uint8_t *c, int32_t e, PFX_decision_t *d)
{
    (void)t; (void)s; (void)g; (void)o; (void)c; (void)e;
    d->level = r;
}

typedef void (*decide_fn)(const PFX_fr_tables_t *, const bool *, uint8_t, uint8_t, const bool *,
                          const uint8_t *, int32_t, PFX_decision_t *);

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One line: the name, then the time per call [ns] of each repeat (N_INPUTS calls each). */
static void report(const char *name)
{
    int k;
    printf("%s", name);
    for (k = 0; k < REPEATS; ++k) printf(" %.3f", per[k]);
    printf("\n");
}

/* The loop each function is timed in: the same for the decision and the empty call. */
#define TIME_LOOP(CALL) do { \
        int k_, i_; \
        PFX_decision_t d_; \
        for (k_ = 0; k_ < REPEATS; ++k_) { \
            const double t0_ = now(); \
            for (i_ = 0; i_ < N_INPUTS; ++i_) { \
                CALL(st[i_], role[i_], regime[i_], on[i_], cycles[i_], ep[i_], &d_); \
                sink += d_.level + d_.rule; \
            } \
            per[k_] = (now() - t0_) * 1e9 / N_INPUTS; \
        } \
    } while (0)

static volatile decide_fn decide_ptr = PFX_fr_decide;
static volatile decide_fn empty_ptr = empty;

#define CALL_TABLES(...) f(&PFX_fr_default_tables, __VA_ARGS__)

static void time_tables(volatile decide_fn fn, const char *name)
{
    const decide_fn f = fn;
    TIME_LOOP(CALL_TABLES);
    report(name);
}

#ifdef HAVE_PREPARED
typedef void (*prepared_fn)(const PFX_fr_prepared_t *, const bool *, uint8_t, uint8_t, const bool *,
                            const uint8_t *, int32_t, PFX_decision_t *);
static volatile prepared_fn prepared_ptr = PFX_fr_decide_prepared;
static PFX_fr_prepared_t prepared;
#define CALL_PREPARED(...) f(&prepared, __VA_ARGS__)

static void time_prepared(void)
{
    const prepared_fn f = prepared_ptr;
    TIME_LOOP(CALL_PREPARED);
    report("prepared");
}

/* fr_prepare is called once per accepted table upload; timed for the record. */
static void time_prepare(void)
{
    static PFX_fr_prepared_t out[64];
    int k, i;
    for (k = 0; k < REPEATS; ++k) {
        const double t0 = now();
        for (i = 0; i < 64; ++i) PFX_fr_prepare(&PFX_fr_default_tables, &out[i]);
        per[k] = (now() - t0) * 1e9 / 64;
        sink += out[k % 64].l2_n_rows;
    }
    report("prepare");
}

/* Both decisions agree on every benchmark input (a benchmark of a wrong function is no use). */
static int same(void)
{
    int i;
    for (i = 0; i < N_INPUTS; ++i) {
        PFX_decision_t a, b;
        memset(&a, 0, sizeof a);
        memset(&b, 0, sizeof b);
        PFX_fr_decide(&PFX_fr_default_tables, st[i], role[i], regime[i], on[i], cycles[i], ep[i], &a);
        PFX_fr_decide_prepared(&prepared, st[i], role[i], regime[i], on[i], cycles[i], ep[i], &b);
        if (memcmp(&a, &b, sizeof a) != 0) return 0;
    }
    return 1;
}
#endif

int main(void)
{
    uint32_t seed = 1u;
    unsigned i, j;
    for (i = 0; i < N_INPUTS; ++i) {
        for (j = 0; j < P_N_STATUSES; ++j) st[i][j] = P_status_working[j];
        for (j = 0; j < P_L2_N_INPUTS; ++j) st[i][P_l2_input_status[j]] = ((i >> (P_L2_N_INPUTS - 1u - j)) & 1u) != 0u;
        for (j = 0; j < P_L1_N_RULES; ++j) if (lcg(&seed) % 20u == 0u) st[i][P_l1_status[j]] = true;
        if (lcg(&seed) % 20u == 0u) st[i][PFX_fr_default_tables.l3_status] = true;
        role[i] = (uint8_t)(lcg(&seed) % P_N_ROLES);
        regime[i] = (uint8_t)(1u + lcg(&seed) % (P_N_REGIMES - 1u));
        for (j = 0; j < P_N_SUBSYSTEMS; ++j) {
            on[i][j] = lcg(&seed) % 10u != 0u;
            cycles[i][j] = (uint8_t)(lcg(&seed) % 4u);
        }
        ep[i] = (int32_t)(lcg(&seed) % 3u) * 40 - 1;
    }
    time_tables(decide_ptr, "tables");
    time_tables(empty_ptr, "empty");
#ifdef HAVE_PREPARED
    PFX_fr_prepare(&PFX_fr_default_tables, &prepared);
    if (!same()) { fprintf(stderr, "fr_decide_prepared differs from fr_decide\n"); return 1; }
    time_prepared();
    time_prepare();
#endif
    printf("sink %ld\n", sink);
    return 0;
}
"""


def _c_bench_exe(model: Model, c_dir: Path, work: Path, repeats: int) -> Path:
    """The benchmark compiled (-O2) against the generated C in ``c_dir`` (``<name>_logic.{h,c}``)."""
    h_rel, c_rel = c99.relpaths(model)
    header = (c_dir / Path(h_rel).name).read_text()
    p, P = f"{model.name}_", model.name.upper() + "_"
    source = (C_BENCH.replace("HEADER", Path(h_rel).name).replace("REPS", str(repeats))
              .replace("PFX_", p).replace("P_N_", f"{P}N_").replace("P_L2_N_", f"{P}L2_N_")
              .replace("P_L1_N_", f"{P}L1_N_").replace("P_status", f"{p}status")
              .replace("P_l2_", f"{p}l2_").replace("P_l1_", f"{p}l1_"))
    work.mkdir(parents=True, exist_ok=True)
    (work / "bench.c").write_text(source)
    exe = work / "bench"
    flags = ["-DHAVE_PREPARED"] if f"{p}fr_decide_prepared(" in header else []
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", *flags, "-I", str(c_dir), "-o", str(exe),
                    str(work / "bench.c"), str(c_dir / Path(c_rel).name)], check=True)
    return exe


def bench_c(model: Model, tmp: Path, repeats: int, baseline: Path | None = None,
            rounds: int = 5) -> dict[str, dict[str, float]] | None:
    """Median ns per call of each C function (``tables``: fr_decide on the tables, ``prepared``:
    fr_decide_prepared, ``empty``, ``prepare``), for the C generated now (``new``) and, if given,
    the C in ``baseline`` (``old``); the binaries run alternately, ``rounds`` times each."""
    if not shutil.which("gcc"):
        return None
    files = c99.generate(model)
    new_dir = tmp / "c_new"
    new_dir.mkdir()
    for rel, text in files.items():
        (new_dir / Path(rel).name).write_text(text)
    exes = {"new": _c_bench_exe(model, new_dir, tmp / "bench_new", repeats)}
    if baseline is not None:
        exes["old"] = _c_bench_exe(model, baseline, tmp / "bench_old", repeats)
    samples: dict[str, dict[str, list[float]]] = {k: {} for k in exes}
    for _ in range(rounds):
        for key, exe in exes.items():
            out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
            for line in out.splitlines():
                name, *values = line.split()
                if name != "sink":
                    samples[key].setdefault(name, []).extend(float(v) for v in values)
    return {key: {name: statistics.median(v) for name, v in per.items()} for key, per in samples.items()}


def bench_generate(repeats: int) -> tuple[float, float]:
    cli = [sys.executable, "-m", "visors_logic"]
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    gen, check = [], []
    with tempfile.TemporaryDirectory() as out:
        for k in range(repeats):
            t0 = time.perf_counter()
            subprocess.run(cli + ["check", "spec/visors", "-q"], cwd=REPO, env=env, check=True)
            check.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            subprocess.run(cli + ["generate", "spec/visors", "--out", f"{out}/g{k}", "-q"], cwd=REPO, env=env,
                           check=True)
            gen.append(time.perf_counter() - t0)
    return statistics.median(gen), statistics.median(check)


C_TARGET_NS = 20.0


def print_c(c: dict[str, dict[str, float]], py_base: float | None) -> None:
    new = c["new"]
    empty = new["empty"]
    if "prepared" in new:
        ns = new["prepared"]
        print(f"C decide, prepared tables (-O2) {ns:8.1f} ns/call   target <= {C_TARGET_NS:g} ns  "
              f"{'OK' if ns <= C_TARGET_NS else 'OVER'}   = {ns / empty:.1f}x the empty call")
        print(f"C prepare (once per upload)     {new['prepare']:8.1f} ns/call")
    print(f"C decide on the tables (-O2)    {new['tables']:8.1f} ns/call   "
          f"= {new['tables'] / empty:.1f}x the empty call")
    print(f"C empty call (baseline)         {empty:8.1f} ns/call"
          + (f"   runtime Python/C = {py_base * 1e9 / new.get('prepared', new['tables']):.0f}x" if py_base else ""))
    old = c.get("old")
    if old is not None:
        print(f"baseline C (--baseline-c), same run: decide {old['tables']:.1f} ns/call = "
              f"{old['tables'] / old['empty']:.1f}x its empty call ({old['empty']:.1f} ns)"
              + (f"; prepared decide of its C {old['prepared']:.1f} ns" if "prepared" in old else ""))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--baseline-c", type=Path, metavar="DIR",
                        help="also time the C in DIR (<name>_logic.h/.c generated by another version), "
                             "alternating with the C generated now")
    parser.add_argument("--only-c", action="store_true", help="time only the generated C")
    args = parser.parse_args()
    spec = load_spec(REPO / "spec" / "visors")
    model = Model(spec)
    print(f"spec {spec.name!r} (fingerprint {model.fingerprint}); Python {sys.version.split()[0]}; "
          f"dot {'found' if shutil.which('dot') else 'MISSING (no SVG)'}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if args.only_c:
            c = bench_c(model, tmp, max(args.repeats, 31), args.baseline_c)
            if c is None:
                print("C decide: gcc not found, skipped")
                return 1
            print_c(c, None)
            return 0
        py, py_base = bench_python(spec, model, tmp, args.repeats)
        print(f"python decide (generated)       {py * 1e6:8.3f} us/call   target <= 2 us   "
              f"{'OK' if py <= 2e-6 else 'OVER'}")
        print(f"python decide (runtime baseline){py_base * 1e6:8.3f} us/call   generated/runtime = {py / py_base:.2f}x")
        c = bench_c(model, tmp, max(args.repeats, 31), args.baseline_c)
        if c is None:
            print("C decide: gcc not found, skipped")
        else:
            print_c(c, py_base)
    gen, check = bench_generate(max(3, args.repeats // 5))
    print(f"generate spec/visors (incl. SVG) {gen:7.3f} s          target <= 5 s    {'OK' if gen <= 5 else 'OVER'}")
    print(f"check spec/visors (baseline)     {check:7.3f} s          generate/check = {gen / check:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
