"""Fixtures of the code-generation tests: the VISORS spec generated once into a temp dir."""
from __future__ import annotations

import shutil

import pytest

from visors_logic.codegen import c99, python_module
from visors_logic.codegen.generate import generate
from visors_logic.codegen.model import Model

from .helpers import CLib, compile_c, import_file


@pytest.fixture(scope="session")
def model(visors_spec) -> Model:
    return Model(visors_spec)


@pytest.fixture(scope="session")
def generated(visors_spec, tmp_path_factory):
    """generated/visors/ written afresh (SVG included when dot is installed)."""
    out = tmp_path_factory.mktemp("generated") / "visors"
    result = generate(visors_spec, out)
    assert result.ok and not result.stale
    return out


@pytest.fixture(scope="session")
def gen_py(generated, model):
    return import_file(generated / python_module.relpath(model), "generated_visors_logic_tables")


@pytest.fixture(scope="session")
def gcc():
    if not shutil.which("gcc"):
        pytest.skip("gcc is not installed")
    return shutil.which("gcc")


@pytest.fixture(scope="session")
def c_lib(gcc, generated, model, tmp_path_factory) -> CLib:
    _, c_path = c99.relpaths(model)
    lib = compile_c([generated / c_path], tmp_path_factory.mktemp("clib") / "libvisors_logic.so", ["-O2"])
    return CLib(lib, model)
