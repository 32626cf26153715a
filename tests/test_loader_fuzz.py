"""Fuzzing the front end: whatever a spec file holds, load_spec either returns a Spec or raises
SpecError - never any other exception (a user sees located errors, never a traceback).

Inputs: random YAML documents (nested dicts/lists/scalars dumped with yaml.safe_dump), random
structural edits of the real spec files (a subtree replaced, a key dropped), and random text and
byte mutations of the real files. Every example writes a fresh copy of the spec into a
tempfile directory (function-scoped fixtures are not reset between hypothesis examples).

Parsing YAML is most of load_spec's time; to keep the run short, the files an example did not
touch are parsed once and their (read-only) trees reused - which is why each fresh copy lands at
the same path. test_parse_cache_is_transparent checks that this gives the same Spec as a plain
load.
"""
from __future__ import annotations

import random
import tempfile
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from visors_logic import SpecError, load_spec
from visors_logic.spec.yamlsource import load_yaml

from spec_helpers import VISORS, ParseCache, fresh_copy

FILES = sorted(p.name for p in VISORS.glob("*.yaml"))
ORIGINAL = {name: (VISORS / name).read_text(encoding="utf-8") for name in FILES}
PARSED = {name: yaml.safe_load(text) for name, text in ORIGINAL.items()}


def _harvest(node, keys, words):
    if isinstance(node, dict):
        for k, v in node.items():
            keys.add(k)
            _harvest(v, keys, words)
    elif isinstance(node, list):
        for v in node:
            _harvest(v, keys, words)
    elif isinstance(node, str) and len(node) < 40:
        words.add(node)


_KEYS, _WORDS = set(), set()
for _doc in PARSED.values():
    _harvest(_doc, _KEYS, _WORDS)
KEYS, WORDS = sorted(map(str, _KEYS)), sorted(_WORDS)
KINDS = sorted(doc["kind"] for doc in PARSED.values())

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**9, 10**9),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12), st.sampled_from(WORDS), st.sampled_from(KINDS),
)
keys = st.one_of(st.sampled_from(KEYS), st.text(max_size=8), st.integers(-3, 3), st.booleans())
trees = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(keys, inner, max_size=4)),
    max_leaves=25)


@pytest.fixture(scope="module")
def workdir():
    """Base directory of the per-example spec copies (each example gets a fresh copy at the
    same path, so the parse cache below can key on the file path)."""
    with tempfile.TemporaryDirectory() as tmp:
        yield Path(tmp)


@pytest.fixture(scope="module")
def cached_loader(workdir):
    """load_spec with the parse of unchanged files cached (spec_helpers.ParseCache)."""
    with ParseCache():
        yield workdir


def load_variant(workdir: Path, replacements: dict[str, bytes | str | None]):
    """Write a fresh copy of the spec with some files replaced (None = deleted) and load it."""
    spec_dir = fresh_copy(workdir / "spec")
    for name, content in replacements.items():
        path = spec_dir / name
        if content is None:
            path.unlink()
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")
    try:
        spec = load_spec(spec_dir)
    except SpecError as exc:
        assert exc.diagnostics
        for d in exc.diagnostics:
            assert d.message and d.hint
            str(d)
        return None
    return spec


def test_parse_cache_is_transparent(cached_loader):
    import dataclasses
    for _ in range(2):   # the second load is served from the cache
        spec = load_variant(cached_loader, {})
        assert spec is not None
        assert dataclasses.replace(spec, source=str(VISORS)) == load_spec(VISORS)


FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@pytest.mark.slow
@FUZZ
@given(name=st.sampled_from(FILES), doc=trees, keep_kind=st.booleans())
def test_random_documents(cached_loader, name, doc, keep_kind):
    if keep_kind:
        doc = {"kind": PARSED[name]["kind"], **(doc if isinstance(doc, dict) else {"x": doc})}
    load_variant(cached_loader, {name: yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)})


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _edit(doc, path, action, value):
    import copy
    doc = copy.deepcopy(doc)
    if not path:
        return value
    parent = doc
    for step in path[:-1]:
        parent = parent[step]
    last = path[-1]
    if action == "delete":
        del parent[last]
    elif action == "duplicate" and isinstance(parent, list):
        parent.insert(last, copy.deepcopy(parent[last]))
    else:
        parent[last] = value
    return doc


@pytest.mark.slow
@FUZZ
@given(name=st.sampled_from(FILES), data=st.data(),
       action=st.sampled_from(["replace", "delete", "duplicate"]), value=trees)
def test_structural_edits_of_real_files(cached_loader, name, data, action, value):
    doc = PARSED[name]
    paths = list(_paths(doc))
    path = data.draw(st.sampled_from(paths[1:]))
    edited = _edit(doc, path, action, value)
    load_variant(cached_loader, {name: yaml.safe_dump(edited, sort_keys=False, allow_unicode=True)})


@st.composite
def text_mutation(draw):
    name = draw(st.sampled_from(FILES))
    text = ORIGINAL[name]
    rng = random.Random(draw(st.integers(0, 2**32 - 1)))
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "insert", "swap_lines", "char", "dup_line", "truncate"]))
        i = rng.randrange(len(text) + 1)
        if kind == "delete":
            text = text[:i] + text[i + rng.randrange(1, 40):]
        elif kind == "insert":
            text = text[:i] + draw(st.one_of(st.text(max_size=10),
                                             st.sampled_from([":", "- ", "{", "]", "\t", "&a", "*a",
                                                              "!!python/object ", "'", '"', "\n  ", "#"]))) + text[i:]
        elif kind == "char":
            text = text[:i] + draw(st.characters()) + text[i + 1:]
        elif kind == "truncate":
            text = text[:i]
        else:
            lines = text.split("\n")
            a, b = rng.randrange(len(lines)), rng.randrange(len(lines))
            if kind == "swap_lines":
                lines[a], lines[b] = lines[b], lines[a]
            else:
                lines.insert(a, lines[b])
            text = "\n".join(lines)
    return name, text


@pytest.mark.slow
@FUZZ
@given(text_mutation())
def test_text_mutations_of_real_files(cached_loader, mutation):
    name, text = mutation
    load_variant(cached_loader, {name: text})


@pytest.mark.slow
@settings(max_examples=100, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(FILES), at=st.floats(0, 1), junk=st.binary(min_size=1, max_size=8),
       delete=st.booleans())
def test_byte_mutations_of_real_files(cached_loader, name, at, junk, delete):
    raw = ORIGINAL[name].encode("utf-8")
    i = int(at * len(raw))
    content = None if delete and junk[0] < 16 else raw[:i] + junk + raw[i:]
    load_variant(cached_loader, {name: content})


@settings(max_examples=150, deadline=None)
@given(st.text(max_size=60))
def test_load_yaml_raises_only_spec_error(text):
    try:
        load_yaml(text, "fuzz.yaml")
    except SpecError as exc:
        assert exc.diagnostics and all(d.location.file == "fuzz.yaml" for d in exc.diagnostics)
