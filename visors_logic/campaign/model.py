"""Campaign files (``kind: campaign``): what varies across the runs of a Monte Carlo campaign.

A campaign names a base scenario (``base:``, a scenario file relative to the campaign file), the
spec it runs against (``spec:``, else the base scenario's own rule: its ``spec:`` key or the
nearest ``spec/visors``), fixed changes to the base (``set:``, merged key by key), and the
distributions of what varies (``vary:``)::

    kind: campaign
    name: visors_science_faults
    base: ../visors/fm04_isl_fault_active.yaml
    runs: 200
    seed: 2026
    set: {duration_s: 10800, dynamics: roe, faults: []}
    vary:
      faults:                      # each entry: one fault, present with `probability`
        - {what: {choice: [isl_hw, prop_hw]}, spacecraft: {choice: [active, passive]},
           at_s: {uniform: [600, 7200]}, duration_s: {uniform: [60, 1800]}, probability: 0.8}
      link_outages: {slots: 2, probability: 0.3, at_s: {uniform: [0, 9000]},
                     duration_s: {loguniform: [30, 1800]}}
      navigation: {nav_sigma_m: {uniform: [0.05, 0.3]}}
      initial_orbit: {angle_deg: {uniform: [60, 120]}}
      bus_exit_warnings: {probability: 0.1, spacecraft: {choice: [dsc, osc]},
                          at_s: {uniform: [600, 9000]}, warning_s: {uniform: [120, 600]}}

A base that is a fleet scenario (``kind: fleet``, scenarios/aff/) makes a fleet campaign: the
same keys, with a fleet's ``vary:`` (faults by member, kind, time and count; AFF noise; monitor,
controller and formation parameters; the response) -- see fleet.py. The keys of one kind of
campaign are refused, where they are written, on a base of the other kind. A fleet campaign
needs no spec; a ``spec:`` (the campaign's or the fleet scenario's own) is passed to its runs.

A value is a constant or a distribution: ``{uniform: [lo, hi]}``, ``{loguniform: [lo, hi]}``,
``{normal: [mean, sigma], min: .., max: ..}`` (continuous), ``{integer: [lo, hi]}``,
``{choice: [a, b, ...], weights: [...]}`` (discrete).

**The latent vector.** Every random draw of a run is one coordinate of a vector u in [0, 1)^d
whose layout (:class:`Param`) is fixed by the campaign file: a distribution maps its u through its
inverse CDF, an occurrence (``probability``) is ``u < p``, the simulation's own noise seed is
``floor(u * 2^31)``. Run ``index`` draws u from ``numpy.random.Generator(PCG64(SeedSequence(seed,
spawn_key=(index,))))`` (the index-th child of the campaign seed), so every run is reproducible
from (campaign, seed, index) alone, in any order, on any worker. The falsifier searches the same
space (its continuous coordinates) -- see falsify.py.
"""
from __future__ import annotations

import copy
import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import Diagnostic, Location, SpecError
from ..sim.scenario import FAULT_KINDS, WHO
from ..spec.errors import Collector
from ..spec.yamlsource import Node, load_yaml_file, nonfinite


class CampaignError(SpecError):
    """A campaign file failed validation (located: file:line:column, with a fix).

    Common causes: a distribution written as ``uniform: 5`` instead of ``uniform: [lo, hi]``, a
    ``lo`` above its ``hi``, a base scenario that does not exist (paths are relative to the
    campaign file), a fault time after the end of the run. Remedy: fix each reported place;
    ``visors-logic campaign FILE --check`` re-checks without running anything.
    """

    subject = "campaign"


_pair = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
_KINDS = ("uniform", "loguniform", "normal", "integer", "choice")
#: A constant, or a mapping with exactly one of _KINDS (checked in _check_dists, located).
DIST = {"anyOf": [
    {"type": ["number", "string", "boolean", "null"]},
    {"type": "object", "additionalProperties": False, "minProperties": 1,
     "properties": {"uniform": _pair, "loguniform": _pair, "normal": _pair,
                    "min": {"type": "number"}, "max": {"type": "number"},
                    "integer": {"type": "array", "items": {"type": "integer"}, "minItems": 2, "maxItems": 2},
                    "choice": {"type": "array", "minItems": 1},
                    "weights": {"type": "array", "items": {"type": "number", "minimum": 0}}}},
]}
_prob = {"type": "number", "minimum": 0, "maximum": 1}
FAULT = {"type": "object", "additionalProperties": False, "required": ["what", "spacecraft", "at_s"],
         "properties": {"what": DIST, "spacecraft": DIST, "at_s": DIST, "duration_s": DIST,
                        "probability": _prob, "signature": DIST, "bus_event": DIST, "warning_s": DIST,
                        "persistent": DIST, "value": DIST, "note": {"type": "string"}}}
SCHEMA: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "visors-logic campaign",
    "type": "object", "additionalProperties": False,
    "required": ["kind", "name", "base", "runs", "seed"],
    "properties": {
        "kind": {"const": "campaign"},
        "name": {"type": "string", "pattern": "^[a-z][a-z0-9_]*$"},
        "description": {"type": "string"}, "cite": {"type": "string"},
        "spec": {"type": "string"},
        "base": {"type": "string"},
        "runs": {"type": "integer", "minimum": 1, "maximum": 10_000_000},
        "seed": {"type": "integer", "minimum": 0},
        "set": {"type": "object"},
        "vary": {"type": "object", "additionalProperties": False, "properties": {
            "faults": {"type": "array", "items": FAULT},
            "link_outages": {"type": "object", "additionalProperties": False, "required": ["at_s", "duration_s"],
                             "properties": {"slots": {"type": "integer", "minimum": 1, "maximum": 20},
                                            "probability": _prob, "at_s": DIST, "duration_s": DIST}},
            "navigation": {"type": "object", "additionalProperties": False,
                           "properties": {k: DIST for k in ("nav_sigma_m", "nav_accel_noise", "nav_growth_m_per_s",
                                                            "nav_reconverge_s", "nav_meas_period_s",
                                                            "exec_scale", "exec_abs_m_s")}},
            "initial_orbit": {"type": "object", "additionalProperties": False,
                              "properties": {"relative_orbit": DIST, "angle_deg": DIST,
                                             "roe_m": {"type": "array", "items": DIST, "minItems": 6, "maxItems": 6}}},
            "bus_exit_warnings": {"type": "object", "additionalProperties": False,
                                  "required": ["spacecraft", "at_s"],
                                  "properties": {"probability": _prob, "spacecraft": DIST, "at_s": DIST,
                                                 "warning_s": DIST, "bus_event": DIST}},
            "link": {"type": "object", "additionalProperties": False,
                     "properties": {"latency_s": DIST, "loss_probability": DIST}},
            "timers": {"type": "object", "additionalProperties": False,
                       "properties": {"hold_s": DIST, "buffer_s": DIST}},
        }},
        "expect": {"type": "object"},
    },
}

FAULT_KEYS: tuple[str, ...] = tuple(FAULT["properties"])  # type: ignore[arg-type]
CONTINUOUS = ("uniform", "loguniform", "normal")
DISCRETE = ("integer", "choice", "occurs", "seed", "pick")


@dataclass(frozen=True)
class Param:
    """One coordinate of the latent vector: where its value goes and how u maps to it."""

    name: str            # e.g. "faults[0].at_s", "link_outages[1].occurs", "seed"
    kind: str            # uniform | loguniform | normal | integer | choice | occurs | seed | pick
    args: tuple = ()
    loc: Location = field(default=Location("<campaign>"), compare=False)

    @property
    def continuous(self) -> bool:
        return self.kind in CONTINUOUS

    def value(self, u: float) -> Any:
        u = min(max(float(u), 0.0), math.nextafter(1.0, 0.0))
        k, a = self.kind, self.args
        if k == "uniform":
            return a[0] + u * (a[1] - a[0])
        if k == "loguniform":
            return math.exp(math.log(a[0]) + u * (math.log(a[1]) - math.log(a[0])))
        if k == "normal":
            from statistics import NormalDist
            x = NormalDist(a[0], a[1]).inv_cdf(min(max(u, 1e-12), 1 - 1e-12))
            return min(max(x, a[2]), a[3])
        if k == "integer":
            return min(a[0] + int(u * (a[1] - a[0] + 1)), a[1])
        if k == "choice":
            options, cum = a
            for option, c in zip(options, cum):
                if u < c:
                    return option
            return options[-1]
        if k == "occurs":
            return u < a[0]
        if k == "seed":
            return int(u * 2**31)
        if k == "pick":  # u itself: the sampler picks among what is left (fleet.py: a healthy member)
            return u
        raise AssertionError(k)


@dataclass
class Campaign:
    name: str
    file: str
    runs: int
    seed: int
    base_file: str
    base: dict           # the base scenario, with ``set`` applied (plain data)
    spec_dir: Path | None  # None: a fleet campaign without a spec
    vary: dict           # the ``vary`` mapping (plain data)
    expect: dict | None
    params: list[Param]
    text_sha256: str
    description: str = ""
    kind: str = "visors"  # | fleet (the base is a kind: fleet scenario; campaign/fleet.py)

    @property
    def dims(self) -> int:
        return len(self.params)

    @property
    def fingerprint(self) -> str:
        """Identifies the runs this campaign defines (its file, its base scenario and spec)."""
        h = hashlib.sha256(self.text_sha256.encode())
        h.update(Path(self.base_file).read_bytes())
        for f in sorted(self.spec_dir.glob("*.yaml")) if self.spec_dir is not None else ():
            h.update(f.name.encode())
            h.update(f.read_bytes())
        return h.hexdigest()[:16]


def plain(data: Any) -> Any:
    """Located YAML (Node/Seq) as plain dicts and lists."""
    if isinstance(data, dict):
        return {k: plain(v) for k, v in data.items()}
    if isinstance(data, list):
        return [plain(v) for v in data]
    return data


def merge(base: dict, changes: dict) -> dict:
    """``changes`` merged into a copy of ``base``: mappings key by key, anything else replaced."""
    out = copy.deepcopy(base)
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _dist_param(name: str, node: Any, loc: Location, out: Collector) -> Param | None:
    """The latent coordinate of a distribution (None for a constant)."""
    if not isinstance(node, dict):
        return None
    kinds = [k for k in node if k in _KINDS]
    if len(kinds) != 1:
        out.error(loc, f"{name}: a distribution names exactly one of {', '.join(_KINDS)}"
                  + (f", not {' and '.join(kinds)}" if kinds else ""),
                  "write e.g. {uniform: [lo, hi]} or {choice: [a, b]}")
        return None
    kind = kinds[0]
    extra = [k for k in node if k != kind and not (kind == "normal" and k in ("min", "max"))
             and not (kind == "choice" and k == "weights")]
    if extra:
        out.error(loc, f"{name}: {', '.join(extra)} does not go with {kind}",
                  "min/max go with normal, weights with choice")
        return None
    a = node[kind]
    if kind in ("uniform", "loguniform", "integer"):
        lo, hi = a
        if lo > hi:
            out.error(loc, f"{name}: {kind} [{lo}, {hi}] has its low end above its high end",
                      f"write {kind}: [{hi}, {lo}]")
            return None
        if kind == "loguniform" and lo <= 0:
            out.error(loc, f"{name}: loguniform needs a positive low end, not {lo}",
                      "use a low end > 0, or uniform")
            return None
        return Param(name, kind, (float(lo), float(hi)) if kind != "integer" else (int(lo), int(hi)), loc)
    if kind == "normal":
        mu, sigma = a
        if sigma < 0:
            out.error(loc, f"{name}: normal sigma {sigma} is negative", "write a sigma >= 0")
            return None
        lo, hi = float(node.get("min", -math.inf)), float(node.get("max", math.inf))
        return Param(name, kind, (float(mu), float(sigma), lo, hi), loc)
    options = list(a)
    weights = [float(w) for w in node.get("weights", [1.0] * len(options))]
    if len(weights) != len(options) or sum(weights) <= 0:
        out.error(loc, f"{name}: {len(weights)} weights for {len(options)} choices (or all zero)",
                  "give one weight >= 0 per choice, not all zero")
        return None
    total, acc, cum = sum(weights), 0.0, []
    for w in weights:
        acc += w / total
        cum.append(acc)
    return Param(name, "choice", (tuple(options), tuple(cum)), loc)


def _bounds(node: Any) -> tuple[Any, Any] | None:
    """(lowest, highest) value a numeric distribution or constant can take."""
    if isinstance(node, bool) or node is None:
        return None
    if isinstance(node, (int, float)):
        return node, node
    if isinstance(node, dict):
        for kind in ("uniform", "loguniform", "integer"):
            if kind in node:
                lo, hi = node[kind]
                return lo, hi
        if "normal" in node:
            return node.get("min", -math.inf), node.get("max", math.inf)
        if "choice" in node:
            nums = [x for x in node["choice"] if isinstance(x, (int, float)) and not isinstance(x, bool)]
            return (min(nums), max(nums)) if nums else None
    return None


def layout(vary: Node, out: Collector) -> list[Param]:
    """The latent coordinates of a ``vary`` mapping, in a fixed order."""
    params: list[Param] = []

    def add(name: str, node: Any, loc: Location) -> None:
        p = _dist_param(name, node, loc, out)
        if p is not None:
            params.append(p)

    for i, f in enumerate(vary.get("faults") or []):
        if "probability" in f:
            params.append(Param(f"faults[{i}].occurs", "occurs", (float(f["probability"]),), f.at("probability")))
        for key in FAULT_KEYS:
            if key in ("probability", "note") or key not in f:
                continue
            add(f"faults[{i}].{key}", f[key], f.at(key))
    lo = vary.get("link_outages")
    if lo:
        for s in range(int(lo.get("slots", 1))):
            if "probability" in lo:
                params.append(Param(f"link_outages[{s}].occurs", "occurs", (float(lo["probability"]),),
                                    lo.at("probability")))
            for key in ("at_s", "duration_s"):
                add(f"link_outages[{s}].{key}", lo[key], lo.at(key))
    for group in ("navigation", "initial_orbit", "link", "timers"):
        g: Any = vary.get(group) or {}
        for key in g:
            if key == "roe_m":
                for j, d in enumerate(g["roe_m"]):
                    add(f"{group}.roe_m[{j}]", d, g["roe_m"].at(j))
            else:
                add(f"{group}.{key}", g[key], g.at(key))
    bw = vary.get("bus_exit_warnings")
    if bw:
        if "probability" in bw:
            params.append(Param("bus_exit_warnings.occurs", "occurs", (float(bw["probability"]),),
                                bw.at("probability")))
        for key in ("spacecraft", "at_s", "warning_s", "bus_event"):
            if key in bw:
                add(f"bus_exit_warnings.{key}", bw[key], bw.at(key))
    params.append(Param("seed", "seed", (), vary.loc if isinstance(vary, Node) else Location("<campaign>")))
    return params


def _check_values(vary: Node, duration: float, out: Collector) -> None:
    """Values that no run may take: unknown fault kinds or members, times after the end."""
    def options(node: Any) -> list:
        if isinstance(node, dict) and "choice" in node:
            return list(node["choice"])
        return [node] if not isinstance(node, dict) else []

    def check_time(node: Any, loc: Location, what: str) -> None:
        b = _bounds(node)
        if b is not None and (b[1] > duration or b[0] < 0):
            out.error(loc, f"{what} can be {b[1] if b[1] > duration else b[0]} s, outside the run "
                      f"(0 to {duration} s)", "keep the distribution within duration_s (see set:)")

    def check_positive(node: Any, loc: Location, what: str) -> None:
        b = _bounds(node)
        if b is not None and b[0] <= 0:
            out.error(loc, f"{what} can be {b[0]} s: a duration must be > 0",
                      "keep the low end above 0 (leave duration_s out for a fault to the end)")

    for i, f in enumerate(vary.get("faults") or []):
        for w in options(f["what"]):
            if w not in FAULT_KINDS:
                out.error(f.at("what"), f"unknown fault kind {w!r}", f"use one of {', '.join(FAULT_KINDS)}")
        for s in options(f["spacecraft"]):
            if s not in WHO:
                out.error(f.at("spacecraft"), f"unknown spacecraft {s!r}", f"use one of {', '.join(WHO)}")
        if "isl_outage" in options(f["what"]):
            out.error(f.at("what"), "link outages are varied under vary.link_outages",
                      "move the outage to vary.link_outages (slots, probability, at_s, duration_s)")
        check_time(f["at_s"], f.at("at_s"), f"faults[{i}].at_s")
        if "duration_s" in f and f["duration_s"] is not None:
            check_positive(f["duration_s"], f.at("duration_s"), f"faults[{i}].duration_s")
    lo = vary.get("link_outages")
    if lo:
        check_time(lo["at_s"], lo.at("at_s"), "link_outages.at_s")
        check_positive(lo["duration_s"], lo.at("duration_s"), "link_outages.duration_s")
    bw = vary.get("bus_exit_warnings")
    if bw:
        check_time(bw["at_s"], bw.at("at_s"), "bus_exit_warnings.at_s")
        for s in options(bw["spacecraft"]):
            if s not in ("dsc", "osc", "active", "passive"):
                out.error(bw.at("spacecraft"), f"a bus exit is on one spacecraft, not {s!r}",
                          "use dsc, osc, active or passive")


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate a campaign file; raise a located :class:`CampaignError`."""
    from ..sim.command import resolve_spec
    from ..sim.scenario import read_document
    from ..spec.load import _check_schema

    path = Path(path)
    data = load_yaml_file(path, CampaignError)
    if not isinstance(data, Node):
        raise CampaignError([Diagnostic(getattr(data, "loc", Location(str(path), 1, 1)),
                                        "a campaign must be a YAML mapping", "start the file with 'kind: campaign'")])
    out = Collector(CampaignError)
    for loc, value, where in nonfinite(data):
        out.error(loc, f"{where} is {value!r}, not a finite number", "write a finite number")
    out.raise_if_any()
    base_doc = None
    if isinstance(data.get("base"), str):  # the base first: its kind decides what may vary
        base_path = path.parent / str(data["base"])
        if not base_path.is_file():
            out.error(data.at("base"), f"the base scenario {data['base']!r} is not found (looked for {base_path})",
                      "write 'base:' relative to the campaign file")
            out.raise_if_any()
        base_doc = read_document(base_path)
        if base_doc.get("kind") not in ("scenario", "fleet"):
            out.error(data.at("base"), f"{data['base']!r} is not a simulation scenario (kind: scenario or fleet)",
                      "name a scenario file (scenarios/visors/*.yaml, or a fleet one in scenarios/aff/)")
            out.raise_if_any()
    fleet = base_doc is not None and base_doc.get("kind") == "fleet"
    from . import fleet as F
    F.foreign_keys(data, fleet, out)
    out.raise_if_any()
    _check_schema(data, F.FLEET_SCHEMA if fleet else SCHEMA, out)
    out.raise_if_any()
    assert base_doc is not None  # the schema requires base: a string
    base = plain(base_doc)
    if "set" in data:
        base = merge(base, plain(data["set"]))
    spec_dir: Path | None
    if "spec" in data:
        spec_dir = path.parent / str(data["spec"])
        if not spec_dir.is_dir():
            out.error(data.at("spec"), f"the spec directory {data['spec']!r} is not found (looked for {spec_dir})",
                      "write 'spec:' relative to the campaign file")
            out.raise_if_any()
    elif fleet:  # a fleet scenario's own spec: (relative to it), passed through; none needed
        spec_dir = base_path.parent / str(base_doc["spec"]) if isinstance(base_doc.get("spec"), str) else None
    else:
        spec_dir = resolve_spec(base_path, base_doc.get("spec"))
    vary = data.get("vary") or Node(data.loc)
    if fleet:
        F.check_values(vary, base, out, has_spec=spec_dir is not None)
        params = F.layout(vary, out)
    else:
        _check_values(vary, float(base.get("duration_s", 0.0)), out)
        params = layout(vary, out)
    out.raise_if_any()
    text = path.read_bytes()
    return Campaign(name=str(data["name"]), file=str(path), runs=int(data["runs"]), seed=int(data["seed"]),
                    base_file=str(base_path), base=base,
                    spec_dir=spec_dir.resolve() if spec_dir is not None else None, vary=plain(vary),
                    expect=plain(data["expect"]) if "expect" in data else None, params=params,
                    text_sha256=hashlib.sha256(text).hexdigest(), description=str(data.get("description", "")),
                    kind="fleet" if fleet else "visors")


__all__ = ["Campaign", "CampaignError", "Param", "load_campaign", "merge", "plain"]
