"""The store survives kill -9: a campaign killed mid-way and resumed has every run exactly once,
with the same records as the runs computed alone."""
from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from visors_logic.campaign.executor import run_task
from visors_logic.campaign.model import load_campaign
from visors_logic.campaign.sampling import latent, scenario, values
from visors_logic.cli import main

from .conftest import HERE, REPO, SMALL, comparable

FLEET_SMALL = HERE / "campaigns" / "fleet_small.yaml"


def _rows(db) -> list[int]:
    if not db.exists():
        return []
    try:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
        try:
            return [i for (i,) in con.execute("SELECT idx FROM runs")]
        finally:
            con.close()
    except sqlite3.OperationalError:  # the table is not created yet
        return []


@pytest.mark.slow
@pytest.mark.parametrize("campaign_file", [SMALL, FLEET_SMALL], ids=["visors", "fleet"])
def test_kill_9_mid_campaign_then_resume_runs_each_run_exactly_once(tmp_path, campaign_file):
    small = load_campaign(campaign_file)
    out = tmp_path / "out"
    db = out / "results.sqlite"
    cmd = [sys.executable, "-m", "visors_logic.cli", "-q", "campaign", str(campaign_file), "--out", str(out),
           "--workers", "1"]
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 300
        while len(_rows(db)) < 3:  # some runs committed ...
            assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
            assert time.monotonic() < deadline, "no run finished in 300 s"
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)  # ... and others not: killed in the middle
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    before = _rows(db)
    assert 3 <= len(before) < small.runs, "the kill must land mid-campaign"
    assert not (out / "summary.json").exists()
    # a second start without --resume is refused (the store is not silently overwritten)
    assert main(["-q", "campaign", str(campaign_file), "--out", str(out), "--workers", "1"]) == 2
    code = main(["-q", "campaign", str(campaign_file), "--out", str(out), "--workers", "1", "--resume"])
    assert code in (0, 1)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs_total"] == summary["runs_done"] == small.runs
    assert summary["runs_this_invocation"] == small.runs - len(before)
    after = sorted(_rows(db))
    assert after == list(range(small.runs))  # every run once: the index is the primary key
    con = sqlite3.connect(db)
    records = [json.loads(r) for (r,) in con.execute("SELECT record FROM runs ORDER BY idx")]
    con.close()
    # each stored record, from either process, is what that run gives when computed alone
    alone = []
    for i in range(small.runs):
        u = latent(small, i)
        alone.append(run_task((str(small.spec_dir or ""), scenario(small, u, i), i,
                               {k: (v if isinstance(v, (bool, int, str)) else float(v))
                                for k, v in values(small, u).items()})))
    assert comparable(records) == comparable(json.loads(json.dumps(alone, default=float)))
    assert sum(summary["outcomes"].values()) == small.runs
    # resuming a finished campaign runs nothing more
    assert main(["-q", "campaign", str(campaign_file), "--out", str(out), "--resume"]) == code
    assert json.loads((out / "summary.json").read_text())["runs_this_invocation"] == 0
