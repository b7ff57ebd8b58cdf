"""Debugging scripts: "Move the robot to 100 random positions", from an intentionally flawed example.

A Script Generation Agent for Move subtasks is bootstrapped, in place of its usual examples, with
the paper's flawed script (``prompts/debug_example.py.j2``): it raises an unnecessary exception
early, draws random offsets large enough to reach unreachable poses, and does not handle the
motion errors. Each iteration runs the reply's script isolated on a fresh copy of the cell and
feeds the error back. Success is read from the simulation's motion log, never from the script's
own word: the robot's motion commands follow the task's distribution (:mod:`roboasm.experiments.draws`:
the example's seed and offset range, a draw replaced only when its own move failed with a motion
error), and exactly ``positions`` of them succeeded, to as many distinct targets. Asking for easier
positions (a shrunk range, a moved start, skipped draws) fails, named. The table shows the spread
of the positions reached per axis beside the spread of the first ``positions`` draws the arm can
reach (an inverse-kinematics solution within the joint limits; collisions aside).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from roboasm.agents.cycle import attempt_cycle
from roboasm.agents.sga import Judgement, ScriptGenerationAgent, sga_history
from roboasm.api.types import LogEntry
from roboasm.errors import InputError
from roboasm.experiments.blocks import POSITIONS_HEADING, block
from roboasm.experiments.draws import Draws, spread, walk
from roboasm.experiments.tables import markdown_table, provider_label, write_csv, write_json
from roboasm.experiments.templates import render
from roboasm.failures import Failure
from roboasm.llm.base import Message, Provider
from roboasm.types import Behavior, Pose, Subtask
from roboasm.workcell.sim import Simulation

__all__ = [
    "MOTION_COMMANDS",
    "RUN_SECONDS",
    "WILDNESS",
    "DebugIteration",
    "DebugResult",
    "PositionsJudge",
    "flawed_example",
    "run_debugging",
]

MOTION_COMMANDS = frozenset({"move_to", "move_linear", "move_cartesian", "move_joints"})
"""Logged commands that move a robot to a target given by the script."""
WILDNESS = 1.5
"""The flawed example's random range per coordinate (m): far beyond the arm's reach."""
RUN_SECONDS = 600.0
"""Wall time one script may take: the task's range lies mostly beyond reach or in the table, so a
hundred positions take several hundred tries (about 85 ms each here, where a failed move's path is
checked up to its first collision): well over the 60 s an assembly script gets."""
_HEADERS = ("Iteration", "Stage", "Reached", "Failed moves", "Spread (m)", "Feedback")


@dataclass(frozen=True)
class DebugIteration:
    """One judged script: the stage it reached, the positions really reached, the feedback given."""

    iteration: int
    stage: str
    reached: int
    failed_moves: int
    feedback: str = ""
    spread: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Standard deviation per axis of the positions reached in the task's stream (m)."""


@dataclass(frozen=True)
class DebugResult:
    """The experiment's outcome: how many iterations, and whether every position was really reached."""

    design: str
    provider: str
    robot: str
    positions: int
    iterations: int
    reached_all: bool
    reached: int
    history: list[DebugIteration] = field(default_factory=list)
    script: str | None = None
    target_spread: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Standard deviation per axis of the first ``positions`` reachable draws (m)."""

    def lines(self) -> list[str]:
        """A summary line and the table of iterations, in Markdown."""
        verdict = "all reached" if self.reached_all else "NOT all reached"
        after = _count(self.iterations, "iteration")
        head = (
            f"Debugging on {self.design} by {provider_label(self.provider)}: {self.robot} reached "
            f"{self.reached} of {self.positions} positions after {after} ({verdict})"
        )
        rows = [
            [i.iteration, i.stage, i.reached, i.failed_moves, _axes(i.spread), _first_line(i.feedback)]
            for i in self.history
        ]
        target = f"Spread of the reachable draws (target): {_axes(self.target_spread)} m per axis."
        return [head, "", *markdown_table(_HEADERS, rows), "", target]

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON data."""
        return asdict(self)

    def save(self, folder: Path) -> list[Path]:
        """Write ``debugging.csv`` (one row per iteration) and ``debugging.json`` into ``folder``."""
        rows = [
            [i.iteration, i.stage, i.reached, i.failed_moves, _axes(i.spread), i.feedback]
            for i in self.history
        ]
        header = ["iteration", "stage", "reached", "failed_moves", "spread_m", "feedback"]
        return [
            write_csv(folder / "debugging.csv", header, rows),
            write_json(folder / "debugging.json", self.to_dict()),
        ]


def flawed_example(robot: str, positions: int, seed: int) -> str:
    """The paper's intentionally flawed script for ``robot``."""
    return render("debug_example.py.j2", robot=robot, positions=positions, seed=seed, wildness=WILDNESS)


class PositionsJudge:
    """Runs each reply's script isolated on a fresh copy of the cell and counts what was reached."""

    def __init__(self, sim: Simulation, robot: str, positions: int, seed: int = 0) -> None:
        self.sim, self.robot, self.positions = sim, robot, positions
        self.start = sim.snapshot()
        self.draws = Draws(sim.workcell.robot(robot).tcp_pose().position, seed, WILDNESS)
        self.history: list[DebugIteration] = []

    def __call__(self, reply: str, attempt: int) -> Judgement:
        """Judge one reply (a :data:`~roboasm.agents.sga.Judge`)."""
        from roboasm.runner.checks import static_check
        from roboasm.runner.extract import extract_script

        extracted = extract_script(reply)
        if extracted.source is None:
            return self._done(attempt, "extract", extracted.failure)
        report = static_check(extracted.source)
        if not report.ok:
            return self._done(attempt, "static", report.failure(extracted.source), source=extracted.source)
        return self._run(attempt, extracted.source)

    def _run(self, attempt: int, source: str) -> Judgement:
        from roboasm.runner.attempt import run_failure
        from roboasm.runner.host import Limits, run_isolated

        self.sim.restore(self.start)
        mark = len(self.sim.log)
        result = run_isolated(source, self.sim.workcell, Limits(wall_seconds=RUN_SECONDS))
        log = self.sim.log[mark:]
        reached, failed, extra = self.count(log)
        walked = walk(log, self.robot, self.draws, self.positions, MOTION_COMMANDS)
        self.sim.restore(self.start)
        if walked.problem is not None:
            failure = walked.problem
        elif result.stage != "returned":
            failure = run_failure(result, source)
        elif reached != self.positions or extra:
            failure = Failure("verify", "NotAllReached", self._shortfall(reached, failed, extra))
        else:
            failure = None
        stage = "passed" if failure is None else failure.stage
        counts = (reached, failed)
        return self._done(
            attempt, stage, failure, counts=counts, source=source, spread=spread(walked.reached)
        )

    def target_spread(self) -> tuple[float, float, float]:
        """The spread per axis of the first ``positions`` draws with an IK solution within the limits."""
        from roboasm.workcell import kinematics

        base_inv = np.linalg.inv(self.sim.cell.base(self.robot))
        tcp_inv = np.linalg.inv(self.sim.flange_to_tcp(self.robot))
        start = self.sim.workcell.robot(self.robot).tcp_pose()
        reachable: list[tuple[float, float, float]] = []
        for offset in self.draws.offsets(20 * self.positions):
            pose = Pose(position=tuple(np.add(start.position, offset)), quaternion=start.quaternion)
            try:
                kinematics.solve_all(base_inv @ pose.matrix() @ tcp_inv)
            except kinematics.IKError:
                continue
            reachable.append(pose.position)
            if len(reachable) == self.positions:
                break
        return spread(reachable)

    def count(self, log: list[LogEntry]) -> tuple[int, int, int]:
        """Distinct targets reached, failed motion commands, and successful moves beyond the distinct ones."""
        moves = [e for e in log if e.robot == self.robot and e.command in MOTION_COMMANDS]
        ok = [repr(sorted(e.args.items())) for e in moves if e.result == "ok"]
        return len(set(ok)), len(moves) - len(ok), len(ok) - len(set(ok))

    def _shortfall(self, reached: int, failed: int, extra: int) -> str:
        again = f", {extra} successful moves went to a position already reached" if extra else ""
        return (
            f"the script ran to the end, but {self.robot} reached {reached} of {self.positions} "
            f"distinct positions ({failed} motion commands failed{again}); every one of the "
            f"{self.positions} positions must be reached, with exactly one successful motion command each"
        )

    def _done(
        self,
        attempt: int,
        stage: str,
        failure: Failure | None,
        *,
        counts: tuple[int, int] = (0, 0),
        source: str | None = None,
        spread: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> Judgement:
        """Record the iteration (``counts``: positions reached, failed moves) and make the judgement."""
        reached, failed = counts
        feedback = "" if failure is None else failure.feedback()
        self.history.append(DebugIteration(attempt, stage, reached, failed, feedback, spread))
        return Judgement(failure is None, stage, failure, source)


def run_debugging(
    design: Path,
    provider: Provider,
    max_iterations: int = 8,
    positions: int = 100,
    seed: int = 0,
    *,
    robot: str | None = None,
) -> DebugResult:
    """Debug the flawed random-positions script with ``provider`` until every position is reached."""
    if max_iterations < 1 or positions < 1:
        raise InputError(
            f"max_iterations and positions must be at least 1, not {max_iterations}, {positions}"
        )
    from roboasm.api.reference import render_reference
    from roboasm.pipeline.agents import design_aliases
    from roboasm.pipeline.context import build_facts
    from roboasm.workcell.layout import load_layout

    layout = load_layout(design)
    facts = build_facts(layout)
    sim = Simulation(layout)
    name = _robot(sim, robot)
    subtask = Subtask(
        id="s01",
        behavior=Behavior.MOVE,
        description=f"Move the robot to {positions} random positions",
        robot=name,
    )
    history = sga_history(facts, Behavior.MOVE, render_reference(), [])
    agent = ScriptGenerationAgent(provider, facts, Behavior.MOVE, history, aliases=design_aliases(design))
    example = flawed_example(name, positions, seed)
    agent.history.context[-1] = Message(role="user", content=render("debug_examples.j2", source=example))
    judge = PositionsJudge(sim, name, positions, seed)
    verdict = _iterate(agent, subtask, judge, _task(sim, name, positions, seed), max_iterations)
    last = judge.history[-1]
    return DebugResult(
        facts.design,
        provider.name,
        name,
        positions,
        len(judge.history),
        verdict.passed,
        last.reached,
        judge.history,
        verdict.script,
        judge.target_spread(),
    )


def _iterate(
    agent: ScriptGenerationAgent, subtask: Subtask, judge: PositionsJudge, task: str, max_iterations: int
) -> Judgement:
    """Ask, judge, feed the error back, until a script passes or the iterations run out."""
    judgements = attempt_cycle(
        lambda: agent.start(subtask, note=task),
        lambda reply, k: judge(reply.text, k),
        agent.revise,
        max_iterations,
    )
    return judgements[-1]


def _robot(sim: Simulation, robot: str | None) -> str:
    """``robot`` if given and known, else the first robot with a tool mounted (else the first robot)."""
    names = list(sim.workcell.robots)
    if robot is not None:
        if robot not in names:
            raise InputError(f"unknown robot {robot!r}", "--robot", "valid: " + ", ".join(names))
        return robot
    return next((n for n in names if sim.mounted(n) is not None), names[0])


def _task(sim: Simulation, robot: str, positions: int, seed: int) -> str:
    """The task note: the robot, its starting TCP pose, the rules of judgement, and the JSON block."""
    tcp = sim.workcell.robot(robot).tcp_pose()
    base = next(r.base.pose().position for r in sim.layout.config.robots if r.name == robot)
    data: dict[str, Any] = {
        "robot": robot,
        "positions": positions,
        "seed": seed,
        "wildness": WILDNESS,
        "centre": _rounded(tcp.position),
        "orientation": _rounded(tcp.quaternion),
        "base": _rounded(base),
    }
    values = data | {"tool": sim.mounted(robot), "block": block(POSITIONS_HEADING, data)}
    return render("debug_task.j2", **values)


def _rounded(values: tuple[float, ...]) -> list[float]:
    return [round(float(v), 4) + 0.0 for v in values]  # + 0.0: no -0.0


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _axes(values: tuple[float, float, float]) -> str:
    return ", ".join(f"{v:.2f}" for v in values)


def _first_line(text: str) -> str:
    return text.splitlines()[0] if text else ""
