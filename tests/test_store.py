"""The run store's SQLite schema: what a run's growth costs."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from roboasm.llm.base import Message
from roboasm.pipeline.store import DB_NAME, RunStore
from roboasm.records import AttemptRecord
from roboasm.types import Subtask


def test_counting_a_steps_attempts_reads_the_index_not_the_stored_prompts(tmp_path: Path) -> None:
    """The count before each subtask is answered from the index on step (a scan of the whole table,
    prompts and all, made a run's store time grow with the square of its parts); an older run's
    database gets the index when it is opened."""
    store = RunStore.create(tmp_path, {"design": "d"})
    for k in range(3):
        store.add_attempt(
            AttemptRecord(step=f"s{k % 2:02d}", attempt=1 + k // 2, stage="passed", passed=True)
        )
    assert store.attempt_count("s00") == 2 and store.attempt_count("s01") == 1
    store.close()
    db = sqlite3.connect(tmp_path / DB_NAME)
    plan = " ".join(
        str(r) for r in db.execute("EXPLAIN QUERY PLAN SELECT COUNT(*) FROM attempts WHERE step = 's00'")
    )
    assert "USING COVERING INDEX attempts_by_step" in plan, plan
    db.execute("DROP INDEX attempts_by_step")
    db.commit()
    db.close()
    RunStore.open(tmp_path).close()
    db = sqlite3.connect(tmp_path / DB_NAME)
    names = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'index'")}
    assert "attempts_by_step" in names


def _sent(*texts: str) -> list[Message]:
    return [Message(role="system" if k == 0 else "user", content=t) for k, t in enumerate(texts)]


def test_a_message_every_attempt_sends_again_is_stored_once_and_read_back_in_place(
    tmp_path: Path,
) -> None:
    """The assembly information goes out with every attempt: the store keeps each distinct text
    once (it grew with parts x attempts), and each attempt reads back exactly what it sent."""
    facts = "# Assembly information\n" + "- part\n" * 2000
    meta = {"design": "d", "run_id": "r", "task": "t", "llm": "builtin"}
    store = RunStore.create(tmp_path, meta)
    plan = [
        Subtask(id=f"s{k:02d}", behavior="Home", description="home", robot="robot_left") for k in range(5)
    ]
    store.save_plan(plan, 1, {})
    sent = [_sent("rules", facts, f"subtask {k}") for k in range(5)]
    for k, messages in enumerate(sent):
        store.add_attempt(
            AttemptRecord(step=f"s{k:02d}", attempt=1, stage="passed", passed=True, messages=messages)
        )
    db = sqlite3.connect(tmp_path / DB_NAME)
    count, chars = db.execute("SELECT COUNT(*), SUM(LENGTH(content)) FROM texts").fetchone()
    assert count == 2 + 5 and chars < 2 * len(facts), (count, chars)
    assert db.execute("SELECT MAX(LENGTH(record)) FROM attempts").fetchone()[0] < 1000
    db.close()
    assert [s.attempts[0].messages for s in store.load().steps] == sent


def test_a_run_stored_before_the_texts_table_reads_back_its_messages(tmp_path: Path) -> None:
    """An older database, its messages inside each attempt's record and no ``messages`` column,
    is given the column when opened and reads back as it was stored."""
    old = AttemptRecord(step="s00", attempt=1, stage="passed", passed=True, messages=_sent("a", "b"))
    db = sqlite3.connect(tmp_path / DB_NAME)
    db.executescript(
        "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
        "CREATE TABLE steps (position INTEGER PRIMARY KEY, id TEXT NOT NULL UNIQUE, subtask TEXT NOT NULL,"
        " status TEXT NOT NULL, script TEXT, log TEXT, state_after TEXT,"
        " replaced INTEGER NOT NULL DEFAULT 0);"
        "CREATE TABLE attempts (n INTEGER PRIMARY KEY AUTOINCREMENT, step TEXT NOT NULL,"
        " record TEXT NOT NULL);"
    )
    db.execute("INSERT INTO attempts (step, record) VALUES (?, ?)", ("s00", old.model_dump_json()))
    for key, value in {"run_id": "r", "design": "d", "task": "t", "llm": "builtin"}.items():
        db.execute("INSERT INTO meta VALUES (?, ?)", (key, f'"{value}"'))
    step = Subtask(id="s00", behavior="Home", description="home", robot="robot_left")
    db.execute(
        "INSERT INTO steps (position, id, subtask, status) VALUES (0, 's00', ?, 'pending')",
        (step.model_dump_json(),),
    )
    db.commit()
    db.close()
    store = RunStore.open(tmp_path)
    store.add_attempt(old.model_copy(update={"attempt": 2}))
    assert [a.messages for a in store.load().steps[0].attempts] == [old.messages, old.messages]
