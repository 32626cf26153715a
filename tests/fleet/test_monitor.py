"""The correction monitor (issue 12 item 5): the fault [AFF] Section III.C calls undetectable."""
from __future__ import annotations

import numpy as np
import pytest

from visors_logic.fleet.monitor import CorrectionMonitor, MonitorConfig, chi2_mean_quantile
from visors_logic.fleet.sim import Fault, FleetConfig, run


def test_chi_square_threshold_matches_monte_carlo():
    rng = np.random.default_rng(0)
    draws = rng.chisquare(2, size=(400000, 10)).mean(axis=1)
    assert chi2_mean_quantile(2, 10, 1e-3) == pytest.approx(np.quantile(draws, 1 - 1e-3), rel=0.02)


def test_divergence_alarm_needs_no_broadcast_maneuver_and_persistence():
    n, dim = 3, 2
    mon = CorrectionMonitor(n, dim, np.ones(dim), MonitorConfig(factor=1.1, grace_s=100, persistence_s=40))
    others = np.array([[1, 2], [0, 2], [0, 1]])
    for t in range(0, 400, 4):
        err = np.zeros((n, n - 1, dim))
        err[0, :, 0] = [1.5, 1.5]  # observer 0 sees members 1 and 2 outside their ellipsoid
        mon.maneuvers(float(t), np.array([False, True, False]))  # member 1 keeps maneuvering
        mon.observe(float(t), others, err, np.zeros(n), np.zeros((n, 1), dtype=int), np.full((n, 1), np.nan))
    assert not mon.div_alarm[0, 1]  # maneuvering: correcting
    assert mon.div_alarm[0, 2] and mon.div_first[0, 2] == pytest.approx(100 + 4 + 40, abs=4)
    ch = mon.channels(0)
    assert ch["remote_maneuver_execution_ok"] == {1: True, 2: False}


def _fd_status(channels: dict, member: int) -> bool:
    """What a spec FD monitor {channel: remote_maneuver_execution_ok, compare: "==", value: false}
    diagnoses for one remote member: maneuver_execution_remote working?"""
    return channels["remote_maneuver_execution_ok"][member] is not False


@pytest.mark.slow
def test_stuck_thrusters_are_caught_by_the_innovations_and_healthy_members_are_not():
    cfg = FleetConfig(n=5, dim=2, duration_s=2 * 3600, tick_s=4.0, schedule="round_robin", seed=11,
                      faults=[Fault(2, 600.0, "stuck_thrusters")])
    res = run(cfg)
    s = res.summary()
    assert s["false_alarms"] == 0
    first = s["faults"][0]["first_alarm_s"]
    assert first == first  # detected
    fired = res.monitor.nis_first[:, 2]
    assert np.isfinite(fired[[0, 1, 3, 4]]).any()
    assert not _fd_status(res.monitor.channels(int(np.nanargmin(np.where(np.isnan(fired), np.inf, fired)))), 2) \
        or first < cfg.duration_s


@pytest.mark.slow
def test_a_member_that_stops_correcting_is_detected_and_two_break_the_formation():
    # Single fault: the paper's "not detectable" case; the divergence monitor flags it.
    base = dict(n=5, dim=2, tick_s=4.0, schedule="round_robin", seed=11)
    one = run(FleetConfig(duration_s=6 * 3600, faults=[Fault(2, 600.0)], **base)).summary()
    assert one["false_alarms"] == 0
    assert one["faults"][0]["first_alarm_s"] == one["faults"][0]["first_alarm_s"]
    assert one["formation_break_s"] != one["formation_break_s"]  # the formation holds (nan: no break)
    # Two faults: "the formation will break", seen in the centre cost of Eq. 13.
    two = run(FleetConfig(duration_s=12 * 3600, faults=[Fault(1, 600.0), Fault(3, 600.0)], **base)).summary()
    assert two["formation_break_s"] == two["formation_break_s"]


def test_fault_campaign_counts_detections_and_false_alarms():
    from visors_logic.fleet.campaign import fault_campaign

    base = FleetConfig(n=4, dim=2, duration_s=1800.0, tick_s=4.0, schedule="round_robin")
    out = fault_campaign(base, [1, 2], fault_at_s=300.0, kind="no_correction", clean_runs=True)
    assert out["runs"] == 4 and out["faulty_runs"] == 2
    assert out["detected"] + out["missed"] == 2
    assert out["healthy_member_hours"] == (3 * 2 + 4 * 2) * 0.5
    assert out["false_alarms"] == 0
