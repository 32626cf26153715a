"""The adapters' ISL model does what the spec's link (assumptions.yaml) allows and nothing more.

Checked by brute force over the sent/received payloads, not against the model's own counters.
"""
from __future__ import annotations

import itertools

import pytest

from visors_logic.adapters.isl import IslLink, LinkOptionError, LinkOptions
from visors_logic.runtime.messages import RoleSwitchCommand, StateOfHealth
from visors_logic.spec import ir

MEMBERS = ("dsc", "osc")


def soh(seq: int) -> StateOfHealth:
    return StateOfHealth("dsc", seq, True, True, "active", "science", "autonomous_nominal", 0)


def run(link: IslLink, n: int, roles: bool = False) -> list[tuple[float, object]]:
    """Send one payload a second for n seconds dsc -> osc; return (receive time, payload)."""
    got = []
    for t in range(n + 20):
        if t < n:
            m = RoleSwitchCommand("dsc", t, 0) if roles else soh(t)
            link.send(float(t), "dsc", [m])
        got += [(float(t), m) for m in link.receive(float(t), "osc")]
    return got


@pytest.mark.parametrize("behaviour", ["drop", "delay", "duplicate", "reorder"])
def test_refuses_misbehaviour_the_spec_forbids(behaviour):
    allowed = ir.Link(**{behaviour: False})
    opts = {"drop": LinkOptions(drop_probability=0.1), "delay": LinkOptions(delay_probability=0.1),
            "duplicate": LinkOptions(duplicate_probability=0.1),
            "reorder": LinkOptions(reorder_probability=0.1)}[behaviour]
    with pytest.raises(LinkOptionError, match=behaviour):
        IslLink(allowed, MEMBERS, opts)


def test_perfect_link_delivers_everything_once_in_order():
    got = run(IslLink(ir.Link(), MEMBERS), 50)
    seqs = [m.seq for _, m in got]
    assert seqs == list(range(50))
    assert all(t == m.seq + 1 for t, m in got)  # one FD period of latency


def test_allowed_misbehaviour_shows_up_and_only_it():
    opts = LinkOptions(drop_probability=0.2, delay_probability=0.2, duplicate_probability=0.2,
                       reorder_probability=0.2)
    got = run(IslLink(ir.Link(), MEMBERS, opts, seed=3), 400)
    seqs = [m.seq for _, m in got]
    assert len(set(seqs)) < 400                                           # drops
    assert len(seqs) > len(set(seqs))                                     # duplicates
    assert any(b < a for a, b in itertools.pairwise(seqs))                # reordering
    assert any(t > m.seq + 1 for t, m in got)                             # delays
    assert all(t >= m.seq + 1 for t, m in got)                            # never early
    # a link that may only drop: nothing late, duplicated or out of order
    got = run(IslLink(ir.Link(delay=False, duplicate=False, reorder=False), MEMBERS,
                      LinkOptions(drop_probability=0.3), seed=3), 400)
    seqs = [m.seq for _, m in got]
    assert seqs == sorted(set(seqs)) and all(t == m.seq + 1 for t, m in got) and len(seqs) < 400


@pytest.mark.parametrize("drop", [True, False])
def test_role_messages_in_flight_never_exceed_capacity(drop):
    """Only role messages are sent, so every queued payload is a role message in flight."""
    cap = 2
    link = IslLink(ir.Link(capacity=cap, drop=drop), MEMBERS,
                   LinkOptions(latency_s=1.0, delay_probability=0.8, max_extra_delay_s=6.0), seed=5)
    received = 0
    for t in range(200):
        link.send(float(t), "dsc", [RoleSwitchCommand("dsc", t, 0)])
        assert len(link.queues["osc"]) <= cap
        received += len(link.receive(float(t), "osc"))
    assert received > 0
    if not drop:  # held back, not lost: every command is delivered eventually
        for t in range(200, 600):
            link.send(float(t), "dsc", [])
            received += len(link.receive(float(t), "osc"))
        assert received == 200


def test_a_forbidden_option_names_the_spec_line(repo):
    """The design that only drops (verification/designs): asking it to duplicate is bad input
    (exit 2) located at its assumptions.yaml link section."""
    from visors_logic.errors import EXIT_BAD_INPUT, exit_code
    from visors_logic.spec.load import load_spec

    spec = load_spec(repo / "verification" / "designs" / "no_epochs_dropping_link")
    assert not spec.link.duplicate
    with pytest.raises(LinkOptionError) as err:
        IslLink(spec.link, MEMBERS, LinkOptions(duplicate_probability=0.1))
    assert f"assumptions.yaml:{spec.link.loc.line}" in str(err.value)
    assert exit_code(err.value) == EXIT_BAD_INPUT
    IslLink(spec.link, MEMBERS, LinkOptions(drop_probability=0.1))  # what it allows is accepted
