"""DIR/study.sqlite: a study's identity, every unit's result as it is committed, and its tasks.

One transaction per finished task: its units (a sweep's points, a multi-start's starts, a Monte
Carlo's samples: index, status, the result as JSON, where Python's float repr round-trips every
double) and the task's row. --resume runs only the units not stored. The table of units is `points`
for every kind.
"""
from __future__ import annotations

import datetime
import json
import os
import sqlite3

FORMAT = "rotoropt-study 1"

SCHEMA = """
CREATE TABLE IF NOT EXISTS study (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS points (idx INTEGER PRIMARY KEY, status TEXT NOT NULL, result TEXT NOT NULL,
                                   run INTEGER NOT NULL, task INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS tasks (run INTEGER NOT NULL, task INTEGER NOT NULL, first INTEGER NOT NULL,
                                  count INTEGER NOT NULL, seconds REAL NOT NULL, worker TEXT NOT NULL,
                                  PRIMARY KEY (run, task));
CREATE TABLE IF NOT EXISTS runs (run INTEGER PRIMARY KEY, started TEXT NOT NULL, scheduler TEXT NOT NULL,
                                 todo INTEGER NOT NULL);
"""


class Store:
    def __init__(self, path: str):
        self.path = path
        self.db = sqlite3.connect(path, isolation_level=None)  # explicit transactions below
        self.db.execute("PRAGMA journal_mode=WAL")
        self.db.execute("PRAGMA synchronous=NORMAL")
        self.db.executescript(SCHEMA)

    def close(self):
        self.db.close()

    def runs(self) -> int:
        return self.db.execute("SELECT count(*) FROM runs").fetchone()[0]

    def remove(self):
        """Delete the (closed) database's files."""
        for suffix in ("", "-wal", "-shm"):
            if os.path.exists(self.path + suffix):
                os.remove(self.path + suffix)

    def identity(self) -> dict:
        return dict(self.db.execute("SELECT key, value FROM study"))

    def set_identity(self, identity: dict):
        with self._transaction():
            self.db.executemany("INSERT INTO study (key, value) VALUES (?, ?)", identity.items())

    def stored(self) -> set:
        return {i for (i,) in self.db.execute("SELECT idx FROM points")}

    def failed(self) -> int:
        return self.db.execute("SELECT count(*) FROM points WHERE status != 'ok'").fetchone()[0]

    def begin_run(self, scheduler: str, todo: int) -> int:
        with self._transaction():
            (last,) = self.db.execute("SELECT coalesce(max(run), 0) FROM runs").fetchone()
            now = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
            self.db.execute("INSERT INTO runs VALUES (?, ?, ?, ?)", (last + 1, now, scheduler, todo))
        return last + 1

    def commit_task(self, run: int, task: int, indices, results, seconds: float, worker: str):
        """The points of one finished task and the task itself, in one transaction."""
        with self._transaction():
            self.db.executemany(
                "INSERT INTO points (idx, status, result, run, task) VALUES (?, ?, ?, ?, ?)",
                [(i, r["status"], json.dumps(r), run, task) for i, r in zip(indices, results)])
            self.db.execute("INSERT INTO tasks VALUES (?, ?, ?, ?, ?, ?)",
                            (run, task, min(indices), len(indices), seconds, worker))

    def results(self) -> list:
        return [json.loads(r) for (r,) in self.db.execute("SELECT result FROM points ORDER BY idx")]

    class _Tx:
        def __init__(self, db):
            self.db = db

        def __enter__(self):
            self.db.execute("BEGIN IMMEDIATE")

        def __exit__(self, kind, value, tb):
            self.db.execute("COMMIT" if kind is None else "ROLLBACK")

    def _transaction(self):
        return Store._Tx(self.db)
