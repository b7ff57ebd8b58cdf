"""Privacy aliases end to end: a TDA and SGAs run over the real SDK, and no private term is on the wire.

The "model" behind the fake server is the built-in planner answering what it received, so it only
ever sees aliases; its replies name aliased tools, which are revealed before the scripts run.
"""

from __future__ import annotations

import json

import pytest

from roboasm.agents.aliases import Aliases
from roboasm.llm.base import Message
from roboasm.llm.openai_provider import OpenAIProvider
from roboasm.pipeline.context import build_facts
from roboasm.pipeline.plan import decompose_task
from roboasm.pipeline.sequential import generate_scripts
from roboasm.planner import BuiltinPlanner
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation

from .fake_llm_server import FakeLLM

SECRETS = {
    "Kingpin": "Pin-A",
    "Powell-Peralta": "Wheel-Co",
    "91257A662": "PN-1001",
    "93298A135": "PN-1002",
    "94645A101": "PN-1003",
    "Aera": "Brand-A",
    "Area-K4": "Model-K",
    "Hardcore": "Brand-H",
    "Skateboard": "Product",
}


def _wire_model(pairs: list[tuple[str, str]]) -> str:
    messages = [Message(role=role, content=text) for role, text in pairs]  # type: ignore[arg-type]
    return BuiltinPlanner().complete(messages).text


def test_no_private_term_is_ever_sent(layout: Layout, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "test-key")
    aliases = Aliases(SECRETS)
    broken = (
        '```python\ndef main(workcell):\n    raise RuntimeError("no Pin-A from Wheel-Co in the tray")\n```'
    )
    with FakeLLM([_wire_model, broken] + [_wire_model] * 12) as server:
        provider = OpenAIProvider("gpt-4o", base_url=server.url, retries=0)
        result = decompose_task(layout, "Assemble the skateboard truck", provider, aliases=aliases)
        assert result.plan is not None
        sim = Simulation(layout)
        facts = build_facts(layout)
        done = generate_scripts(sim, facts, result.plan[:6], provider, aliases=aliases, max_attempts=3)
    assert [r.passed for r in done] == [True] * 6
    assert "no Kingpin from Powell-Peralta" in done[0].judgements[0].feedback  # revealed, then run
    wire = "\n".join(json.dumps(entry["body"]) for entry in server.log).lower()
    assert [t for t in SECRETS if t.lower() in wire] == []
    assert "pin-a_gripper" in wire and "no pin-a from wheel-co" in wire  # aliased tools and feedback
    assert "kingpin_gripper" in done[0].script  # revealed before it ran
