"""Robotic assembly: the paper's three steps on the truck, each scripted by an SGA and run in order.

The paper's steps are *Pick Kingpin Bolt*, *Place Kingpin Bolt on Baseplate* and *Insert Part on
Kingpin Bolt*. In our design the kingpin is the base part: it stands on its head in the fixture
and the baseplate comes down over it. Our plan convention has one behavior per subtask, so each
paper step is the group of subtasks of the built-in decomposition
(:func:`roboasm.planner.decompose.decompose`, the plan a TDA would verify) that does it:

1. *Pick Kingpin Bolt*: ChangeTool (mount the kingpin gripper), Pick the base part;
2. *Place Kingpin Bolt on Baseplate*: Move it to its approach frame, Place it in the fixture,
   Release, Clamp;
3. *Insert Part on Kingpin Bolt*: ChangeTool, Pick the next part (the baseplate), Move it to its
   approach frame, Insert it onto the base part, Release.

Every subtask gets a fresh SGA (:func:`~roboasm.pipeline.agents.make_sga`) and is judged by
:func:`~roboasm.pipeline.agents.script_judge` (extraction, static checks, isolated run,
verification) on one simulation, after the one before; the first subtask that no attempt gets
right stops the experiment, and the later ones are reported as not run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from roboasm.errors import InputError
from roboasm.experiments.tables import markdown_table, provider_label, write_csv, write_json
from roboasm.facts import CellFacts
from roboasm.llm.base import Provider
from roboasm.types import Behavior, Subtask

if TYPE_CHECKING:
    from roboasm.agents.aliases import Aliases
    from roboasm.workcell.sim import Simulation

__all__ = [
    "PAPER_STEPS",
    "AssemblyOutcomes",
    "StepOutcome",
    "SubtaskOutcome",
    "experiment_plan",
    "run_assembly_experiment",
]

PAPER_STEPS = ("Pick Kingpin Bolt", "Place Kingpin Bolt on Baseplate", "Insert Part on Kingpin Bolt")
"""The paper's three steps, in order."""
_HEADERS = ("Step (paper)", "Our subtasks", "Success", "Attempts")


@dataclass(frozen=True)
class SubtaskOutcome:
    """One subtask: whether a script was verified, after how many attempts, and the last feedback."""

    id: str
    behavior: str
    description: str
    ran: bool
    passed: bool
    attempts: int
    stage: str = ""
    feedback: str = ""
    script: str | None = None


@dataclass(frozen=True)
class StepOutcome:
    """One of the paper's steps: its subtasks, and whether all of them were verified."""

    step: str
    description: str
    subtasks: tuple[SubtaskOutcome, ...]

    @property
    def passed(self) -> bool:
        """Every subtask of the step was verified."""
        return all(s.passed for s in self.subtasks)

    @property
    def attempts(self) -> int:
        """Replies judged over the step's subtasks."""
        return sum(s.attempts for s in self.subtasks)

    def cells(self) -> list[object]:
        """The row of the table."""
        behaviors = ", ".join(s.behavior for s in self.subtasks)
        return [self.step, behaviors, "yes" if self.passed else "no", self.attempts]


class AssemblyOutcomes(list[StepOutcome]):
    """The experiment's result: the paper's steps in order, with ``lines()`` and ``save()``."""

    def __init__(self, steps: list[StepOutcome], design: str, provider: str) -> None:
        super().__init__(steps)
        self.design, self.provider = design, provider

    def lines(self) -> list[str]:
        """A summary line and the table of steps, in Markdown."""
        done = sum(s.passed for s in self)
        who = provider_label(self.provider)
        head = f"Assembly steps on {self.design} by {who}: {done} of {len(self)} succeeded"
        return [head, "", *markdown_table(_HEADERS, [s.cells() for s in self])]

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON data."""
        steps = [asdict(s) | {"passed": s.passed, "attempts": s.attempts} for s in self]
        return {"design": self.design, "provider": self.provider, "steps": steps}

    def save(self, folder: Path) -> list[Path]:
        """Write ``assembly.csv`` (one row per subtask) and ``assembly.json`` into ``folder``."""
        headers = ["step", "subtask", "behavior", "description", "ran", "passed", "attempts", "stage"]
        rows = [
            [step.step, s.id, s.behavior, s.description, s.ran, s.passed, s.attempts, s.stage]
            for step in self
            for s in step.subtasks
        ]
        return [
            write_csv(folder / "assembly.csv", headers, rows),
            write_json(folder / "assembly.json", self.to_dict()),
        ]


def experiment_plan(facts: CellFacts) -> list[tuple[str, str, list[Subtask]]]:
    """The paper's steps as (paper title, our description, subtasks) from the built-in decomposition."""
    from roboasm.planner.decompose import decompose, numbered

    if len(facts.parts) < 2 or facts.parts[1].host != facts.base_part:
        raise InputError(
            "the assembly experiment needs a second part that goes onto the base part", facts.design
        )
    base, second = facts.part(facts.base_part), facts.parts[1]
    steps = decompose(facts)
    plan = [Subtask.model_validate(d) for d in numbered(steps)]
    pick = _index(plan, Behavior.PICK, base.id)
    clamp = _index(plan, Behavior.CLAMP, base.id)
    release = _index(plan, Behavior.RELEASE, second.id)
    return [
        (PAPER_STEPS[0], f"pick the {base.description} ({base.id})", plan[: pick + 1]),
        (
            PAPER_STEPS[1],
            f"place the {base.description} in the fixture and clamp it",
            plan[pick + 1 : clamp + 1],
        ),
        (
            PAPER_STEPS[2],
            f"insert the {second.description} ({second.id}) onto it",
            plan[clamp + 1 : release + 1],
        ),
    ]


def _index(plan: list[Subtask], behavior: Behavior, part: str) -> int:
    """Where the first ``behavior`` subtask of ``part`` is in ``plan``."""
    for k, subtask in enumerate(plan):
        if subtask.behavior == behavior and subtask.part == part:
            return k
    raise InputError(f"the built-in plan has no {behavior.value} of {part}")


def run_assembly_experiment(design: Path, provider: Provider, max_attempts: int = 5) -> AssemblyOutcomes:
    """Script and run the paper's three steps of ``design`` in order, with ``provider`` as the SGAs' model."""
    if max_attempts < 1:
        raise InputError(f"max_attempts must be at least 1, not {max_attempts}")
    from roboasm.pipeline.agents import design_aliases
    from roboasm.pipeline.context import build_facts
    from roboasm.workcell.layout import load_layout
    from roboasm.workcell.sim import Simulation

    layout = load_layout(design)
    facts = build_facts(layout)
    runner = _Runner(provider, facts, Simulation(layout), design_aliases(design), max_attempts)
    steps = [
        StepOutcome(title, text, runner.group(subtasks)) for title, text, subtasks in experiment_plan(facts)
    ]
    return AssemblyOutcomes(steps, facts.design, provider.name)


class _Runner:
    """Runs subtasks in order on one simulation; after a failure the rest are not run."""

    def __init__(
        self, provider: Provider, facts: CellFacts, sim: Simulation, aliases: Aliases, max_attempts: int
    ) -> None:
        self.provider, self.facts, self.sim = provider, facts, sim
        self.aliases, self.max_attempts = aliases, max_attempts
        self.failed = False
        self.done: list[Subtask] = []

    def group(self, subtasks: list[Subtask]) -> tuple[SubtaskOutcome, ...]:
        """The outcomes of one step's subtasks."""
        return tuple(self.one(s) for s in subtasks)

    def one(self, subtask: Subtask) -> SubtaskOutcome:
        """Generate and judge one subtask's script (unless an earlier subtask failed)."""
        from roboasm.pipeline.agents import make_sga, script_judge

        if self.failed:
            return _outcome(subtask, ran=False, passed=False, attempts=0, stage="not run")
        agent = make_sga(self.provider, self.facts, subtask.behavior, self.aliases)
        result = agent.generate(subtask, script_judge(subtask, self.sim), self.max_attempts, before=self.done)
        self.failed = not result.passed
        self.done.append(subtask)
        last = result.judgements[-1]
        return _outcome(
            subtask,
            ran=True,
            passed=result.passed,
            attempts=result.attempts,
            stage=last.stage,
            feedback=last.feedback,
            script=result.script,
        )


def _outcome(subtask: Subtask, **values: Any) -> SubtaskOutcome:
    """A subtask's outcome, named as in the plan."""
    return SubtaskOutcome(subtask.id, subtask.behavior.value, subtask.description, **values)
