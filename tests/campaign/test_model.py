"""Campaign files: validation with located errors, and runs reproducible from (seed, index)."""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from visors_logic.campaign.model import CampaignError, load_campaign
from visors_logic.campaign.sampling import latent, run_scenario_dict, scenario, values
from visors_logic.cli import main

from .conftest import REPO, SMALL

SHIPPED = sorted((REPO / "scenarios" / "campaigns").glob("*.yaml"))


@pytest.mark.parametrize("path", SHIPPED + [SMALL], ids=lambda p: p.stem)
def test_every_shipped_campaign_is_valid(path, capsys):
    assert main(["campaign", str(path), "--check"]) == 0
    assert "is valid" in capsys.readouterr().out


def _bad(tmp_path: Path, old: str, new: str) -> Path:
    text = SMALL.read_text(encoding="utf-8")
    assert old in text, old
    target = tmp_path / "bad.yaml"
    target.write_text(text.replace(old, new).replace("../../../", str(REPO) + "/"), encoding="utf-8")
    return target


@pytest.mark.parametrize("old,new,message", [
    ("at_s: {uniform: [60, 3000]}", "at_s: {uniform: [3000, 60]}", "low end above its high end"),
    ("choice: [isl_hw,", "choice: [isl_hww,", "unknown fault kind 'isl_hww'"),
    ("at_s: {uniform: [60, 3000]}", "at_s: {uniform: [60, 5000]}", "outside the run"),
    ("duration_s: {loguniform: [60, 2000]}", "duration_s: {loguniform: [0, 2000]}", "positive low end"),
    ("runs: 24", "runs: many", "must be an integer"),
    ("  navigation:", "  navigaton:", "unknown key 'navigaton'"),
    ("base: ../../../scenarios/visors/fm04_isl_fault_active.yaml", "base: nowhere.yaml", "is not found"),
    ("at_s: {uniform: [60, 3000]}", "at_s: {uniform: 60}", "must be"),
])
def test_bad_campaigns_are_located_errors(tmp_path, capsys, old, new, message):
    path = _bad(tmp_path, old, new)
    with pytest.raises(CampaignError) as exc:
        load_campaign(path)
    assert any(message in d.message for d in exc.value.diagnostics), exc.value.render()
    # the command line: exit 2, file:line:column of the offending line, and a fix
    assert main(["campaign", str(path), "--check"]) == 2
    err = capsys.readouterr().err
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if new.strip() in text)
    assert re.search(rf"{re.escape(str(path))}:{line}:\d+: error: ", err), err
    assert "fix:" in err


def test_latent_vector_is_the_index_th_child_of_the_campaign_seed(small):
    """numpy's documented way to derive independent streams: SeedSequence(seed).spawn(n)[i]."""
    children = np.random.SeedSequence(small.seed).spawn(small.runs)
    for i in (0, 3, small.runs - 1):
        expected = np.random.Generator(np.random.PCG64(children[i])).random(small.dims)
        assert np.array_equal(latent(small, i), expected)


def test_a_run_does_not_depend_on_the_other_runs_or_their_order(small):
    forward = [run_scenario_dict(small, i) for i in range(small.runs)]
    backward = [run_scenario_dict(small, i) for i in reversed(range(small.runs))][::-1]
    assert forward == backward
    again = load_campaign(SMALL)
    assert [run_scenario_dict(again, i) for i in range(small.runs)] == forward
    assert len({sc["seed"] for sc in forward}) == small.runs  # each run its own noise seed


def test_drawn_values_land_where_the_campaign_says(small):
    """Brute force over many latent vectors: bounds, occurrence rates and the scenario built."""
    rng = np.random.default_rng(0)
    n = 3000
    kinds, occurs, outages = {}, 0, 0
    for _ in range(n):
        u = rng.random(small.dims)
        v = values(small, u)
        sc = scenario(small, u, 0)
        assert 60 <= v["faults[0].at_s"] <= 3000
        assert 60 <= v["faults[0].duration_s"] <= 2000
        assert 0.05 <= v["navigation.nav_sigma_m"] <= 0.3 and sc["gnc"]["nav_sigma_m"] == pytest.approx(
            v["navigation.nav_sigma_m"], abs=1e-6)
        injected = [f for f in sc["faults"] if f["what"] != "isl_outage"]
        assert len(injected) == int(v["faults[0].occurs"])
        if injected:
            occurs += 1
            kinds[injected[0]["what"]] = kinds.get(injected[0]["what"], 0) + 1
            assert injected[0]["at_s"] == pytest.approx(v["faults[0].at_s"], abs=1e-6)
        outage = [f for f in sc["faults"] if f["what"] == "isl_outage"]
        outages += bool(outage)
        for f in sc["faults"]:  # nothing outlasts the run
            assert f["at_s"] + f.get("duration_s", 0) <= sc["duration_s"] + 1e-6
    # occurrence 0.8 and 0.3, four kinds equally likely: within 4 binomial sigmas
    for got, p in ((occurs, 0.8), (outages, 0.3)):
        assert abs(got - n * p) < 4 * math.sqrt(n * p * (1 - p))
    for k in ("isl_hw", "prop_hw", "nav_diverged", "fsw_assert"):
        p = 0.25
        assert abs(kinds[k] - occurs * p) < 4 * math.sqrt(occurs * p * (1 - p)), kinds
    # loguniform: half the draws below the geometric mean of the bounds
    below = sum(values(small, rng.random(small.dims))["faults[0].duration_s"] < math.sqrt(60 * 2000)
                for _ in range(n))
    assert abs(below - n / 2) < 4 * math.sqrt(n / 4)


def test_small_drawn_values_keep_their_digits(tmp_path):
    """A navigation noise of ~1e-6 m/s^1.5 drawn by a campaign reaches the scenario as drawn (to
    7 significant digits), not rounded to 6 decimals (0 or 1e-6)."""
    text = SMALL.read_text(encoding="utf-8").replace("../../../", str(REPO) + "/")
    text = text.replace("    nav_sigma_m: {uniform: [0.05, 0.3]}",
                        "    nav_sigma_m: {uniform: [0.05, 0.3]}\n    nav_accel_noise: {uniform: [5.0e-7, 2.0e-6]}")
    path = tmp_path / "noise.yaml"
    path.write_text(text, encoding="utf-8")
    c = load_campaign(path)
    for i in range(20):
        v = values(c, latent(c, i))["navigation.nav_accel_noise"]
        got = run_scenario_dict(c, i)["gnc"]["nav_accel_noise"]
        assert 5e-7 <= got <= 2e-6 and got == pytest.approx(v, rel=1e-6)
