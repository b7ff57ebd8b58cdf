"""The pipeline end to end: run, parallel, kill -9 and resume, replace, rollback, stop conditions.

The built-in planner (offline) and the fake server (the real OpenAI SDK) provide the replies;
the workcell, the isolated runner, the verifier and the SQLite store are all real.
"""

from __future__ import annotations

import json
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from roboasm.cli import main
from roboasm.llm.base import Message
from roboasm.pipeline.budget import RunOptions
from roboasm.pipeline.jobs import list_runs, replay_run, resume_run, start_run
from roboasm.pipeline.store import RunStore
from roboasm.planner import BuiltinPlanner

from .conftest import ROOT, TRUCK
from .fake_llm_server import FakeLLM

PULLEY = ROOT / "examples" / "pulley_block"
TASK = "Assemble the pulley block"
FAST = RunOptions(pictures=False)


def _verified(folder: Path) -> dict[str, str]:
    store = RunStore.open(folder)
    record = store.load()
    store.close()
    return {s.subtask.id: s.script or "" for s in record.verified()}


def test_the_truck_runs_offline_to_a_verified_program(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "truck"
    with pytest.raises(SystemExit) as done:
        main(["run", str(TRUCK), "--task", "Assemble the skateboard truck", "--out", str(out)])
    err = capsys.readouterr().err
    assert done.value.code == 0, err
    assert "not a language model" in err and "final assembly: as designed" in err
    assert f"report: {out / 'report.html'}" in err
    plan = json.loads((out / "plan.json").read_text())
    scripts = sorted((out / "scripts").glob("s*.py"))
    assert len(scripts) == len(plan) >= 40
    compile((out / "program.py").read_text(), "program.py", "exec")
    assert len(list((out / "pictures").glob("s*.png"))) == len(plan)
    assert replay_run(out).ok


def test_parallel_and_sequential_runs_agree(tmp_path: Path) -> None:
    one = start_run(PULLEY, TASK, "builtin", tmp_path / "one", FAST)
    three = start_run(PULLEY, TASK, "builtin", tmp_path / "three", FAST.model_copy(update={"parallel": 3}))
    assert one.ok and three.ok
    assert _verified(tmp_path / "one") == _verified(tmp_path / "three")
    assert one.record.steps[-1].state_after == three.record.steps[-1].state_after


def test_a_killed_run_resumes_without_redoing_a_verified_subtask(tmp_path: Path) -> None:
    out = tmp_path / "killed"
    command = [
        sys.executable,
        "-m",
        "roboasm.cli",
        "run",
        str(TRUCK),
        "--task",
        "Assemble it",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen([*command, "--no-pictures"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_for_verified(out, 8, proc)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    before = _verified(out)
    attempts = _attempt_rows(out)
    assert 8 <= len(before) < 51
    outcome = resume_run(out)
    assert outcome.ok, outcome.record.stop_reason
    after = _verified(out)
    assert {k: after[k] for k in before} == before
    rows = _attempt_rows(out)
    assert all(rows[step] == attempts[step] for step in before)  # nothing verified was tried again


def _wait_for_verified(out: Path, count: int, proc: subprocess.Popen[bytes]) -> None:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "run.db").exists():
            with sqlite3.connect(f"file:{out / 'run.db'}?mode=ro", uri=True) as db:
                try:
                    done = db.execute("SELECT count(*) FROM steps WHERE status = 'verified'").fetchone()[0]
                except sqlite3.OperationalError:
                    done = 0
            if done >= count:
                return
        time.sleep(0.05)
    raise AssertionError("the run did not get far enough to be killed")


def _attempt_rows(out: Path) -> dict[str, int]:
    with sqlite3.connect(out / "run.db") as db:
        return dict(db.execute("SELECT step, count(*) FROM attempts GROUP BY step").fetchall())


def test_replace_a_step_and_revalidate_the_rest(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert start_run(PULLEY, TASK, "builtin", out, FAST).ok
    record = RunStore.open(out).load()
    step = next(s for s in record.steps if s.subtask.behavior.value == "Release")
    edited = tmp_path / "mine.py"
    edited.write_text("# checked by hand\n" + (step.script or ""))
    outcome = resume_run(out, replace={step.subtask.id: edited})
    assert outcome.ok
    again = RunStore.open(out).load()
    assert again.steps[step.position].replaced and again.steps[step.position].script == edited.read_text()
    assert all(s.status == "verified" for s in again.steps)
    wrong = tmp_path / "wrong.py"
    wrong.write_text("def main(workcell):\n    pass\n")
    with pytest.raises(SystemExit) as stop:
        main(["resume", str(out), "--replace", f"{step.subtask.id}={wrong}"])
    assert stop.value.code == 1
    assert f"the script put in place for {step.subtask.id} fails" in capsys.readouterr().err


def test_limits_stop_the_run_and_resume_finishes_it(tmp_path: Path) -> None:
    out = tmp_path / "run"
    stopped = start_run(PULLEY, TASK, "builtin", out, FAST.model_copy(update={"max_calls": 6}))
    assert (
        stopped.record.status == "stopped"
        and "model-call limit reached (6 of 6)" in stopped.record.stop_reason
    )
    assert len(stopped.record.verified()) == 5  # one call planned, five scripts verified
    assert any("stopped" in line for line in stopped.lines()) and stopped.outputs.report is not None
    again = resume_run(out)  # the stored limit holds again: six more calls
    assert again.record.status == "stopped" and len(again.record.verified()) == 11
    assert resume_run(out, limits={"max_calls": 100}).ok
    assert [line.split()[1] for line in list_runs(tmp_path)] == ["verified"]


def test_a_failing_provider_stops_the_run_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with FakeLLM([500] * 8) as server, pytest.raises(SystemExit) as stop:
        main(
            [
                "run",
                str(PULLEY),
                "--task",
                TASK,
                "--llm",
                f"openai-compatible:m@{server.url}",
                "--out",
                str(tmp_path / "r"),
                "--no-pictures",
            ]
        )
    err = capsys.readouterr().err
    assert stop.value.code == 1 and "Traceback" not in err
    assert "run r: stopped (" in err and "InternalServerError" in err


BLOCKING_RELEASE = """from roboasm.api import Pose, Workcell


def main(workcell: Workcell) -> None:
    arm = workcell.robot({robot!r})
    arm.gripper.release()
    arm.move_linear(Pose.from_matrix(arm.tcp_pose().matrix() @ Pose(position=(0.0, 0.0, -0.1)).matrix()))
    arm.home()
    joints = list(arm.joints())
    joints[0] += {turn}  # leaves the robot turned over the work area
    arm.move_joints(joints)
"""


def test_a_subtask_blocked_by_an_earlier_one_rolls_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An early Release leaves its robot over the work; the other robot's next motion fails; the Release
    is written again (told why) and the rest follows."""

    def model(pairs: list[tuple[str, str]]) -> str:
        messages = [Message(role=r, content=t) for r, t in pairs]  # type: ignore[arg-type]
        user = [m.content for m in messages if m.role == "user"]
        task = next((u for u in user if "## Subtask (JSON)" in u), "")
        if '"behavior":"Release"' in task and '"id":"s05"' in task and "in the way" not in task:
            robot = json.loads(task.split("```json\n")[1].split("\n```")[0])["robot"]
            return f"```python\n{BLOCKING_RELEASE.format(robot=robot, turn=-1.2)}```"
        cut = next(k for k, m in enumerate(messages) if task and m.content == task) if task else len(messages)
        return BuiltinPlanner().complete(messages[: cut + 1]).text  # ignores feedback: never parks

    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
    with FakeLLM([model] * 200) as server:
        outcome = start_run(
            PULLEY,
            TASK,
            f"openai-compatible:fake@{server.url}",
            tmp_path / "r",
            FAST.model_copy(update={"max_attempts": 2}),
        )
    record = outcome.record
    assert outcome.ok, record.stop_reason
    release = record.steps[4]
    assert release.subtask.id == "s05" and len(release.attempts) == 2
    assert "in the way" in json.dumps([m.model_dump() for m in release.attempts[-1].messages])
    blocked = [s for s in record.steps if any(not a.passed for a in s.attempts) and s.position > 4]
    assert blocked and "collision" in blocked[0].attempts[0].feedback
