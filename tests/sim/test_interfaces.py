"""A user's own plant, navigation and telemetry drive the verified agents (interfaces.py).

The plant below is what a user would write against the Dynamics protocol alone: two
spacecraft on Keplerian orbits (Kepler: the mean argument of latitude advances at n, nothing
else moves), impulses applied to the ECI velocity. Nothing in it is the engine's.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from visors_logic.sim import gnc as G
from visors_logic.sim.constants import MU_EARTH_M3_S2
from visors_logic.sim.elements import (
    nonsingular_from_roe,
    nonsingular_to_state,
    roe_from_nonsingular,
    state_to_nonsingular,
)
from visors_logic.sim.engine import Simulation
from visors_logic.sim.interfaces import Dynamics, NavigationFilter, builtin_navigation
from visors_logic.sim.results import evaluate
from visors_logic.sim.roe import ChiefOrbit, RelativeOrbitModel
from visors_logic.sim.scenario import load_scenario
from visors_logic.sim.truth import apply_impulse_rtn, eci_to_rtn
from visors_logic.spec.load import load_spec

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "scenarios" / "visors"


class KeplerPlant:
    """Pure two-body motion of both spacecraft (no J2, no drag): mean = osculating elements."""

    kind = "kepler"

    def __init__(self, chief: ChiefOrbit, roe0: np.ndarray):
        c = chief.as_array()
        self.segments = [(0.0, np.array([c, nonsingular_from_roe(c, roe0)]))]  # (epoch, elements (2, 6))
        self.calls = 0

    def _elements(self, t: np.ndarray) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        starts = np.array([s[0] for s in self.segments])
        out = np.empty(t.shape + (2, 6))
        for k in range(len(t)):
            t0, el = self.segments[int(np.searchsorted(starts, t[k], side="right")) - 1]
            e = el.copy()
            e[:, 5] = (e[:, 5] + np.sqrt(MU_EARTH_M3_S2 / e[:, 0] ** 3) * (t[k] - t0)) % (2 * math.pi)
            out[k] = e
        return out

    def mean_roe(self, t: float) -> np.ndarray:
        self.calls += 1
        e = self._elements(t)[0]
        return roe_from_nonsingular(e[0], e[1])

    def model_at(self, t: float) -> RelativeOrbitModel:
        return RelativeOrbitModel(ChiefOrbit.from_array(self._elements(t)[0, 0]), j2=False)

    def impulse(self, t: float, spacecraft: int, dv_rtn: np.ndarray) -> None:
        states = nonsingular_to_state(self._elements(t)[0])
        states[spacecraft] = apply_impulse_rtn(states[spacecraft], dv_rtn)
        self.segments.append((t, state_to_nonsingular(states)))

    def history(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        el = self._elements(times)
        states = nonsingular_to_state(el)
        return eci_to_rtn(states[:, 0], states[:, 1]), roe_from_nonsingular(el[:, 0], el[:, 1])


@pytest.fixture(scope="module")
def spec():
    return load_spec(ROOT / "spec" / "visors")


def _keplerian(spec, name: str):
    sc = load_scenario(SCEN / f"{name}.yaml", spec)
    return dataclasses.replace(sc, orbit={**sc.orbit, "j2": False, "drag": False})


def test_a_user_keplerian_plant_drives_the_agents(spec):
    sc = _keplerian(spec, "planner_fail_active")
    probe = Simulation(sc, spec)  # only for the scenario's initial chief and relative orbit
    plant = KeplerPlant(probe.chief, probe.targets["science"])
    assert isinstance(plant, Dynamics)
    sim = Simulation(sc, spec, plant=plant)
    result = sim.run()
    assert sim.plant is plant and result.scenario.dynamics == "kepler" and plant.calls > 100
    # the papers' logic on this plant: L2 rows 6 and 5, one handover, Science kept by the dsc
    assert not [f"{c.name}: {c.detail}" for c in evaluate(result) if not c.passed]
    # the recorded trajectory is the user's plant's: Kepler keeps the RN ellipse of the science
    # orbit fixed (20 m minimum cross-track, ConOps Table 3): no keeping burn is needed
    assert np.allclose(result.rtn[0], plant.history(np.array([0.0]))[0][0])
    assert abs(float(np.min(result.rn_sep)) - 20.0) < 0.1 and sum(result.dv_total.values()) == 0.0
    # and event stepping is still exactly the 1 Hz run on it
    ref = Simulation(sc, spec, plant=KeplerPlant(probe.chief, probe.targets["science"]), event_stepping=False).run()
    assert ref.events == result.events and np.array_equal(ref.rtn, result.rtn)


def test_a_user_telemetry_source_and_navigation_factory(spec):
    """A table-driven prop temperature (FM Table 3: > 50 C for 1 min is Prop HW Error) fed
    through the telemetry seam reaches FD and FR like the built-in prop_hw fault does."""
    sc = load_scenario(SCEN / "planner_fail_active.yaml", spec)
    sc = dataclasses.replace(sc, faults=[], duration_s=1800.0, expect={})
    table = [(0.0, 20.0), (1200.0, 61.0)]  # (from t [s], osc prop temperature [C])

    def telemetry(sim, member, t):
        values = Simulation.fault_telemetry(sim, member, t)
        if member.id == "osc" and values["prop_temperature_c"] < 50.0:
            values["prop_temperature_c"] = next(v for t0, v in reversed(table) if t >= t0)
        return values

    made: list[str] = []

    def navigation(member, config, a_m, rng, x0, model) -> NavigationFilter:
        made.append(member)
        return builtin_navigation(member, config, a_m, rng, x0, model)

    result = Simulation(sc, spec, telemetry=telemetry, navigation=navigation).run()
    assert made == [s.id for s in spec.spacecraft]
    hits = [t for t, m, text in result.events if m == "osc" and "prop_hw_error" in text]
    assert hits and 1260.0 <= hits[0] <= 1262.0  # held for the 60 s persistence, then L1
    ref = Simulation(sc, spec, telemetry=telemetry, event_stepping=False).run()
    assert ref.events == result.events


def test_builtin_plants_and_filter_satisfy_the_protocols(spec):
    sim = Simulation(load_scenario(SCEN / "planner_fail_active.yaml", spec), spec)
    assert isinstance(sim.plant, Dynamics)
    assert all(isinstance(ms.nav, NavigationFilter) for ms in sim.members.values())
    roe_sim = Simulation(dataclasses.replace(sim.sc, dynamics="roe"), spec)
    assert isinstance(roe_sim.plant, Dynamics) and isinstance(G.Navigation(G.NavConfig(), sim.a,
                                                                           np.random.default_rng(0)), NavigationFilter)
