"""The Basilisk adapter: the spec's agent inside a Basilisk simulation (issue 13 item 1).

Skipped only where Basilisk (PyPI ``bsk``, extra ``basilisk``) cannot be imported. The checks
are facts of the papers, not numbers of the code under test:

* [CONOPS] Table 3: the science relative orbit has a 20 m minimum cross-track (RN) separation;
* [FM] L3 Escape Decision Logic / [CONOPS] GNC-047: on a collision risk the active member flies
  one collision-avoidance maneuver and ends in Safe, the passive member goes Safe and never
  maneuvers (passive role: "never maneuvers"); after one CAM no further autonomous Escape;
* [CONOPS] Table 4: the CAM stays within the 150 mm/s escape allocation;
* [CONOPS] GNC-046: the separation never falls below the 5 m risk threshold;
* [FM] Fault Detection Implementation: FD runs at 1 Hz whatever the task rate.
"""
from __future__ import annotations

import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("Basilisk", reason="Basilisk (PyPI bsk, extra 'basilisk') is not installed")


@pytest.mark.slow
def test_example_flies_the_pair_six_hours_with_a_cam(repo):
    out = subprocess.run([sys.executable, str(repo / "examples" / "basilisk_pair.py"), "--hours", "6"],
                         capture_output=True, text=True, timeout=900, check=True).stdout
    s = json.loads(out)
    assert s["hours"] >= 6
    dsc, osc = s["members"]["dsc"], s["members"]["osc"]
    assert osc["final"]["role"] == "active" and dsc["final"]["role"] == "passive"
    assert osc["final"]["mode"] == "safe" and dsc["final"]["mode"] == "safe"
    assert "escape" in osc["modes"] and "escape" not in dsc["modes"]
    assert osc["modes"].index("escape") < osc["modes"].index("safe")
    cams = [b for b in osc["burns"] if b["purpose"] == "cam" and b["executed"]]
    assert len(cams) == 1
    assert 0 < cams[0]["dv_mm_s"] <= 150.0
    assert cams[0]["t"] >= s["fault_at_s"]
    assert dsc["burns"] == []
    assert s["never_both_maneuvering"]
    assert s["min_rn_separation_m"] > 5.0
    assert s["min_separation_m"] >= s["min_rn_separation_m"]


def test_module_ticks_at_fd_rate_and_sees_table3_orbit(repo, visors_spec):
    """Two modules in a 0.5 s task: the agents tick once per FD period (1 s), and the Basilisk
    states they read put the pair on the ConOps science orbit (20 m minimum RN separation)."""
    mod_spec = importlib.util.spec_from_file_location("basilisk_pair", repo / "examples" / "basilisk_pair.py")
    assert mod_spec and mod_spec.loader
    example = importlib.util.module_from_spec(mod_spec)
    mod_spec.loader.exec_module(example)
    from Basilisk.utilities import macros

    from visors_logic.sim.truth import eci_to_rtn

    sim, _, modules, recorders, _, _ = example.build(visors_spec, seed=2, fsw_period_s=0.5)
    ticks: dict[str, list[float]] = {"dsc": [], "osc": []}
    for m, fm in modules.items():
        step = fm.logic.step
        fm.logic.step = lambda t, x, m=m, step=step: (ticks[m].append(t), step(t, x))[1]
    sim.InitializeSimulation()
    n = 300
    sim.ConfigureStopTime(macros.sec2nano(float(n)))
    sim.ExecuteSimulation()
    for m in ("dsc", "osc"):
        assert ticks[m] == [float(k) for k in range(n + 1)]
    r = {m: np.hstack([recorders[m].r_BN_N, recorders[m].v_BN_N]) for m in recorders}
    rel = eci_to_rtn(r["dsc"], r["osc"])
    rn = np.hypot(rel[:, 0], rel[:, 2])
    assert 19.0 < rn.min() < 21.0
    assert all(fm.agent.state.mode == "science" for fm in modules.values())


@pytest.mark.parametrize("burn_mode", ["impulsive", "finite"])
def test_commanded_burn_changes_the_velocity_by_dv(visors_spec, burn_mode):
    """Newton, independently of the module: two spacecraft from one state, one burns dv (as an
    impulse on the hub's velocity state, or as force m dv / T over one FD period T); ten seconds
    later their velocities differ by dv (to well under 1 %: the gravity gradient over 10 s and a
    few metres is ~1e-5 of it)."""
    from Basilisk.simulation import extForceTorque, spacecraft
    from Basilisk.utilities import SimulationBaseClass, macros, simIncludeGravBody

    from visors_logic.adapters.basilisk import VisorsFaultManagement
    from visors_logic.adapters.isl import IslLink

    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("p")
    proc.addTask(sim.CreateNewTask("fsw", macros.sec2nano(1.0)), 20)
    proc.addTask(sim.CreateNewTask("dyn", macros.sec2nano(1.0)), 10)
    grav = simIncludeGravBody.gravBodyFactory()
    earth = grav.createEarth()
    earth.isCentralBody = True
    r0, v0 = [[6978137.0], [0.0], [0.0]], [[0.0], [7557.0], [0.0]]
    scs = []
    for name in ("a", "b"):
        sc = spacecraft.Spacecraft()
        sc.ModelTag = name
        sc.hub.mHub = 12.0
        sc.hub.r_CN_NInit, sc.hub.v_CN_NInit = r0, v0
        sc.gravField.gravBodies = spacecraft.GravBodyVector(list(grav.gravBodies.values()))
        sim.AddModelToTask("dyn", sc)
        scs.append(sc)
    fm = VisorsFaultManagement(visors_spec, "osc", IslLink(visors_spec.link, ("dsc", "osc")),
                               burn_mode=burn_mode, mass_kg=12.0)
    fm.scStateInMsg.subscribeTo(scs[0].scStateOutMsg)
    if burn_mode == "impulsive":
        fm.attach_spacecraft(scs[0])
    else:
        ext = extForceTorque.ExtForceTorque()
        ext.ModelTag = "thrust"
        ext.cmdForceInertialInMsg.subscribeTo(fm.cmdForceOutMsg)
        scs[0].addDynamicEffector(ext)
        sim.AddModelToTask("dyn", ext)
    sim.AddModelToTask("fsw", fm)
    rec = [sc.scStateOutMsg.recorder() for sc in scs]
    for r in rec:
        sim.AddModelToTask("dyn", r)
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(10.0))
    sim.ExecuteSimulation()
    dv = np.array([0.003, -0.002, 0.001])
    fm.command_burn(dv)
    sim.ConfigureStopTime(macros.sec2nano(20.0))
    sim.ExecuteSimulation()
    diff = np.asarray(rec[0].v_BN_N[-1]) - np.asarray(rec[1].v_BN_N[-1])
    assert np.linalg.norm(diff - dv) < 1e-2 * np.linalg.norm(dv)


def test_a_task_slower_than_the_fd_period_is_reported(repo, visors_spec, capfd):
    mod_spec = importlib.util.spec_from_file_location("basilisk_pair", repo / "examples" / "basilisk_pair.py")
    assert mod_spec and mod_spec.loader
    example = importlib.util.module_from_spec(mod_spec)
    mod_spec.loader.exec_module(example)
    from Basilisk.utilities import macros

    sim, _, modules, _, _, _ = example.build(visors_spec, seed=2, fsw_period_s=2.0)
    ticks: list[float] = []
    step = modules["osc"].logic.step
    modules["osc"].logic.step = lambda t, x: (ticks.append(t), step(t, x))[1]
    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(10.0))
    sim.ExecuteSimulation()
    out = capfd.readouterr()
    assert "slower than the spec's FD period" in out.out + out.err
    assert ticks == [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]  # it can only tick when Basilisk calls it
