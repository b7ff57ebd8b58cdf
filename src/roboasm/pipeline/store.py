"""The run store: one SQLite database (WAL) per run folder, written as the run happens.

Every write is its own committed transaction, so a run killed at any point (``kill -9`` included)
keeps every attempt and every verified subtask up to that moment; ``roboasm resume`` reads it back.
Tables: ``meta`` (settings, status, plan, initial state), ``steps`` (one row per subtask: status,
verified script, motion log, the cell state it left), ``attempts`` (one row per judged reply) and
``texts`` (each distinct message an attempt sent, once).
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from pydantic import TypeAdapter

from roboasm.api.types import LogEntry
from roboasm.errors import InputError
from roboasm.llm.base import Message
from roboasm.records import AttemptRecord, RunRecord, StepRecord
from roboasm.types import Subtask

__all__ = ["DB_NAME", "RunStore", "now"]

_LOG = TypeAdapter(list[LogEntry])
"""Motion logs to and from JSON (pydantic's serializer: the log is most of what a run stores)."""

DB_NAME = "run.db"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS steps (
    position INTEGER PRIMARY KEY, id TEXT NOT NULL UNIQUE, subtask TEXT NOT NULL,
    status TEXT NOT NULL, script TEXT, log TEXT, state_after TEXT, replaced INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE IF NOT EXISTS attempts (
    n INTEGER PRIMARY KEY AUTOINCREMENT, step TEXT NOT NULL, record TEXT NOT NULL, messages TEXT
);
CREATE INDEX IF NOT EXISTS attempts_by_step ON attempts (step);
CREATE TABLE IF NOT EXISTS texts (hash TEXT PRIMARY KEY, content TEXT NOT NULL);
"""
"""The attempts are counted per step before each subtask: without the index every count read the
whole table, prompts and all (a 100-part run: 452 counts, 1.9 s, growing with the square of the
parts); a run stored before the index gets it when opened.

An attempt's ``messages`` column lists ``[role, hash, [picture hashes]]`` into ``texts``: every attempt sends
the assembly information and the API reference again, so storing them per attempt grew with parts
x attempts (a 100-part run: 190 kB an attempt, a 150 MB database). A run stored before keeps its
messages inside ``record`` (``messages`` NULL), and reads back the same."""


def now() -> str:
    """The current time, ISO 8601 in UTC (seconds)."""
    return datetime.now(UTC).isoformat(timespec="seconds")


class RunStore:
    """Read and write one run's database."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self._db = sqlite3.connect(folder / DB_NAME, isolation_level=None, check_same_thread=False)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        _migrate(self._db)
        self._db.executescript(_SCHEMA)

    @classmethod
    def create(cls, folder: Path, meta: dict[str, Any]) -> RunStore:
        """A new run in ``folder`` (which must not hold one yet)."""
        if (folder / DB_NAME).exists():
            raise InputError(
                f"{folder} already holds a run", str(folder), "use roboasm resume, or another --out"
            )
        folder.mkdir(parents=True, exist_ok=True)
        store = cls(folder)
        for key, value in ({"created": now(), "status": "running"} | meta).items():
            store.set(key, value)
        return store

    @classmethod
    def open(cls, folder: Path) -> RunStore:
        """The run stored in ``folder``; a folder without one is a one-line error."""
        if not (folder / DB_NAME).is_file():
            raise InputError(
                f"no run in {folder}", str(folder), f"a run folder holds {DB_NAME}; see roboasm runs"
            )
        return cls(folder)

    def close(self) -> None:
        """Close the database."""
        self._db.close()

    def set(self, key: str, value: Any) -> None:
        """Store one setting (any JSON value)."""
        self._db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, json.dumps(value)))

    def get(self, key: str, default: Any = None) -> Any:
        """One setting, or ``default``."""
        row = self._db.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return default if row is None else json.loads(row[0])

    def save_plan(self, plan: Sequence[Subtask], attempts: int, history: dict[str, Any]) -> None:
        """The verified plan and the TDA's history; one pending row per subtask."""
        with self._db:
            self._db.execute("BEGIN")
            for position, subtask in enumerate(plan):
                self._db.execute(
                    "INSERT INTO steps (position, id, subtask, status) VALUES (?, ?, ?, 'pending')",
                    (position, subtask.id, subtask.model_dump_json()),
                )
            for key, value in (("plan_attempts", attempts), ("plan_history", history)):
                self._db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, json.dumps(value)))

    def add_attempt(self, record: AttemptRecord) -> None:
        """One judged reply; each distinct message text it sent is stored once for the whole run."""
        pairs = [[m.role, self._text(m.content), [self._text(b) for b in m.images]] for m in record.messages]
        body = record.model_copy(update={"messages": []}).model_dump_json()
        self._db.execute(
            "INSERT INTO attempts (step, record, messages) VALUES (?, ?, ?)",
            (record.step, body, json.dumps(pairs)),
        )

    def _text(self, content: str) -> str:
        key = hashlib.sha256(content.encode()).hexdigest()
        self._db.execute("INSERT OR IGNORE INTO texts VALUES (?, ?)", (key, content))
        return key

    def verify(
        self, position: int, script: str, log: Sequence[LogEntry], state: str, *, replaced: bool = False
    ) -> None:
        """Mark a subtask verified, with its script, motion log and the state it left."""
        entries = _LOG.dump_json(list(log)).decode()
        self._db.execute(
            "UPDATE steps SET status = 'verified', script = ?, log = ?, state_after = ?, replaced = ? "
            "WHERE position = ?",
            (script, entries, state, int(replaced), position),
        )

    def fail(self, position: int) -> None:
        """Mark a subtask failed (no attempt got it right)."""
        self._db.execute("UPDATE steps SET status = 'failed' WHERE position = ?", (position,))

    def attempt_count(self, step: str) -> int:
        """How many replies were judged for ``step`` (without loading the run)."""
        row = self._db.execute("SELECT COUNT(*) FROM attempts WHERE step = ?", (step,)).fetchone()
        return int(row[0])

    def reset_from(self, position: int) -> None:
        """Make this subtask and every later one pending again (a rollback or a replaced script)."""
        self._db.execute(
            "UPDATE steps SET status = 'pending', script = NULL, log = NULL, state_after = NULL, "
            "replaced = 0 WHERE position >= ?",
            (position,),
        )

    def load(self) -> RunRecord:
        """The whole run as stored."""
        meta = {k: json.loads(v) for k, v in self._db.execute("SELECT key, value FROM meta")}
        texts = dict(self._db.execute("SELECT hash, content FROM texts").fetchall())
        attempts: dict[str, list[AttemptRecord]] = {}
        for step, text, pairs in self._db.execute("SELECT step, record, messages FROM attempts ORDER BY n"):
            attempts.setdefault(step, []).append(_attempt(text, pairs, texts))
        steps = [_step(row, attempts) for row in self._db.execute("SELECT * FROM steps ORDER BY position")]
        known = set(RunRecord.model_fields) - {"plan", "steps"}
        return RunRecord(
            **{k: v for k, v in meta.items() if k in known},
            plan=[s.subtask for s in steps],
            steps=steps,
        )


def _migrate(db: sqlite3.Connection) -> None:
    """Give a run stored before the ``messages`` column that column (its rows keep NULL)."""
    columns = {row[1] for row in db.execute("PRAGMA table_info(attempts)")}
    if columns and "messages" not in columns:
        db.execute("ALTER TABLE attempts ADD COLUMN messages TEXT")


def _attempt(text: str, pairs: str | None, texts: dict[str, str]) -> AttemptRecord:
    record = AttemptRecord.model_validate_json(text)
    if pairs is None:
        return record
    messages = [
        Message(role=role, content=texts[key], images=tuple(texts[i] for i in images[0]) if images else ())
        for role, key, *images in json.loads(pairs)
    ]
    return record.model_copy(update={"messages": messages})


def _step(row: tuple[Any, ...], attempts: dict[str, list[AttemptRecord]]) -> StepRecord:
    position, step_id, subtask, status, script, log, state, replaced = row
    return StepRecord(
        subtask=Subtask.model_validate_json(subtask),
        position=position,
        status=status,
        script=script,
        attempts=attempts.get(step_id, []),
        log=_LOG.validate_json(log or "[]"),
        state_after=json.loads(state) if state else None,
        replaced=bool(replaced),
    )
