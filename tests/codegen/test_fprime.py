"""F Prime artifacts: FPP parameter declarations, the fprime-prm-write JSON, their agreement."""
from __future__ import annotations

import json
import re

from visors_logic.codegen import c99, fprime
from visors_logic.codegen.model import L2_CELL_NAMES, upper

from .helpers import header_defines


def _read(generated, model):
    fpp_path, json_path, md_path = fprime.relpaths(model)
    return ((generated / fpp_path).read_text(), json.loads((generated / json_path).read_text()),
            (generated / md_path).read_text())


def _fpp_model(fpp: str):
    """Enums, constants, arrays and params (name -> (component, type, default text))."""
    enums = {}
    for name, body in re.findall(r"^  enum (\w+): U8 \{\n(.*?)^  \}", fpp, re.S | re.M):
        enums[name] = {c: int(v) for c, v in re.findall(r"^    (\w+) = (\d+)$", body, re.M)}
    constants = {n: int(v) for n, v in re.findall(r"^  constant (\w+) = (\d+)$", fpp, re.M)}
    arrays = {n: (constants[size], elem)
              for n, size, elem in re.findall(r"^  array (\w+) = \[(\w+)\] (\w+)$", fpp, re.M)}
    params = {}
    for comp, body in re.findall(r"^  passive component (\w+) \{\n(.*?)^  \}", fpp, re.S | re.M):
        for name, typ, default in re.findall(r"^    param (\w+): (\w+) \\\n      default (.+)$", body, re.M):
            params[name] = (comp, typ, default)
    return enums, constants, arrays, params


def _parse_default(default: str, element: str, enums):
    def one(tok: str):
        tok = tok.strip()
        if element in enums:
            enum, _, const = tok.partition(".")
            assert enum == element and const in enums[element], tok
            return const
        return float(tok) if element == "F64" else int(tok)
    if default.startswith("["):
        assert default.endswith("]")
        return [one(t) for t in default[1:-1].split(",")]
    return one(default)


def test_fpp_is_well_formed_and_declares_every_column(generated, model):
    fpp, data, _ = _read(generated, model)
    assert fpp.count("{") == fpp.count("}") and fpp.count("[") == fpp.count("]")
    enums, constants, arrays, params = _fpp_model(fpp)
    assert constants == {"FD_ROWS": len(model.fd_rows), "L1_RULES": len(model.fr.l1.rules),
                         "L2_ROWS": len(model.fr.l2.rows), "FR_LEVELS": 3}
    # One parameter per column of the FD monitor table and of the L2 table ([FM]).
    for name in ("FD_CHANNEL", "FD_COMBINATION", "FD_COMPARISON", "FD_THRESHOLD", "FD_PERSISTENCE_S",
                 "FD_STATUS", "L2_ROLE_IF_ACTIVE", "L2_ROLE_IF_PASSIVE", "L2_MODE_RESPONSE"):
        assert name in params
    for i in model.fr.l2.inputs:
        assert params[f"L2_{upper(i)}"][1] == "L2CellColumn"
    for name, (comp, typ, default) in params.items():
        assert comp in ("FaultDetection", "FaultResponse")
        if typ in arrays:
            size, elem = arrays[typ]
            value = _parse_default(default, elem, enums)
            assert len(value) == size, name
        else:
            assert typ in enums or typ in ("U8", "I32", "F64"), (name, typ)
    # Special ports a component with parameters needs.
    for port in ("command recv port", "command reg port", "command resp port", "param get port", "param set port"):
        assert fpp.count(port) == 2


def test_json_is_the_fprime_prm_write_shape_with_the_fpp_defaults(generated, model):
    fpp, data, md = _read(generated, model)
    enums, _, arrays, params = _fpp_model(fpp)
    fd_name, fr_name = fprime.instance_names(fprime.default_deployment(model))
    assert set(data) == {fd_name, fr_name} == {"VisorsDeployment.faultDetection", "VisorsDeployment.faultResponse"}
    for instance, values in data.items():
        assert isinstance(values, dict)
        for name, value in values.items():
            comp, typ, default = params[name]
            assert (instance == fd_name) == (comp == "FaultDetection")
            element = arrays[typ][1] if typ in arrays else typ
            assert _parse_default(default, element, enums) == value, name
            assert f"`{name}`" in md  # documented
    assert {n for v in data.values() for n in v} == set(params)


def test_values_are_the_spec(generated, model, visors_spec):
    _, data, _ = _read(generated, model)
    fd, fr = (data[n] for n in fprime.instance_names(fprime.default_deployment(model)))
    conds = [(m.status, c) for m in visors_spec.monitors for c in m.conditions]
    assert fd["FD_STATUS"] == [upper(s) for s, _ in conds]
    assert fd["FD_CHANNEL"] == [upper(c.channel) for _, c in conds]
    assert fd["FD_THRESHOLD"] == [float(c.value) for _, c in conds]
    assert fd["FD_PERSISTENCE_S"] == [c.persistence_s for _, c in conds]
    cells = {v: k for k, v in L2_CELL_NAMES.items()}
    patterns = ["".join(cells[fr[f"L2_{upper(i)}"][r]] for i in visors_spec.fault_response.l2.inputs)
                for r in range(len(visors_spec.fault_response.l2.rows))]
    assert patterns == [r.pattern for r in visors_spec.fault_response.l2.rows]
    assert fr["L2_MODE_RESPONSE"] == [upper(r.mode) for r in visors_spec.fault_response.l2.rows]
    assert fr["FR_ORDER"] == list(visors_spec.fault_response.order)


def test_fpp_enum_values_equal_the_c_constants(generated, model):
    fpp, _, _ = _read(generated, model)
    enums, *_ = _fpp_model(fpp)
    defs = header_defines((generated / c99.relpaths(model)[0]).read_text())
    prefixes = {"Status": "STATUS_", "Signal": "SIGNAL_", "Combine": "COMBINE_", "Compare": "CMP_",
                "L2Cell": "L2_CELL_", "RoleResponse": "ROLE_RESPONSE_", "ModeResponse": "MODE_RESPONSE_",
                "Subsystem": "SUBSYSTEM_", "L1Action": "ACTION_", "Level": "LEVEL_", "Gate": "GATE_"}
    assert set(enums) == set(prefixes)
    for enum, constants in enums.items():
        for const, value in constants.items():
            assert defs[f"VISORS_{prefixes[enum]}{const}"] == value, (enum, const)
