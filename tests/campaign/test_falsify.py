"""Falsification finds the 2022 ConOps flaw where uniform random sampling of the same budget does not.

The flaw (verification/README.md, "From the ConOps logic itself"; tests/fidelity/test_conops2022.py
test_neither_responsible_both_fly_a_cam): in an ISL blackout between two healthy radios neither
member judges itself responsible, so with a collision risk the deputy keeps its role (and flies
its CAM) while the chief, once its buffer has run out, auto-switches to deputy: two deputies.
The campaign (scenarios/campaigns/conops2022_blackout_cola.yaml) draws the blackout and the risk
window uniformly; the flaw needs the risk to cover the lost link (read lost 120 s after the
silence starts) for the whole 300 s buffer, which only the longest blackouts allow.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from visors_logic.campaign import falsify
from visors_logic.campaign.executor import make
from visors_logic.campaign.model import load_campaign
from visors_logic.campaign.sampling import latent, scenario, values
from visors_logic.cli import main

from .conftest import CONOPS2022

BUDGET = 40
SILENCE_S, BUFFER_S = 120.0, 300.0  # ISL read lost after 120 s of silence (spec); the campaign's buffer


def buffer_window_s(params: dict) -> float:
    """Independent of the simulation: how long the chief's auto-switch condition (collision risk,
    link lost) holds, from the drawn windows alone."""
    o0, od = params["link_outages[0].at_s"], params["link_outages[0].duration_s"]
    r0, rd = params["faults[0].at_s"], params["faults[0].duration_s"]
    return min(o0 + od, r0 + rd) - max(o0 + SILENCE_S, r0)


def test_the_flaw_is_rare_under_uniform_sampling():
    """Brute force over the campaign's timing space (no simulation): the share of runs whose
    windows let the buffer run out is small, so random sampling of the budget mostly misses."""
    campaign = load_campaign(CONOPS2022)
    hits = np.mean([buffer_window_s(values(campaign, latent(campaign, i))) >= BUFFER_S for i in range(20000)])
    assert 0.001 < hits < 0.02
    assert (1 - hits) ** BUDGET > 0.5  # more likely than not, BUDGET random runs miss it


@pytest.mark.slow
def test_cma_es_finds_two_deputies_where_random_sampling_of_the_same_budget_does_not(tmp_path, capsys):
    campaign = load_campaign(CONOPS2022)
    ex = make(None, None)
    try:
        # uniform random sampling: the campaign's first BUDGET runs (same seed)
        rand: list[dict] = []
        tasks = ((str(campaign.spec_dir), scenario(campaign, latent(campaign, i), i), i,
                  {k: (v if isinstance(v, (bool, int, str)) else float(v))
                   for k, v in values(campaign, latent(campaign, i)).items()}) for i in range(BUDGET))
        ex.run(tasks, rand.append)
        found = falsify.search(campaign, "both_active_margin_s", BUDGET, ex=ex)
    finally:
        ex.close()
    assert len(rand) == found.evaluations == BUDGET
    # the simulation agrees with the timing condition on every run (a margin of a few seconds for
    # the link's latency and the 1 Hz tick)
    for rec in rand + [e.record for e in found.history]:
        window = buffer_window_s(rec["params"])
        if window < BUFFER_S - 5:
            assert rec["outcome"] != "both_active", rec
        if window > BUFFER_S + 5:
            assert rec["outcome"] == "both_active", rec
    assert not [r for r in rand if r["outcome"] in ("both_active", "separation_below_5m")]
    best = found.best
    assert best.record["outcome"] == "both_active" and best.objective < 0
    assert buffer_window_s(best.record["params"]) >= BUFFER_S - 5
    # the worst run replays alone with visors-logic sim, and fails never_both_active there too
    falsify.save(campaign, found, tmp_path)
    saved = json.loads((tmp_path / "falsify.json").read_text())
    assert saved["first_violation"]["evaluation"] < BUDGET
    assert main(["-q", "sim", str(tmp_path / "worst.yaml"), "--out", str(tmp_path / "worst.json")]) == 1
    assert "FAIL  never_both_active" in capsys.readouterr().out
    replay = json.loads((tmp_path / "worst.json").read_text())
    assert replay["both_active_autonomous_s"] == best.record["both_active_autonomous_s"]


@pytest.mark.slow
def test_the_2022_timers_are_exact_under_event_stepping(tmp_path):
    """The holding period and the auto-switch buffer end at the same seconds whether the engine
    steps on events or ticks every second (the reference), on a run with two deputies."""
    from visors_logic.campaign.sampling import scenario_yaml
    from visors_logic.sim.engine import run_scenario
    from visors_logic.sim.scenario import load_scenario
    from visors_logic.spec.load import load_spec

    campaign = load_campaign(CONOPS2022)
    # a run whose risk covers the lost link for longer than the buffer (found by brute force
    # over the campaign's own runs, without simulating)
    index = next(i for i in range(5000) if buffer_window_s(values(campaign, latent(campaign, i))) > BUFFER_S + 3)
    sc = scenario(campaign, latent(campaign, index), index)
    where = tmp_path / "run.yaml"
    where.write_text(scenario_yaml(sc, campaign, where), encoding="utf-8")
    spec = load_spec(campaign.spec_dir)
    scn = load_scenario(where, spec)
    fast, slow = run_scenario(scn, spec), run_scenario(scn, spec, event_stepping=False)
    assert fast.events == slow.events and fast.timeline == slow.timeline
    assert fast.both_active_autonomous_s == slow.both_active_autonomous_s > 0
    lines = [(t, m, text) for t, m, text in fast.events if "holding period over" in text or "auto-switch" in text]
    starts = {m: t for t, m, text in fast.events if text == "auto-switch buffer starts"}
    promoted = [(t, m) for t, m, text in lines if text.startswith("auto-switch: promoted")]
    assert promoted and all(t - starts[m] == BUFFER_S for t, m in promoted)  # the buffer lasts 300 s
