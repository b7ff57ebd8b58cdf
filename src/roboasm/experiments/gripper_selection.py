"""Gripper selection: can the model pick the right gripper from a part's description, or its CAD name?

For every distinct part of the design, ``trials`` fresh agents are asked which gripper of the rack
picks it, in two conditions:

* **GLD** (general language description): the part is presented by its description;
* **DLD** (CAD-derived language description): only its CAD name, nothing else that reveals what
  it is (no class, no description, no size).

Two modes (:data:`MODES`) say how much else is shown. ``language``, as the paper ran it: the
grippers are described in words only (name, title, description) and the GLD is the description
alone, so an answer cannot be a lookup of class names. ``classes``: each gripper also lists the part
classes it holds and its width and mass limits, and the GLD adds the part's class ("a Kingpin
(class bolt)"). The grippers are presented the same way in both conditions of a mode.
The answer is ``{"gripper": "<name>"}``. A wrong answer is
retried up to ``retries`` times; the feedback says only that the choice was wrong (as in the
paper), so the retry column measures the model. A choice is right when the gripper holds the
part's true class (from ``assembly.json``), carries its mass, and some extent of the part lies
within its finger range. The table shows first-try success in both conditions and, for DLD, the
success within the retries.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from roboasm.agents.agent import Agent, History
from roboasm.agents.aliases import Aliases
from roboasm.agents.cycle import attempt_cycle
from roboasm.errors import InputError
from roboasm.experiments.blocks import GRIPPER_HEADING, block, parse_choice
from roboasm.experiments.tables import markdown_table, percent, provider_label, write_csv, write_json
from roboasm.experiments.templates import render
from roboasm.facts import CellFacts, PartFact, ToolFact
from roboasm.llm.base import Message, Provider, Reply

__all__ = [
    "CONDITIONS",
    "MODES",
    "GripperRow",
    "GripperTable",
    "GripperTrial",
    "correct_grippers",
    "gripper_history",
    "gripper_question",
    "run_gripper_selection",
]

CONDITIONS = ("GLD", "DLD")
"""General language description (description and class) and CAD-derived name only."""
MODES = {
    "language": "grippers described in words only, GLD = the part's description (the paper's setting)",
    "classes": "grippers listing the part classes they hold, GLD = description and class",
}
"""What each mode shows the model."""
_LIMITS = ("holds", "min_width", "max_width", "max_mass")
"""The gripper facts shown only in the ``classes`` mode."""
_HEADERS = ("Part (GLD)", "SR%", "DLD (CAD name)", "SR%", "SR% w/ retry")


@dataclass(frozen=True)
class GripperTrial:
    """One fresh agent's answers for one part in one condition (None: no valid answer)."""

    choices: tuple[str | None, ...]
    correct: tuple[str, ...]

    @property
    def first(self) -> bool:
        """Right at the first answer."""
        return bool(self.choices) and self.choices[0] in self.correct

    @property
    def eventually(self) -> bool:
        """Right at some answer (the first, or a retry)."""
        return any(c in self.correct for c in self.choices)


@dataclass(frozen=True)
class GripperRow:
    """One distinct part: its descriptions, the right grippers and the trials of both conditions."""

    description: str
    name: str
    part_class: str
    correct: tuple[str, ...]
    gld: tuple[GripperTrial, ...]
    dld: tuple[GripperTrial, ...]

    def rate(self, condition: str, retry: bool = False) -> float:
        """Success rate (%) of ``condition``, at the first answer or within the retries."""
        trials = self.gld if condition == "GLD" else self.dld
        return percent(sum(t.eventually if retry else t.first for t in trials), len(trials))

    def cells(self) -> list[object]:
        """The row of the table."""
        return [self.description, self.rate("GLD"), self.name, self.rate("DLD"), self.rate("DLD", retry=True)]

    def to_dict(self) -> dict[str, Any]:
        """Everything about the row, for JSON."""
        trials = {c.lower(): [list(t.choices) for t in getattr(self, c.lower())] for c in CONDITIONS}
        rates = {
            "gld_sr": self.rate("GLD"),
            "gld_sr_retry": self.rate("GLD", retry=True),
            "dld_sr": self.rate("DLD"),
            "dld_sr_retry": self.rate("DLD", retry=True),
        }
        names = {"part": self.description, "dld": self.name, "part_class": self.part_class}
        return names | {"correct": list(self.correct)} | rates | {"choices": trials}


@dataclass(frozen=True)
class GripperTable:
    """The experiment's result: one row per distinct part."""

    design: str
    provider: str
    trials: int
    retries: int
    rows: tuple[GripperRow, ...]
    mode: str = "language"

    def lines(self) -> list[str]:
        """The table in Markdown, with a heading line that names the mode."""
        head = (
            f"Gripper selection on {self.design} by {provider_label(self.provider)}: "
            f"{self.trials} trial(s) per part and condition, up to {self.retries} retries; "
            f"mode {self.mode}: {MODES[self.mode]}"
        )
        return [head, "", *markdown_table(_HEADERS, [r.cells() for r in self.rows])]

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON data."""
        meta = {"design": self.design, "provider": self.provider, "mode": self.mode, "trials": self.trials}
        return meta | {"retries": self.retries, "rows": [r.to_dict() for r in self.rows]}

    def save(self, folder: Path) -> list[Path]:
        """Write ``gripper_selection.csv``, ``.json`` and ``.md`` into ``folder``."""
        headers = ["part", "gld_sr", "dld", "dld_sr", "dld_sr_retry", "part_class", "correct", "trials"]
        rows = [[*r.cells(), r.part_class, " ".join(r.correct), self.trials] for r in self.rows]
        markdown = folder / "gripper_selection.md"
        folder.mkdir(parents=True, exist_ok=True)
        markdown.write_text("\n".join(self.lines()) + "\n", encoding="utf-8")
        return [
            write_csv(folder / "gripper_selection.csv", headers, rows),
            write_json(folder / "gripper_selection.json", self.to_dict()),
            markdown,
        ]


def correct_grippers(part: PartFact, tools: tuple[ToolFact, ...]) -> tuple[str, ...]:
    """The grippers that can pick ``part``: its class, its mass, and an extent within the fingers' range."""
    return tuple(
        t.name
        for t in tools
        if part.part_class in t.holds
        and part.mass <= t.max_mass
        and any(t.min_width <= s <= min(t.max_width, t.stroke) for s in part.size)
    )


def _mode(mode: str) -> str:
    if mode not in MODES:
        raise InputError(f"unknown mode {mode!r}", "--mode", f"valid: {', '.join(MODES)}")
    return mode


def gripper_history(facts: CellFacts, mode: str = "language") -> History:
    """A fresh selector's history: its role, and the grippers of the rack as ``mode`` shows them."""
    tools = render("gripper_tools.j2", tools=facts.tools, limits=_mode(mode) == "classes")
    return History(
        system=[Message(role="system", content=render("gripper_role.j2"))],
        context=[Message(role="user", content=tools)],
    )


def gripper_question(facts: CellFacts, part: PartFact, condition: str, mode: str = "language") -> str:
    """The question about ``part`` in ``condition``, with the JSON block the built-in planner reads."""
    if condition not in CONDITIONS:
        raise ValueError(f"condition must be one of {CONDITIONS}, not {condition!r}")
    limits = _mode(mode) == "classes"
    klass = part.part_class if condition == "GLD" and limits else None
    shown: dict[str, Any] = {"description": part.description} if condition == "GLD" else {"name": part.name}
    shown |= {"class": klass} if klass else {}
    keys = {"name", "title", "description", *(_LIMITS if limits else ())}
    tools = [t.model_dump(include=keys) for t in facts.tools]
    data = block(GRIPPER_HEADING, {"part": shown, "tools": tools})
    gld = condition == "GLD"
    values = {"gld": gld, "description": part.description, "part_class": klass, "cad_name": part.name}
    return render("gripper_question.j2", **values, block=data)


def run_gripper_selection(
    design: Path, provider: Provider, trials: int, retries: int = 3, mode: str = "language"
) -> GripperTable:
    """Ask ``provider`` to choose the gripper of every distinct part of ``design``, GLD and DLD."""
    _mode(mode)
    if trials < 1:
        raise InputError(f"trials must be at least 1, not {trials}", "--trials")
    if retries < 0:
        raise InputError(f"retries must be 0 or more, not {retries}", "--retries")
    from roboasm.pipeline.agents import design_aliases
    from roboasm.pipeline.context import build_facts
    from roboasm.workcell.layout import load_layout

    layout = load_layout(design)
    facts = build_facts(layout)
    run = _Run(provider, facts, design_aliases(design), retries, mode)
    rows = tuple(run.row(part, trials) for part in _distinct(facts))
    return GripperTable(facts.design, provider.name, trials, retries, rows, mode)


def _distinct(facts: CellFacts) -> list[PartFact]:
    """One part per CAD name, in assembly order."""
    seen: dict[str, PartFact] = {}
    for part in facts.parts:
        seen.setdefault(part.name, part)
    return list(seen.values())


@dataclass(frozen=True)
class _Run:
    """What every trial shares: the provider, the facts, the aliases and the retry budget."""

    provider: Provider
    facts: CellFacts
    aliases: Aliases
    retries: int
    mode: str

    def row(self, part: PartFact, trials: int) -> GripperRow:
        """``trials`` trials of each condition for ``part``."""
        right = correct_grippers(part, self.facts.tools)
        gld = tuple(self.trial(part, "GLD", right) for _ in range(trials))
        dld = tuple(self.trial(part, "DLD", right) for _ in range(trials))
        return GripperRow(part.description, part.name, part.part_class, right, gld, dld)

    def trial(self, part: PartFact, condition: str, right: tuple[str, ...]) -> GripperTrial:
        """A fresh agent answers, and is told "wrong" until it is right or the retries run out."""
        agent = Agent(self.provider, gripper_history(self.facts, self.mode), self.aliases)
        names = [t.name for t in self.facts.tools]

        def judge(reply: Reply, attempt: int) -> _Choice:
            return _Choice(parse_choice(reply.text), right)

        def again(attempt: int, said: _Choice) -> Reply:
            known = said.choice in names
            return agent.ask(
                render("gripper_retry.j2") if known else render("gripper_invalid.j2", names=names)
            )

        first = gripper_question(self.facts, part, condition, self.mode)
        choices = attempt_cycle(lambda: agent.ask(first), judge, again, self.retries + 1)
        return GripperTrial(tuple(c.choice for c in choices), right)


@dataclass(frozen=True)
class _Choice:
    """One answer: the gripper named (None: no valid answer) and the right ones."""

    choice: str | None
    right: tuple[str, ...]

    @property
    def passed(self) -> bool:
        """The named gripper can pick the part."""
        return self.choice in self.right
