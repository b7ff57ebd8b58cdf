"""The paper's algorithm as the product's main loop: plan, then per subtask generate, run, verify.

The TDA's plan is verified first. Then, in plan order, each subtask's SGA writes a script that is
judged (static checks, isolated run against the state the verified subtasks before it left,
postconditions); its error goes back to it. Model calls go through
:class:`~roboasm.pipeline.requests.Requests`: the first reply of every subtask is requested ahead,
at most ``parallel`` calls in flight and the subtask being validated served first, so even with one
in flight the next reply is generated while a script is validated; validation still goes in order
against checkpointed states. A subtask that fails because an earlier script left a robot in its
way rolls the run back to that earlier subtask, which is written again with that feedback
(bounded). Every attempt and every verified subtask is written to the run store as it happens;
the run stops on any stop condition and says why.
"""

from __future__ import annotations

import base64
import dataclasses
import functools
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from dataclasses import dataclass, field

from roboasm.agents.aliases import Aliases
from roboasm.agents.cycle import attempt_cycle
from roboasm.agents.plans import plan_json
from roboasm.agents.sga import Judgement, ScriptGenerationAgent
from roboasm.agents.tda import TaskDecompositionAgent
from roboasm.api.types import LogEntry
from roboasm.errors import InputError
from roboasm.failures import Failure
from roboasm.llm.base import ProviderError, Reply
from roboasm.pipeline.agents import SGAFactory, plan_check, script_judge
from roboasm.pipeline.budget import MeteredProvider, RunOptions, StopConditionError
from roboasm.pipeline.context import build_facts
from roboasm.pipeline.plan import demonstration
from roboasm.pipeline.requests import Requests
from roboasm.pipeline.rollback import culprit_of, rollback_note
from roboasm.pipeline.store import RunStore, now
from roboasm.records import AttemptRecord, RunRecord
from roboasm.runner.checks import static_check
from roboasm.runner.extract import extract_script
from roboasm.types import Subtask
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation
from roboasm.workcell.state import CellState

__all__ = ["Pipeline", "Progress"]

Progress = Callable[[str], None]
"""Receives one line per event (plan verified, subtask verified or failed, rollback)."""


@dataclass
class _Job:
    """One subtask's SGA and its next reply (maybe still being generated)."""

    agent: ScriptGenerationAgent
    before: Sequence[Subtask]
    """The plan's earlier subtasks (where each robot stands when this one starts)."""
    reply: Future[tuple[Reply, float]] | None = None
    reuse: str | None = None
    manual: bool = False
    note: str = ""
    attempts: list[Judgement] = field(default_factory=list)


def _timed(call: Callable[[], Reply]) -> tuple[Reply, float]:
    start = time.monotonic()
    reply = call()
    return reply, time.monotonic() - start


def _start(job: _Job, subtask: Subtask) -> tuple[Reply, float]:
    return _prechecked(_timed(lambda: job.agent.start(subtask, job.note, job.before)))


def _prechecked(timed: tuple[Reply, float]) -> tuple[Reply, float]:
    """The reply, its script's static check already done (remembered for the judge), on the thread
    that waited for it rather than on the validation path."""
    source = extract_script(timed[0].text).source
    if source is not None:
        static_check(source)
    return timed


class Pipeline:
    """Runs (or resumes) the run stored in ``store`` to its end or to a stop condition."""

    def __init__(
        self,
        store: RunStore,
        layout: Layout,
        provider: MeteredProvider,
        options: RunOptions,
        *,
        aliases: Aliases | None = None,
        progress: Progress | None = None,
    ) -> None:
        self.store, self.layout, self.provider, self.options = store, layout, provider, options
        self.aliases, self.say = aliases, progress or (lambda line: None)
        self.facts = build_facts(layout)
        self.make_sga = SGAFactory(provider, self.facts, aliases)
        self.jobs: dict[int, _Job] = {}
        self.plan: list[Subtask] = []
        self.requests = Requests(options.parallel)

    def run(self) -> RunRecord:
        """Plan if needed, then validate every subtask in order; the stored record at the end."""
        self.store.set("status", "running")
        try:
            plan = self.store.load().plan or self._decompose()
            self.plan = plan
            self._validate(plan)
            self._finish("verified", "")
        except (StopConditionError, ProviderError) as exc:
            self._finish("stopped", str(exc))
        finally:
            self.requests.close()
        return self.store.load()

    def _finish(self, status: str, reason: str) -> None:
        self.store.set("status", status)
        self.store.set("stop_reason", reason)
        self.store.set("finished", now())

    # --- the plan ----------------------------------------------------------------------------
    def _decompose(self) -> list[Subtask]:
        agent = TaskDecompositionAgent(self.provider, self.facts, demonstration(), self.aliases)
        check = plan_check(self.layout.assembly, self.layout.config)
        task = str(self.store.get("task"))
        result = agent.decompose(task, check, self.options.max_plan_attempts)
        history = {
            g: [m.model_dump() for m in getattr(result.history, g)] for g in ("system", "context", "runtime")
        }
        if result.plan is None:
            self.store.set("plan_attempts", result.attempts)
            self.store.set("plan_history", history)
            problems = "; ".join(result.problems[:3])
            raise StopConditionError(f"no verified plan after {result.attempts} attempts: {problems}")
        self.store.save_plan(result.plan, result.attempts, history)
        (self.store.folder / "plan.json").write_text(plan_json(result.plan) + "\n", encoding="utf-8")
        self.say(f"plan verified: {len(result.plan)} subtasks after {result.attempts} attempt(s)")
        return result.plan

    # --- the subtasks ------------------------------------------------------------------------
    def _validate(self, plan: list[Subtask]) -> None:
        record = self.store.load()
        position = next((s.position for s in record.steps if s.status != "verified"), len(plan))
        self._prefetch(plan, position)  # the model works while the cell is built
        sim = Simulation(self.layout, self._state_before(record, position))
        if record.initial_state is None:
            self.store.set("initial_state", sim.snapshot().model_dump(mode="json"))
        rollbacks = 0
        while position < len(plan):
            self._prefetch(plan, position)
            failure = self._settle(plan[position], position, sim)
            if failure is None:
                position += 1
                continue
            culprit = culprit_of(self.store.load(), position, failure, sim)
            if culprit is None or rollbacks >= self.options.max_rollbacks:
                self.store.fail(position)
                step = plan[position]
                raise StopConditionError(
                    f"{step.id} ({step.behavior.value}) failed after {self.options.max_attempts} attempts: "
                    f"{failure.feedback().splitlines()[0]}"
                )
            rollbacks += 1
            position = self._roll_back(plan, culprit, position, failure, sim)

    def _state_before(self, record: RunRecord, position: int) -> CellState | None:
        if position > 0 and record.steps[position - 1].state_after is not None:
            return CellState.model_validate(record.steps[position - 1].state_after)
        return CellState.model_validate(record.initial_state) if record.initial_state else None

    def _job(self, subtask: Subtask, position: int) -> _Job:
        if position not in self.jobs:
            agent = self.make_sga(subtask.behavior)
            self.jobs[position] = _Job(agent, self.plan[:position])
        return self.jobs[position]

    def _prefetch(self, plan: list[Subtask], position: int) -> None:
        """The first replies of this subtask and of the next ``parallel`` pending ones are requested
        now (served after the current one): the model never waits for validation, and a run that
        stops has spent at most that many calls ahead."""
        for k in range(position, min(len(plan), position + 1 + self.options.parallel)):
            job = self._job(plan[k], k)
            if job.reply is None and job.reuse is None:
                job.reply = self.requests.submit(k, functools.partial(_start, job, plan[k]))

    def _first(self, job: _Job, subtask: Subtask, position: int) -> tuple[Reply, float]:
        if job.reuse is not None:
            return Reply(text=f"```python\n{job.reuse}```\n", model="reused verified script"), 0.0
        if job.reply is None:
            job.reply = self.requests.submit(position, functools.partial(_start, job, subtask))
        return job.reply.result()

    def _settle(self, subtask: Subtask, position: int, sim: Simulation) -> Failure | None:
        """Judge replies for one subtask until one passes (None) or attempts run out (the failure)."""
        job = self._job(subtask, position)
        judge = script_judge(subtask, sim, self.store.folder / "attempts")

        def judged(timed: tuple[Reply, float], attempt: int) -> Judgement:
            reply, seconds = timed
            mark, start = len(sim.log), time.monotonic()
            verdict = self._seen(judge(reply.text, attempt), sim)
            log = [] if verdict.passed else sim.log[mark:]
            self._record(
                job,
                subtask,
                attempt,
                reply,
                verdict,
                seconds=seconds,
                judged=time.monotonic() - start,
                log=log,
            )
            if verdict.passed:
                self._verified(job, subtask, verdict, position=position, attempt=attempt, sim=sim, mark=mark)
            else:
                self.say(
                    f"{subtask.id} {subtask.behavior.value}: attempt {attempt} failed at {verdict.stage}"
                )
            return verdict

        def again(attempt: int, verdict: Judgement) -> tuple[Reply, float]:
            if job.manual:
                raise StopConditionError(
                    f"the script put in place for {subtask.id} fails: {verdict.feedback}"
                )
            return self.requests.submit(position, lambda: self._next(job, subtask, attempt, verdict)).result()

        done = self.store.attempt_count(subtask.id)
        cycle = attempt_cycle(
            lambda: self._first(job, subtask, position),
            judged,
            again,
            self.options.max_attempts,
            start=done + 1,
        )
        last = cycle[-1]
        assert last.passed or last.failure is not None, "a failed attempt always has its failure"
        return None if last.passed else last.failure

    def _verified(
        self,
        job: _Job,
        subtask: Subtask,
        verdict: Judgement,
        *,
        position: int,
        attempt: int,
        sim: Simulation,
        mark: int,
    ) -> None:
        """Store the verified script, the motion log from ``mark`` and the state it left."""
        assert verdict.script is not None, "a verified attempt has its script"
        state = sim.snapshot().to_json()
        self.store.verify(position, verdict.script, sim.log[mark:], state, replaced=job.reuse is not None)
        spent = f"{self.provider.budget.calls} calls, {self.provider.budget.tokens} tokens so far"
        self.say(f"{subtask.id} {subtask.behavior.value}: verified (attempt {attempt}; {spent})")
        del self.jobs[position]

    def _seen(self, verdict: Judgement, sim: Simulation) -> Judgement:
        """With ``--vision``, a collision's verdict carries its picture, from the state the subtask
        started in (the simulation's, as a failed attempt leaves it)."""
        if not self.options.vision or verdict.failure is None:
            return verdict
        from roboasm.export.pictures import PictureError, collision_png

        try:
            png = collision_png(sim.layout, sim.snapshot(), dict(verdict.failure.fields))
        except PictureError:
            return verdict
        return (
            verdict if png is None else dataclasses.replace(verdict, picture=base64.b64encode(png).decode())
        )

    def _next(self, job: _Job, subtask: Subtask, attempt: int, verdict: Judgement) -> tuple[Reply, float]:
        """The reply after a failed one: the SGA revises, or writes anew if a reused script failed."""
        if job.reuse is None:
            return _prechecked(_timed(lambda: job.agent.revise(attempt, verdict)))
        job.reuse = None
        assert verdict.failure is not None
        note = f"A script that worked before now fails:\n{verdict.feedback}\n{verdict.failure.block()}"
        return _prechecked(_timed(lambda: job.agent.start(subtask, note, job.before)))

    def _record(
        self,
        job: _Job,
        subtask: Subtask,
        attempt: int,
        reply: Reply,
        verdict: Judgement,
        *,
        seconds: float,
        judged: float,
        log: Sequence[LogEntry] = (),
    ) -> None:
        self.store.add_attempt(
            AttemptRecord(
                step=subtask.id,
                attempt=attempt,
                stage=verdict.stage,
                passed=verdict.passed,
                feedback=verdict.feedback,
                failure=None if verdict.failure is None else verdict.failure.data(),
                reply=reply.text,
                script=verdict.script,
                messages=list(job.agent.history.messages()) if job.reuse is None else [],
                model=reply.model,
                input_tokens=reply.usage.input_tokens,
                output_tokens=reply.usage.output_tokens,
                cached_tokens=reply.usage.cached_tokens,
                cost_usd=reply.usage.cost_usd,
                model_seconds=round(seconds, 4),
                judge_seconds=round(judged, 4),
                created=now(),
                log=list(log),
            )
        )

    def replace(self, step: str, script: str) -> None:
        """Put a hand-edited script in place of ``step``'s; it and every later step are validated again."""
        record = self.store.load()
        position = next((s.position for s in record.steps if s.subtask.id == step), None)
        if position is None:
            ids = ", ".join(s.subtask.id for s in record.steps)
            raise InputError(f"no step {step!r} in this run", "--replace", f"steps: {ids}")
        kept = {s.position: s.script for s in record.steps[position + 1 :] if s.script}
        self.store.reset_from(position)
        self.plan = record.plan  # each job is told the steps before it
        job = self._job(record.plan[position], position)
        job.reuse, job.manual = script, True
        for k, text in kept.items():
            self._job(record.plan[k], k).reuse = text
        self.say(f"{step}: the given script replaces the verified one; validating it and every later step")

    def _roll_back(
        self, plan: list[Subtask], culprit: int, position: int, failure: Failure, sim: Simulation
    ) -> int:
        """Back to the state before ``culprit``, which is written again; later steps reuse their scripts."""
        record = self.store.load()
        kept = {s.position: s.script for s in record.steps[culprit + 1 : position] if s.script}
        self.store.reset_from(culprit)
        before = self._state_before(self.store.load(), culprit)
        sim.restore(before if before is not None else Simulation(self.layout).snapshot())
        for k in range(culprit, len(plan)):
            dropped = self.jobs.pop(k, None)
            if dropped is not None and dropped.reply is not None:
                dropped.reply.cancel()  # a request still queued is never sent
        self._job(plan[culprit], culprit).note = rollback_note(plan[culprit], plan[position], failure)
        for k, script in kept.items():
            self._job(plan[k], k).reuse = script
        failed, redo = plan[position].id, plan[culprit].id
        self.say(f"rollback: {failed} failed because of {redo}; writing {redo} again")
        return culprit
