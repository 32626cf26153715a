"""Fly the VISORS pair in Basilisk with the verified fault-management logic in the loop.

Two Basilisk spacecraft (point masses) about an Earth with J2 (degree-2 zonal harmonic), in the
ConOps Table 3 science relative orbit ([CONOPS] Table 3: 20 m minimum cross-track separation;
40 m at alignment) about a 600 km sun-synchronous orbit; the OSC active, the DSC passive, both in
Science under the autonomous nominal regime. One :class:`VisorsFaultManagement` module per
spacecraft runs the spec's agent at 1 Hz, exchanges ISL messages through the spec's link, and
executes the burns of the GNC stand-ins (science keeping, the GNC-047 CAM) impulsively.

A fault is injected (``--fault``):

* ``collision_risk`` (default): both members' GNC-046 service reports a risk in 1 h at 1 h ([FM]
  L3 Escape Decision Logic; [CONOPS] GNC-046/047): the active member flies one CAM and goes Safe,
  the passive one goes Safe and never maneuvers;
* ``isl_hw_active``: the active OSC's XLINK radio fails (overcurrent) at 1 h (FMECA scenario 4);
* ``prop_hw_active``: the active OSC's propulsion overheats (60 C) at 1 h ([FM] Table 3). The
  temperature override stays after L1 turns the unit off (the sensor reads the hot unit), so the
  OSC's maneuver execution stays failed and the role goes to the DSC; the built-in simulation's
  ``prop_hw`` reads nominal once the unit is unpowered, where no role switch follows (its
  scenario ``prop_hw_active`` reports that as a gap to review).

Prints a JSON summary: per member the final role/mode/regime, the modes visited, the burns, and
the formation's minimum separation (3-D and RN-plane) over the run. Usage::

    .venv/bin/python examples/basilisk_pair.py [--hours 6] [--fault collision_risk] [--spec spec/visors]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

FAULT_AT_S = 3600.0


def build(spec, seed: int = 1, burn_mode: str = "impulsive", fsw_period_s: float | None = None,
          link_options=None):
    """The Basilisk simulation: (sim, spacecraft objects, FM modules, state recorders, link, chief).
    ``fsw_period_s``: the flight-software task's period (default: the spec's FD period);
    ``link_options``: the ISL's misbehaviour rates (:class:`LinkOptions`, default a perfect link)."""
    from Basilisk.simulation import extForceTorque, gravityEffector, spacecraft
    from Basilisk.utilities import SimulationBaseClass, macros, simIncludeGravBody

    from visors_logic.adapters.basilisk import VisorsFaultManagement
    from visors_logic.adapters.isl import IslLink, LinkOptions
    from visors_logic.adapters.member import MemberConfig
    from visors_logic.sim.constants import J2_EARTH, MU_EARTH_M3_S2, R_EARTH_M
    from visors_logic.sim.elements import nonsingular_from_roe, nonsingular_to_state
    from visors_logic.sim.gnc import science_roe
    from visors_logic.sim.meanosc import mean_to_osc
    from visors_logic.sim.plant import chief_from_config

    sim = SimulationBaseClass.SimBaseClass()
    proc = sim.CreateNewProcess("visors")
    dt = macros.sec2nano(spec.fd_period_s)
    # the flight software runs before the dynamics in each step (higher priority first)
    proc.addTask(sim.CreateNewTask("fsw", macros.sec2nano(fsw_period_s or spec.fd_period_s)), 20)
    proc.addTask(sim.CreateNewTask("dynamics", dt), 10)

    grav = simIncludeGravBody.gravBodyFactory()
    earth = grav.createEarth()
    earth.isCentralBody = True
    earth.mu = MU_EARTH_M3_S2
    earth.radEquator = R_EARTH_M
    harm = gravityEffector.SphericalHarmonicsGravityModel()
    harm.muBody, harm.radEquator, harm.maxDeg = MU_EARTH_M3_S2, R_EARTH_M, 2
    harm.cBar = [[1.0], [0.0, 0.0], [-J2_EARTH / math.sqrt(5.0), 0.0, 0.0]]  # fully normalised C20
    harm.sBar = [[0.0], [0.0, 0.0], [0.0, 0.0, 0.0]]
    earth.gravityModel = harm

    # Initial states: the science orbit as mean ROE of the OSC w.r.t. the DSC, mapped to
    # osculating elements (Brouwer-Lyddane, as the built-in truth plant does).
    chief = chief_from_config(600e3, None)
    roe0 = science_roe(chief.a_m)
    mean = np.array([chief.as_array(), nonsingular_from_roe(chief.as_array(), roe0)])
    states = nonsingular_to_state(mean_to_osc(mean))

    link = IslLink(spec.link, ("dsc", "osc"), link_options or LinkOptions(), seed=seed, tick_s=spec.fd_period_s)
    roles = {"dsc": "passive", "osc": "active"}
    objects, modules = {}, {}
    for k, m in enumerate(("dsc", "osc")):
        sc = spacecraft.Spacecraft()
        sc.ModelTag = m
        sc.hub.mHub = 10.0
        sc.hub.r_CN_NInit = states[k, :3].reshape(3, 1).tolist()
        sc.hub.v_CN_NInit = states[k, 3:].reshape(3, 1).tolist()
        sc.gravField.gravBodies = spacecraft.GravBodyVector(list(grav.gravBodies.values()))
        sim.AddModelToTask("dynamics", sc)
        fm = VisorsFaultManagement(spec, m, link, MemberConfig(mode="science", role=roles[m], seed=seed + k),
                                   burn_mode=burn_mode, mass_kg=sc.hub.mHub)
        fm.scStateInMsg.subscribeTo(sc.scStateOutMsg)
        if burn_mode == "impulsive":
            fm.attach_spacecraft(sc)
        else:  # finite burns: the module's force command drives an external-force effector
            ext = extForceTorque.ExtForceTorque()
            ext.ModelTag = f"{m}_thrust"
            ext.cmdForceInertialInMsg.subscribeTo(fm.cmdForceOutMsg)
            sc.addDynamicEffector(ext)
            sim.AddModelToTask("dynamics", ext)
            objects[m + "_thrust"] = ext
        sim.AddModelToTask("fsw", fm)
        objects[m], modules[m] = sc, fm
    recorders = {m: objects[m].scStateOutMsg.recorder(macros.sec2nano(10.0)) for m in ("dsc", "osc")}
    for rec in recorders.values():
        sim.AddModelToTask("dynamics", rec)
    return sim, objects, modules, recorders, link, chief


def inject(modules, fault: str):
    osc, dsc = modules["osc"].logic, modules["dsc"].logic
    if fault == "collision_risk":
        for lg in (osc, dsc):
            lg.telemetry_overrides["gnc_time_to_risk_s"] = 3600.0
    elif fault == "isl_hw_active":
        osc.telemetry_overrides["isl_radio_current_a"] = 2.0
        osc.radio_ok = False
    elif fault == "prop_hw_active":
        osc.telemetry_overrides["prop_temperature_c"] = 60.0
        osc.propulsion_ok = False
    else:
        raise SystemExit(f"unknown fault {fault!r}")


def clear(modules, fault: str):
    if fault == "collision_risk":  # the forced GNC-046 report lasts 10 minutes (scenario collision_risk_cam)
        for m in modules.values():
            m.logic.telemetry_overrides.pop("gnc_time_to_risk_s", None)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default=str(Path(__file__).resolve().parent.parent / "spec" / "visors"))
    ap.add_argument("--hours", type=float, default=6.0)
    ap.add_argument("--fault", default="collision_risk", choices=["collision_risk", "isl_hw_active", "prop_hw_active"])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--burn-mode", default="impulsive", choices=["impulsive", "finite"])
    for what in ("drop", "delay", "duplicate", "reorder"):
        ap.add_argument(f"--link-{what}", type=float, default=0.0, metavar="P",
                        help=f"probability that the ISL may {what} a message (the spec's link must allow it)")
    a = ap.parse_args(argv)

    from Basilisk.utilities import macros

    from visors_logic.sim.truth import eci_to_rtn
    from visors_logic.spec.load import load_spec

    wall0 = time.perf_counter()
    spec = load_spec(a.spec)
    from visors_logic.adapters.isl import LinkOptions
    opts = LinkOptions(drop_probability=a.link_drop, delay_probability=a.link_delay,
                       duplicate_probability=a.link_duplicate, reorder_probability=a.link_reorder)
    from visors_logic.adapters.isl import LinkOptionError
    try:
        sim, objects, modules, recorders, link, chief = build(spec, a.seed, a.burn_mode, link_options=opts)
    except LinkOptionError as exc:
        print(f"basilisk_pair: error: {exc}", file=sys.stderr)
        return 2
    sim.InitializeSimulation()
    end = a.hours * 3600.0
    marks = sorted({FAULT_AT_S, FAULT_AT_S + 600.0, end})
    for t_mark in marks:
        if t_mark > end:
            break
        sim.ConfigureStopTime(macros.sec2nano(t_mark))
        sim.ExecuteSimulation()
        if t_mark == FAULT_AT_S:
            inject(modules, a.fault)
        elif t_mark == FAULT_AT_S + 600.0:
            clear(modules, a.fault)
    r = {m: np.hstack([recorders[m].r_BN_N, recorders[m].v_BN_N]) for m in recorders}
    rel = eci_to_rtn(r["dsc"], r["osc"])
    sep = np.linalg.norm(rel[:, :3], axis=1)
    rn = np.hypot(rel[:, 0], rel[:, 2])
    times = recorders["dsc"].times() * 1e-9
    summary = {
        "spec": spec.name, "hours": a.hours, "fault": a.fault, "fault_at_s": FAULT_AT_S, "seed": a.seed,
        "burn_mode": a.burn_mode, "fd_period_s": spec.fd_period_s,
        "link": {"drop": a.link_drop, "delay": a.link_delay, "duplicate": a.link_duplicate,
                 "reorder": a.link_reorder, "capacity": spec.link.capacity},
        "orbit": {"altitude_km": 600.0, "inclination_deg": round(math.degrees(chief.i_rad), 3), "j2": True,
                  "relative_orbit": "science ([CONOPS] Table 3)"},
        "min_separation_m": round(float(sep.min()), 3), "min_rn_separation_m": round(float(rn.min()), 3),
        "min_separation_at_s": float(times[int(np.argmin(sep))]),
        "members": {m: modules[m].logic.summary() for m in modules},
        "never_both_maneuvering": not any(
            abs(b1.t - b2.t) < 1e-9 for b1 in modules["dsc"].logic.burns for b2 in modules["osc"].logic.burns),
        "wall_s": round(time.perf_counter() - wall0, 2),
    }
    for m in summary["members"].values():
        m.pop("timeline")
    json.dump(summary, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
