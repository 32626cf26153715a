"""Fault detection: persistence and AND/OR semantics on telemetry sequences.

Facts from [FM] Table 3 and "Fault Detection Implementation":
* prop temperature > 50 C for 1 min OR prop pressure > 5 atm for 1 min -> Prop HW Error;
* time since last message from remote > 2 min (no persistence) OR ISL HW Error held for 2 min
  -> ISL Disconnected;
* FD reads telemetry at 1 Hz; "it will only pass a set of anomalous subsystem/formation statuses
  if they do not exactly match the ones from the component's previous call".

Persistence at 1 Hz, as documented in visors_logic/runtime/detection.py: a condition true on the
samples t0, t0+1, ..., counts from the sample t0+k with k >= persistence. So 60 s of violation
(the sample at t0+60) fires, 59 s (t0+59) does not.
"""
from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visors_logic import load_spec
from visors_logic.runtime.detection import FaultDetector

from spec_helpers import copy_spec, healthy_statuses, nominal_telemetry, patch

HOT, PRESSED = 50.5, 5.5         # just beyond [FM] Table 3 thresholds
AT_TEMP, AT_PRESSURE = 50.0, 5.0  # exactly at the threshold: not "greater than"


def feed(fd, telemetry, samples):
    """Step ``samples`` times with the same telemetry; return the list of (statuses, changed)."""
    return [fd.step(dict(telemetry)) for _ in range(samples)]


@pytest.fixture
def fd(visors_spec):
    return FaultDetector(visors_spec)


@pytest.fixture
def nominal(visors_spec):
    return nominal_telemetry(visors_spec)


def test_nominal_telemetry_is_healthy(fd, nominal):
    for statuses, changed in feed(fd, nominal, 5):
        assert statuses == healthy_statuses()
        assert changed is False


@pytest.mark.parametrize("channel,value", [("prop_temperature_c", HOT), ("prop_pressure_atm", PRESSED)])
def test_prop_hw_error_after_one_minute_either_channel(fd, nominal, channel, value):
    bad = dict(nominal, **{channel: value})
    history = feed(fd, bad, 61)             # samples at t0 .. t0+60
    fired = [s["prop_hw_error"] for s, _ in history]
    assert not any(fired[:60]), "fired before 60 s of violation"
    assert fired[60], "did not fire after 60 s of violation"
    # exactly one change reported for this fault, at the sample where it appeared
    assert [c for _, c in history].count(True) == 1 and history[60][1] is True


def test_prop_hw_error_not_at_59_seconds(fd, nominal):
    bad = dict(nominal, prop_temperature_c=HOT)
    history = feed(fd, bad, 60)              # t0 .. t0+59: 59 s of violation
    assert not any(s["prop_hw_error"] for s, _ in history)


@pytest.mark.parametrize("channel,value", [("prop_temperature_c", AT_TEMP), ("prop_pressure_atm", AT_PRESSURE)])
def test_at_threshold_is_not_a_violation(fd, nominal, channel, value):
    history = feed(fd, dict(nominal, **{channel: value}), 200)
    assert not any(s["prop_hw_error"] for s, _ in history)


def test_persistence_resets_when_condition_drops_for_one_sample(fd, nominal):
    bad = dict(nominal, prop_temperature_c=HOT)
    h = feed(fd, bad, 59)                    # t0 .. t0+58
    h += feed(fd, nominal, 1)                # t0+59: back to nominal for one sample
    h += feed(fd, bad, 60)                   # t0+60 .. t0+119: 59 s of a new violation
    assert not any(s["prop_hw_error"] for s, _ in h)
    statuses, changed = fd.step(bad)         # t0+120: 60 s of the new violation
    assert statuses["prop_hw_error"] and changed


def test_or_combines_persisted_conditions_not_raw_ones(fd, nominal):
    """Each channel needs its own minute: 30 s hot then 40 s over-pressure is no error."""
    h = feed(fd, dict(nominal, prop_temperature_c=HOT), 30)
    h += feed(fd, dict(nominal, prop_pressure_atm=PRESSED), 40)
    assert not any(s["prop_hw_error"] for s, _ in h)


def test_both_channels_violating_fires_once(fd, nominal):
    bad = dict(nominal, prop_temperature_c=HOT, prop_pressure_atm=PRESSED)
    h = feed(fd, bad, 61)
    assert [s["prop_hw_error"] for s, _ in h].index(True) == 60


def test_prop_hw_error_clears_when_telemetry_recovers(fd, nominal):
    feed(fd, dict(nominal, prop_temperature_c=HOT), 61)
    statuses, changed = fd.step(dict(nominal))
    assert statuses["prop_hw_error"] is False and changed is True


# ------------------------------------------------------------------ ISL disconnected

@pytest.mark.parametrize("age,connected", [(0.0, True), (60.0, True), (119.0, True), (120.0, True),
                                           (120.5, False), (121.0, False), (10000.0, False)])
def test_isl_disconnected_immediately_after_two_minutes_of_silence(fd, nominal, age, connected):
    statuses, changed = fd.step(dict(nominal, time_since_remote_msg_s=age))
    assert statuses["isl_connected"] is connected
    assert changed is (not connected)


def test_isl_reconnects_on_a_fresh_message(fd, nominal):
    ages = [100.0, 110.0, 121.0, 122.0, 0.0]
    got = [fd.step(dict(nominal, time_since_remote_msg_s=a))[0]["isl_connected"] for a in ages]
    assert got == [True, True, False, False, True]


def isl_hw_violation(spec):
    """Telemetry that makes the ISL HW error monitor's first condition true, and its persistence.

    The paper gives no ISL HW error threshold (only the status, Table 4), so this one comes from
    the spec; what is tested against the paper is the 2-minute hold that follows."""
    monitor = next(m for m in spec.monitors if m.status == "isl_hw_error")
    cond = monitor.conditions[0]
    assert cond.channel and cond.compare in (">", ">=", "<", "<=")
    delta = 1.0 if cond.compare.startswith(">") else -1.0
    return cond.channel, float(cond.value) + delta, cond.persistence_s


def test_isl_hw_error_held_two_minutes_disconnects(visors_spec, fd, nominal):
    channel, value, persistence = isl_hw_violation(visors_spec)
    bad = dict(nominal, **{channel: value})
    h = feed(fd, bad, int(persistence) + 1)
    first_error = [s["isl_hw_error"] for s, _ in h].index(True)
    assert first_error == int(persistence)
    # from the first sample with an ISL HW error, 119 more samples stay connected ...
    h2 = feed(fd, bad, 119)
    assert all(s["isl_hw_error"] and s["isl_connected"] for s, _ in h2)
    # ... and 2 minutes after the error appeared, the ISL is diagnosed disconnected
    statuses, changed = fd.step(bad)
    assert statuses["isl_connected"] is False and changed is True


def test_isl_hw_error_shorter_than_two_minutes_keeps_link(visors_spec, fd, nominal):
    channel, value, persistence = isl_hw_violation(visors_spec)
    bad = dict(nominal, **{channel: value})
    h = feed(fd, bad, int(persistence) + 100)      # error present for 100 s
    h += feed(fd, nominal, 1)                      # error clears
    h += feed(fd, bad, int(persistence) + 100)
    assert all(s["isl_connected"] for s, _ in h)


def test_isl_either_condition_alone_suffices(visors_spec, fd, nominal):
    # silence alone (no HW error) already tested; HW error alone with fresh messages:
    channel, value, persistence = isl_hw_violation(visors_spec)
    h = feed(fd, dict(nominal, **{channel: value}, time_since_remote_msg_s=0.0), int(persistence) + 121)
    assert h[-1][0]["isl_connected"] is False
    assert h[-1][0]["isl_hw_error"] is True


# ------------------------------------------------------------------ report only a changed diagnosis

def test_changed_only_when_diagnosis_differs(fd, nominal):
    seq = [nominal, nominal, dict(nominal, fsw_assert=True), dict(nominal, fsw_assert=True),
           dict(nominal, fsw_assert=True, remote_maneuver_planning_ok=False),
           dict(nominal, fsw_assert=True, remote_maneuver_planning_ok=False),
           dict(nominal, remote_maneuver_planning_ok=False), nominal, nominal]
    changed = [fd.step(dict(t))[1] for t in seq]
    assert changed == [False, False, True, False, True, False, True, True, False]


# Channels whose monitors have no persistence in the spec; each maps to the status it drives
# and a value that makes it faulty. Sequences over these make the diagnosis change often.
INSTANT = {
    "fsw_assert": True,
    "remote_shutdown_notice": True,
    "remote_maneuver_planning_ok": False,
    "remote_maneuver_execution_ok": False,
    "time_since_remote_msg_s": 500.0,
    "gnc_time_to_risk_s": 10.0,
    "prop_temperature_c": 80.0,   # 60 s persistence: mostly invisible in short runs
}


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sets(st.sampled_from(sorted(INSTANT))), min_size=1, max_size=40))
def test_changed_is_true_exactly_when_the_diagnosis_differs(visors_spec, steps):
    fd = FaultDetector(visors_spec)
    nominal = nominal_telemetry(visors_spec)
    previous = healthy_statuses()
    for faulty in steps:
        telemetry = dict(nominal, **{c: INSTANT[c] for c in faulty})
        statuses, changed = fd.step(telemetry)
        assert changed is (statuses != previous)
        previous = statuses


# ------------------------------------------------------------------ AND-combined monitors

@pytest.fixture(scope="module")
def and_spec(tmp_path_factory):
    d = copy_spec(tmp_path_factory.mktemp("and") / "spec")
    patch(d, "monitors.yaml", "  - status: prop_hw_error\n    combine: or\n",
          "  - status: prop_hw_error\n    combine: and\n")
    spec = load_spec(d)
    assert next(m for m in spec.monitors if m.status == "prop_hw_error").combine == "and"
    return spec


def test_and_monitor_needs_every_condition(and_spec):
    fd = FaultDetector(and_spec)
    nominal = nominal_telemetry(and_spec)
    h = feed(fd, dict(nominal, prop_temperature_c=HOT), 200)
    h += feed(fd, dict(nominal, prop_pressure_atm=PRESSED), 200)
    assert not any(s["prop_hw_error"] for s, _ in h)


def test_and_monitor_each_condition_keeps_its_own_persistence(and_spec):
    fd = FaultDetector(and_spec)
    nominal = nominal_telemetry(and_spec)
    h = feed(fd, dict(nominal, prop_temperature_c=HOT), 30)              # t = 0..29 hot only
    h += feed(fd, dict(nominal, prop_temperature_c=HOT, prop_pressure_atm=PRESSED), 60)  # 30..89
    assert not any(s["prop_hw_error"] for s, _ in h)                     # pressure: 59 s
    statuses, changed = fd.step(dict(nominal, prop_temperature_c=HOT, prop_pressure_atm=PRESSED))
    assert statuses["prop_hw_error"] and changed                          # t = 90: both held
    statuses, changed = fd.step(dict(nominal, prop_temperature_c=HOT))   # pressure drops
    assert not statuses["prop_hw_error"] and changed


def test_and_monitor_is_different_from_or(visors_spec, and_spec):
    """The same telemetry gives different diagnoses under OR and AND (the edit took effect)."""
    for spec, expected in ((visors_spec, True), (and_spec, False)):
        fd = FaultDetector(spec)
        h = feed(fd, dict(nominal_telemetry(spec), prop_temperature_c=HOT), 61)
        assert h[-1][0]["prop_hw_error"] is expected


def test_reset_forgets_persistence(fd, nominal):
    feed(fd, dict(nominal, prop_temperature_c=HOT), 59)
    fd.reset()
    h = feed(fd, dict(nominal, prop_temperature_c=HOT), 60)
    assert not any(s["prop_hw_error"] for s, _ in h)


@pytest.mark.parametrize("spec_dir", ["visors", "visors_conops2022"])
@pytest.mark.parametrize("period", [1.0, 0.5, 2.0])
def test_generated_cycle_equals_the_loop(repo, spec_dir, period):
    """evaluate (the straight-line function generated per spec) against evaluate_loop (the
    monitors as data) on telemetry that sits on, just off and far from every threshold, with
    runs long enough for every persistence; the persistence counters must agree too."""
    import random

    spec = load_spec(repo / "spec" / spec_dir)
    fast, loop = FaultDetector(spec), FaultDetector(spec)
    fast.period = loop.period = period
    rng = random.Random(7)
    thresholds = {c.channel: [] for m in spec.monitors for c in m.conditions if c.channel}
    for m in spec.monitors:
        for c in m.conditions:
            if c.channel and isinstance(c.value, (int, float)) and not isinstance(c.value, bool):
                thresholds[c.channel].append(float(c.value))
    values = {c.id: c.nominal for c in spec.channels}
    faulty = set()
    for _ in range(3000):
        for c in spec.channels:
            if rng.random() < 0.05:
                if isinstance(c.nominal, bool):
                    values[c.id] = not values[c.id]
                elif thresholds.get(c.id):
                    t = rng.choice(thresholds[c.id])
                    values[c.id] = rng.choice((t, t + 0.5, t - 0.5, 3 * t + 1, c.nominal))
        got = fast.evaluate(values)
        assert got == loop.evaluate_loop(values)
        assert fast._runs == loop._runs
        faulty |= {k for k, v in got.items() if v != fast.healthy[k]}
    assert len(faulty) >= 5, faulty  # the trace reaches many diagnoses, not only the healthy one
