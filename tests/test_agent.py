"""The Agent's history, privacy aliases on everything sent, strict prompt templates."""

from __future__ import annotations

import subprocess
import sys

import jinja2
import pytest

from roboasm.agents.agent import Agent, History
from roboasm.agents.aliases import Aliases
from roboasm.agents.prompts import render, template_names
from roboasm.llm.base import Message, Reply

SECRET = {
    "Aera-Trucks-4140-Axle-+4MM": "Axle-A",
    "Powell-Peralta": "WheelMaker",
    "Acme Skate Co": "Customer-1",
}


class Wire:
    """A provider that logs exactly what it was sent (the fake server's log, for the provider layer)."""

    name = "wire:test"

    def __init__(self, reply: str) -> None:
        self.sent: list[list[Message]] = []
        self.reply = reply

    def complete(self, messages: list[Message]) -> Reply:
        self.sent.append(messages)
        return Reply(text=self.reply, model="wire")


def _agent(provider: Wire) -> Agent:
    history = History(
        system=[Message(role="system", content=render("sga_role.j2", robots=["robot_left", "robot_right"]))],
        context=[
            Message(
                role="user",
                content="Parts: Aera-Trucks-4140-Axle-+4MM, POWELL-PERALTA-90a wheel (for Acme Skate Co)",
            )
        ],
    )
    return Agent(provider, history, Aliases(SECRET))


def test_the_whole_history_is_sent_in_its_three_groups() -> None:
    wire = Wire("```python\ndef main(workcell):\n    pass\n```")
    agent = _agent(wire)
    agent.ask("Write the script for s03: Pick the axle")
    agent.ask("[run] UnreachableError: unreachable position ...")
    assert [m.role for m in wire.sent[1]] == ["system", "user", "user", "assistant", "user"]
    assert len(agent.history.runtime) == 4 and len(agent.usage) == 2
    groups = agent.history.to_json()
    assert '"system"' in groups and '"context"' in groups and '"runtime"' in groups


def test_no_private_term_is_ever_sent_and_replies_are_revealed() -> None:
    wire = Wire("I will pick Axle-A from the tray of customer-1.")
    agent = _agent(wire)
    reply = agent.ask("The part Aera-Trucks-4140-Axle-+4MM failed for ACME SKATE CO: see powell-peralta")
    sent = "\n".join(m.content for call in wire.sent for m in call).lower()
    assert all(term.lower() not in sent for term in SECRET), sent
    assert "axle-a" in sent and "wheelmaker" in sent
    assert reply.text == "I will pick Aera-Trucks-4140-Axle-+4MM from the tray of Acme Skate Co."


def test_templates_are_package_data_rendered_strictly() -> None:
    assert {"sga_role.j2", "sga_rules.j2", "tda_role.j2", "tda_context.j2"} <= set(template_names())
    assert "You handle Pick subtasks." in render("sga_examples.j2", behavior="Pick", examples=[])
    with pytest.raises(jinja2.UndefinedError):
        render("sga_examples.j2", behavior="Pick")


def test_agents_never_import_the_workcell() -> None:
    banned = "('roboasm.workcell', 'mujoco')"
    code = f"import sys, roboasm.agents.agent; print([m for m in sys.modules if m.startswith({banned})])"
    assert (
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        ).stdout.strip()
        == "[]"
    )
