"""Falsification: search a campaign's space for the run that minimises a robustness objective.

**Optimiser: CMA-ES** (Hansen's ``cma`` package), chosen over hypothesis ``target()`` because

* the objective is a black box that costs a whole closed-loop simulation (0.1 to a few seconds),
  over a low-dimensional continuous space (fault start times and durations, outage windows,
  navigation noise): the setting CMA-ES is built for, derivative-free and needing no model;
* CMA-ES uses only the *ranks* of the objective values, so a robustness measure in metres or in
  seconds, with plateaus and kinks, is searched the same way;
* a generation (the population) is evaluated at once, so it runs on the campaign's process pool
  or Dask cluster, and the budget is an exact number of simulations; hypothesis runs examples
  one after another in the calling process, spends part of ``max_examples`` on generation and
  shrinking phases, and targets a score as a side goal of finding failing examples.

**The space** is the campaign's latent vector (model.py): every draw of a run is a coordinate
u_i in [0, 1), so a point maps to a scenario exactly as a random run does (sampling.scenario).
*Continuous* coordinates (uniform, loguniform, normal draws: fault times and durations, outage
windows, noise levels) are searched in the unit cube under box bounds. *Discrete* coordinates
(fault kind and member choices, integer draws, whether an optional fault occurs) have no useful
neighbourhood in u, so each is searched as an integer variable over its categories (the options
of positive probability; CMA-ES's integer handling, ``integer_variables``, keeps their step size
from collapsing below one category), and a category maps back to the middle of its u-interval.
The simulation's noise seed is a nuisance, not a design variable (neighbouring seeds are
unrelated noise): it is held fixed within a restart. Restart r starts from run r's latent vector
-- the first point uniform random sampling would draw, with its seed -- and restarts happen when
CMA-ES stops or makes no progress for 6 generations; the budget is shared by all restarts.

The result is the best (lowest-objective) run seen, its latent vector and its record, saved as a
replayable scenario (``worst.yaml``) with every evaluation in ``falsify.json``.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UsageError
from . import executor as X
from .outcome import objective as objective_of
from .sampling import latent, scenario, scenario_yaml, values

STALL_GENERATIONS = 6


@dataclass
class Evaluation:
    n: int
    restart: int
    u: list[float]
    objective: float
    record: dict


@dataclass
class Result:
    objective: str
    evaluations: int = 0
    history: list[Evaluation] = field(default_factory=list)

    @property
    def best(self) -> Evaluation:
        return min(self.history, key=lambda e: (e.objective, e.n))


def _jsonable(v: Any) -> Any:
    if isinstance(v, (bool, int, str)) or v is None:
        return v
    try:
        return float(v)
    except (TypeError, ValueError):
        return str(v)


def _evaluate(campaign, points: list[np.ndarray], start_n: int, ex, name: str) -> list[dict]:
    spec_dir = str(campaign.spec_dir)
    tasks = []
    for k, u in enumerate(points):
        n = start_n + k
        sc = scenario(campaign, u, n)
        sc["name"] = f"{campaign.name}_falsify{n}"
        tasks.append((spec_dir, sc, n, {p: _jsonable(v) for p, v in values(campaign, u).items()}))
    got: dict[int, dict] = {}
    ex.run(tasks, lambda rec: got.__setitem__(rec["index"], rec))
    return [got[start_n + k] for k in range(len(points))]


def search(campaign, objective: str, budget: int, workers: int | None = None, scheduler: str | None = None,
           popsize: int | None = None, quiet: bool = True, ex=None) -> Result:
    """Spend ``budget`` simulations minimising ``objective`` over the campaign's space."""
    try:
        import cma  # type: ignore[import-untyped]
    except ImportError:
        raise UsageError("falsify needs the cma package (CMA-ES): pip install -e '.[campaign]'") from None

    from ..console import progress_reporter

    if campaign.kind == "fleet":
        raise UsageError(f"{campaign.file}: falsify searches VISORS campaigns (its objectives are the pair's "
                         "separations and the both-active margin); run this fleet campaign with "
                         "`visors-logic campaign`")
    spec = X._spec(str(campaign.spec_dir))
    if objective == "both_active_margin_s" and spec.fault_response.auto_switch is None:
        raise UsageError(f"--objective both_active_margin_s needs a spec with the [CONOPS] chief auto-switch "
                         f"({campaign.spec_dir} has none); use min_rn_separation_m")
    cont = [i for i, p in enumerate(campaign.params) if p.continuous]
    disc = [(i, cells) for i, p in enumerate(campaign.params) if len(cells := _cells(p)) >= 2]
    nc, nd = len(cont), len(disc)
    result = Result(objective)
    progress = progress_reporter(quiet)
    own = ex is None
    ex = ex or X.make(workers, scheduler)
    try:
        restart = 0
        while result.evaluations < budget:
            base = latent(campaign, restart)
            if nc + nd == 0:  # nothing to search: the restarts are the campaign's own runs
                recs = _evaluate(campaign, [base], result.evaluations, ex, objective)
                _note(result, restart, [base], recs, objective)
                restart += 1
                continue
            x0 = [float(base[i]) for i in cont] + [float(_cell_of(base[i], cells)) for i, cells in disc]
            lam = popsize or (4 + int(3 * math.log(nc + nd)))
            opts = {"bounds": [[0.0] * nc + [-0.49] * nd, [1.0] * nc + [len(c) - 0.51 for _, c in disc]],
                    "popsize": lam, "seed": int(campaign.seed) + 1 + restart, "verbose": -9,
                    "tolfun": 1e-9, "tolx": 1e-6}
            if nd:
                opts["CMA_stds"] = [1.0] * nc + [max(1.0, len(c) / 1.2) for _, c in disc]
                opts["integer_variables"] = list(range(nc, nc + nd))
            es = cma.CMAEvolutionStrategy(x0, 0.3, opts) if nc + nd > 1 else None
            best_here, stall = math.inf, 0
            while result.evaluations < budget and stall < STALL_GENERATIONS and not (es and es.stop()):
                if es is not None:
                    xs = es.ask()[: budget - result.evaluations]
                else:  # one coordinate: CMA-ES needs two; a uniform line search instead
                    scale = 1.0 if nc else float(len(disc[0][1]))
                    xs = [np.array([r * scale - (0.0 if nc else 0.5)])
                          for r in np.random.default_rng(restart).random(lam)][: budget - result.evaluations]
                points = [_point(base, np.asarray(x, float), cont, disc) for x in xs]
                recs = _evaluate(campaign, points, result.evaluations, ex, objective)
                fs = _note(result, restart, points, recs, objective)
                if es is None or len(xs) < lam:
                    break
                # -inf (a crash) and +inf (not applicable) are ranked as the extremes
                es.tell(xs, [max(min(f, 1e12), -1e12) for f in fs])
                gen_best = min(fs)
                if gen_best < best_here - 1e-3 * (1.0 + abs(best_here) if math.isfinite(best_here) else 0.0):
                    best_here, stall = gen_best, 0
                else:
                    stall += 1
                progress(f"falsify {campaign.name}: {result.evaluations}/{budget} runs, restart {restart}, "
                         f"best {objective} {result.best.objective:.3f}")
            restart += 1
    finally:
        progress.done()
        if own:
            ex.close()
    return result


def _cells(p) -> list[tuple[float, float]]:
    """The u-intervals of a discrete parameter's categories of positive probability."""
    if p.kind == "choice":
        edges = [0.0, *p.args[1]]
        cells = list(zip(edges[:-1], edges[1:]))
    elif p.kind == "integer":
        n = p.args[1] - p.args[0] + 1
        cells = [(j / n, (j + 1) / n) for j in range(n)]
    elif p.kind == "occurs":
        cells = [(0.0, p.args[0]), (p.args[0], 1.0)]
    else:
        return []
    return [(a, b) for a, b in cells if b - a > 1e-12]


def _cell_of(u: float, cells: list[tuple[float, float]]) -> int:
    return next((k for k, (a, b) in enumerate(cells) if a <= u < b), len(cells) - 1)


def _point(base: np.ndarray, x: np.ndarray, cont: list[int], disc: list) -> np.ndarray:
    """The latent vector of a search point: continuous coordinates as they are, categories at the
    middle of their u-interval, everything else (the noise seed) from the restart's base."""
    u = base.copy()
    top = math.nextafter(1.0, 0.0)
    for j, i in enumerate(cont):
        u[i] = min(max(float(x[j]), 0.0), top)
    for j, (i, cells) in enumerate(disc):
        k = min(max(int(round(float(x[len(cont) + j]))), 0), len(cells) - 1)
        u[i] = 0.5 * (cells[k][0] + cells[k][1])
    return u


def _note(result: Result, restart: int, points, recs, objective: str) -> list[float]:
    fs = []
    for u, rec in zip(points, recs):
        f = objective_of(rec, objective)
        result.history.append(Evaluation(result.evaluations, restart, [float(x) for x in u], f, rec))
        result.evaluations += 1
        fs.append(f)
    return fs


def save(campaign, result: Result, out: Path) -> dict:
    """``out/worst.yaml`` (the best run found, replayable) and ``out/falsify.json``."""
    out.mkdir(parents=True, exist_ok=True)
    best = result.best
    sc = scenario(campaign, np.asarray(best.u), best.n)
    sc["name"] = f"{campaign.name}_worst"
    sc["description"] = (f"The run with the lowest {result.objective} ({best.objective:.3f}) found by "
                         f"visors-logic falsify in {result.evaluations} runs of campaign {campaign.name!r}.")
    where = out / "worst.yaml"
    where.write_text(scenario_yaml(sc, campaign, where), encoding="utf-8")
    summary = {
        "campaign": campaign.name, "objective": result.objective, "budget_used": result.evaluations,
        "best": {"evaluation": best.n, "restart": best.restart, "objective": best.objective, "u": best.u,
                 "record": best.record, "replay": str(where)},
        "first_violation": next(({"evaluation": e.n, "outcome": e.record["outcome"]} for e in result.history
                                 if e.record["outcome"] != "passed"), None),
        "history": [{"evaluation": e.n, "restart": e.restart, "objective": e.objective,
                     "outcome": e.record["outcome"], "params": e.record["params"]} for e in result.history],
    }
    (out / "falsify.json").write_text(json.dumps(summary, indent=2, default=float), encoding="utf-8")
    return {"objective": best.objective, "record": best.record, "evaluation": best.n, "path": where}
