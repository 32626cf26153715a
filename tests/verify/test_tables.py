"""Table checks on the paper's L2 table and on edits that break each property.

The broken tables are written here from the paper's Figure 13 with one deliberate change
each, so every check is shown to pass on the paper's table and to fail for a reason.
"""
import dataclasses

import pytest

from visors_logic.verify.tables import L2Checker, fd_conditions_can_fire, fd_single_definition

FIGURE_13 = [  # (pattern, if active, if passive, mode) as printed in [FM] Figure 13
    ("0------", "send_switch", "no_switch", "revert_to_standby"),
    ("10-----", "no_switch", "no_switch", "revert_to_standby"),
    ("110----", "no_switch", "recv_switch", "revert_to_standby"),
    ("11100--", "no_switch", "no_switch", "switch_to_safe"),
    ("11110--", "no_switch", "recv_switch", "no_mode_switch"),
    ("11101--", "send_switch", "no_switch", "no_mode_switch"),
    ("1111100", "no_switch", "no_switch", "switch_to_safe"),
    ("1111110", "no_switch", "recv_switch", "no_mode_switch"),
    ("1111101", "send_switch", "no_switch", "no_mode_switch"),
    ("1111111", "no_switch", "no_switch", "no_mode_switch"),
]


def with_rows(spec, rows):
    fr = spec.fault_response
    template = fr.l2.rows[0]
    new = tuple(dataclasses.replace(template, index=i + 1, pattern=p, if_active=a, if_passive=b, mode=m,
                                    priority=10) for i, (p, a, b, m) in enumerate(rows))
    return dataclasses.replace(spec, fault_response=dataclasses.replace(
        fr, l2=dataclasses.replace(fr.l2, rows=new)))


def test_spec_encodes_figure_13(visors_spec):
    got = [(r.pattern, r.if_active, r.if_passive, r.mode) for r in visors_spec.fault_response.l2.rows]
    assert got == FIGURE_13


@pytest.mark.parametrize("check", ["complete", "deterministic", "role_wellformed", "congruent"])
def test_paper_table_passes(visors_spec, check):
    assert getattr(L2Checker(with_rows(visors_spec, FIGURE_13)), check)().holds


def test_incomplete_table_names_the_uncovered_input(visors_spec):
    verdict = L2Checker(with_rows(visors_spec, FIGURE_13[:-1])).complete()
    assert not verdict.holds and verdict.witness["inputs"] == "1111111"


def test_overlapping_rows_are_found(visors_spec):
    rows = list(FIGURE_13)
    rows[1] = ("1------", "no_switch", "no_switch", "revert_to_standby")
    verdict = L2Checker(with_rows(visors_spec, rows)).deterministic()
    assert not verdict.holds and verdict.witness["rows"][0] == 2


def test_active_receiving_a_switch_is_ill_formed(visors_spec):
    rows = list(FIGURE_13)
    rows[4] = ("11110--", "recv_switch", "recv_switch", "no_mode_switch")
    verdict = L2Checker(with_rows(visors_spec, rows)).role_wellformed()
    assert not verdict.holds and verdict.witness["inputs"].startswith("11110")


def test_one_sided_handover_is_incongruent(visors_spec):
    # The active member no longer hands over when its own planning fails (mirror of row 5).
    rows = list(FIGURE_13)
    rows[5] = ("11101--", "no_switch", "no_switch", "no_mode_switch")
    verdict = L2Checker(with_rows(visors_spec, rows)).congruent()
    assert not verdict.holds
    assert verdict.witness["inputs"].startswith("11101") or verdict.witness["mirror"].startswith("11101")


def test_disagreeing_mode_responses_are_incongruent(visors_spec):
    rows = list(FIGURE_13)
    rows[4] = ("11110--", "no_switch", "recv_switch", "switch_to_safe")
    assert not L2Checker(with_rows(visors_spec, rows)).congruent().holds


def test_link_down_is_outside_congruence(visors_spec):
    # With the link down (row 2) the two views cannot be consistent; principle 4 governs.
    rows = list(FIGURE_13)
    rows[1] = ("10-----", "no_switch", "no_switch", "switch_to_safe")
    assert L2Checker(with_rows(visors_spec, rows)).congruent().holds


def test_fd_checks(visors_spec):
    assert fd_single_definition(visors_spec).holds
    assert fd_conditions_can_fire(visors_spec).holds
    from visors_logic.spec import expr as E
    m = visors_spec.monitors[0]
    dead = dataclasses.replace(m, combine="and", conditions=(
        dataclasses.replace(m.conditions[0], expr=E.parse("prop_temperature_c > 50.0")),
        dataclasses.replace(m.conditions[1], expr=E.parse("prop_temperature_c < 40.0"))))
    broken = dataclasses.replace(visors_spec, monitors=(dead,) + visors_spec.monitors[1:])
    verdict = fd_conditions_can_fire(broken)
    assert not verdict.holds and "AND" in verdict.detail
    twice = dataclasses.replace(visors_spec, monitors=visors_spec.monitors + (m,))
    assert not fd_single_definition(twice).holds
