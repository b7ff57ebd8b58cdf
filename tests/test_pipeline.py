"""The pipeline end to end: run, parallel, kill -9 and resume, replace, rollback, stop conditions.

The built-in planner (offline) and the fake server (the real OpenAI SDK) provide the replies;
the workcell, the isolated runner, the verifier and the SQLite store are all real.
"""

from __future__ import annotations

import json
import re
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from roboasm.cli import main
from roboasm.llm.base import Message
from roboasm.pipeline.budget import RunOptions
from roboasm.pipeline.jobs import RunOutcome, list_runs, replay_run, resume_run, start_run
from roboasm.pipeline.store import RunStore
from roboasm.planner import BuiltinPlanner
from roboasm.records import RunRecord

from .conftest import ROOT, TRUCK
from .fake_llm_server import FakeLLM, most_in_flight

PULLEY = ROOT / "examples" / "pulley_block"
TASK = "Assemble the pulley block"
FAST = RunOptions(pictures=False)
GATHER_WAIT = 90.0
"""How long a held request waits for the others to arrive (s): only a guard against hanging, well
under the provider's 120 s request timeout; a loaded machine took over 10 s."""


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
    assert len(list((out / "pictures").glob("s*.png"))) == 2 * len(plan)  # overview and close-up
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
    # and stays there, over the vise: no way around it reaches the work
"""


class _Model:
    """A model on the wire that answers like the built-in planner and numbers its replies.

    Every script it writes starts with ``# request N`` (N counts its requests from 0), and
    :attr:`requests` says, per N, which subtask was asked for (None: the plan) and whether the
    rollback note was in the question. With ``blocking``, s05's Release leaves its robot over the
    vise until it is told it was in the way. With ``gather``, the first ``gather`` script
    requests are each held until that many are in flight at once (:attr:`gathered` says if they were).
    """

    def __init__(self, *, blocking: bool = False, gather: int = 0) -> None:
        self.blocking, self.gather = blocking, gather
        self.server: FakeLLM | None = None
        self.requests: list[tuple[str | None, bool]] = []
        self.gathered: list[bool] = []
        self._lock = threading.Lock()

    def __call__(self, pairs: list[tuple[str, str]]) -> str:
        messages = [Message(role=r, content=t) for r, t in pairs]  # type: ignore[arg-type]
        user = [m.content for m in messages if m.role == "user"]
        task = next((u for u in user if "## Subtask (JSON)" in u), "")
        subtask = json.loads(task.split("```json\n")[1].split("\n```")[0]) if task else None
        with self._lock:
            number = len(self.requests)
            self.requests.append((subtask["id"] if subtask else None, "in the way" in task))
            hold = subtask is not None and len(self.gathered) < self.gather
            if hold:
                self.gathered.append(False)
                slot = len(self.gathered) - 1
        if hold:
            assert self.server is not None
            self.gathered[slot] = self.server.gather(self.gather, timeout=GATHER_WAIT)
        if self.blocking and subtask and subtask["id"] == "s05" and "in the way" not in task:
            text = f"```python\n{BLOCKING_RELEASE.format(robot=subtask['robot'])}```"
        else:
            cut = next(k for k, m in enumerate(messages) if m.content == task) if task else len(messages)
            text = BuiltinPlanner().complete(messages[: cut + 1]).text  # ignores feedback: never parks
        return text.replace("```python\n", f"```python\n# request {number}\n", 1)


def _tag(reply: str) -> int | None:
    """The request number a reply of :class:`_Model` carries."""
    found = re.search(r"^# request (\d+)$", reply, flags=re.M)
    return int(found.group(1)) if found else None


def _run_on_the_wire(model: _Model, out: Path, options: RunOptions) -> tuple[RunOutcome, FakeLLM]:
    with FakeLLM([model] * 300) as server:
        model.server = server
        outcome = start_run(PULLEY, TASK, f"openai-compatible:fake@{server.url}", out, options)
    return outcome, server


def test_parallel_requests_are_in_flight_at_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
    limits = FAST.model_copy(update={"max_calls": 7})
    model = _Model(gather=3)
    three, server = _run_on_the_wire(model, tmp_path / "three", limits.model_copy(update={"parallel": 3}))
    assert model.gathered == [True, True, True], "three script requests were never in flight at once"
    assert most_in_flight(server.log) == 3 and len(server.log) == 7
    one, alone = _run_on_the_wire(_Model(), tmp_path / "one", limits)
    assert most_in_flight(alone.log) == 1 and len(alone.log) == 7
    assert len(three.record.verified()) == len(one.record.verified()) == 6


def test_the_call_limit_holds_with_replies_prefetched(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
    options = FAST.model_copy(update={"max_calls": 6, "parallel": 3})
    outcome, server = _run_on_the_wire(_Model(), tmp_path / "r", options)
    record = outcome.record
    assert record.status == "stopped" and "model-call limit reached (6 of 6)" in record.stop_reason
    assert len(server.log) == 6, "a prefetched request went over the limit"
    assert len(record.verified()) == 5  # one call planned, five scripts verified, as without prefetching
    assert outcome.record.totals()["model_calls"] == 6


def test_a_subtask_blocked_by_an_earlier_one_rolls_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An early Release leaves its robot over the vise; the other robot's next motion fails; the Release
    is written again (told why) and the rest follows."""

    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
    outcome, _ = _run_on_the_wire(
        _Model(blocking=True), tmp_path / "r", FAST.model_copy(update={"max_attempts": 2})
    )
    record = outcome.record
    assert outcome.ok, record.stop_reason
    release = record.steps[4]
    assert release.subtask.id == "s05" and len(release.attempts) == 2
    assert "in the way" in json.dumps([m.model_dump() for m in release.attempts[-1].messages])
    blocked = [s for s in record.steps if any(not a.passed for a in s.attempts) and s.position > 4]
    assert blocked and "collision" in blocked[0].attempts[0].feedback


def test_a_rollback_under_parallel_uses_no_reply_fetched_before_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Replies prefetched for the steps after the rewritten one were asked without its new script in
    place: the rollback drops them, and every step after it is asked again."""
    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
    model = _Model(blocking=True)
    options = FAST.model_copy(update={"max_attempts": 2, "parallel": 3})
    outcome, _ = _run_on_the_wire(model, tmp_path / "r", options)
    record = outcome.record
    assert outcome.ok, record.stop_reason
    redo = next(n for n, (step, told) in enumerate(model.requests) if told)  # s05 written again
    assert model.requests[redo][0] == "s05"
    blocked = next(s for s in record.steps if s.position > 4 and any(not a.passed for a in s.attempts))
    # requests that arrived before the blocked step's second attempt was asked for were surely sent
    # before the rollback (later ones may come from either side of it: the pool sends them at once)
    second = [n for n, (step, _) in enumerate(model.requests) if step == blocked.subtask.id][1]
    before = {n: step for n, (step, _) in enumerate(model.requests[:second])}
    dropped = {
        n for n, step in before.items() if step is not None and _position(record, step) > blocked.position
    }
    assert dropped, "no reply was prefetched past the blocked step: nothing to drop"
    used = {
        _tag(a.reply): (s, a) for s in record.steps for a in s.attempts if a.model != "reused verified script"
    }
    assert not dropped & used.keys(), "a reply prefetched before the rollback was judged after it"
    # the blocked step fails twice before the rollback, then passes on a reply asked for after it (its
    # request can arrive before s05's new one: both are sent at once, so only the order of its own counts)
    tags = [_tag(a.reply) for a in blocked.attempts]
    assert [a.passed for a in blocked.attempts] == [False, False, True]
    assert all(t is not None and t < redo for t in tags[:2]), tags
    assert tags[2] is not None and tags[2] > max(t for t in tags[:2] if t is not None), tags


def _position(record: RunRecord, step: str) -> int:
    return next(s.position for s in record.steps if s.subtask.id == step)


@pytest.mark.parametrize("parallel", [1, 3])
def test_a_rollback_wastes_at_most_the_requests_fetched_ahead(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, parallel: int
) -> None:
    """Replies are asked for at most ``parallel`` subtasks ahead, and a rollback cancels what is
    still queued: the calls whose replies were never judged are at most the ones in flight then."""
    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
    model = _Model(blocking=True)
    options = FAST.model_copy(update={"max_attempts": 2, "parallel": parallel})
    outcome, _ = _run_on_the_wire(model, tmp_path / "r", options)
    assert outcome.ok, outcome.record.stop_reason
    judged = {_tag(a.reply) for s in outcome.record.steps for a in s.attempts} - {None}
    scripts = {n for n, (step, _) in enumerate(model.requests) if step is not None}
    rollbacks = sum(told for _, told in model.requests)
    assert rollbacks >= 1
    assert len(scripts - judged) <= (parallel + 1) * rollbacks


def test_a_replaced_step_and_the_steps_after_it_are_told_the_steps_before_them(tmp_path: Path) -> None:
    """A reused script that fails is written anew with the situation of the steps before it."""
    from roboasm.pipeline.budget import Budget, MeteredProvider
    from roboasm.pipeline.run import Pipeline
    from roboasm.workcell.layout import load_layout

    out = tmp_path / "r"
    assert start_run(PULLEY, TASK, "builtin", out, FAST).ok
    store = RunStore.open(out)
    record = store.load()
    pipeline = Pipeline(store, load_layout(PULLEY), MeteredProvider(BuiltinPlanner(), Budget(FAST)), FAST)
    step = record.steps[3]
    pipeline.replace(step.subtask.id, step.script or "")
    assert len(pipeline.jobs) == len(record.plan) - 3
    assert all(list(job.before) == record.plan[:k] for k, job in pipeline.jobs.items())


def test_with_vision_a_collision_goes_back_with_its_picture(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``--vision``: the retry after a collision carries the picture of it as an image part (a PNG
    of the cell); without it, no request carries a picture."""
    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
    options = FAST.model_copy(update={"max_attempts": 2, "vision": True})
    outcome, server = _run_on_the_wire(_Model(blocking=True), tmp_path / "seen", options)
    assert outcome.ok, outcome.record.stop_reason
    pictures = [
        part["image_url"]["url"]
        for request in server.log
        for m in request["body"]["messages"]
        if isinstance(m["content"], list)
        for part in m["content"]
        if part.get("type") == "image_url"
    ]
    assert pictures and all(p.startswith("data:image/png;base64,iVBORw0KGgo") for p in pictures)
    collided = next(
        a
        for s in outcome.record.steps
        for a in s.attempts
        if a.failure and a.failure["kind"] == "CollisionError"
    )
    retry = next(s for s in outcome.record.steps if collided in s.attempts).attempts[collided.attempt]
    assert [m.images for m in retry.messages if m.images], "the stored retry keeps the picture it sent"
    _, plain = _run_on_the_wire(
        _Model(blocking=True), tmp_path / "blind", options.model_copy(update={"vision": False})
    )
    assert not any(
        isinstance(m["content"], list) and any(p.get("type") == "image_url" for p in m["content"])
        for r in plain.log
        for m in r["body"]["messages"]
    )
