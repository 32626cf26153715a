"""The generated Python module is standalone and agrees with the runtime on every input."""
from __future__ import annotations

import ast
import subprocess
import sys

from visors_logic.codegen import python_module
from visors_logic.codegen.model import Model
from visors_logic.runtime.detection import FaultDetector
from visors_logic.runtime.modes import ModeTable
from visors_logic.runtime.response import FaultResponder

from . import cases
from .helpers import import_file


def test_module_imports_only_the_standard_library(generated, model):
    path = generated / python_module.relpath(model)
    tree = ast.parse(path.read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            imported.add((node.module or "").split(".")[0])
    assert imported <= {"__future__", "typing"}, imported
    assert "eval(" not in path.read_text() and "exec(" not in path.read_text()
    # Importing it in a fresh, isolated interpreter pulls in none of the project's dependencies.
    code = ("import sys; sys.dont_write_bytecode = True; sys.path.insert(0, sys.argv[1]);"
            "import visors_logic_tables as m;"
            "bad = sorted(n for n in sys.modules if n.split('.')[0] in "
            "('visors_logic', 'yaml', 'z3', 'transitions', 'numpy', 'jsonschema'));"
            "print(m.SPEC_FINGERPRINT, bad)")
    out = subprocess.run([sys.executable, "-I", "-c", code, str(path.parent)], capture_output=True,
                         text=True, check=True)
    assert out.stdout.split() == [model.fingerprint, "[]"]


def test_vocabularies_and_tables_match_the_ir(gen_py, visors_spec, model):
    assert gen_py.SPEC_NAME == "visors"
    assert gen_py.MODES == visors_spec.mode_ids and gen_py.ROLES == visors_spec.role_ids
    assert gen_py.STATUSES == model.statuses and gen_py.CHANNELS == model.channels
    fr = visors_spec.fault_response
    assert gen_py.FR_ORDER == fr.order
    rows = [''.join(gen_py.L2_INPUT_COLUMNS[name][k] for name in gen_py.L2_INPUTS)
            for k in range(len(gen_py.L2_ROW))]
    assert rows == [r.pattern for r in fr.l2.rows]
    assert len(gen_py.L2_LOOKUP) == 2 ** len(fr.l2.inputs)
    assert gen_py.FD_STATUS == tuple(r.status for r in model.fd_rows)
    assert set(gen_py.MODE_TRANSITIONS) == {t.id for t in visors_spec.mode_transitions}


def _check_decide(gen_py, responder: FaultResponder, inputs) -> int:
    n = 0
    for args in inputs:
        expected = responder.decide(*args).as_dict()
        got = gen_py.decide(*args).as_dict()
        assert got == expected, (args, got, expected)
        n += 1
    return n


def test_decide_every_l2_input_role_regime_and_episode(gen_py, runtime, model):
    assert _check_decide(gen_py, runtime.responder, cases.fr_exhaustive_l2(model)) == 128 * 2 * 2 * 3 * 10


def test_decide_every_l1_situation(gen_py, runtime, model):
    assert _check_decide(gen_py, runtime.responder, cases.fr_exhaustive_l1(model)) > 10_000


def test_decide_random(gen_py, runtime, model):
    _check_decide(gen_py, runtime.responder, cases.fr_random(model, 5000))


def test_decide_on_an_edited_table_follows_the_edit(visors_spec, tmp_path):
    """Other orders, the strict gate and a changed L2 table compile into the same semantics."""
    edited = cases.edited_spec(visors_spec)
    model = Model(edited)
    path = tmp_path / "edited.py"
    path.write_text(python_module.generate(model)[python_module.relpath(model)])
    mod = import_file(path, "edited_visors_tables")
    responder = FaultResponder(edited)
    _check_decide(mod, responder, cases.fr_exhaustive_l2(model))
    _check_decide(mod, responder, cases.fr_random(model, 3000, seed=3))


def test_fire_every_mode_trigger_origin_regime_and_guard_valuation(gen_py, visors_spec, model):
    table = ModeTable(visors_spec)
    n = 0
    for mode, variables, trigger, origin, role, regime, st in cases.mode_cases(model):
        m, v, t = table.fire(mode, variables, trigger, origin, role, regime, st)
        assert gen_py.fire(mode, variables, trigger, origin, role, regime, st) == (m, v, t.id if t else None)
        n += 1
    assert n == len(model.modes) * len(model.triggers) * 2 * len(model.regimes) * len(model.roles) * 4


def test_fire_rejects_an_unknown_trigger(gen_py):
    import pytest
    with pytest.raises(KeyError):
        gen_py.fire("standby", ("science", False), "no_such_trigger", "ground", "active",
                    "autonomous_nominal", {})


def test_regime_bus_and_role_switch_rules(gen_py, runtime, model, visors_spec):
    for regime in model.regimes:
        for trigger in model.regime_triggers + ("unknown",):
            edge = runtime.regime_edges.get((regime, trigger))
            assert gen_py.regime_fire(regime, trigger) == ((edge.target, edge.id) if edge else (regime, None))
    for bus in model.bus_states:
        for trigger in model.bus_triggers + ("unknown",):
            edge = runtime.bus_edges.get((bus, trigger))
            assert gen_py.bus_fire(bus, trigger) == ((edge.target, edge.id) if edge else (bus, None))
    for r in visors_spec.regimes:
        assert gen_py.REGIME_RESET_ON_ENTRY[r.id] == r.reset_on_entry
    accept = visors_spec.role_switch.accept_when
    for variables, st in cases.valuations(model, [accept]):
        for mode in model.modes:
            for role in model.roles:
                for regime in model.regimes:
                    env = runtime.modes.env(mode, role, regime, variables, st)
                    allowed = bool(runtime.accept_guard(env))
                    for msg, own in ((1, 0), (0, 0), (0, 1), (5, 4)):
                        assert gen_py.role_switch_accepted(msg, own, mode, role, regime, variables, st) == \
                            (msg > own and allowed)


def test_fault_detector_matches_the_runtime_on_random_traces(gen_py, visors_spec, model):
    for seed, period in ((1, 1.0), (2, 1.0), (3, 2.0), (4, 0.5)):
        ref = FaultDetector(visors_spec)
        ref.period = period
        gen = gen_py.FaultDetector(period)
        changes = 0
        for telemetry in cases.telemetry_trace(model, 1500, seed):
            expected = ref.step(telemetry)
            assert gen.step(telemetry) == expected
            changes += expected[1]
        assert changes > 5  # the trace does exercise the monitors
    assert gen_py.FaultDetector().healthy == FaultDetector(visors_spec).healthy


def test_the_2022_variant_with_l3_override_and_auto_switch(repo, tmp_path):
    """spec/visors_conops2022 adds an L3 active override (read from the member's state) and an
    auto-switch rule: the Python module follows the runtime; C and F Prime refuse clearly."""
    import pytest

    from visors_logic import Runtime, load_spec
    from visors_logic.codegen import c99, fprime
    from visors_logic.codegen.model import CodegenError

    spec_dir = repo / "spec" / "visors_conops2022"
    if not spec_dir.is_dir():
        pytest.skip("no spec/visors_conops2022")
    spec = load_spec(spec_dir)
    model = Model(spec)
    path = tmp_path / "c22.py"
    path.write_text(python_module.generate(model)[python_module.relpath(model)])
    mod = import_file(path, "c22_visors_logic_tables")
    runtime = Runtime(spec)
    variables = tuple(v.initial for v in spec.variables)
    for k, (st, role, regime, on, cycles, ep) in enumerate(cases.fr_random(model, 6000, seed=5)):
        mode = model.modes[k % len(model.modes)]
        env = runtime.modes.env(mode, role, regime, variables, st)
        assert mod.decide(st, role, regime, on, cycles, ep, env).as_dict() == \
            runtime.responder.decide(st, role, regime, on, cycles, ep, env).as_dict()
        if spec.fault_response.auto_switch is not None:
            assert mod.auto_switch_condition(mode, role, regime, variables, st) == bool(runtime.auto_guard(env))
    if spec.fault_response.l3.active_override is not None:
        assert any(mod.decide(*c).rule == "l3.active_override" for c in cases.fr_random(model, 2000, seed=6))
    for backend in (c99, fprime):
        with pytest.raises(CodegenError) as err:
            backend.generate(model)
        assert "active_override" in str(err.value) or "'when' expression" in str(err.value)


def test_an_ir_field_the_generator_does_not_know_is_refused(visors_spec, monkeypatch):
    import pytest

    from visors_logic.codegen import model as model_module
    from visors_logic.codegen.model import CodegenError

    assert Model(visors_spec).unknown_features() == []
    known = dict(model_module._KNOWN)
    known["L3"] = known["L3"] - {"if_passive"}  # pretend the IR grew a field we do not implement
    monkeypatch.setattr(model_module, "_KNOWN", known)
    with pytest.raises(CodegenError, match="L3.if_passive is set"):
        python_module.generate(Model(visors_spec))
