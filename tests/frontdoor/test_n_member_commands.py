"""Every command on a spec of three members (spec/hub3): what passes `check` never crashes.

`check`, `decide`, `prove`, `generate`, `report` and `fuzz` take any number of members; the
commands that run two agents over one link (`sim`, the promela backend, SPIN's cross-check)
refuse it as bad input (exit 2) with the reason, never an internal error.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from .conftest import VISORS

HUB3 = VISORS.parent / "hub3"
SCENARIO = VISORS.parent.parent / "scenarios" / "visors" / "nominal_campaign.yaml"


def _hub3_scenario(tmp_path: Path) -> Path:
    text = SCENARIO.read_text(encoding="utf-8")
    out = tmp_path / "hub3_scenario.yaml"
    lines = [line for line in text.splitlines() if not line.startswith("spec:")]
    out.write_text(f"spec: {HUB3}\n" + "\n".join(lines) + "\n", encoding="utf-8")
    return out


@pytest.mark.parametrize("argv,text", [
    (["check", HUB3], "is valid"),
    (["decide", HUB3, "--role", "active", "--mode", "science", "--regime", "autonomous_nominal",
      "--status", "maneuver_planning_local=0"], "send_switch"),
    (["prove", HUB3, "--only", "l2.complete", "l2.congruent"], "PROVED"),
    (["fuzz", HUB3, "--examples", "3", "--steps", "10", "--seed", "0"], "no violation found"),
])
def test_commands_that_take_any_number_of_members(tmp_path, cli, argv, text):
    r = cli(*argv)
    assert r.code == 0, r
    assert text in r.out + r.err


def test_generate_and_report_take_three_members(tmp_path, cli):
    for spec in (HUB3, VISORS.parent / "hub4"):  # hub4: max_active 2 is nothing the tables hold
        r = cli("generate", spec, "--out", tmp_path / spec.name, "--no-svg")
        assert r.code == 0, r
        assert (tmp_path / spec.name / "c" / f"{spec.name}_logic.c").exists()
    r = cli("report", HUB3, "--only", "l2.complete", "--out", tmp_path / "r.html")
    assert r.code == 0, r


@pytest.mark.parametrize("argv", [
    lambda t: ["sim", _hub3_scenario(t)],
    lambda t: ["generate", HUB3, "--out", t / "g", "--backend", "promela"],
    lambda t: ["prove", HUB3, "--cross-check", "spin"],
], ids=["sim", "promela", "spin"])
def test_two_agent_commands_refuse_more_members_as_bad_input(tmp_path, cli, argv):
    r = cli(*argv(tmp_path))
    assert r.code == 2, r
    assert "has 3 (hub, r1, r2)" in r.err, r
    assert "internal error" not in r.err and "Traceback" not in r.err
