"""A run's concrete scenario: from (campaign, seed, index), or from a latent vector u in [0, 1)^d.

:func:`latent` draws run ``index``'s u from the index-th child of the campaign seed
(``SeedSequence(seed, spawn_key=(index,))``, numpy's way of deriving independent streams), so a
run does not depend on which other runs were made, in what order or where. :func:`scenario`
maps u through the campaign's parameter layout (model.Param) onto the base scenario: the
varied faults, link outages and bus-exit warnings are appended to the base's ``faults``, the
navigation noise goes to ``gnc``, the initial relative orbit to ``formation``, the link's
latency and loss to ``link``, the 2022 timers to ``timers``, and the simulation's own noise
seed to ``seed``. The result is a plain scenario mapping that ``visors-logic sim`` accepts
(:func:`scenario_yaml` writes it replayable). A fleet campaign's runs are fleet scenarios
(``kind: fleet``), made by :func:`.fleet.scenario` from the same drawn values.
"""
from __future__ import annotations

import copy
import os
from pathlib import Path
from typing import Any

import numpy as np

from .model import Campaign


def latent(campaign: Campaign, index: int) -> np.ndarray:
    """Run ``index``'s latent vector (reproducible from the campaign seed and the index alone)."""
    ss = np.random.SeedSequence(campaign.seed, spawn_key=(int(index),))
    return np.random.Generator(np.random.PCG64(ss)).random(campaign.dims)


def values(campaign: Campaign, u: np.ndarray) -> dict[str, Any]:
    """Every drawn value by parameter name (what a run's record keeps as its parameters)."""
    return {p.name: p.value(x) for p, x in zip(campaign.params, u)}


def drawn_number(x: Any, decimals: int | None = 6) -> Any:
    """A drawn value as a run's scenario file writes it, for VISORS and fleet runs alike: a float
    to 7 significant digits below 1e-3 (navigation.nav_accel_noise is ~1e-6 m/s^1.5, a fleet's
    noise_n ~1e-7 N: a fixed number of decimals would write 0 or 1e-6), at or above 1e-3 to
    ``decimals`` decimals (VISORS runs: 6) or, with ``decimals=None``, to 7 significant digits
    there too (fleet runs: their rule since fleet campaigns came, kept so that every existing
    campaign draws the same runs); a numpy integer as int; anything else (bool, str, int) as is."""
    if isinstance(x, (np.floating, float)):
        x = float(x)
        if decimals is None or 0.0 < abs(x) < 1e-3:
            return float(f"{x:.7g}")
        return float(round(x, decimals))
    if isinstance(x, np.integer):
        return int(x)
    return x


def run_base(campaign: Campaign, drawn: dict[str, Any], index: int) -> dict:
    """Run ``index``'s scenario before what varies: a copy of the base with the run's name, its
    drawn seed, a description that says how to replay it, and the campaign's expectations."""
    sc: dict[str, Any] = copy.deepcopy(campaign.base)
    sc["name"] = f"{campaign.name}_run{index}"
    sc["seed"] = int(drawn["seed"])
    sc["description"] = (f"Run {index} of campaign {campaign.name!r} (seed {campaign.seed}): "
                         "replay with visors-logic sim.")
    if campaign.expect is not None:
        sc["expect"] = copy.deepcopy(campaign.expect)
    return sc


def scenario(campaign: Campaign, u: np.ndarray, index: int) -> dict:
    """The concrete scenario of latent vector ``u`` (run ``index`` names it)."""
    drawn = values(campaign, u)
    if campaign.kind == "fleet":
        from . import fleet
        return fleet.scenario(campaign, drawn, index)
    sc = run_base(campaign, drawn, index)
    vary = campaign.vary

    def get(name: str, const: Any) -> Any:
        """The drawn value of a parameter, or the constant written in the campaign."""
        return drawn_number(drawn[name]) if name in drawn else const

    sc.pop("outcome", None)
    faults = list(sc.get("faults") or [])
    for i, f in enumerate(vary.get("faults") or []):
        if not get(f"faults[{i}].occurs", True):
            continue
        fault: dict[str, Any] = {}
        for key, const in f.items():
            if key in ("probability",):
                continue
            value = get(f"faults[{i}].{key}", const)
            if value is not None:
                fault[key] = value
        faults.append(fault)
    lo = vary.get("link_outages")
    if lo:
        for s in range(int(lo.get("slots", 1))):
            if get(f"link_outages[{s}].occurs", True):
                faults.append({"what": "isl_outage", "spacecraft": "both",
                               "at_s": get(f"link_outages[{s}].at_s", lo["at_s"]),
                               "duration_s": get(f"link_outages[{s}].duration_s", lo["duration_s"])})
    bw = vary.get("bus_exit_warnings")
    if bw and get("bus_exit_warnings.occurs", True):
        w = {"what": "bus_exit_warning", "spacecraft": get("bus_exit_warnings.spacecraft", bw["spacecraft"]),
             "at_s": get("bus_exit_warnings.at_s", bw["at_s"])}
        for key in ("warning_s", "bus_event"):
            if key in bw:
                w[key] = get(f"bus_exit_warnings.{key}", bw[key])
        faults.append(w)
    duration = float(sc["duration_s"])
    for f in faults:  # a fault that would outlast the run is cut at its end (same behaviour)
        if f.get("duration_s") is not None and f["at_s"] + f["duration_s"] > duration:
            f["duration_s"] = drawn_number(max(duration - f["at_s"], 1.0))
    sc["faults"] = faults
    for group, target in (("navigation", "gnc"), ("link", "link"), ("timers", "timers")):
        g = vary.get(group)
        if g:
            section = dict(sc.get(target) or {})
            for key, const in g.items():
                section[key] = get(f"{group}.{key}", const)
            sc[target] = section
    orbit = vary.get("initial_orbit")
    if orbit:
        form = dict(sc.get("formation") or {})
        for key, const in orbit.items():
            if key == "roe_m":
                form["roe_m"] = [get(f"initial_orbit.roe_m[{j}]", c) for j, c in enumerate(const)]
                form["relative_orbit"] = "custom"
            else:
                form[key] = get(f"initial_orbit.{key}", const)
        sc["formation"] = form
    assert campaign.spec_dir is not None  # a VISORS campaign always has its spec
    spec_rel = os.path.relpath(campaign.spec_dir, Path(campaign.file).resolve().parent)
    sc["spec"] = spec_rel  # relative to the campaign file; scenario_yaml rewrites it per file
    return sc


def run_scenario_dict(campaign: Campaign, index: int) -> dict:
    return scenario(campaign, latent(campaign, index), index)


def scenario_yaml(sc: dict, campaign: Campaign, where: Path) -> str:
    """The scenario as a YAML file at ``where`` (its ``spec:`` relative to that file)."""
    import yaml

    out = dict(sc)
    if campaign.spec_dir is not None:
        out["spec"] = os.path.relpath(campaign.spec_dir, Path(where).resolve().parent)
    else:
        out.pop("spec", None)  # a fleet scenario without a spec
    head = {k: out.pop(k) for k in ("kind", "name", "description", "spec", "seed") if k in out}
    return yaml.safe_dump(head, sort_keys=False, width=100) + yaml.safe_dump(out, sort_keys=False, width=100)
