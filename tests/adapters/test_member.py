"""The simulator-independent member logic of the adapters (no Basilisk needed).

Two :class:`MemberLogic` on a two-body science formation ([CONOPS] Table 3) joined by the spec's
ISL. Checked against the FM paper: an active member whose bus announces an exit from FRP
delegates its role in its shutdown notice and the passive member takes it over ([FM] Table 2
principle 5: only an active member delegates, demoting itself first; [FM] Figure 5, exit with
warning); at no tick are both members active.
"""
from __future__ import annotations

import numpy as np

from visors_logic.adapters.isl import IslLink
from visors_logic.adapters.member import MemberConfig, MemberLogic
from visors_logic.sim.elements import nonsingular_from_roe, nonsingular_to_state
from visors_logic.sim.gnc import science_roe
from visors_logic.sim.plant import chief_from_config


def _states(t: float) -> dict[str, np.ndarray]:
    chief = chief_from_config(600e3, None).as_array()
    dep = nonsingular_from_roe(chief, science_roe(chief[0]))
    n = float(np.sqrt(3.986004418e14 / chief[0] ** 3))
    out = {}
    for m, el in (("dsc", chief), ("osc", dep)):
        e = el.copy()
        e[5] = e[5] + n * t  # two-body: the argument of latitude advances at the mean motion
        out[m] = nonsingular_to_state(e)
    return out


def test_bus_exit_warning_on_the_active_member_hands_the_role_over(visors_spec):
    link = IslLink(visors_spec.link, ("dsc", "osc"))
    members = {m: MemberLogic(visors_spec, m, link, MemberConfig(mode="science", role=r, seed=k))
               for k, (m, r) in enumerate((("dsc", "passive"), ("osc", "active")))}
    active = members["osc"].rt.active
    both_active = 0
    for t in range(0, 400):
        if t == 120:
            members["osc"].bus.append((None, True))  # the bus announces an exit from FRP
        x = _states(float(t))
        for m in ("dsc", "osc"):
            members[m].step(float(t), x[m])
        roles = [members[m].agent.state.role for m in ("dsc", "osc")]
        running = [members[m].agent.state.app_running for m in ("dsc", "osc")]
        both_active += all(r == active for r in roles) and all(running)
    dsc, osc = members["dsc"].agent.state, members["osc"].agent.state
    assert both_active == 0
    assert not osc.app_running and osc.role != active
    assert dsc.app_running and dsc.role == active
    assert any("shutdown notice" in line for _, line in members["osc"].log)
    assert members["dsc"].nav is not None  # the GNSS packets crossed the link: relative navigation ran


def test_a_removed_override_returns_the_channel_to_nominal(visors_spec):
    """A fault that clears: the channel reads its nominal value again (monitors.yaml), so the
    monitor's status recovers instead of staying latched on the last faulty value."""
    link = IslLink(visors_spec.link, ("dsc", "osc"))
    osc = MemberLogic(visors_spec, "osc", link, MemberConfig(mode="science", role="active"))
    x = _states(0.0)["osc"]
    osc.telemetry_overrides["prop_temperature_c"] = 60.0
    osc.step(0.0, x)
    assert osc.agent.db.values["prop_temperature_c"] == 60.0
    del osc.telemetry_overrides["prop_temperature_c"]
    osc.step(1.0, x)
    nominal = next(c.nominal for c in visors_spec.channels if c.id == "prop_temperature_c")
    assert osc.agent.db.values["prop_temperature_c"] == nominal
