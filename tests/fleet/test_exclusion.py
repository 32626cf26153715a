"""The exclusion response (issue 12 item 5, after detection): an observer drops a member its
correction monitor flags from its virtual centre (``response: exclude``, :mod:`visors_logic.fleet.sim`).

[AFF] Section III.C: one member that stops correcting is a de-facto leader and the formation
holds; "if two or more spacecraft experience a similar fault, the formation will break", seen
in the centre cost of Eq. 13. With W_i = I the healthy members hold the mean of all members,
so with two faulty members they chase the midpoint of two bodies drifting on their own
biases: the cost grows without bound and the chase costs fuel. Excluding the flagged members
leaves each healthy observer a centre over the healthy members only, which they can hold
within their ellipsoids (each |e| <= e_max, plus estimation error of cm).
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from visors_logic.errors import ScenarioError
from visors_logic.fleet import scenario as fs
from visors_logic.fleet.sim import Fault, FleetConfig, FleetResult, run

AFF = Path(__file__).resolve().parents[2] / "scenarios" / "aff"


def _healthy_exclusions(res: FleetResult) -> dict[int, set[int]]:
    """Which members each healthy observer excluded."""
    h = res.healthy()
    ex = res.excluded_at
    assert ex is not None
    return {int(i): {int(j) for j in np.flatnonzero(~np.isnan(ex[i]))} for i in np.flatnonzero(h)}


def _after(res: FleetResult, t0: float) -> np.ndarray:
    return res.t >= t0


@pytest.mark.slow
def test_two_members_not_correcting_break_the_formation_unless_they_are_excluded():
    none_sc = fs.load(AFF / "fault_two_no_correction.yaml")
    excl_sc = fs.load(AFF / "fault_two_no_correction_excluded.yaml")
    # the same run but for the response
    assert replace(excl_sc.config, response="none", name=none_sc.config.name) == none_sc.config
    none, excl = run(none_sc.config), run(excl_sc.config)
    cfg = excl.config
    h = excl.healthy()
    e_max = cfg.e_max_m
    # Without a response the paper's break: the healthy members' centre cost passes 4 N e_max^2.
    s_none = none.summary()
    assert not math.isnan(s_none["formation_break_s"])
    assert all(ok for _, ok, _ in fs.evaluate(none_sc, none))  # its expectation: formation_breaks
    # With it: every healthy observer excludes exactly the two faulty members, nobody else.
    faulty = {f.member for f in cfg.faults}
    assert _healthy_exclusions(excl) == {int(i): faulty for i in np.flatnonzero(h)}
    ex = excl.excluded_at
    assert ex is not None
    done = float(np.nanmax(ex[h]))  # the last healthy observer's last exclusion
    assert done < cfg.duration_s / 2
    # ... the excluded members were flagged first (an exclusion follows its monitor's alarm)
    for i in np.flatnonzero(h):
        for j in faulty:
            first = np.nanmin([excl.monitor.div_first[i, j], excl.monitor.nis_first[i, j]])
            assert first <= ex[i, j]
    # ... the cost over the members each healthy observer still uses stays that of three members
    # in their ellipsoids (3 e_max^2, with a 20% margin on e_max for estimation error), where
    # without the response it is hundreds of m^2 by then
    late = _after(excl, done + 3600.0)
    assert excl.cost[late][:, h].max() <= 3 * (1.2 * e_max) ** 2
    assert none.cost[late][:, h].max() > 100 * e_max**2
    assert math.isnan(excl.summary()["formation_break_s"])
    # ... the healthy members keep their own formation: every error from their centre within
    # the ellipsoid (20% margin), RMS below e_max
    herr = excl.healthy_err[late][:, h]
    assert herr.max() <= 1.2 * e_max
    assert np.sqrt(np.mean(herr**2)) <= e_max
    # ... and stop chasing the faulty pair's midpoint, which costs fuel (>= 30% less here)
    assert excl.fuel_m_s[h].mean() < 0.7 * none.fuel_m_s[h].mean()
    # ... while the faulty members, which nobody follows any more, drift off on their biases
    far = excl.healthy_err[-1][~h]
    assert far.min() > 10 * e_max
    # the scenario's own expectations
    assert all(ok for _, ok, _ in fs.evaluate(excl_sc, excl))


@pytest.mark.slow
def test_healthy_fleets_exclude_nobody_over_the_campaign_seeds():
    # The fault campaign's false-alarm runs (README: 10 seeded 6 h runs of 5 spacecraft) without
    # a fault: no member is excluded, and the run is the one without the response, bit for bit.
    base = FleetConfig(n=5, dim=2, duration_s=6 * 3600, tick_s=4.0, schedule="round_robin", response="exclude")
    for seed in range(1, 11):
        res = run(replace(base, seed=seed))
        assert res.excluded_at is not None and np.isnan(res.excluded_at).all(), seed
        assert res.summary()["false_exclusions"] == 0
        if seed == 1:
            ref = run(replace(base, seed=seed, response="none"))
            assert np.array_equal(ref.formation_err, res.formation_err)
            assert np.array_equal(ref.fuel_m_s, res.fuel_m_s)


@pytest.mark.slow
def test_one_member_not_correcting_is_excluded_and_the_formation_still_holds():
    base = dict(n=5, dim=2, tick_s=4.0, schedule="round_robin", seed=11, duration_s=6 * 3600,
                faults=[Fault(2, 600.0)])
    none = run(FleetConfig(**base))
    excl = run(FleetConfig(response="exclude", **base))
    h = excl.healthy()
    s = excl.summary()
    assert s["false_alarms"] == 0 and s["false_exclusions"] == 0
    assert math.isnan(s["formation_break_s"])  # holds, with or without the response
    assert math.isnan(none.summary()["formation_break_s"])
    assert _healthy_exclusions(excl) == {int(i): {2} for i in np.flatnonzero(h)}
    ex = excl.excluded_at
    assert ex is not None
    late = _after(excl, float(np.nanmax(ex[h])) + 1800.0)
    assert late.any()
    herr = excl.healthy_err[late][:, h]
    assert herr.max() <= 1.2 * excl.config.e_max_m
    # the healthy members no longer follow the drifting de-facto leader
    assert excl.fuel_m_s[h].mean() < none.fuel_m_s[h].mean()


@pytest.mark.parametrize("extra, line, words", [
    ("response: isolate\n", 5, "use one of none, exclude"),
    ("expect: {no_false_exclusions: true}\n", 5, "needs a response that excludes"),
])
def test_bad_response_keys_are_located_errors(tmp_path, extra, line, words):
    p = tmp_path / "s.yaml"
    p.write_text("kind: fleet\nname: t\nduration_s: 100\nspacecraft: 3\n" + extra, encoding="utf-8")
    with pytest.raises(ScenarioError) as info:
        fs.load(p)
    diag = info.value.diagnostics[0]
    assert diag.location.line == line, str(info.value)
    assert words in str(info.value)
    assert diag.hint  # with a fix


def test_unknown_response_in_a_config_is_refused():
    with pytest.raises(ValueError, match="unknown response"):
        run(FleetConfig(n=3, duration_s=8.0, tick_s=4.0, schedule="round_robin", response="isolate"))
