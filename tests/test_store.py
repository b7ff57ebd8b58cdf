"""The run store's SQLite schema: what a run's growth costs."""

from __future__ import annotations

import sqlite3
from pathlib import Path

from roboasm.pipeline.store import DB_NAME, RunStore
from roboasm.records import AttemptRecord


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
