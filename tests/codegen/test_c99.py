"""The generated C99 builds strictly, has no dynamic memory or recursion, and agrees with the
runtime on every L2 input and role and on every mode-machine input."""
from __future__ import annotations

import re

import pytest

from visors_logic.codegen import c99, fprime
from visors_logic.codegen.model import CodegenError, Model
from visors_logic.runtime.detection import FaultDetector
from visors_logic.runtime.modes import ModeTable

from . import cases
from .helpers import compile_c, header_defines


def _strip(d: dict) -> dict:
    return {k: v for k, v in d.items() if k != "reason"}


def test_builds_with_strict_flags_as_c99_object(gcc, generated, model, tmp_path):
    h, c = c99.relpaths(model)
    compile_c([generated / c], tmp_path / "x.o", ["-c", "-O2"], shared=False)
    # The header alone is valid C99 too (and usable from C++ through extern "C").
    (tmp_path / "use.c").write_text(f'#include "{(generated / h).as_posix()}"\nint main(void) {{ return 0; }}\n')
    compile_c([tmp_path / "use.c"], tmp_path / "use", shared=False)


def _functions(source: str) -> dict[str, str]:
    """name -> body of every function defined in the generated C file."""
    out = {}
    for m in re.finditer(r"^(?:static )?[a-z_0-9]+(?: \*)? ?\*?([a-z_0-9]+)\([^;{]*?\)\n\{\n(.*?)^\}",
                         source, re.S | re.M):
        out[m.group(1)] = m.group(2)
    return out


def test_no_dynamic_memory_and_no_recursion(generated, model):
    source = (generated / c99.relpaths(model)[1]).read_text()
    for banned in ("malloc", "calloc", "realloc", "free(", "alloca", "goto", "stdlib.h", "printf"):
        assert banned not in source, banned
    funcs = _functions(source)
    assert {"visors_fr_decide", "visors_fr_prepare", "visors_fr_decide_prepared", "visors_mode_fire",
            "visors_fd_step", "visors_regime_fire", "visors_bus_fire", "visors_role_switch_accepted",
            "visors_fd_reset"} <= set(funcs)
    calls = {f: {g for g in funcs if re.search(rf"\b{g}\(", body)} for f, body in funcs.items()}
    # The call graph is acyclic (depth-first search over it finds no back edge).
    state: dict[str, int] = {}

    def visit(f: str, path: list[str]) -> None:
        assert state.get(f) != 1, f"recursion: {' -> '.join(path + [f])}"
        if state.get(f) == 2:
            return
        state[f] = 1
        for g in calls[f]:
            visit(g, path + [f])
        state[f] = 2

    for f in funcs:
        visit(f, [])


def test_header_numbering_matches_the_model(generated, model):
    defs = header_defines((generated / c99.relpaths(model)[0]).read_text())
    assert defs["VISORS_N_STATUSES"] == len(model.statuses)
    assert defs["VISORS_L2_N_ROWS"] == len(model.fr.l2.rows)
    assert defs["VISORS_FD_N_ROWS"] == len(model.fd_rows)
    for i, mode in enumerate(model.modes):
        assert defs[f"VISORS_MODE_{mode.upper()}"] == i
    for i, s in enumerate(model.signals):
        assert defs[f"VISORS_SIGNAL_{s.upper()}"] == i


def test_decide_every_l2_input_and_role(c_lib, runtime, model):
    n = 0
    for args in cases.fr_exhaustive_l2(model):
        assert c_lib.decide(*args) == _strip(runtime.responder.decide(*args).as_dict()), args
        n += 1
    assert n == 128 * 2 * 2 * 3 * 10


def test_decide_every_l1_situation_and_random(c_lib, runtime, model):
    for args in list(cases.fr_exhaustive_l1(model)) + list(cases.fr_random(model, 5000, seed=11)):
        assert c_lib.decide(*args) == _strip(runtime.responder.decide(*args).as_dict()), args


def test_mode_fire_every_mode_trigger_origin_regime_and_guard_valuation(c_lib, visors_spec, model):
    table = ModeTable(visors_spec)
    for mode, variables, trigger, origin, role, regime, st in cases.mode_cases(model):
        m, v, t = table.fire(mode, variables, trigger, origin, role, regime, st)
        assert c_lib.fire(mode, variables, trigger, origin, role, regime, st) == (m, v, t.id if t else None)


def test_regime_bus_and_role_switch_rules(c_lib, runtime, model, visors_spec):
    for regime in model.regimes:
        for k, trigger in enumerate(model.regime_triggers):
            edge = runtime.regime_edges.get((regime, trigger))
            assert c_lib.regime_fire(regime, k) == ((edge.target, edge.id) if edge else (regime, None))
    for bus in model.bus_states:
        for k, trigger in enumerate(model.bus_triggers):
            edge = runtime.bus_edges.get((bus, trigger))
            assert c_lib.bus_fire(bus, k) == ((edge.target, edge.id) if edge else (bus, None))
    for variables, st in cases.valuations(model, [visors_spec.role_switch.accept_when]):
        for mode in model.modes:
            for role in model.roles:
                for regime in model.regimes:
                    allowed = bool(runtime.accept_guard(runtime.modes.env(mode, role, regime, variables, st)))
                    for msg, own in ((1, 0), (0, 0), (0, 1), (2 ** 40, 2 ** 40 - 1)):
                        assert c_lib.role_accepted(msg, own, mode, role, regime, variables, st) == \
                            (msg > own and allowed)


def test_fd_step_matches_the_runtime_on_random_traces(c_lib, visors_spec, model):
    for seed, period in ((1, 1.0), (5, 1.0), (3, 2.0), (4, 0.5)):
        ref = FaultDetector(visors_spec)
        ref.period = period
        fd = c_lib.fd(period)
        for step, telemetry in enumerate(cases.telemetry_trace(model, 1500, seed)):
            assert fd.step(telemetry) == ref.step(telemetry), (seed, step)


def _with_when_condition(spec):
    import dataclasses
    monitors = list(spec.monitors)
    m = monitors[1]
    cond = dataclasses.replace(m.conditions[0], channel="", compare="", value=None,
                               text="prop_heartbeat_age_s > 5.0")
    monitors[1] = dataclasses.replace(m, conditions=(cond,))
    return dataclasses.replace(spec, monitors=tuple(monitors))


def test_general_when_conditions_are_refused_not_approximated(visors_spec):
    model = Model(_with_when_condition(visors_spec))
    for backend in (c99, fprime):
        with pytest.raises(CodegenError) as err:
            backend.generate(model)
        assert "general 'when' expression" in str(err.value)
        assert "prop_sw_error" in str(err.value)


def test_decide_on_an_edited_table_follows_the_edit(gcc, visors_spec, tmp_path):
    """Another level order, the strict gate, a changed row and a missing all-working row."""
    from visors_logic.runtime.response import FaultResponder

    from .cases import edited_spec
    from .helpers import CLib

    spec = edited_spec(visors_spec)
    model = Model(spec)
    for rel, text in c99.generate(model).items():
        (tmp_path / rel.split("/")[-1]).write_text(text)
    lib = CLib(compile_c([tmp_path / "visors_logic.c"], tmp_path / "libedited.so", ["-O2"]), model)
    responder = FaultResponder(spec)
    for args in list(cases.fr_exhaustive_l2(model)) + list(cases.fr_random(model, 3000, seed=3)):
        assert lib.decide(*args) == _strip(responder.decide(*args).as_dict()), args
