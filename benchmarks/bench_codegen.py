#!/usr/bin/env python3
"""Benchmark the generated code and the generator (run: python benchmarks/bench_codegen.py).

Prints, each measured in this run next to its baseline:

* generated Python ``decide()`` per call vs the runtime's ``FaultResponder.decide`` (target
  <= 2 us per call);
* generated C ``<spec>_fr_decide()`` per call, timed by a loop inside C (``-O2``), vs an empty
  call through a function pointer in the same loop (target median <= 100 ns per call);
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
#include <time.h>
#include "HEADER"

#define N_INPUTS 4096
#define REPEATS REPS

static bool st[N_INPUTS][P_N_STATUSES];
static uint8_t role[N_INPUTS], regime[N_INPUTS];
static bool on[N_INPUTS][P_N_SUBSYSTEMS];
static uint8_t cycles[N_INPUTS][P_N_SUBSYSTEMS];
static int32_t ep[N_INPUTS];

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

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_ns(volatile decide_fn fn, long *sink)
{
    static double per[REPEATS];
    PFX_decision_t d;
    int k, i;
    for (k = 0; k < REPEATS; ++k) {
        const decide_fn f = fn;
        const double t0 = now();
        for (i = 0; i < N_INPUTS; ++i) {
            f(&PFX_fr_default_tables, st[i], role[i], regime[i], on[i], cycles[i], ep[i], &d);
            *sink += d.level + d.rule;
        }
        per[k] = (now() - t0) * 1e9 / N_INPUTS;
    }
    qsort(per, REPEATS, sizeof per[0], cmp);
    return per[REPEATS / 2];
}

int main(void)
{
    uint32_t seed = 1u;
    long sink = 0;
    int i, j;
    for (i = 0; i < N_INPUTS; ++i) {
        for (j = 0; j < P_N_STATUSES; ++j) st[i][j] = P_status_working[j];
        for (j = 0; j < P_L2_N_INPUTS; ++j) st[i][P_l2_input_status[j]] = ((i >> (P_L2_N_INPUTS - 1 - j)) & 1) != 0;
        for (j = 0; j < P_L1_N_RULES; ++j) if (lcg(&seed) % 20u == 0u) st[i][P_l1_status[j]] = true;
        if (lcg(&seed) % 20u == 0u) st[i][PFX_fr_default_tables.l3_status] = true;
        role[i] = (uint8_t)(lcg(&seed) % P_N_ROLES);
        regime[i] = (uint8_t)(1u + lcg(&seed) % (P_N_REGIMES - 1u));
        for (j = 0; j < P_N_SUBSYSTEMS; ++j) { on[i][j] = lcg(&seed) % 10u != 0u; cycles[i][j] = (uint8_t)(lcg(&seed) % 4u); }
        ep[i] = (int32_t)(lcg(&seed) % 3u) * 40 - 1;
    }
    printf("%.3f %.3f %ld\n", median_ns(PFX_fr_decide, &sink), median_ns(empty, &sink), sink);
    return 0;
}
"""


def bench_c(model: Model, tmp: Path, repeats: int) -> tuple[float, float] | None:
    if not shutil.which("gcc"):
        return None
    files = c99.generate(model)
    h_rel, c_rel = c99.relpaths(model)
    (tmp / Path(h_rel).name).write_text(files[h_rel])
    (tmp / Path(c_rel).name).write_text(files[c_rel])
    p, P = f"{model.name}_", model.name.upper() + "_"
    source = (C_BENCH.replace("HEADER", Path(h_rel).name).replace("REPS", str(repeats))
              .replace("PFX_", p).replace("P_N_", f"{P}N_").replace("P_L2_N_", f"{P}L2_N_")
              .replace("P_L1_N_", f"{P}L1_N_").replace("P_status", f"{p}status")
              .replace("P_l2_", f"{p}l2_").replace("P_l1_", f"{p}l1_"))
    source = source.replace("#include <time.h>", "#include <time.h>\n#include <stdlib.h>")
    (tmp / "bench.c").write_text(source)
    exe = tmp / "bench"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-o", str(exe), str(tmp / "bench.c"),
                    str(tmp / Path(c_rel).name)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    return float(out[0]), float(out[1])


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


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    spec = load_spec(REPO / "spec" / "visors")
    model = Model(spec)
    print(f"spec {spec.name!r} (fingerprint {model.fingerprint}); Python {sys.version.split()[0]}; "
          f"dot {'found' if shutil.which('dot') else 'MISSING (no SVG)'}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        py, py_base = bench_python(spec, model, tmp, args.repeats)
        print(f"python decide (generated)       {py * 1e6:8.3f} us/call   target <= 2 us   "
              f"{'OK' if py <= 2e-6 else 'OVER'}")
        print(f"python decide (runtime baseline){py_base * 1e6:8.3f} us/call   generated/runtime = {py / py_base:.2f}x")
        c = bench_c(model, tmp, max(args.repeats, 31))
        if c is None:
            print("C decide: gcc not found, skipped")
        else:
            ns, empty_ns = c
            print(f"C decide (generated, -O2)       {ns:8.1f} ns/call   target <= 100 ns "
                  f"{'OK' if ns <= 100 else 'OVER'}")
            print(f"C empty call (baseline)         {empty_ns:8.1f} ns/call   decide/empty = {ns / empty_ns:.1f}x; "
                  f"runtime Python/C = {py_base * 1e9 / ns:.0f}x")
    gen, check = bench_generate(max(3, args.repeats // 5))
    print(f"generate spec/visors (incl. SVG) {gen:7.3f} s          target <= 5 s    {'OK' if gen <= 5 else 'OVER'}")
    print(f"check spec/visors (baseline)     {check:7.3f} s          generate/check = {gen / check:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
