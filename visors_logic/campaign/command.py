"""``visors-logic campaign`` and ``visors-logic falsify``.

``campaign CAMPAIGN.yaml --out DIR [--workers K] [--scheduler tcp://HOST:PORT] [--resume]``
runs every run of the campaign (all cores by default; a Dask cluster with ``--scheduler``),
committing each to ``DIR/results.sqlite`` as it finishes (store.py). ``--resume`` runs only the
indices the store lacks, so a campaign killed at any point (``kill -9`` included) finishes with
every run done exactly once. At the end: ``DIR/summary.json``, ``DIR/report.html`` (+ PNGs in
``DIR/report/``) and ``DIR/runs/<index>.yaml`` for every run that did not pass (and the ten worst), each a scenario
``visors-logic sim`` replays alone (``--write-runs 3,17`` writes chosen ones on demand).
Exit 0 when every run passed, 1 when some did not (a finding), 2 for a bad campaign file.
A campaign whose base is a fleet scenario (``kind: fleet``) runs the same way (fleet.py); its
runs replay as fleet scenarios. ``falsify`` is for VISORS campaigns (exit 2 on a fleet one).

``falsify CAMPAIGN.yaml --objective NAME --budget N --out DIR`` searches the campaign's space
for the run that minimises the objective (falsify.py) and writes ``DIR/worst.yaml`` and
``DIR/falsify.json``. Exit 1 when the worst run found violates (does not pass), else 0.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from ..errors import EXIT_OK, UsageError, outcome


def register(sub) -> None:
    p = sub.add_parser("campaign", help="run a Monte Carlo campaign of scenarios (local cores or a Dask cluster)")
    p.add_argument("campaign", type=Path, metavar="CAMPAIGN")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="results directory (store, summary.json, report.html, runs/)")
    p.add_argument("--workers", type=int, default=None, metavar="K",
                   help="local worker processes (default: every core; 1 = in this process)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="run on this Dask cluster instead of local processes")
    p.add_argument("--resume", action="store_true", help="finish the campaign in DIR: run only the missing runs")
    p.add_argument("--runs", type=int, default=None, metavar="N", help="run only the first N runs (default: runs:)")
    p.add_argument("--write-runs", default=None, metavar="I,J,...",
                   help="write DIR/runs/<index>.yaml for these runs (replayable with visors-logic sim) and exit")
    p.add_argument("--check", action="store_true", help="only validate the campaign (and its first run); exit 0/2")
    p.set_defaults(func=cmd_campaign)

    f = sub.add_parser("falsify", help="search a campaign's space for the run minimising a robustness objective")
    f.add_argument("campaign", type=Path, metavar="CAMPAIGN")
    from .outcome import OBJECTIVES
    f.add_argument("--objective", choices=OBJECTIVES, default="min_rn_separation_m")
    f.add_argument("--budget", type=int, default=100, metavar="N", help="simulation runs to spend (default 100)")
    f.add_argument("--out", type=Path, required=True, metavar="DIR")
    f.add_argument("--workers", type=int, default=None, metavar="K",
                   help="evaluate a generation on K local processes (default: every core)")
    f.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT")
    f.add_argument("--popsize", type=int, default=None, metavar="P", help="CMA-ES population (default 4 + 3 ln d)")
    f.set_defaults(func=cmd_falsify)


def _positive(value, flag: str) -> None:
    if value is not None and value < 1:
        raise UsageError(f"{flag} must be at least 1, not {value}")


def _validated(path: Path):
    """The campaign, with its first run materialised and validated as a scenario."""
    from ..errors import Diagnostic, SpecError
    from .executor import _spec
    from .model import CampaignError, load_campaign
    from .sampling import run_scenario_dict, scenario_yaml

    campaign = load_campaign(path)
    import tempfile

    if campaign.kind == "fleet":
        from ..fleet.scenario import load
        with tempfile.TemporaryDirectory(prefix="visors-campaign-") as tmp:
            where = Path(tmp) / "run0.yaml"
            where.write_text(scenario_yaml(run_scenario_dict(campaign, 0), campaign, where), encoding="utf-8")
            try:
                load(where)
            except SpecError as exc:
                raise CampaignError([Diagnostic(path_loc(path), f"run 0 is not a valid fleet scenario: {d.message}",
                                                d.hint) for d in exc.diagnostics]) from None
        return campaign
    spec = _spec(str(campaign.spec_dir))

    from ..sim.scenario import load_scenario
    with tempfile.TemporaryDirectory(prefix="visors-campaign-") as tmp:
        where = Path(tmp) / "run0.yaml"
        where.write_text(scenario_yaml(run_scenario_dict(campaign, 0), campaign, where), encoding="utf-8")
        try:
            load_scenario(where, spec)
        except SpecError as exc:
            raise CampaignError([Diagnostic(path_loc(path), f"run 0 is not a valid scenario: {d.message}",
                                            d.hint) for d in exc.diagnostics]) from None
    return campaign


def path_loc(path: Path):
    from ..errors import Location
    return Location(str(path), 1, 1)


class _Bar:
    """Progress of a campaign: a bar with rate and ETA on a terminal, a line every few seconds
    otherwise (console.Progress decides which)."""

    def __init__(self, name: str, total: int, already: int):
        from ..console import progress_reporter

        self.p = progress_reporter()
        self.name, self.total, self.done, self.start_done = name, total, already, already
        self.t0 = time.monotonic()

    def step(self, rec: dict) -> None:
        self.done += 1
        dt = time.monotonic() - self.t0
        rate = (self.done - self.start_done) / dt if dt > 0 else 0.0
        left = self.total - self.done
        eta = left / rate if rate > 0 else float("inf")
        frac = self.done / self.total if self.total else 1.0
        eta_txt = f"{eta:.0f} s" if eta != float("inf") else "?"
        text = f"{self.done}/{self.total} runs, {rate:.2f} runs/s, ETA {eta_txt}"
        if self.p.tty:
            bar = "#" * int(30 * frac)
            self.p(f"{self.name[:24]:24s} [{bar:30s}] {text}")
        else:
            self.p(f"{self.name}: {text}")

    def close(self) -> None:
        self.p.done()


def write_run(campaign, directory: Path, index: int) -> Path:
    from .sampling import run_scenario_dict, scenario_yaml

    where = directory / "runs" / f"{index}.yaml"
    where.parent.mkdir(parents=True, exist_ok=True)
    where.write_text(scenario_yaml(run_scenario_dict(campaign, index), campaign, where), encoding="utf-8")
    return where


def _indices(text: str, runs: int) -> list[int]:
    out = []
    for part in text.split(","):
        part = part.strip()
        if not part.isdigit() or int(part) >= runs:
            raise UsageError(f"--write-runs: {part!r} is not a run index from 0 to {runs - 1}")
        out.append(int(part))
    return out


def cmd_campaign(args) -> int:
    from . import executor, report, stats
    from .sampling import latent, scenario, values
    from .store import Store

    _positive(args.workers, "--workers")
    _positive(args.runs, "--runs")
    campaign = _validated(args.campaign)
    quiet = bool(getattr(args, "quiet", False))
    if args.check:
        if not quiet:
            what = (f"fleet of {campaign.base['spacecraft']} spacecraft" if campaign.kind == "fleet"
                    else f"spec {campaign.spec_dir}")
            print(f"{args.campaign}: campaign {campaign.name!r} is valid: {campaign.runs} runs, "
                  f"{campaign.dims} latent parameters, {what}")
        return EXIT_OK
    if args.out is None:
        raise UsageError("campaign needs --out DIR (the results directory)")
    runs = min(args.runs or campaign.runs, campaign.runs)
    if args.write_runs is not None:
        for i in _indices(args.write_runs, campaign.runs):
            print(write_run(campaign, args.out, i))
        return EXIT_OK
    # a Dask cluster is reached first: an unreachable scheduler leaves no store behind
    cluster = executor.make(None, args.scheduler) if args.scheduler else None
    try:
        store = Store(args.out, campaign.fingerprint, campaign.runs, args.resume)
    except BaseException:
        if cluster is not None:
            cluster.close()
        raise
    done = store.done()
    todo = [i for i in range(runs) if i not in done]
    spec_dir = str(campaign.spec_dir) if campaign.spec_dir is not None else ""

    def tasks():
        for i in todo:
            u = latent(campaign, i)
            yield (spec_dir, scenario(campaign, u, i), i, {k: _jsonable(v) for k, v in values(campaign, u).items()})

    bar = _Bar(campaign.name, runs, len([i for i in done if i < runs]))
    t0 = time.perf_counter()
    ex = cluster or (executor.make(args.workers, None) if todo else None)
    try:
        if ex is not None:
            if not quiet:
                bar.p.line(f"campaign {campaign.name}: {len(todo)} of {runs} runs to do on {ex.label}")

            def on_done(rec: dict) -> None:
                store.add(rec)
                bar.step(rec)

            ex.run(tasks(), on_done)
    finally:
        bar.close()
        if ex is not None:
            ex.close()
    wall = time.perf_counter() - t0
    records = [r for r in store.records() if r["index"] < runs]
    store.close()
    summary = stats.summarize(records, runs, campaign)
    summary["wall_s_this_invocation"] = round(wall, 3)
    summary["runs_this_invocation"] = len(todo)
    for i in sorted(set(summary["failing_runs"]) | {w["index"] for w in summary["worst_runs"]}):
        write_run(campaign, args.out, i)  # replayable alone: failing runs and the worst ones
    page = report.write(records, summary, args.out)
    summary["report"] = str(page)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2, default=float), encoding="utf-8")
    if not quiet or summary["failing_runs"]:
        o = summary["outcomes"]
        print(f"campaign {campaign.name}: {summary['runs_done']}/{runs} runs; "
              + ", ".join(f"{k} {v}" for k, v in o.items() if v) + f"; {len(todo)} run now in {wall:.1f} s")
        print(f"  summary {args.out / 'summary.json'}, report {page}"
              + (f", failing runs replay from {args.out / 'runs'}" if summary["failing_runs"] else ""))
    return outcome(not summary["failing_runs"])


def _jsonable(v):
    if isinstance(v, float) or hasattr(v, "item"):
        try:
            return float(v) if not isinstance(v, (bool, int, str)) else v
        except (TypeError, ValueError):
            return str(v)
    return v


def cmd_falsify(args) -> int:
    from . import falsify

    _positive(args.workers, "--workers")
    _positive(args.budget, "--budget")
    _positive(args.popsize, "--popsize")
    campaign = _validated(args.campaign)
    result = falsify.search(campaign, args.objective, args.budget, args.workers, args.scheduler,
                            popsize=args.popsize, quiet=bool(getattr(args, "quiet", False)))
    best = falsify.save(campaign, result, args.out)
    print(f"falsify {campaign.name}: {result.evaluations} runs, worst {args.objective} = "
          f"{best['objective']:.3f} ({best['record']['outcome']}) at evaluation {best['evaluation']}; "
          f"replay: visors-logic sim {args.out / 'worst.yaml'}")
    return outcome(best["record"]["outcome"] == "passed")
