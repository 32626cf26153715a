"""The simulation reads what ids mean from the spec (meaning: fields, spec.facts), never the ids.

Brute force: rename the Science mode of the VISORS spec to ``observation`` (declared
``meaning: science``) and fly the nominal campaign (standby, transfer, science, transfer back)
on both specs: the GNC must do exactly the same, burn for burn.
"""
from __future__ import annotations

import dataclasses
import re
import shutil
import types
from pathlib import Path

import numpy as np
import pytest

from visors_logic.sim import meanings
from visors_logic.sim.engine import Simulation
from visors_logic.sim.scenario import load_scenario
from visors_logic.spec.load import load_spec

ROOT = Path(__file__).resolve().parents[2]
SCEN = ROOT / "scenarios" / "visors"


@pytest.fixture(scope="module")
def spec():
    return load_spec(ROOT / "spec" / "visors")


def _renamed(tmp_path: Path) -> Path:
    spec_dir = tmp_path / "spec"
    shutil.copytree(ROOT / "spec" / "visors", spec_dir)
    modes = spec_dir / "modes.yaml"
    text = re.sub(r"\b(id|from|to|initial|transfer_target): science\b", r"\1: observation", modes.read_text())
    modes.write_text(text.replace("[science, standby]", "[observation, standby]").replace("'science'", "'observation'"))
    props = spec_dir / "properties.yaml"
    props.write_text(props.read_text().replace("'science'", "'observation'"))
    return spec_dir


def test_a_renamed_science_mode_flies_the_same_campaign(spec, tmp_path):
    renamed = load_spec(_renamed(tmp_path))
    assert renamed.facts.mode["science"] == "observation" and "science" not in renamed.mode_ids
    scenario = (SCEN / "nominal_campaign.yaml").read_text().replace("mode: science", "mode: observation")
    (tmp_path / "campaign.yaml").write_text(scenario)
    a = Simulation(dataclasses.replace(load_scenario(SCEN / "nominal_campaign.yaml", spec), dynamics="roe"), spec).run()
    b = Simulation(dataclasses.replace(load_scenario(tmp_path / "campaign.yaml", renamed), dynamics="roe"),
                   renamed).run()
    assert any(m == "observation" for _, _, _, _, m, _, _ in b.timeline)
    assert a.dv_log == b.dv_log and np.array_equal(a.rtn, b.rtn)
    assert [(t, m, text.replace("science", "observation")) for t, m, text in a.events
            if "science" not in text or "->" in text] == [
        (t, m, text) for t, m, text in b.events if "science" not in text or "->" in text]


def test_meanings_fall_back_to_the_visors_ids_without_facts(spec):
    bare = types.SimpleNamespace(modes=spec.modes, fault_response=spec.fault_response,
                                 spacecraft=spec.spacecraft, variables=spec.variables)
    got = meanings.of(bare)
    assert dict(got.mode) == {m: m for m in ("standby", "transfer", "science", "safe", "escape")}
    assert got.link_subsystem == "isl" and got.prop_subsystem == "prop"
    assert got.members == tuple(s.id for s in spec.spacecraft) == meanings.of(spec).members
    assert dict(meanings.of(spec).mode) == dict(spec.facts.mode)
