"""Markdown docs cover every table of the spec."""
from __future__ import annotations


def test_modes_doc_lists_modes_and_own_transitions(generated, visors_spec):
    doc = (generated / "docs/modes.md").read_text()
    for m in visors_spec.modes:
        assert f"`{m.id}`" in doc
    for t in visors_spec.mode_transitions:
        if not t.generated:
            assert f"| `{t.id}` |" in doc
    assert f"adds {sum(t.generated for t in visors_spec.mode_transitions)} command transitions" in doc


def test_monitor_doc_has_one_row_per_condition(generated, model):
    doc = (generated / "docs/monitors.md").read_text()
    rows = [line for line in doc.splitlines() if line.startswith("| ") and " s | `" in line]
    assert len(rows) == len(model.fd_rows)
    for c in model.spec.channels:
        assert f"`{c.id}`" in doc


def test_fault_response_doc_prints_the_l2_table_as_in_the_paper(generated, visors_spec):
    doc = (generated / "docs/fault_response.md").read_text()
    for row in visors_spec.fault_response.l2.rows:
        assert f"| {row.index} | " + " | ".join(row.pattern) + " |" in doc
    for rule in visors_spec.fault_response.l1.rules:
        assert f"`{rule.status}`" in doc
    assert "the table is complete" in doc


def test_fmeca_doc_shows_printed_and_recomputed_rpn(generated, visors_spec):
    doc = (generated / "docs/fmeca.md").read_text()
    assert "RPN (paper)" in doc and "S x L x O" in doc
    for matrix in visors_spec.fmeca:
        assert f"## `{matrix.id}`" in doc
        for s in matrix.scenarios:
            product = s.severity * s.likelihood * s.observability
            assert (f"| {s.id} | {s.severity} | {s.likelihood} | {s.observability} | {s.rpn} | "
                    f"{product} | yes |") in doc
    assert "**NO**" not in doc


def test_other_docs(generated, visors_spec):
    assert all(f"`{a.id}`" in (generated / "docs/assumptions.md").read_text() for a in visors_spec.assumptions)
    bus = (generated / "docs/bus.md").read_text()
    assert all(f"`{t.id}`" in bus for t in visors_spec.bus.transitions)
    regimes = (generated / "docs/regimes_roles.md").read_text()
    assert visors_spec.role_switch.accept_when_text in regimes
    assert all(f"`{r.id}`" in regimes for r in visors_spec.regimes)
