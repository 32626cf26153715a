"""The prepared FR tables of the generated C (issue 8): ``<p>_fr_prepare`` derives bit sets from a
``<p>_fr_tables_t`` once, and ``<p>_fr_decide_prepared`` on them decides exactly as
``<p>_fr_decide`` on the tables themselves.

Checked three ways: against the runtime (the independent reference) on the same input spaces as
``<p>_fr_decide``; against ``<p>_fr_decide`` in C, field by field, for every 8-bit value of every
8-bit table entry (and a set of values of every priority) and for random tables with many entries
out of range at once; and under ASan/UBSan for every value of every byte of a prepared table
(whatever it holds, the decision reads in bounds and its responses are in range).
"""
from __future__ import annotations

import ctypes
import dataclasses
import os
import subprocess
from pathlib import Path

import pytest

from visors_logic.codegen import c99
from visors_logic.codegen.model import CodegenError, Model
from visors_logic.runtime.response import FaultResponder

from . import cases
from .helpers import CDecision, CLib, compile_c, need_tool

_SHIM = r"""
#include "visors_logic.h"
/* fr_decide's signature, deciding through fr_prepare + fr_decide_prepared, so that CLib (and
 * every input space it drives) can call the prepared decision. */
void shim_decide_prepared(const pfx_fr_tables_t *t, const bool statuses[PFX_N_STATUSES],
    uint8_t role, uint8_t regime, const bool subsystem_on[PFX_N_SUBSYSTEMS],
    const uint8_t power_cycles[PFX_N_SUBSYSTEMS], int32_t episode_priority, pfx_decision_t *out);
void shim_decide_prepared(const pfx_fr_tables_t *t, const bool statuses[PFX_N_STATUSES],
    uint8_t role, uint8_t regime, const bool subsystem_on[PFX_N_SUBSYSTEMS],
    const uint8_t power_cycles[PFX_N_SUBSYSTEMS], int32_t episode_priority, pfx_decision_t *out)
{
    pfx_fr_prepared_t p;
    pfx_fr_prepare(t, &p);
    pfx_fr_decide_prepared(&p, statuses, role, regime, subsystem_on, power_cycles, episode_priority, out);
}
"""

# Both decisions on the same tables, compared field by field on N_IN inputs per table: every L2
# input pattern, the other statuses set with probability 1/4 (so L3 and L1 rules apply often),
# random roles and regimes (those without fault response and one past the last too), power
# states, power-cycle counts around the limit and episode priorities around the spec's.
_EQUIVALENCE = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "visors_logic.h"

#define N_IN 384
#define L1_LEN (PFX_L1_N_RULES > 0u ? PFX_L1_N_RULES : 1u)
#define L2_LEN (PFX_L2_N_ROWS > 0u ? PFX_L2_N_ROWS : 1u)
#define N_U8_COLS (4u + PFX_L2_N_INPUTS)  /* row number, if active, if passive, mode, the inputs */

static bool st[N_IN][PFX_N_STATUSES];
static uint8_t role[N_IN], regime[N_IN], cycles[N_IN][PFX_N_SUBSYSTEMS];
static bool on[N_IN][PFX_N_SUBSYSTEMS];
static int32_t ep[N_IN];
static const int32_t PRIORITIES[] = {INT32_MIN, -2, -1, 0, 1, 39, 40, 41, 60, 79, 80, 81, INT32_MAX};
#define N_PRIORITIES (sizeof PRIORITIES / sizeof PRIORITIES[0])
static uint32_t seed = 12345u;
static unsigned long compared;

static uint32_t lcg(void) { seed = seed * 1664525u + 1013904223u; return seed >> 8; }

/* A copy of the default tables whose columns are its own, writable arrays, each allocated on
 * its own with the table's length (so that ASan sees a read past one). */
typedef struct {
    pfx_fr_tables_t t;
    uint8_t *l1[3];
    uint8_t *l2[N_U8_COLS];
    int32_t *l2_priority;
} tables_t;

static void allocate(tables_t *c)
{
    unsigned i;
    for (i = 0; i < 3u; ++i) c->l1[i] = malloc(L1_LEN);
    for (i = 0; i < N_U8_COLS; ++i) c->l2[i] = malloc(L2_LEN);
    c->l2_priority = malloc(sizeof(int32_t) * L2_LEN);
}

static void copy_defaults(tables_t *c)
{
    const pfx_fr_tables_t *d = &pfx_fr_default_tables;
    unsigned i;
    c->t = *d;
    memcpy(c->l1[0], d->l1_status, PFX_L1_N_RULES);
    memcpy(c->l1[1], d->l1_subsystem, PFX_L1_N_RULES);
    memcpy(c->l1[2], d->l1_action, PFX_L1_N_RULES);
    memcpy(c->l2[0], d->l2_row_number, PFX_L2_N_ROWS);
    memcpy(c->l2[1], d->l2_if_active, PFX_L2_N_ROWS);
    memcpy(c->l2[2], d->l2_if_passive, PFX_L2_N_ROWS);
    memcpy(c->l2[3], d->l2_mode, PFX_L2_N_ROWS);
    for (i = 0; i < PFX_L2_N_INPUTS; ++i) {
        memcpy(c->l2[4 + i], d->l2_in[i], PFX_L2_N_ROWS);
        c->t.l2_in[i] = c->l2[4 + i];
    }
    memcpy(c->l2_priority, d->l2_priority, sizeof(int32_t) * PFX_L2_N_ROWS);
    c->t.l1_status = c->l1[0]; c->t.l1_subsystem = c->l1[1]; c->t.l1_action = c->l1[2];
    c->t.l2_row_number = c->l2[0]; c->t.l2_if_active = c->l2[1]; c->t.l2_if_passive = c->l2[2];
    c->t.l2_mode = c->l2[3]; c->t.l2_priority = c->l2_priority;
}

static int same(const pfx_decision_t *a, const pfx_decision_t *b)
{
    return a->level == b->level && a->rule_level == b->rule_level && a->rule == b->rule
        && a->role_response == b->role_response && a->mode_response == b->mode_response
        && a->subsystem == b->subsystem && a->action == b->action && a->priority == b->priority
        && a->gated == b->gated;
}

static void show(const char *name, const pfx_decision_t *d)
{
    printf(" %s(level %d rule_level %d rule %d role %d mode %d subsystem %d action %d priority %d gated %d)",
           name, (int)d->level, (int)d->rule_level, (int)d->rule, (int)d->role_response, (int)d->mode_response,
           (int)d->subsystem, (int)d->action, (int)d->priority, (int)d->gated);
}

/* Entries past the rules and rows the prepared tables hold are 0 (the header says so). */
static int unused_zero(const pfx_fr_prepared_t *p)
{
    unsigned j, w;
    for (j = p->l1_n_rules; j < PFX_L1_N_RULES; ++j) {
        if (p->l1_rule[j] || p->l1_status[j] || p->l1_subsystem[j] || p->l1_action[j]) return 0;
    }
    for (j = p->l2_n_rows; j < PFX_L2_N_ROWS; ++j) {
        for (w = 0; w < PFX_STATUS_WORDS; ++w) if (p->l2_care[j][w] || p->l2_value[j][w]) return 0;
        if (p->l2_rule[j] || p->l2_if_active[j] || p->l2_if_passive[j] || p->l2_mode[j] || p->l2_priority[j]) return 0;
    }
    return 1;
}

static int check(const pfx_fr_tables_t *t, const char *what, unsigned a, unsigned b)
{
    pfx_fr_prepared_t p;
    int i;
    memset(&p, (a + b) % 2u ? 0xff : 0xa5, sizeof p);  /* whatever it held before */
    pfx_fr_prepare(t, &p);
    if (!unused_zero(&p)) { printf("UNUSED %s %u %u\n", what, a, b); return 0; }
    for (i = 0; i < N_IN; ++i) {
        pfx_decision_t x, y;
        pfx_fr_decide(t, st[i], role[i], regime[i], on[i], cycles[i], ep[i], &x);
        pfx_fr_decide_prepared(&p, st[i], role[i], regime[i], on[i], cycles[i], ep[i], &y);
        ++compared;
        if (!same(&x, &y)) {
            printf("DIFF %s %u %u input %d:", what, a, b, i);
            show("tables", &x);
            show("prepared", &y);
            printf("\n");
            return 0;
        }
    }
    return 1;
}

static uint8_t any_u8(uint32_t range) { return (uint8_t)((lcg() % 4u) ? lcg() % (range + 1u) : lcg() % 256u); }

int main(void)
{
    unsigned i, j, k, v, field;
    const unsigned kmax = PFX_L2_N_ROWS > PFX_L1_N_RULES ? PFX_L2_N_ROWS : PFX_L1_N_RULES;
    tables_t c;
    allocate(&c);
    for (i = 0; i < N_IN; ++i) {
        for (j = 0; j < PFX_N_STATUSES; ++j) st[i][j] = (lcg() % 4u) == 0u;
        for (j = 0; j < PFX_L2_N_INPUTS; ++j) st[i][pfx_l2_input_status[j]] = ((i >> j) & 1u) != 0u;
        role[i] = (uint8_t)(lcg() % (PFX_N_ROLES + 1u));       /* one past the roles too */
        regime[i] = (uint8_t)(lcg() % (PFX_N_REGIMES + 1u));   /* and one past the regimes */
        for (j = 0; j < PFX_N_SUBSYSTEMS; ++j) {
            on[i][j] = (lcg() % 5u) != 0u;
            cycles[i][j] = (uint8_t)(lcg() % (pfx_fr_default_tables.l1_power_cycle_limit + 2u));
        }
        ep[i] = PRIORITIES[lcg() % N_PRIORITIES];
    }
    copy_defaults(&c);
    if (!check(&c.t, "defaults", 0, 0)) return 1;
    /* every 8-bit value of every 8-bit entry, one entry at a time */
    for (field = 0; field < 15u + PFX_L2_N_INPUTS; ++field) {
        for (k = 0; k < kmax || k < 3u; ++k) {
            for (v = 0; v < 256u; ++v) {
                int applies = 1;
                copy_defaults(&c);
                switch (field) {
                case 0: if (k < 3u) c.t.order[k] = (uint8_t)v; else applies = 0; break;
                case 1: if (k == 0u) c.t.gate = (uint8_t)v; else applies = 0; break;
                case 2: if (k == 0u) c.t.l3_status = (uint8_t)v; else applies = 0; break;
                case 3: if (k == 0u) c.t.l3_if_active = (uint8_t)v; else applies = 0; break;
                case 4: if (k == 0u) c.t.l3_if_passive = (uint8_t)v; else applies = 0; break;
                case 5: if (k == 0u) c.t.l1_n_rules = (uint8_t)v; else applies = 0; break;
                case 6: if (k == 0u) c.t.l2_n_rows = (uint8_t)v; else applies = 0; break;
                case 7: if (k == 0u) c.t.l1_power_cycle_limit = (uint8_t)v; else applies = 0; break;
                case 8: case 9: case 10:
                    if (k < PFX_L1_N_RULES) c.l1[field - 8u][k] = (uint8_t)v; else applies = 0;
                    break;
                default:
                    if (k < PFX_L2_N_ROWS) c.l2[field - 11u][k] = (uint8_t)v; else applies = 0;
                    break;
                }
                if (applies && !check(&c.t, "entry", field, k * 256u + v)) return 1;
            }
        }
    }
    /* every priority, set to values around the spec's */
    for (k = 0; k < PFX_L2_N_ROWS + 2u; ++k) {
        for (v = 0; v < N_PRIORITIES; ++v) {
            copy_defaults(&c);
            if (k == PFX_L2_N_ROWS) c.t.l3_priority = PRIORITIES[v];
            else if (k == PFX_L2_N_ROWS + 1u) c.t.l1_priority = PRIORITIES[v];
            else c.l2_priority[k] = PRIORITIES[v];
            if (!check(&c.t, "priority", k, v)) return 1;
        }
    }
    /* random tables: every entry at once, mostly in range, some not */
    for (k = 0; k < 4000u; ++k) {
        copy_defaults(&c);
        for (i = 0; i < 3u; ++i) c.t.order[i] = any_u8(3u);
        c.t.gate = any_u8(PFX_N_GATES);
        c.t.l3_status = any_u8(PFX_N_STATUSES);
        c.t.l3_if_active = any_u8(PFX_N_MODE_RESPONSES);
        c.t.l3_if_passive = any_u8(PFX_N_MODE_RESPONSES);
        c.t.l3_priority = PRIORITIES[lcg() % N_PRIORITIES];
        c.t.l1_n_rules = any_u8(PFX_L1_N_RULES);
        c.t.l2_n_rows = any_u8(PFX_L2_N_ROWS);
        c.t.l1_power_cycle_limit = any_u8(4u);
        c.t.l1_priority = PRIORITIES[lcg() % N_PRIORITIES];
        for (j = 0; j < PFX_L1_N_RULES; ++j) {
            c.l1[0][j] = any_u8(PFX_N_STATUSES);
            c.l1[1][j] = any_u8(PFX_N_SUBSYSTEMS);
            c.l1[2][j] = any_u8(PFX_N_ACTIONS);
        }
        for (j = 0; j < PFX_L2_N_ROWS; ++j) {
            c.l2[0][j] = (uint8_t)(lcg() % 256u);
            c.l2[1][j] = any_u8(PFX_N_ROLE_RESPONSES);
            c.l2[2][j] = any_u8(PFX_N_ROLE_RESPONSES);
            c.l2[3][j] = any_u8(PFX_N_MODE_RESPONSES);
            for (i = 0; i < PFX_L2_N_INPUTS; ++i) c.l2[4 + i][j] = any_u8(PFX_N_L2_CELLS);
            c.l2_priority[j] = PRIORITIES[lcg() % N_PRIORITIES];
        }
        if (!check(&c.t, "random", k, 0)) return 1;
    }
    /* the prepared tables are a snapshot: changing the tables afterwards changes nothing */
    {
        static pfx_decision_t before[N_IN];
        pfx_fr_prepared_t p;
        copy_defaults(&c);
        pfx_fr_prepare(&c.t, &p);
        for (i = 0; i < N_IN; ++i) pfx_fr_decide(&c.t, st[i], role[i], regime[i], on[i], cycles[i], ep[i], &before[i]);
        for (j = 0; j < PFX_L2_N_ROWS; ++j) {
            c.l2[1][j] = c.l2[2][j] = c.l2[3][j] = 0u;
            for (i = 0; i < PFX_L2_N_INPUTS; ++i) c.l2[4 + i][j] = PFX_L2_CELL_IRRELEVANT;
            c.l2_priority[j] = -7;
        }
        for (j = 0; j < PFX_L1_N_RULES; ++j) c.l1[2][j] = 0u;
        c.t.order[0] = c.t.order[1] = c.t.order[2] = PFX_LEVEL_L2;
        for (i = 0; i < N_IN; ++i) {
            pfx_decision_t x;
            pfx_fr_decide_prepared(&p, st[i], role[i], regime[i], on[i], cycles[i], ep[i], &x);
            if (!same(&x, &before[i])) { printf("SNAPSHOT input %u\n", i); return 1; }
        }
    }
    printf("compared %lu\n", compared);
    return 0;
}
"""

# Every value of every byte of the prepared default tables, decided on a few inputs each; the
# sanitizers abort on any out-of-bounds read, the checks below on an out-of-range response.
_ANY_BYTES = r"""
#include <stdio.h>
#include <string.h>
#include "visors_logic.h"

int main(void)
{
    pfx_fr_prepared_t good, p;
    bool st[PFX_N_STATUSES];
    bool on[PFX_N_SUBSYSTEMS];
    uint8_t cycles[PFX_N_SUBSYSTEMS];
    unsigned b, v, i, j, role, regime;
    unsigned long calls = 0;
    pfx_fr_prepare(&pfx_fr_default_tables, &good);
    for (j = 0; j < PFX_N_SUBSYSTEMS; ++j) { on[j] = true; cycles[j] = 0u; }
    for (b = 0; b < sizeof p; ++b) {
        for (v = 0; v < 256u; ++v) {
            memcpy(&p, &good, sizeof p);
            ((unsigned char *)&p)[b] = (unsigned char)v;
            for (i = 0; i < 8u; ++i) {
                for (j = 0; j < PFX_N_STATUSES; ++j) st[j] = ((i * 7u + j) % (i + 2u)) == 0u;
                for (role = 0; role <= PFX_N_ROLES; ++role) {
                    for (regime = 0; regime <= PFX_N_REGIMES; ++regime) {
                        pfx_decision_t d;
                        pfx_fr_decide_prepared(&p, st, (uint8_t)role, (uint8_t)regime, on, cycles, -1, &d);
                        ++calls;
                        if (d.level < 0 || d.level >= (int32_t)PFX_N_LEVELS
                            || d.rule_level < 0 || d.rule_level >= (int32_t)PFX_N_LEVELS
                            || d.role_response < 0 || d.role_response >= (int32_t)PFX_N_ROLE_RESPONSES
                            || d.mode_response < 0 || d.mode_response >= (int32_t)PFX_N_MODE_RESPONSES
                            || d.subsystem < -1 || d.subsystem >= (int32_t)PFX_N_SUBSYSTEMS
                            || d.action < 0 || d.action >= (int32_t)PFX_N_ACTIONS
                            || (d.rule_level == PFX_LEVEL_L1 && (d.rule < 0 || d.rule >= (int32_t)PFX_L1_N_RULES))) {
                            printf("OUT OF RANGE byte %u value %u: level %d rule %d role %d mode %d subsystem %d"
                                   " action %d\n", b, v, (int)d.level, (int)d.rule, (int)d.role_response,
                                   (int)d.mode_response, (int)d.subsystem, (int)d.action);
                            return 1;
                        }
                    }
                }
            }
        }
    }
    printf("calls %lu\n", calls);
    return 0;
}
"""


def _need(tool: str) -> str:
    return need_tool(tool, f"apt-get install {tool}; .ci/run installs it")


def _c_text(text: str, model: Model) -> str:
    return text.replace("pfx_", f"{model.name}_").replace("PFX_", f"{model.name.upper()}_")


def _write(model: Model, out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    for rel, text in c99.generate(model).items():
        (out / Path(rel).name).write_text(text)
    return out / Path(c99.relpaths(model)[1]).name


def _run_harness(model: Model, harness: str, tmp: Path, flags: list[str], cc: str = "gcc") -> str:
    source = _write(model, tmp)
    (tmp / "harness.c").write_text(_c_text(harness, model))
    exe = tmp / "harness"
    cmd = [cc, "-std=c99", "-Wall", "-Wextra", "-Werror", *flags, "-I", str(tmp), str(tmp / "harness.c"),
           str(source), "-o", str(exe)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0 and "-fsanitize=address,undefined" in flags and "asan" in proc.stderr.lower():
        pytest.skip(f"this gcc cannot link the sanitizers: {proc.stderr[-300:]}")
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stderr}"
    run = subprocess.run([str(exe)], capture_output=True, text=True, timeout=600,
                         env=dict(os.environ, ASAN_OPTIONS="detect_leaks=0"))
    assert run.returncode == 0, (run.stdout[-3000:], run.stderr[-3000:])
    return run.stdout


def _prepared_lib(model: Model, tmp: Path) -> CLib:
    """The generated C with the shim, as a CLib whose decide goes through fr_prepare +
    fr_decide_prepared."""
    source = _write(model, tmp)
    (tmp / "shim.c").write_text(_c_text(_SHIM, model))
    lib = CLib(compile_c([source, tmp / "shim.c"], tmp / "libprepared.so", ["-O2", "-I", str(tmp)]), model)
    fn = lib.lib.shim_decide_prepared
    B, U8 = ctypes.c_bool, ctypes.c_uint8
    fn.argtypes = [ctypes.c_void_p, ctypes.POINTER(B), U8, U8, ctypes.POINTER(B), ctypes.POINTER(U8),
                   ctypes.c_int32, ctypes.POINTER(CDecision)]
    fn.restype = None
    lib.decide_fn = fn
    return lib


def _strip(d: dict) -> dict:
    return {k: v for k, v in d.items() if k != "reason"}


@pytest.mark.parametrize("which", ["visors", "edited"])
def test_prepared_decision_agrees_with_the_runtime(gcc, visors_spec, which, tmp_path):
    """Every L2 input x role x regime x collision x episode, every L1 situation, random inputs;
    on the spec and on an edited one (another level order, the strict gate, changed rows)."""
    spec = visors_spec if which == "visors" else cases.edited_spec(visors_spec)
    model = Model(spec)
    lib = _prepared_lib(model, tmp_path)
    responder = FaultResponder(spec)
    args = list(cases.fr_exhaustive_l2(model)) + list(cases.fr_exhaustive_l1(model)) + \
        list(cases.fr_random(model, 4000, seed=31))
    for a in args:
        assert lib.decide(*a) == _strip(responder.decide(*a).as_dict()), a


def _with_spare_statuses(spec, n: int):
    """The spec with n more fault statuses ahead of its own, so that its statuses (the L2 inputs
    among them) are numbered from n: with n = 30 they fill two 32-bit words."""
    base = next(s for s in spec.statuses if s.polarity == "fault")
    spare = tuple(dataclasses.replace(base, id=f"spare_{k}", title=f"spare {k}", meaning="", mirror="")
                  for k in range(n))
    return dataclasses.replace(spec, statuses=spare + spec.statuses)


@pytest.mark.parametrize("which", ["visors", "edited", "two_words", "visors_clang"])
def test_prepared_decision_equals_the_tables_decision_on_every_entry_value(gcc, visors_spec, which, tmp_path):
    """fr_decide_prepared after fr_prepare(t) == fr_decide(t), field by field, for every 8-bit
    value of every 8-bit entry, values around the priorities, random tables, and after t is
    changed (the prepared tables are a snapshot); entries past the rules and rows are 0. Built
    by gcc, and for the spec by clang too."""
    cc = _need("clang") if which == "visors_clang" else "gcc"
    spec = {"visors": visors_spec, "visors_clang": visors_spec, "edited": cases.edited_spec(visors_spec),
            "two_words": _with_spare_statuses(visors_spec, 30)}[which]
    model = Model(spec)
    words = 2 if which == "two_words" else 1
    assert f"#define {model.name.upper()}_STATUS_WORDS {words}u" in c99.generate(model)[c99.relpaths(model)[0]]
    out = _run_harness(model, _EQUIVALENCE, tmp_path, ["-O2"], cc)
    n_fields = 15 + len(model.fr.l2.inputs)
    assert int(out.split()[-1]) > n_fields * 256 * 384  # the harness did compare (it counts)


_SANITIZE = ["-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer"]


def test_prepared_decision_reads_in_bounds_whatever_the_prepared_tables_hold(gcc, model, tmp_path):
    out = _run_harness(model, _ANY_BYTES, tmp_path, _SANITIZE)
    assert int(out.split()[-1]) > 0


@pytest.mark.slow
def test_prepare_reads_in_bounds_for_every_entry_value(gcc, model, tmp_path):
    """The equivalence harness again, under ASan/UBSan: fr_prepare (and both decisions) read in
    bounds for every 8-bit value of every entry and on the random tables (~7 s)."""
    out = _run_harness(model, _EQUIVALENCE, tmp_path, _SANITIZE)
    assert int(out.split()[-1]) > (15 + len(model.fr.l2.inputs)) * 256 * 384


def test_duplicate_l2_inputs_are_refused(visors_spec):
    """The loader refuses an L2 input listed twice; the C backend does too (its prepared rows are
    sets of statuses, where one status cannot be both 0 and 1)."""
    fr = visors_spec.fault_response
    inputs = (fr.l2.inputs[0],) + tuple(fr.l2.inputs[1:-1]) + (fr.l2.inputs[0],)
    spec = dataclasses.replace(visors_spec, fault_response=dataclasses.replace(
        fr, l2=dataclasses.replace(fr.l2, inputs=inputs)))
    with pytest.raises(CodegenError) as err:
        c99.generate(Model(spec))
    assert "L2 input listed twice" in str(err.value)
