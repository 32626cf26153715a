"""Flight-grade C (issue 13 item 4): strict warnings on gcc and clang, no MISRA C:2012 required
finding from cppcheck's MISRA addon, and parameter tables that are never trusted - an entry out
of range takes the fallback the header documents (c99.FALLBACKS) instead of reading out of bounds.

The fallbacks are checked against independent references: the runtime on a spec edited the way
the fallback says (a rule removed, a response set to "nothing"), the C on the valid default
table, and AddressSanitizer/UBSan on every value 0..255 of every 8-bit table entry.

gcc, clang and cppcheck are Debian packages (.ci/run installs them); where one is missing the
test skips, except under CI, where it fails.
"""
from __future__ import annotations

import ctypes
import dataclasses
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from visors_logic.codegen import c99
from visors_logic.codegen.model import Model
from visors_logic.runtime.response import FaultResponder

from . import cases
from .helpers import STRICT, CLib, need_tool

# MISRA C:2012 advisory rules whose findings the generated C keeps (documented in c99's
# docstring and the README). Every other finding - any required or mandatory rule, or another
# advisory one - fails the test.
ADVISORY_KEPT = {"2.4", "2.5", "8.7"}


def _need(tool: str) -> str:
    return need_tool(tool, f"apt-get install {tool}; .ci/run installs it")


def _strip(d: dict) -> dict:
    return {k: v for k, v in d.items() if k != "reason"}


@pytest.mark.parametrize("compiler", ["gcc", "clang"])
def test_strict_warnings_clean_on_gcc_and_clang(compiler, generated, model, visors_spec, tmp_path):
    cc = _need(compiler)
    edited = tmp_path / "edited"
    edited.mkdir()
    for rel, text in c99.generate(Model(cases.edited_spec(visors_spec))).items():
        (edited / rel.split("/")[-1]).write_text(text)
    for source in (generated / c99.relpaths(model)[1], edited / "visors_logic.c"):
        for opt in ("-O0", "-O2"):
            cmd = [cc, *STRICT, opt, "-c", str(source), "-o", str(tmp_path / "x.o")]
            proc = subprocess.run(cmd, capture_output=True, text=True)
            assert proc.returncode == 0 and not proc.stderr, f"{' '.join(cmd)}\n{proc.stderr}"
    assert {"-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion", "-Wshadow"} <= set(STRICT)


def test_clang_build_agrees_with_the_runtime(model, visors_spec, generated, tmp_path):
    """The same C built by clang (the equivalence tests use gcc) decides and fires as the runtime."""
    from visors_logic.runtime.modes import ModeTable

    from .helpers import compile_c

    _need("clang")
    lib = CLib(compile_c([generated / c99.relpaths(model)[1]], tmp_path / "libclang.so", ["-O2"], cc="clang"), model)
    _same(lib, FaultResponder(visors_spec), list(cases.fr_exhaustive_l2(model)) + list(cases.fr_exhaustive_l1(model)))
    table = ModeTable(visors_spec)
    for mode, variables, trigger, origin, role, regime, st in cases.mode_cases(model):
        m, v, t = table.fire(mode, variables, trigger, origin, role, regime, st)
        assert lib.fire(mode, variables, trigger, origin, role, regime, st) == (m, v, t.id if t else None)


def test_no_misra_required_findings(generated, model, tmp_path):
    cppcheck = _need("cppcheck")
    source = generated / c99.relpaths(model)[1]
    cmd = [cppcheck, "--addon=misra", "--std=c99", "--language=c", "-q", f"--cppcheck-build-dir={tmp_path}",
           "--template={file}:{line}:{id}", str(source)]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=source.parent)
    assert proc.returncode == 0, proc.stderr
    findings = re.findall(r"^(\S+):(\d+):misra-c2012-(\d+\.\d+)$", proc.stderr, re.M)
    other = [line for line in proc.stderr.splitlines() if line and "misra-c2012-" not in line]
    assert not other, other  # cppcheck's own checks: nothing either
    rules = {rule for _, _, rule in findings}
    assert findings, "the MISRA addon reported nothing at all: is it running?"
    assert rules <= ADVISORY_KEPT, sorted((r, f"{Path(f).name}:{n}") for f, n, r in findings
                                          if r not in ADVISORY_KEPT)


# ---------------------------------------------------------------- out-of-range parameters

def _tables_types(model: Model):
    P8, P32 = ctypes.POINTER(ctypes.c_uint8), ctypes.POINTER(ctypes.c_int32)
    n_in = len(model.fr.l2.inputs)

    class FrTables(ctypes.Structure):
        _fields_ = [("order", ctypes.c_uint8 * 3), ("gate", ctypes.c_uint8), ("l3_status", ctypes.c_uint8),
                    ("l3_if_active", ctypes.c_uint8), ("l3_if_passive", ctypes.c_uint8),
                    ("l3_priority", ctypes.c_int32), ("l1_n_rules", ctypes.c_uint8),
                    ("l1_power_cycle_limit", ctypes.c_uint8), ("l1_priority", ctypes.c_int32),
                    ("l1_status", P8), ("l1_subsystem", P8), ("l1_action", P8), ("l2_n_rows", ctypes.c_uint8),
                    ("l2_in", P8 * n_in), ("l2_row_number", P8), ("l2_if_active", P8), ("l2_if_passive", P8),
                    ("l2_mode", P8), ("l2_priority", P32)]

    PD = ctypes.POINTER(ctypes.c_double)

    class FdTable(ctypes.Structure):
        _fields_ = [("n_rows", ctypes.c_uint8), ("signal", P8), ("combine", P8), ("compare", P8),
                    ("threshold", PD), ("persistence_s", PD), ("status", P8)]

    return FrTables, FdTable


class _Editable:
    """A copy of the C default tables whose columns are writable arrays of their own."""

    def __init__(self, c_lib: CLib, model: Model):
        self.lib = CLib(Path(c_lib.lib._name), model)
        FrTables, FdTable = _tables_types(model)
        self.fr = FrTables.from_buffer_copy(FrTables.in_dll(self.lib.lib, "visors_fr_default_tables"))
        self.fd = FdTable.from_buffer_copy(FdTable.in_dll(self.lib.lib, "visors_fd_default_table"))
        self._keep = []
        n1, n2, nfd = len(model.fr.l1.rules), len(model.fr.l2.rows), len(model.fd_rows)
        for name in ("l1_status", "l1_subsystem", "l1_action"):
            self._own(self.fr, name, ctypes.c_uint8, n1)
        for name in ("l2_row_number", "l2_if_active", "l2_if_passive", "l2_mode"):
            self._own(self.fr, name, ctypes.c_uint8, n2)
        self._own(self.fr, "l2_priority", ctypes.c_int32, n2)
        for i in range(len(model.fr.l2.inputs)):
            column = (ctypes.c_uint8 * n2)(*self.fr.l2_in[i][:n2])
            self._keep.append(column)
            self.fr.l2_in[i] = ctypes.cast(column, ctypes.POINTER(ctypes.c_uint8))
        for name in ("signal", "combine", "compare", "status"):
            self._own(self.fd, name, ctypes.c_uint8, nfd)
        for name in ("threshold", "persistence_s"):
            self._own(self.fd, name, ctypes.c_double, nfd)
        self.lib.fr_tables = ctypes.addressof(self.fr)
        self.lib.fd_table = ctypes.addressof(self.fd)

    def _own(self, struct, name, ctype, n):
        column = (ctype * n)(*getattr(struct, name)[:n])
        self._keep.append(column)
        setattr(struct, name, ctypes.cast(column, ctypes.POINTER(ctype)))


def _responder(spec, fr_changes=None, l1_drop=(), l2_rows=None):
    fr = spec.fault_response
    l1 = dataclasses.replace(fr.l1, rules=tuple(r for k, r in enumerate(fr.l1.rules) if k not in l1_drop))
    l2 = dataclasses.replace(fr.l2, rows=l2_rows) if l2_rows is not None else fr.l2
    fr = dataclasses.replace(fr, l1=l1, l2=l2, **(fr_changes or {}))
    return FaultResponder(dataclasses.replace(spec, fault_response=fr))


def _same(lib: CLib, responder: FaultResponder, args_list) -> None:
    for args in args_list:
        assert lib.decide(*args) == _strip(responder.decide(*args).as_dict()), args


def test_out_of_range_fr_scalars_and_counts_fall_back_to_the_spec(c_lib, model, visors_spec):
    t = _Editable(c_lib, model)
    t.fr.order[:] = [0, 9, 255]          # none of them a level
    t.fr.gate = 2                          # N_GATES
    t.fr.l3_status = 200
    t.fr.l3_if_active = t.fr.l3_if_passive = 4   # N_MODE_RESPONSES
    t.fr.l1_n_rules = t.fr.l2_n_rows = 255        # clamped to the compiled capacity
    args = list(cases.fr_exhaustive_l1(model)) + list(cases.fr_random(model, 3000, seed=21))
    _same(t.lib, FaultResponder(visors_spec), args)


def test_out_of_range_l1_entries_make_the_rule_never_apply(c_lib, model, visors_spec):
    """The reference drops the rules; the first rule of each subsystem stays first, so the
    subsystem list (which the runtime derives from the rules, in order) is unchanged."""
    n_sub = len(model.subsystems)
    args = list(cases.fr_exhaustive_l1(model)) + list(cases.fr_random(model, 3000, seed=22))
    reference = _responder(visors_spec, l1_drop={1, 2, 3})
    assert reference.spec.fault_response.l1.subsystems == model.subsystems
    for action in (0, 200):                # ACTION_NONE (never in a table), and no action at all
        t = _Editable(c_lib, model)
        t.fr.l1_status[1] = 250            # no such status
        t.fr.l1_subsystem[2] = n_sub       # no such subsystem
        t.fr.l1_action[3] = action
        _same(t.lib, reference, args)


def test_out_of_range_l2_entries_read_as_nothing_or_irrelevant(c_lib, model, visors_spec):
    t = _Editable(c_lib, model)
    rows = list(visors_spec.fault_response.l2.rows)
    t.fr.l2_if_active[0] = 3               # N_ROLE_RESPONSES
    t.fr.l2_if_passive[1] = 255
    t.fr.l2_mode[3] = 250
    t.fr.l2_in[0][1] = 7                   # a cell that is neither 0 nor 1: irrelevant
    rows[0] = dataclasses.replace(rows[0], if_active="no_switch")
    rows[1] = dataclasses.replace(rows[1], if_passive="no_switch", pattern="-" + rows[1].pattern[1:])
    rows[3] = dataclasses.replace(rows[3], mode="no_mode_switch")
    args = list(cases.fr_exhaustive_l2(model)) + list(cases.fr_random(model, 3000, seed=23))
    _same(t.lib, _responder(visors_spec, l2_rows=tuple(rows)), args)


def test_out_of_range_fd_signal_or_comparison_never_holds(c_lib, model):
    """Rows 0 and 1 with an unknown signal / comparison diagnose as rows that never hold (the
    valid default table with thresholds no telemetry reaches), and a row count above the
    capacity is clamped."""
    bad, ref = _Editable(c_lib, model), _Editable(c_lib, model)
    bad.fd.signal[0] = len(model.signals)
    bad.fd.compare[1] = 6                  # N_CMPS
    bad.fd.n_rows = 255
    for r in (0, 1):
        ref.fd.compare[r] = 0              # CMP_EQ with a threshold no trace value equals
        ref.fd.threshold[r] = 1e300
    for seed in (2, 6):
        a, b = bad.lib.fd(1.0), ref.lib.fd(1.0)
        for step, telemetry in enumerate(cases.telemetry_trace(model, 800, seed)):
            assert a.step(telemetry) == b.step(telemetry), (seed, step)


_HARNESS = r"""
#include <string.h>
#include "visors_logic.h"
/* Every 8-bit entry of every parameter table set to every value 0..255 in turn, FR called for
 * every role and regime, FD stepped and both validity checks run; ASan/UBSan abort on any
 * out-of-bounds read. */
static uint8_t fr_u8[8][VISORS_L2_N_ROWS + VISORS_L1_N_RULES + 8];
int main(void)
{
    bool statuses[VISORS_N_STATUSES];
    bool on[VISORS_N_SUBSYSTEMS];
    uint8_t cycles[VISORS_N_SUBSYSTEMS];
    double values[VISORS_N_SIGNALS];
    uint8_t fd_cols[4][VISORS_FD_MAX_ROWS];
    visors_decision_t out;
    visors_fd_state_t state;
    unsigned v, field, k, role, regime, i;
    unsigned long calls = 0;
    for (i = 0; i < VISORS_N_STATUSES; ++i) statuses[i] = (i % 2u) == 0u;
    for (i = 0; i < VISORS_N_SUBSYSTEMS; ++i) { on[i] = true; cycles[i] = 0; }
    for (i = 0; i < VISORS_N_SIGNALS; ++i) values[i] = 1.0;
    for (field = 0; field < 14; ++field) {
        for (k = 0; k < VISORS_L2_N_ROWS || k < VISORS_L1_N_RULES || k < VISORS_FD_MAX_ROWS; ++k) {
            for (v = 0; v < 256; ++v) {
                visors_fr_tables_t t = visors_fr_default_tables;
                visors_fd_table_t f = visors_fd_default_table;
                uint8_t l1[3][VISORS_L1_N_RULES];
                uint8_t l2[4][VISORS_L2_N_ROWS];
                memcpy(l1[0], t.l1_status, sizeof l1[0]); memcpy(l1[1], t.l1_subsystem, sizeof l1[1]);
                memcpy(l1[2], t.l1_action, sizeof l1[2]);
                memcpy(l2[0], t.l2_if_active, sizeof l2[0]); memcpy(l2[1], t.l2_if_passive, sizeof l2[1]);
                memcpy(l2[2], t.l2_mode, sizeof l2[2]); memcpy(l2[3], t.l2_in[0], sizeof l2[3]);
                memcpy(fd_cols[0], f.signal, sizeof fd_cols[0]); memcpy(fd_cols[1], f.combine, sizeof fd_cols[1]);
                memcpy(fd_cols[2], f.compare, sizeof fd_cols[2]); memcpy(fd_cols[3], f.status, sizeof fd_cols[3]);
                t.l1_status = l1[0]; t.l1_subsystem = l1[1]; t.l1_action = l1[2];
                t.l2_if_active = l2[0]; t.l2_if_passive = l2[1]; t.l2_mode = l2[2]; t.l2_in[0] = l2[3];
                f.signal = fd_cols[0]; f.combine = fd_cols[1]; f.compare = fd_cols[2]; f.status = fd_cols[3];
                switch (field) {
                case 0: if (k < 3) t.order[k] = (uint8_t)v; break;
                case 1: t.gate = (uint8_t)v; t.l3_status = (uint8_t)v; break;
                case 2: t.l3_if_active = (uint8_t)v; t.l3_if_passive = (uint8_t)v; break;
                case 3: t.l1_n_rules = (uint8_t)v; t.l2_n_rows = (uint8_t)v; f.n_rows = (uint8_t)v; break;
                case 4: if (k < VISORS_L1_N_RULES) l1[0][k] = (uint8_t)v; break;
                case 5: if (k < VISORS_L1_N_RULES) l1[1][k] = (uint8_t)v; break;
                case 6: if (k < VISORS_L1_N_RULES) l1[2][k] = (uint8_t)v; break;
                case 7: if (k < VISORS_L2_N_ROWS) l2[0][k] = (uint8_t)v; break;
                case 8: if (k < VISORS_L2_N_ROWS) { l2[1][k] = (uint8_t)v; l2[2][k] = (uint8_t)v; } break;
                case 9: if (k < VISORS_L2_N_ROWS) l2[3][k] = (uint8_t)v; break;
                case 10: if (k < VISORS_FD_MAX_ROWS) fd_cols[0][k] = (uint8_t)v; break;
                case 11: if (k < VISORS_FD_MAX_ROWS) fd_cols[1][k] = (uint8_t)v; break;
                case 12: if (k < VISORS_FD_MAX_ROWS) fd_cols[2][k] = (uint8_t)v; break;
                default: if (k < VISORS_FD_MAX_ROWS) fd_cols[3][k] = (uint8_t)v; break;
                }
                for (role = 0; role < VISORS_N_ROLES; ++role) {
                    for (regime = 0; regime < VISORS_N_REGIMES; ++regime) {
                        visors_fr_decide(&t, statuses, (uint8_t)role, (uint8_t)regime, on, cycles, -1, &out);
                        ++calls;
                    }
                }
                visors_fd_reset(&state);
                (void)visors_fd_step(&f, 1.0, &state, values, statuses);
                (void)visors_fr_tables_valid(&t);
                (void)visors_fd_table_valid(&f);
                (void)fr_u8;
            }
        }
    }
    return calls > 0u ? 0 : 1;
}
"""


@pytest.mark.slow
def test_every_8_bit_table_value_stays_in_bounds_under_sanitizers(generated, model, tmp_path):
    gcc = _need("gcc")
    (tmp_path / "harness.c").write_text(_HARNESS)
    h, c = c99.relpaths(model)
    shutil.copy(generated / h, tmp_path / "visors_logic.h")
    exe = tmp_path / "harness"
    cmd = [gcc, "-std=c99", "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
           "-fno-omit-frame-pointer", str(tmp_path / "harness.c"), str(generated / c), "-I", str(tmp_path),
           "-o", str(exe)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0 and "asan" in proc.stderr.lower():
        pytest.skip(f"this gcc cannot link the sanitizers: {proc.stderr[-300:]}")
    assert proc.returncode == 0, proc.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True,
                         env=dict(os.environ, ASAN_OPTIONS="detect_leaks=0"))
    assert run.returncode == 0, run.stderr[-3000:]


def test_features_the_tables_cannot_hold_are_refused_with_file_and_line(repo, tmp_path, capsys):
    """The 2022 ConOps variant has an L3 override, an auto-switch and a holding period (and
    general monitor expressions): generate refuses the C (and F´) backend, naming where each is."""
    from visors_logic.cli import main

    spec_dir = repo / "spec" / "visors_conops2022"
    assert main(["generate", str(spec_dir), "--out", str(tmp_path / "o"), "--backend", "c"]) == 2
    err = capsys.readouterr().err
    assert "nothing was written" in err and not (tmp_path / "o").exists()
    lines = (spec_dir / "fault_response.yaml").read_text().splitlines()
    for key, what in (("l3", "L3 active_override"), ("auto_switch", "auto_switch"), ("holding", "holding period")):
        m = re.search(rf"fault_response\.yaml:(\d+):\d+: the {what}", err)
        assert m, (what, err)
        n = int(m.group(1))
        # The location is inside the YAML block of that key: the nearest key above it at the top level.
        block = next(line for line in reversed(lines[:n]) if re.match(r"^\w+:", line))
        assert block.startswith(f"{key}:"), (what, n, block)
    assert re.search(r"monitors\.yaml:\d+:\d+\) is a general 'when' expression", err)


def _valid(t: _Editable) -> tuple[bool, bool]:
    fr_ok = t.lib.lib.visors_fr_tables_valid
    fd_ok = t.lib.lib.visors_fd_table_valid
    fr_ok.restype = fd_ok.restype = ctypes.c_bool
    fr_ok.argtypes = fd_ok.argtypes = [ctypes.c_void_p]
    return bool(fr_ok(ctypes.addressof(t.fr))), bool(fd_ok(ctypes.addressof(t.fd)))


def test_validity_checks_flag_exactly_the_out_of_range_entries(c_lib, model):
    """<p>_fr_tables_valid / <p>_fd_table_valid accept the spec's tables and in-range edits and
    reject each out-of-range entry the fallback tests feed (what a component checks before it
    accepts an uplinked parameter)."""
    assert _valid(_Editable(c_lib, model)) == (True, True)
    n_sub, n_sig = len(model.subsystems), len(model.signals)
    fine = _Editable(c_lib, model)
    fine.fr.l1_n_rules, fine.fr.l2_n_rows, fine.fd.n_rows = 2, 3, 4      # fewer rows than the capacity
    fine.fr.order[:] = [3, 1, 2]
    fine.fr.l2_in[0][1] = 2                                               # IRRELEVANT
    fine.fd.threshold[0], fine.fd.persistence_s[0] = -5.0, 0.0
    assert _valid(fine) == (True, True)
    fr_edits = [lambda t: setattr(t.fr, "gate", 2), lambda t: setattr(t.fr, "l3_status", 200),
                lambda t: setattr(t.fr, "l3_if_active", 4), lambda t: setattr(t.fr, "l3_if_passive", 4),
                lambda t: setattr(t.fr, "l1_n_rules", 255), lambda t: setattr(t.fr, "l2_n_rows", 255),
                lambda t: t.fr.order.__setitem__(1, 9), lambda t: t.fr.order.__setitem__(1, t.fr.order[0]),
                lambda t: t.fr.l1_status.__setitem__(1, 250), lambda t: t.fr.l1_subsystem.__setitem__(2, n_sub),
                lambda t: t.fr.l1_action.__setitem__(3, 0), lambda t: t.fr.l2_if_active.__setitem__(0, 3),
                lambda t: t.fr.l2_if_passive.__setitem__(9, 255), lambda t: t.fr.l2_mode.__setitem__(3, 250),
                lambda t: t.fr.l2_in[6].__setitem__(9, 3)]
    fd_edits = [lambda t: setattr(t.fd, "n_rows", 255), lambda t: t.fd.signal.__setitem__(0, n_sig),
                lambda t: t.fd.compare.__setitem__(1, 6), lambda t: t.fd.combine.__setitem__(2, 2),
                lambda t: t.fd.status.__setitem__(3, 99), lambda t: t.fd.threshold.__setitem__(4, float("nan")),
                lambda t: t.fd.persistence_s.__setitem__(5, -1.0)]
    for k, edit in enumerate(fr_edits):
        t = _Editable(c_lib, model)
        edit(t)
        assert _valid(t) == (False, True), k
    for k, edit in enumerate(fd_edits):
        t = _Editable(c_lib, model)
        edit(t)
        assert _valid(t) == (True, False), k
