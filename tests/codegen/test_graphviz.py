"""Diagrams: what the DOT files draw, deterministic SVG, and the missing-dot path."""
from __future__ import annotations

import re
import shutil

import pytest

from visors_logic.codegen import graphviz
from visors_logic.codegen.generate import build


def _edges(dot: str) -> list[tuple[str, str, str]]:
    return re.findall(r'^  "([^"]+)" -> "([^"]+)" \[(.*)\];$', dot, re.M)


def test_modes_diagram_draws_own_edges_and_summarises_generated_ones(generated, visors_spec):
    dot = (generated / "diagrams/modes.dot").read_text()
    edges = [e for e in _edges(dot) if not e[0].startswith("__")]
    own = [t for t in visors_spec.mode_transitions if not t.generated]
    assert len(edges) == len(own)
    for t in own:
        attrs = next(a for s, d, a in edges if s == t.source and d == t.target and t.trigger in a)
        assert ('style="dashed"' in attrs) == (t.kind == "command"), t.id
        if t.guard_text:
            assert f"[{t.guard_text}]" in attrs.replace('\\"', '"')
    generated_count = sum(t.generated for t in visors_spec.mode_transitions)
    assert f"{generated_count} generated edges, not drawn" in dot
    assert not any("cmd_mode_" in a for _, _, a in edges)


def test_bus_and_regime_diagrams(generated, visors_spec):
    bus = (generated / "diagrams/bus.dot").read_text()
    assert len([e for e in _edges(bus) if not e[0].startswith("__")]) == len(visors_spec.bus.transitions)
    assert "hosted software (HSA) runs here" in bus
    regimes = (generated / "diagrams/regimes.dot").read_text()
    for r in visors_spec.regimes:
        for a, b in r.allowed_roles:
            assert f"{a}-{b}" in regimes


def test_l2_decision_tree_decides_like_the_table(model):
    """Walking the Figure-7 style tree with any input reaches the row the table picks."""
    root = model.l2_decision_tree()
    n = len(model.fr.l2.inputs)
    for index in range(1 << n):
        node = root
        while not node.leaf:
            working = bool(index >> (n - 1 - node.depth) & 1)
            node = node.children[0 if working else 1]
        assert node.row == model.l2_lookup[index]
        assert node.all_working == (index == model.l2_all_working)


def test_l2_decision_diagram_has_every_row_in_input_order(generated, model):
    dot = (generated / "diagrams/l2_decision.dot").read_text()
    deciding = {v for i, v in enumerate(model.l2_lookup) if i != model.l2_all_working}
    for row in model.fr.l2.rows:
        assert (f'"row_{row.index}"' in dot) == (row.index in deciding)
    assert '"all_working"' in dot and "no formation fault, no response" in dot
    order = [dot.index(f"({name})") for name in model.fr.l2.inputs]
    assert order == sorted(order)
    assert dot.index("level_L3") < dot.index("level_L1") < dot.index("level_L2")


@pytest.mark.skipif(not shutil.which("dot"), reason="Graphviz dot is not installed")
def test_svg_is_rendered_and_deterministic(visors_spec, generated):
    a = build(visors_spec, ("graphviz",))
    b = build(visors_spec, ("graphviz",))
    svgs = sorted(p for p in a.files if p.endswith(".svg"))
    assert svgs == [f"diagrams/{n}.svg" for n in sorted(graphviz.DIAGRAMS)]
    for p in svgs:
        assert a.files[p] == b.files[p]
        assert a.files[p].lstrip().startswith(b"<?xml") and b"<svg" in a.files[p]
        assert (generated / p).read_bytes() == a.files[p]


def test_without_dot_the_dot_files_are_still_written(visors_spec, monkeypatch):
    monkeypatch.setenv("PATH", "")
    made = build(visors_spec, ("graphviz",))
    assert not any(p.endswith(".svg") for p in made.files)
    assert sorted(made.missing_svg) == [f"diagrams/{n}.svg" for n in sorted(graphviz.DIAGRAMS)]
    assert all(f"diagrams/{n}.dot" in made.files for n in graphviz.DIAGRAMS)
    assert any("apt-get install graphviz" in note for note in made.notes)
