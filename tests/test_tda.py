"""The Task Decomposition Agent through the real SDKs against the local fake server.

Scripted replies exercise each feedback path: a reply with no plan, a plan with a precedence
error, then a sound plan, which is verified; the history keeps the paper's three groups.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from roboasm.cli import main
from roboasm.pipeline.context import build_facts
from roboasm.pipeline.plan import decompose_task
from roboasm.planner.decompose import decompose, numbered
from roboasm.workcell.layout import Layout

from .conftest import TRUCK
from .fake_llm_server import SDK_PROVIDERS, FakeLLM

TASK = "Assemble the skateboard truck"


def truck_plan(layout: Layout) -> list[dict[str, Any]]:
    """A sound plan for the truck, as a model would write it."""
    steps = decompose(build_facts(layout))
    return numbered(steps)


def _reply(steps: list[dict[str, Any]]) -> str:
    return f"Here is the plan.\n```json\n{json.dumps(steps)}\n```"


def _axle_too_early(steps: list[dict[str, Any]], axle: str) -> list[dict[str, Any]]:
    """The axle's steps moved right after the clamp, before its host (the hanger) is in place."""
    mine = [s for s in steps if s.get("part") == axle]
    rest = [s for s in steps if s.get("part") != axle]
    clamp = next(k for k, s in enumerate(rest) if s["behavior"] == "Clamp")
    moved = rest[: clamp + 1] + mine + rest[clamp + 1 :]
    return [s | {"id": f"s{k:02d}"} for k, s in enumerate(moved, 1)]


PROVIDERS = SDK_PROVIDERS
pytestmark = pytest.mark.usefixtures("sdk_keys")


@pytest.mark.parametrize("kind", sorted(PROVIDERS))
def test_feedback_until_the_plan_is_verified(kind: str, layout: Layout) -> None:
    good = truck_plan(layout)
    axle = next(p.id for p in layout.assembly.parts if p.part_class == "axle")
    script = ["I would start with the kingpin.", _reply(_axle_too_early(good, axle)), _reply(good)]
    with FakeLLM(script) as server:
        result = decompose_task(layout, TASK, PROVIDERS[kind](server))
    assert result.plan is not None and result.attempts == 3 and len(result.plan) == len(good)
    sent = [json.dumps(entry["body"]) for entry in server.log]
    assert "no ```json block" in sent[1] and "before part_03 is in place" in sent[2]
    groups = result.history
    assert (len(groups.system), len(groups.context), len(groups.runtime)) == (1, 2, 6)
    assert "Assembly sequence (S)" in groups.context[0].content and "Example (E)" in groups.context[1].content
    assert groups.runtime[0].content.startswith(f"Task (T): {TASK}")


def test_a_malformed_subtask_names_its_field(layout: Layout) -> None:
    bad = truck_plan(layout)
    bad[2] = bad[2] | {"behavior": "Teleport"}
    with FakeLLM([_reply(bad), '```json\n[{"id": 1}\n```']) as server:
        result = decompose_task(layout, TASK, PROVIDERS["openai"](server), max_attempts=2)
    assert result.plan is None and result.attempts == 2
    first_feedback = server.log[1]["body"]["messages"][-1]["content"]
    assert "subtask 3 (s03): field 'behavior'" in first_feedback and "'Pick'" in first_feedback
    assert "the JSON does not parse" in result.problems[0]


def test_plan_command_writes_a_verified_plan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "plan.json"
    main(["plan", str(TRUCK), "--task", TASK, "-o", str(out)])
    plan = json.loads(out.read_text())
    err = capsys.readouterr().err
    assert "not a language model" in err and f"verified plan: {len(plan)} subtasks" in err
    assert json.loads(out.with_suffix(".history.json").read_text())["system"][0]["role"] == "system"


def test_plan_command_against_a_compatible_server(
    tmp_path: Path, layout: Layout, capsys: pytest.CaptureFixture[str]
) -> None:
    with FakeLLM([_reply(truck_plan(layout))]) as server:
        main(
            [
                "plan",
                str(TRUCK),
                "--task",
                TASK,
                "--llm",
                f"openai-compatible:llama3:8b@{server.url}",
                "-o",
                str(tmp_path / "p.json"),
            ]
        )
    assert server.log[0]["body"]["model"] == "llama3:8b"
    assert "verified plan" in capsys.readouterr().err


def test_plan_command_reports_a_failing_provider(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with FakeLLM([500, 500, 500, 500]) as server, pytest.raises(SystemExit) as stop:
        main(
            [
                "plan",
                str(TRUCK),
                "--task",
                TASK,
                "--llm",
                f"openai-compatible:m@{server.url}",
                "-o",
                str(tmp_path / "p.json"),
            ]
        )
    assert stop.value.code == 1
    err = capsys.readouterr().err
    assert err.startswith("roboasm: error:") and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "p.json").exists()
