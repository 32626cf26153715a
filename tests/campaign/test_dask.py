"""A real Dask cluster (distributed.LocalCluster, two worker processes) runs a campaign with the
same results as the local process pool and as this process, for the same seeds."""
from __future__ import annotations

import json
import sqlite3

import pytest

from visors_logic.cli import main

from .conftest import SMALL, comparable

RUNS = 4


def _records(out) -> list[dict]:
    con = sqlite3.connect(out / "results.sqlite")
    try:
        return [json.loads(r) for (r,) in con.execute("SELECT record FROM runs ORDER BY idx")]
    finally:
        con.close()


@pytest.mark.slow
def test_dask_cluster_gives_the_local_pools_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        code = main(["-q", "campaign", str(SMALL), "--out", str(tmp_path / "dask"), "--runs", str(RUNS),
                     "--scheduler", address])
        with distributed.Client(address) as client:  # the runs really went to the worker processes
            assert len(client.scheduler_info()["workers"]) == 2
    assert main(["-q", "campaign", str(SMALL), "--out", str(tmp_path / "pool"), "--runs", str(RUNS),
                 "--workers", "2"]) == code
    assert main(["-q", "campaign", str(SMALL), "--out", str(tmp_path / "serial"), "--runs", str(RUNS),
                 "--workers", "1"]) == code
    dask, pool, serial = (_records(tmp_path / d) for d in ("dask", "pool", "serial"))
    assert [r["index"] for r in dask] == list(range(RUNS))
    assert comparable(dask) == comparable(pool) == comparable(serial)
    s_dask, s_pool = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("dask", "pool"))
    for key in ("outcomes", "cam_count_distribution", "worst_runs", "failing_runs", "min_rn_separation_m"):
        assert s_dask[key] == s_pool[key]
    # the report is one self-contained page, and the worst runs replay alone as scenario files
    page = (tmp_path / "dask" / "report.html").read_text()
    assert page.count('src="data:image/png;base64,') == 4 and "<img" in page and "http" not in page
    assert len(list((tmp_path / "dask" / "report").glob("*.png"))) == 4
    for w in s_dask["worst_runs"]:
        assert main(["-q", "sim", "--check", str(tmp_path / "dask" / w["replay"])]) == 0
