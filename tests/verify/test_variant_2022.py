"""The two published designs compared by proof: [FM] (spec/visors) and [CONOPS] 2022.

The 2022 logic lets the chief promote itself after a buffer on link loss with collision risk,
without the deputy's approval ([CONOPS] Fault Tolerant Collision Avoidance Logic). Two actives
can then coexist until the flag arrives, and both can maneuver when the deputy does not judge
itself responsible for the link loss. The FM design forbids any promotion without a handover.
"""
import json

import pytest

from visors_logic.cli import main

FORMATION = ["formation.never_both_active", "formation.never_both_maneuvering"]


@pytest.fixture(scope="module")
def variant(repo, tmp_path_factory):
    out = tmp_path_factory.mktemp("v") / "r.json"
    code = main(["prove", str(repo / "spec" / "visors_conops2022"), "--only", *FORMATION,
                 "--no-assumption-checks", "--format", "json", "--out", str(out)])
    return code, {p["name"]: p for p in json.loads(out.read_text())["properties"]}


def test_2022_variant_violates_the_formation_properties(variant):
    code, props = variant
    assert code == 1
    for name in FORMATION:
        assert props[name]["status"] == "violated", name


def test_2022_counterexample_is_an_auto_switch(variant):
    _, props = variant
    cex = props["formation.never_both_maneuvering"]["counterexample"]
    final = cex["steps"][cex["failing_step"]]
    roles = [m["role"] for m in final["members"]]
    assert roles == ["active", "active"]
    # The self-promoted member announced itself with a role-switch flag.
    flags = [s for link in final["links"] for s in link["in_flight"] if s["kind"] == "flag"]
    assert flags
    # It got there on its buffer timer, not on a handover from the other member.
    events = [e["event"] for st in cex["steps"] for e in st.get("inputs", [])]
    assert "buffer_elapsed" in events


def test_variant_differs_from_visors_only_in_collision_avoidance(repo):
    from visors_logic import load_spec

    fm, v22 = load_spec(repo / "spec" / "visors"), load_spec(repo / "spec" / "visors_conops2022")
    assert fm.fault_response.auto_switch is None and v22.fault_response.auto_switch is not None
    assert v22.fault_response.holding is not None
    assert fm.fault_response.l2 == v22.fault_response.l2
    assert fm.mode_transitions == v22.mode_transitions
