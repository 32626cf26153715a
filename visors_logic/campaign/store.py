"""The results store: ``DIR/results.sqlite``, one row per finished run, keyed by its index.

Why SQLite and not Parquet: a campaign's results arrive one run at a time from many workers and
must survive a ``kill -9`` at any instant. SQLite (in the standard library) commits each run in
its own transaction to a write-ahead log: a killed process loses at most the runs that had not
been committed, never a committed one, and never leaves a half-written row (the WAL is
replayed or discarded as a whole on the next open). Parquet files are written whole, so a
store of them would need one file per run (thousands of small files) or a rewrite per run.
With ``synchronous=NORMAL`` under WAL a commit survives the process dying (not a power cut,
which this store does not promise).

The primary key is the run index: ``--resume`` runs exactly the indices without a row, and a
second row for an index is refused by the database itself (exactly once). The ``meta`` table
holds the campaign's fingerprint so a store is resumed only with the campaign that wrote it.
"""
from __future__ import annotations

import json
import sqlite3
from pathlib import Path
from typing import Any

from ..errors import UsageError

FILE = "results.sqlite"


class Store:
    def __init__(self, directory: Path, fingerprint: str, runs_total: int, resume: bool):
        directory.mkdir(parents=True, exist_ok=True)
        self.path = directory / FILE
        existed = self.path.exists()
        if existed and not resume:
            raise UsageError(f"{directory} already holds a campaign's results ({self.path}); pass --resume "
                             "to finish it, or choose another --out")
        self.db = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=NORMAL")
        self.db.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
        self.db.execute("CREATE TABLE IF NOT EXISTS runs (idx INTEGER PRIMARY KEY, outcome TEXT NOT NULL, "
                        "record TEXT NOT NULL)")
        meta = dict(self.db.execute("SELECT key, value FROM meta").fetchall())
        if meta:
            if meta.get("fingerprint") != fingerprint:
                raise UsageError(f"{self.path} was written by a different campaign (or the campaign, its base "
                                 f"scenario or spec changed since: fingerprint {meta.get('fingerprint')} there, "
                                 f"{fingerprint} now); choose another --out")
        else:
            self.db.execute("BEGIN IMMEDIATE")
            self.db.executemany("INSERT INTO meta VALUES (?, ?)",
                                [("fingerprint", fingerprint), ("runs_total", str(runs_total))])
            self.db.execute("COMMIT")

    def done(self) -> set[int]:
        return {i for (i,) in self.db.execute("SELECT idx FROM runs")}

    def add(self, rec: dict[str, Any]) -> None:
        """Commit one finished run (its own transaction)."""
        text = json.dumps(rec, sort_keys=True, default=float)
        self.db.execute("BEGIN IMMEDIATE")
        try:
            self.db.execute("INSERT INTO runs VALUES (?, ?, ?)", (int(rec["index"]), rec["outcome"], text))
        except BaseException:
            self.db.execute("ROLLBACK")
            raise
        self.db.execute("COMMIT")

    def records(self) -> list[dict[str, Any]]:
        return [json.loads(text) for (text,) in self.db.execute("SELECT record FROM runs ORDER BY idx")]

    def count(self) -> int:
        return int(self.db.execute("SELECT COUNT(*) FROM runs").fetchone()[0])

    def close(self) -> None:
        self.db.close()
