"""The generated F´ artifacts, checked with the real F Prime tools (issue 13 item 3).

``fpp-check`` accepts the FPP (the model, the example topology and the framework stubs),
``fpp-to-dict`` turns it into the F´ JSON dictionary, and ``fprime-prm-write`` loads the params
JSON exactly as generated: written to a PrmDb ``.dat`` file and decoded by ``fprime-prm-decode``
it comes back equal. The types the dictionary gives each parameter are those of the C fields the
parameter fills, and the framework stubs give the framework types the widths fprime-gds reads.

The tools come from the ``fprime`` extra (in ``test``); where they are missing the tests skip,
except under CI (``CI`` set), where a missing tool is a failure.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from visors_logic.cli import main
from visors_logic.codegen import c99, fprime

from .helpers import need_tool

_BIN = Path(sys.executable).parent


def _tool(name: str) -> str:
    return need_tool(name, "pip install -e '.[fprime]' installs the F Prime tools", str(_BIN))


def _run(cmd: list[str], cwd: Path) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stdout}\n{proc.stderr}"
    return proc


def _fpp_files(directory: Path, model) -> list[str]:
    names = [fprime.FRAMEWORK_RELPATH, fprime.relpaths(model)[0],
             fprime.topology_relpath(fprime.default_deployment(model))]
    return [str(directory / n) for n in names]


@pytest.fixture(scope="module")
def dictionary(generated, model, tmp_path_factory) -> dict:
    """fpp-to-dict's dictionary of the generated example topology (after fpp-check accepts it)."""
    deployment = fprime.default_deployment(model)
    files = _fpp_files(generated, model)
    _run([_tool("fpp-check"), *files], generated)
    out = tmp_path_factory.mktemp("dict")
    _run([_tool("fpp-to-dict"), "-d", str(out), *files], out)
    path = out / f"{deployment}TopologyDictionary.json"
    assert path.is_file(), sorted(p.name for p in out.iterdir())
    return {"path": path, "json": json.loads(path.read_text())}


def test_fpp_check_accepts_the_model_and_needs_only_the_marked_stubs(generated, model, tmp_path):
    files = _fpp_files(generated, model)
    _run([_tool("fpp-check"), *files], tmp_path)
    # Without the stubs the model names undefined framework symbols: the stubs are what it uses.
    proc = subprocess.run([_tool("fpp-check"), *files[1:]], capture_output=True, text=True)
    assert proc.returncode != 0 and "Fw" in proc.stdout + proc.stderr
    stubs = (generated / fprime.FRAMEWORK_RELPATH).read_text()
    assert stubs.startswith("# FrameworkStubs.fpp - NOT PART OF THE GENERATED MODEL")
    # The model itself defines no framework symbol (all of them live in the one marked file).
    model_fpp = (generated / fprime.relpaths(model)[0]).read_text()
    assert "module Fw" not in model_fpp and not re.search(r"^\s*type Fw", model_fpp, re.M)


def test_prm_write_loads_the_json_as_generated_and_the_dat_decodes_equal(generated, model, dictionary, tmp_path):
    js = generated / fprime.relpaths(model)[1]
    dat, back = tmp_path / "params.dat", tmp_path / "back.json"
    _run([_tool("fprime-prm-write"), "dat", str(js), "--dictionary", str(dictionary["path"]), "-o", str(dat)],
         tmp_path)
    _run([_tool("fprime-prm-decode"), str(dat), "--dictionary", str(dictionary["path"]), "-o", str(back)],
         tmp_path)
    written, decoded = json.loads(js.read_text()), json.loads(back.read_text())
    assert decoded == written
    # Every parameter made it into the .dat file (none was skipped as "falsy").
    assert sum(len(v) for v in decoded.values()) == len(dictionary["json"]["parameters"])


def _c_fields(header: str) -> dict[str, str]:
    """'<struct>.<field>' -> C element type, from the typedef structs of the generated header."""
    out = {}
    for body, name in re.findall(r"typedef struct \{\n(.*?)\n\} visors_(\w+);", header, re.S):
        for ctype, field in re.findall(r"^\s+(?:const )?(\w+) \*?(\w+)(?:\[[^\]]*\])?;", body, re.M):
            out[f"{name}.{field}"] = ctype
    return out


_C_OF = {("integer", 8, False): "uint8_t", ("integer", 32, True): "int32_t", ("float", 64, None): "double"}


def test_parameter_types_in_the_dictionary_are_the_c_field_types(generated, model, dictionary):
    """The integer (and float) type fpp-to-dict gives each parameter is the type of the C field
    its value is copied into - no widening or truncation between F´ and the C tables."""
    d = dictionary["json"]
    types = {t["qualifiedName"]: t for t in d["typeDefinitions"]}

    def scalar(t: dict) -> tuple:
        if t["kind"] == "qualifiedIdentifier":
            t = types[t["name"]]
            if t["kind"] == "array":
                return scalar(t["elementType"])
            if t["kind"] == "enum":
                return scalar(t["representationType"])
            raise AssertionError(t)
        return (t["kind"], t["size"], t.get("signed"))

    fields = _c_fields((generated / c99.relpaths(model)[0]).read_text())
    source = (generated / c99.relpaths(model)[1]).read_text()
    params = {p.name: p for p in fprime._Params(model).params}
    assert {q["name"].rsplit(".", 1)[1] for q in d["parameters"]} == set(params)
    for entry in d["parameters"]:
        name = entry["name"].rsplit(".", 1)[1]
        where = params[name].c_field
        if where.startswith("arg:"):
            assert re.search(rf"\bdouble {where[4:]}\b", source), where
            c_type = "double"
        else:
            c_type = fields[where]
        assert _C_OF[scalar(entry["type"])] == c_type, (name, entry["type"], where, c_type)


_PRIMITIVE = {f"{k}{n}": (n, k == "I") for k in "UI" for n in (8, 16, 32, 64)}


def _stub_aliases(text: str) -> dict[str, tuple[int, bool]]:
    """'type A = B' of the stubs, resolved to (bits, signed)."""
    raw = dict(re.findall(r"^type (\w+) = (\w+)$", text, re.M))

    def resolve(name: str) -> tuple[int, bool]:
        return _PRIMITIVE[name] if name in _PRIMITIVE else resolve(raw[name])

    return {name: resolve(name) for name in raw}


def test_framework_stub_types_have_the_widths_fprime_gds_reads(generated, dictionary):
    """The framework aliases of the stubs - as fpp-to-dict writes them into the dictionary - have
    the widths fprime-gds assumes when it reads one: the PrmDb record's parameter id
    (FW_PRM_ID_TYPE_SIZE bytes, fixed in fprime-prm-write) and the GDS's built-in defaults of the
    framework types (ConfigManager)."""
    from fprime_gds.common.tools.params import FW_PRM_ID_TYPE_SIZE
    from fprime_gds.common.utils.config_manager import ConfigManager

    stubs = _stub_aliases((generated / fprime.FRAMEWORK_RELPATH).read_text())
    assert stubs["FwPrmIdType"] == (8 * FW_PRM_ID_TYPE_SIZE, False)
    aliases = {t["qualifiedName"]: t["underlyingType"] for t in dictionary["json"]["typeDefinitions"]
               if t["kind"] == "alias"}
    assert aliases and set(aliases) <= set(stubs)
    for name, underlying in aliases.items():
        assert (underlying["size"], underlying["signed"]) == stubs[name], name
    config = ConfigManager()
    checked = 0
    for name, underlying in aliases.items():
        try:
            gds = config.get_type(name)
        except Exception:  # a type the GDS has no default for
            continue
        assert underlying["size"] == 8 * gds.getMaxSize(), name
        assert underlying["signed"] == gds.__name__.startswith("I"), name
        checked += 1
    assert checked >= 6  # FwPacketDescriptorType, FwChanIdType, FwEventIdType, FwOpcodeType, ...


def test_deployment_prefix_is_a_generate_option(repo, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["generate", str(repo / "spec" / "visors"), "--out", str(out), "--backend", "fprime",
                 "--fprime-deployment", "Ref", "-q"]) == 0
    data = json.loads((out / "fprime" / "visors_params.json").read_text())
    assert set(data) == {"Ref.faultDetection", "Ref.faultResponse"}
    files = [str(out / fprime.FRAMEWORK_RELPATH), str(out / "fprime" / "VisorsFaultManagement.fpp"),
             str(out / "fprime" / "RefTopology.fpp")]
    _run([_tool("fpp-to-dict"), "-d", str(tmp_path), *files], tmp_path)
    _run([_tool("fprime-prm-write"), "dat", str(out / "fprime" / "visors_params.json"), "--dictionary",
          str(tmp_path / "RefTopologyDictionary.json"), "-o", str(tmp_path / "p.dat")], tmp_path)
    # A name FPP cannot take is a usage error (exit 2), before anything is written.
    for bad in ("9lives", "module", "a-b"):
        assert main(["generate", str(repo / "spec" / "visors"), "--out", str(tmp_path / "bad"),
                     "--backend", "fprime", "--fprime-deployment", bad]) == 2
        assert "--fprime-deployment" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


def test_fpp_to_cpp_generates_the_component_bases(generated, model, tmp_path):
    """The F´ C++ autocoder accepts the model too and writes the two component base classes (with
    their parameter get/set code) and the topology."""
    files = _fpp_files(generated, model)
    _run([_tool("fpp-to-cpp"), "-p", str(generated / "fprime"), *files], tmp_path)
    made = {p.name for p in tmp_path.iterdir()}
    for base in ("FaultDetectionComponentAc", "FaultResponseComponentAc"):
        assert {f"{base}.hpp", f"{base}.cpp"} <= made, sorted(made)
    header = (tmp_path / "FaultResponseComponentAc.hpp").read_text()
    for param in ("L2_PRIORITY", "L3_STATUS", "L1_POWER_CYCLE_LIMIT"):
        assert f"PARAMID_{param}" in header, param
