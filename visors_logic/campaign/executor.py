"""Where a campaign's runs execute: in this process, a local process pool, or a Dask cluster.

A task is plain data -- (spec directory, scenario mapping, index, drawn parameters) -- and its
result is the run's record (outcome.record; for a ``kind: fleet`` scenario fleet.record, the
spec directory unused), so the same :func:`run_task` runs unchanged in
this process, in a pool worker and on a Dask worker, and the three give the same records for
the same seeds (tests/campaign/test_dask.py). Each worker loads a spec once and keeps it.

* :class:`Serial` -- one worker: the runs in this process, no start-up cost;
* :class:`LocalPool` -- ``--workers K`` (default: every core) processes of a
  ``concurrent.futures.ProcessPoolExecutor`` (fork on Linux: the workers inherit the loaded
  modules);
* :class:`DaskCluster` -- ``--scheduler tcp://HOST:PORT``: a ``distributed.Client`` on an
  existing cluster. The workers must import visors_logic and see the spec directory at the same
  path (a shared file system, or the same machine).

Every executor keeps a bounded number of runs in flight (a few per worker) and hands each
record to the caller as soon as it arrives, so the store commits runs while others still run.
"""
from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

Task = tuple[str, dict, int, dict]

_SPECS: dict[str, Any] = {}


def _dumper():
    """libyaml's safe dumper when PyYAML has it (the same text as yaml.safe_dump, ~5x faster:
    1.4 -> 0.3 ms per pair-day scenario), else the pure-Python one."""
    import yaml
    return getattr(yaml, "CSafeDumper", yaml.SafeDumper)


_DUMPER = _dumper()


def _spec(spec_dir: str):
    if spec_dir not in _SPECS:
        from ..spec.load import load_spec
        _SPECS[spec_dir] = load_spec(Path(spec_dir))
    return _SPECS[spec_dir]


def run_task(task: Task) -> dict:
    """Run one scenario of a campaign and return its record (a crash is a record too)."""
    import yaml

    from ..sim import results as R
    from ..sim.engine import DEFAULT_TIMERS_S, run_scenario
    from ..sim.scenario import load_scenario, scenario_from_data
    from . import outcome

    spec_dir, sc, index, params = task
    if sc.get("kind") == "fleet":
        return run_fleet_task(task)
    try:
        spec = _spec(spec_dir)
        body = dict(sc)
        body.pop("spec", None)
        try:  # the mapping validated and built as it is (no YAML text written and parsed again)
            scenario = scenario_from_data(body, spec, f"{sc['name']}.yaml")
        except Exception:  # what a written file gives: the error located at its line, as before
            with tempfile.TemporaryDirectory(prefix="visors-campaign-") as tmp:
                path = Path(tmp) / f"{sc['name']}.yaml"
                path.write_text(yaml.dump(body, Dumper=_DUMPER, sort_keys=False), encoding="utf-8")
                scenario = load_scenario(path, spec)
        result = run_scenario(scenario, spec)
        checks = R.evaluate(result)
        buffer_s = None
        if spec.fault_response.auto_switch is not None:
            buffer_s = float((sc.get("timers") or {}).get("buffer_s", DEFAULT_TIMERS_S["buffer_s"]))
        return outcome.record(result, checks, index, sc, params, buffer_s)
    except Exception as exc:  # recorded, reported in the summary; the campaign goes on
        return outcome.crashed(index, sc, params, exc)


def warm() -> None:
    """Import what a VISORS run needs (the simulation, its results, the navigation filter's
    compiled update when numba is there: ~0.3 s of imports at a worker's first run) in this
    process, so that workers forked from it start with them."""
    from ..sim import engine, kalman_jit, results  # noqa: F401
    from . import outcome  # noqa: F401

    kalman_jit.kernel()


def run_fleet_task(task: Task) -> dict:
    """Run one fleet scenario (``kind: fleet``) of a campaign: the scenario written to a file and
    read by the fleet loader (fleet.scenario.load, as ``visors-logic sim`` reads a replay), run
    by the fleet loop (fleet.sim.run), its expectations evaluated; a crash is a record too."""
    import yaml

    from ..fleet.scenario import evaluate, load
    from ..fleet.sim import run
    from . import fleet

    _, sc, index, params = task
    try:
        with tempfile.TemporaryDirectory(prefix="visors-campaign-") as tmp:
            path = Path(tmp) / f"{sc['name']}.yaml"
            path.write_text(yaml.dump(dict(sc), Dumper=_DUMPER, sort_keys=False), encoding="utf-8")
            scenario = load(path)
        result = run(scenario.config)
        return fleet.record(result.summary(), evaluate(scenario, result), index, sc, params)
    except Exception as exc:  # recorded, reported in the summary; the campaign goes on
        return fleet.crashed(index, sc, params, exc)


class Serial:
    workers = 1
    label = "this process"

    def run(self, tasks: Iterable[Task], on_done: Callable[[dict], None]) -> None:
        for task in tasks:
            on_done(run_task(task))

    def close(self) -> None:
        pass


def _windowed(submit: Callable[[Task], Any], wait_one: Callable[[set], tuple[Any, set]],
              tasks: Iterable[Task], window: int, on_done: Callable[[dict], None]) -> None:
    it: Iterator[Task] = iter(tasks)
    pending: set = set()
    for task in it:
        pending.add(submit(task))
        if len(pending) >= window:
            break
    while pending:
        done, pending = wait_one(pending)
        for fut in done:
            on_done(fut.result())
            nxt = next(it, None)
            if nxt is not None:
                pending.add(submit(nxt))


class LocalPool:
    def __init__(self, workers: int):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        self.workers = workers
        self.label = f"{workers} local processes"
        ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
        if ctx is not None:
            warm()  # the forked workers inherit it: imported once, not once per worker
        self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)

    def run(self, tasks: Iterable[Task], on_done: Callable[[dict], None]) -> None:
        from concurrent.futures import FIRST_COMPLETED, wait

        def wait_one(pending: set):
            done, rest = wait(pending, return_when=FIRST_COMPLETED)
            return done, set(rest)

        _windowed(lambda t: self.pool.submit(run_task, t), wait_one, tasks, 4 * self.workers, on_done)

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


class DaskCluster:
    def __init__(self, address: Any):
        from ..errors import UsageError

        try:
            from distributed import Client
        except ImportError:
            raise UsageError("--scheduler needs Dask's distributed package: pip install -e '.[campaign]'") from None
        self._own = not hasattr(address, "submit")
        if self._own:
            try:
                self.client: Any = Client(address, timeout="10s")
            except (OSError, TimeoutError, ValueError) as exc:
                raise UsageError(f"--scheduler {address}: cannot reach a Dask scheduler there ({exc}); start one "
                                 "with `dask scheduler` (and workers with `dask worker ADDRESS`), or leave "
                                 "--scheduler out to run on this machine's cores") from None
        else:
            self.client = address
        info = self.client.scheduler_info()
        self.workers = max(1, sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()))
        try:  # every worker imports the simulation (and loads the compiled filter) before its first run
            self.client.run(warm)
        except Exception:  # a worker that cannot: its runs say why, as crashed records
            pass
        self.label = f"Dask cluster {self.client.scheduler.address} ({self.workers} worker threads)"

    def run(self, tasks: Iterable[Task], on_done: Callable[[dict], None]) -> None:
        from distributed import wait

        def submit(task: Task):
            return self.client.submit(run_task, task, pure=False)

        def wait_one(pending: set):
            done, rest = wait(list(pending), return_when="FIRST_COMPLETED")
            return set(done), set(rest)

        _windowed(submit, wait_one, tasks, 4 * self.workers, on_done)

    def close(self) -> None:
        if self._own:
            self.client.close()


def make(workers: int | None, scheduler: str | None):
    """The executor the command line asks for (all cores by default)."""
    if scheduler:
        return DaskCluster(scheduler)
    n = workers or os.cpu_count() or 1
    return Serial() if n == 1 else LocalPool(n)
