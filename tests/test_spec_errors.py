"""Broken specs are rejected at load with located, actionable diagnostics.

The corpus is data: tests/bad_specs/cases.yaml lists small patches to a copy of spec/visors and
the file, line (and column) and message each must produce. Every case must

* raise visors_logic.SpecError from load_spec, with a diagnostic at the expected place whose
  message says what is wrong and whose hint says how to fix it;
* make `visors-logic check DIR` exit 2 with that located error on stderr and no traceback.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from visors_logic import SpecError, load_spec
from visors_logic.cli import main as cli_main

from spec_helpers import REPO, ParseCache, copy_spec, fresh_copy

CASES_FILE = Path(__file__).parent / "bad_specs" / "cases.yaml"
CASES = yaml.safe_load(CASES_FILE.read_text(encoding="utf-8"))


def build_case(case, root: Path) -> Path:
    spec_dir = fresh_copy(root / "spec")
    path = spec_dir / case["file"]
    if case.get("delete"):
        path.unlink()
        return spec_dir
    text = path.read_text(encoding="utf-8")
    count = text.count(case["find"])
    assert count == 1, f"case {case['id']}: 'find' occurs {count} times in {case['file']}"
    path.write_text(text.replace(case["find"], case["replace"]), encoding="utf-8")
    return spec_dir


def expected_location(case, spec_dir: Path):
    """(file, line, column) the case expects; line 0 = file level, column None = not checked."""
    if case["expect_file"] == ".":
        return str(spec_dir), 0, None
    path = spec_dir / case["expect_file"]
    if "expect_at" not in case:
        return str(path), 0, None
    text = path.read_text(encoding="utf-8")
    anchor = case["expect_at"]
    assert text.count(anchor) == 1, f"case {case['id']}: expect_at must occur once in the patched file"
    start = text.index(anchor)
    line = text[:start].count("\n") + 1
    column = None
    if "expect_column_at" in case:
        line_text = text.splitlines()[line - 1]
        assert case["expect_column_at"] in line_text, case["id"]
        column = line_text.index(case["expect_column_at"]) + 1
    return str(path), line, column


def matches(diag, file, line, column, case) -> bool:
    loc = diag.location
    return (loc.file == file and loc.line == line and (column is None or loc.column == column)
            and case["expect_message"] in diag.message
            and case.get("expect_hint", "") in diag.hint)


def test_corpus_is_big_enough_and_ids_unique():
    ids = [c["id"] for c in CASES]
    assert len(ids) >= 20
    assert len(ids) == len(set(ids))
    for case in CASES:
        assert {"id", "file", "expect_file", "expect_message"} <= set(case), case
        assert case.get("delete") or {"find", "replace"} <= set(case), case


@pytest.fixture(scope="module")
def case_root(tmp_path_factory):
    """Each case is rebuilt from a fresh copy at one path, loaded with the parse of the
    untouched files cached (spec_helpers.ParseCache) - the patched file is always parsed."""
    root = tmp_path_factory.mktemp("cases")
    with ParseCache():
        yield root


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_bad_spec_is_located(case, case_root, capsys):
    spec_dir = build_case(case, case_root)
    file, line, column = expected_location(case, spec_dir)
    with pytest.raises(SpecError) as info:
        load_spec(spec_dir)
    diagnostics = info.value.diagnostics
    assert diagnostics, "a SpecError without diagnostics"
    for diag in diagnostics:
        assert diag.hint, f"no fix hint for: {diag}"
        assert diag.message
    hit = [d for d in diagnostics if matches(d, file, line, column, case)]
    assert hit, (f"expected {file}:{line}:{column} {case['expect_message']!r}; got:\n"
                 + info.value.render())

    code = cli_main(["check", str(spec_dir)])
    err = capsys.readouterr().err
    assert code == 2
    assert "Traceback" not in err
    assert case["expect_message"] in err
    where = f"{file}:{line}:" if line else file
    assert where in err
    assert "fix:" in err


def test_valid_spec_checks_clean(capsys, repo):
    assert cli_main(["check", str(repo / "spec" / "visors")]) == 0
    out = capsys.readouterr()
    assert "is valid" in out.out and out.err == ""


def test_all_problems_reported_at_once(tmp_path):
    """A spec with two independent mistakes in two files reports both in one SpecError."""
    spec_dir = copy_spec(tmp_path / "spec")
    (spec_dir / "bus.yaml").write_text((spec_dir / "bus.yaml").read_text().replace(
        "to: sun_point, trigger: deployed", "to: sunpoint, trigger: deployed"))
    (spec_dir / "fmeca.yaml").write_text((spec_dir / "fmeca.yaml").read_text().replace(
        "observability: 4, rpn: 32, faults: null}\n      - {id: \"2\"",
        "observability: 4, rpn: 31, faults: null}\n      - {id: \"2\""))
    with pytest.raises(SpecError) as info:
        load_spec(spec_dir)
    files = {Path(d.location.file).name for d in info.value.diagnostics}
    assert {"bus.yaml", "fmeca.yaml"} <= files


def test_missing_directory(tmp_path, capsys):
    with pytest.raises(SpecError, match="not found"):
        load_spec(tmp_path / "nope")
    assert cli_main(["check", str(tmp_path / "nope")]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_empty_directory(tmp_path):
    with pytest.raises(SpecError, match=r"no \*\.yaml files"):
        load_spec(tmp_path)


def test_not_utf8(tmp_path):
    spec_dir = copy_spec(tmp_path / "spec")
    (spec_dir / "bus.yaml").write_bytes(b"kind: bus\nstates: \xff\xfe\n")
    with pytest.raises(SpecError) as info:
        load_spec(spec_dir)
    assert any(d.location.file.endswith("bus.yaml") and "UTF-8" in d.message
               for d in info.value.diagnostics)


def test_second_file_of_same_kind(tmp_path):
    spec_dir = copy_spec(tmp_path / "spec")
    (spec_dir / "bus2.yaml").write_text((spec_dir / "bus.yaml").read_text())
    with pytest.raises(SpecError, match="a second file of kind 'bus'"):
        load_spec(spec_dir)


@pytest.mark.parametrize("case_id", ["yaml_python_tag", "guard_unknown_name", "missing_required_file"])
def test_check_subprocess_exits_2_without_traceback(case_id, tmp_path):
    """The installed entry point (python -m visors_logic) behaves as main() does."""
    case = next(c for c in CASES if c["id"] == case_id)
    spec_dir = build_case(case, tmp_path)
    proc = subprocess.run([sys.executable, "-m", "visors_logic", "check", str(spec_dir)],
                          capture_output=True, text=True, cwd=REPO, timeout=60)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert case["expect_message"] in proc.stderr


def test_shipped_json_schemas_match_the_loader(repo):
    """spec/schema/*.json (for editors) are exactly the schemas the loader enforces, and the
    real spec validates against them with a plain YAML + JSON Schema toolchain."""
    import json

    import jsonschema

    from visors_logic.spec.schema import SCHEMAS, schema_text

    for kind in SCHEMAS:
        shipped = repo / "spec" / "schema" / f"{kind}.schema.json"
        assert shipped.read_text(encoding="utf-8") == schema_text(kind), kind
    for path in sorted((repo / "spec" / "visors").glob("*.yaml")):
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
        schema = json.loads((repo / "spec" / "schema" / f"{doc['kind']}.schema.json").read_text())
        jsonschema.Draft202012Validator(schema).validate(doc)
