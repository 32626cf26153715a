"""Event stepping is exactly the 1 Hz run: same decisions at the same seconds, on every scenario."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from visors_logic.sim.engine import Simulation
from visors_logic.sim.scenario import load_scenario
from visors_logic.spec.load import load_spec

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "scenarios" / "visors"
LONG = {"nominal_campaign", "fm13_sudden_frp_exit_active_48h", "drag_collision_risk"}
ALL = sorted(p.stem for p in SCEN.glob("*.yaml"))


@pytest.fixture(scope="module")
def spec():
    return load_spec(ROOT / "spec" / "visors")


def _compare(spec, name, dynamics, link=None):
    sc = load_scenario(SCEN / f"{name}.yaml", spec)
    sc.dynamics = dynamics
    if link is not None:
        sc.link = link
    ref_sim = Simulation(sc, spec, event_stepping=False)
    ref = ref_sim.run()
    sim = Simulation(sc, spec, event_stepping=True)
    got = sim.run()
    for field in ("timeline", "events", "final", "dv_log", "cams", "role_switches", "link_stats", "l2_rows",
                  "both_active_s", "both_active_autonomous_s", "both_maneuvering_s", "risk_evaluations"):
        assert getattr(got, field) == getattr(ref, field), field
    assert np.array_equal(got.rtn, ref.rtn) and np.array_equal(got.roe, ref.roe)
    assert np.array_equal(got.sigma, ref.sigma)
    # the agents' own memory ends identical too
    for m in ("dsc", "osc"):
        a, b = ref_sim.members[m].agent, sim.members[m].agent
        assert (a.state, a.seq, a.statuses, a.db.values, a.db.last_remote_time, a.db.last_remote_seq,
                a.fd._runs) == (b.state, b.seq, b.statuses, b.db.values, b.db.last_remote_time,
                                b.db.last_remote_seq, b.fd._runs)
    return ref_sim.ticks, sim.ticks


@pytest.mark.parametrize("name", [n if n not in LONG else pytest.param(n, marks=pytest.mark.slow) for n in ALL])
def test_event_stepping_equals_1hz_on_every_scenario(spec, name):
    ticks_1hz, ticks = _compare(spec, name, "roe")
    assert ticks <= ticks_1hz


def test_event_stepping_equals_1hz_on_the_truth_plant(spec):
    ticks_1hz, ticks = _compare(spec, "conops1_xlink_fault", "truth")
    assert ticks < ticks_1hz / 3


@pytest.mark.parametrize("name,link", [
    ("fm04_isl_fault_active", {"loss_probability": 0.3}),
    ("conops1_xlink_fault", {"loss_probability": 0.5, "duplicate_probability": 0.2, "reorder_probability": 0.2}),
    # 97 % loss: the time since the last message crosses FD's 2 min inside would-be skips, and a
    # state of health with new content arrives only late (both end a skip: _fast_forward_random)
    ("planner_fail_active", {"loss_probability": 0.97}),
])
def test_event_stepping_equals_1hz_over_a_random_link(spec, name, link):
    ticks_1hz, ticks = _compare(spec, name, "roe", link)
    assert ticks < ticks_1hz / 10


def test_the_compiled_skip_is_flown_in_the_comparison(spec, monkeypatch):
    # non-vacuity of the comparisons above for the compiled measurement-only slots
    # (kalman_jit.flyer, events.EventStepper._fly_batch): on this scenario they fly most of the
    # filter updates, leave slots pending to the Python duties (GNC-046's regrown test), and
    # fly the Transfer's orbit_reached check slots -- and the run still equals the 1 Hz one
    pytest.importorskip("numba")
    import os

    from visors_logic.sim import kalman_jit
    if os.environ.get("VISORS_LOGIC_NO_JIT", "") not in ("", "0"):
        pytest.skip("VISORS_LOGIC_NO_JIT is set")
    fly = kalman_jit.flyer()
    seen = {"slots": 0, "pending": 0, "checking": 0}

    def counted(*args):
        k, pending, s = fly(*args)
        seen["slots"] += k
        seen["pending"] += int(pending)
        seen["checking"] += int(args[18].any()) * k  # (chk: the Transfer checks)
        return k, pending, s

    monkeypatch.setattr(kalman_jit, "_FLY", counted)
    _compare(spec, "conops2_xlink_fault", "roe")
    assert seen["slots"] > 100 and seen["pending"] > 0 and seen["checking"] > 0, seen
