"""A Script Generation Agent writes the kingpin's Pick through the real SDKs and the fake server.

The scripted replies walk every feedback path of one subtask -- a syntax error, an unreachable
pose, the wrong gripper, a script that does nothing -- before the right script, which the isolated
runner and the verifier accept. The exchange is recorded, and the replay reproduces it offline.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from roboasm.agents.sga import ScriptResult
from roboasm.llm.base import Provider
from roboasm.llm.replay import Recorder, Replay
from roboasm.pipeline.agents import make_sga, script_judge
from roboasm.pipeline.context import build_facts
from roboasm.pipeline.sequential import generate_scripts
from roboasm.planner import BuiltinPlanner
from roboasm.planner.decompose import decompose, numbered
from roboasm.planner.scripts import script_for
from roboasm.types import Behavior, Subtask
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation

from .fake_llm_server import SDK_PROVIDERS, FakeLLM

PROVIDERS = SDK_PROVIDERS
pytestmark = pytest.mark.usefixtures("sdk_keys")


def _code(body: str) -> str:
    return f"Here is the script.\n```python\nfrom roboasm.api import Pose, Workcell\n\n\n{body}```\n"


def _kingpin_pick(layout: Layout) -> tuple[Simulation, Subtask]:
    """A cell where the kingpin's gripper is mounted (by the built-in planner's ChangeTool), and the Pick."""
    steps = decompose(build_facts(layout))
    plan = [Subtask.model_validate(d) for d in numbered(steps[:2])]
    assert plan[0].behavior == Behavior.CHANGE_TOOL and plan[1].behavior == Behavior.PICK
    sim = Simulation(layout)
    done = generate_scripts(sim, build_facts(layout), plan[:1], BuiltinPlanner())
    assert done[0].passed
    return sim, plan[1]


def _replies(layout: Layout, pick: Subtask) -> list[str]:
    robot, part = repr(pick.robot), repr(pick.part)
    right = script_for(build_facts(layout), pick.model_dump(mode="json"), [])
    return [
        _code("def main(workcell: Workcell) -> None\n    pass\n"),
        _code(
            f"def main(workcell: Workcell) -> None:\n    workcell.robot({robot}).move_to("
            "Pose(position=(3.0, 0.0, 0.5), quaternion=(0.0, 1.0, 0.0, 0.0)))\n"
        ),
        _code(
            f"def main(workcell: Workcell) -> None:\n    arm = workcell.robot({robot})\n"
            "    arm.return_tool()\n    arm.pick_tool('ratcheting_gripper')\n"
            f"    arm.gripper.grasp({part})\n"
        ),
        _code(f"def main(workcell: Workcell) -> None:\n    workcell.robot({robot}).home()\n"),
        f"Fixed.\n```python\n{right}```\n",
    ]


def _generate(layout: Layout, sim: Simulation, pick: Subtask, provider: Provider) -> ScriptResult:
    agent = make_sga(provider, build_facts(layout), Behavior.PICK)
    return agent.generate(pick, script_judge(pick, sim), max_attempts=6)


@pytest.mark.parametrize("kind", sorted(PROVIDERS))
def test_every_feedback_path_then_a_verified_pick(kind: str, layout: Layout, tmp_path: Path) -> None:
    sim, pick = _kingpin_pick(layout)
    start = sim.snapshot()
    cassette = tmp_path / "sga.jsonl"
    with FakeLLM(_replies(layout, pick)) as server:
        result = _generate(layout, sim, pick, Recorder(PROVIDERS[kind](server), cassette))
    assert result.passed and result.attempts == 5
    assert [j.stage for j in result.judgements] == ["static", "run", "run", "verify", "passed"]
    feedback = [j.feedback for j in result.judgements[:4]]
    assert "SyntaxError" in feedback[0] and "unreachable position" in feedback[1]
    assert feedback[2].splitlines() == [
        "[run] GraspError: ratcheting_gripper cannot hold part_02 (bolt): it holds nut and the cell gives "
        "it no grasp frame for part_02; tools that can: kingpin_gripper",
        "line 8: arm.gripper.grasp('part_02')",
    ]
    assert "holds nothing, not" in feedback[3]
    last = json.dumps(server.log[-1]["body"])
    assert all(json.dumps(f)[1:-1][:60] in last for f in feedback)  # the whole history is sent each time
    h = result.history
    assert (len(h.system), len(h.context), len(h.runtime)) == (1, 3, 10)
    assert (
        "Assembly information (A)" in h.context[0].content and "Examples (E) of Pick" in h.context[2].content
    )
    assert sim.handler.holding("kingpin_gripper") == pick.part

    sim.restore(start)
    replayed = _generate(layout, sim, pick, Replay(cassette))  # no server now
    assert replayed.script == result.script
    assert [j.stage for j in replayed.judgements] == [j.stage for j in result.judgements]


def test_every_sga_of_a_run_shares_a_byte_identical_prefix(layout: Layout) -> None:
    facts = build_facts(layout)
    histories = [make_sga(BuiltinPlanner(), facts, b).history for b in (Behavior.PICK, Behavior.FASTEN)]
    first, second = (h.messages() for h in histories)
    assert first[:3] == second[:3]  # role + rules, assembly + workcell, API reference
    assert first[3] != second[3] and "Fasten" in second[3].content  # the behavior's own examples
    again = make_sga(BuiltinPlanner(), build_facts(layout), Behavior.PICK)
    assert again.history.messages() == first


def test_a_runs_agents_of_one_behavior_start_alike_and_grow_apart(
    layout: Layout, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The factory renders each behavior's context once; each agent appends to its own history."""
    from roboasm.llm.base import Message
    from roboasm.pipeline import agents

    rendered: list[Behavior] = []
    real = agents.sga_history
    monkeypatch.setattr(
        agents, "sga_history", lambda facts, b, *rest: rendered.append(b) or real(facts, b, *rest)
    )
    make = agents.SGAFactory(BuiltinPlanner(), build_facts(layout))
    first, second, fasten = make(Behavior.PICK), make(Behavior.PICK), make(Behavior.FASTEN)
    assert rendered == [Behavior.PICK, Behavior.FASTEN]
    assert first.history.messages() == second.history.messages() != fasten.history.messages()
    first.history.runtime.append(Message(role="user", content="first only"))
    first.history.context.append(Message(role="user", content="first only"))
    assert second.history.messages() == make(Behavior.PICK).history.messages()
    assert len(first.history.messages()) == len(second.history.messages()) + 2
