"""Behaviors as modules: one registry, and what each module says is what the system does."""

from __future__ import annotations

from importlib import resources

import pytest

from roboasm.agents.prompts import render
from roboasm.behaviors import BEHAVIORS, putting
from roboasm.pipeline.context import build_facts
from roboasm.types import Behavior
from roboasm.verify.postconditions import verify_subtask
from roboasm.workcell.layout import load_layout

from .conftest import TRUCK
from .pulley_run import Run, pulley_run

NEEDED = [(label, field) for label, spec in BEHAVIORS.items() for field in spec.needs]


@pytest.fixture(scope="module")
def pulley() -> Run:
    """The pulley block assembled by its bundled example scripts (s01 ... s33)."""
    return pulley_run()


def test_every_label_has_its_module_and_its_template() -> None:
    templates = resources.files("roboasm.planner") / "templates"
    assert list(BEHAVIORS) == [
        Behavior.DETECT,
        Behavior.PICK,
        Behavior.MOVE,
        Behavior.PLACE,
        Behavior.INSERT,
        Behavior.FASTEN,
        Behavior.CHANGE_TOOL,
        Behavior.CLAMP,
        Behavior.RELEASE,
        Behavior.HOME,
    ]
    for label, spec in BEHAVIORS.items():
        assert spec.label is label
        assert spec.check.__module__ == f"roboasm.behaviors.{label.value.lower()}"
        assert (templates / spec.template).is_file(), spec.template


def test_the_decomposition_agent_is_told_every_field_a_postcondition_needs() -> None:
    text = render("tda_context.j2", facts=build_facts(load_layout(TRUCK)), behaviors=list(BEHAVIORS.values()))
    for label, spec in BEHAVIORS.items():
        assert f"\n- {label.value}: {spec.summary}.\n" in text
        for field in spec.needs:
            assert f'"{field}"' in spec.summary, (label, field)


def test_puts_are_place_insert_and_fasten_of_which_fasten_may_continue_an_insert() -> None:
    assert putting() == (Behavior.PLACE, Behavior.INSERT, Behavior.FASTEN)
    assert putting(again=False) == (Behavior.PLACE, Behavior.INSERT)


@pytest.mark.parametrize(("label", "field"), NEEDED, ids=[f"{b.value}-{f}" for b, f in NEEDED])
def test_a_subtask_without_a_field_its_behavior_needs_fails(pulley: Run, label: Behavior, field: str) -> None:
    """The real subtask of that behavior passes; without the field, it fails naming the field."""
    step = next(s for s, t in pulley.subtasks.items() if t.behavior is label)
    subtask, before = pulley.at(step)
    assert verify_subtask(subtask, before, pulley.sim, pulley.logs[step]) is None
    failure = verify_subtask(subtask.model_copy(update={field: None}), before, pulley.sim, pulley.logs[step])
    assert failure is not None
    assert (failure.kind, failure.message) == (
        f"{label.value}NotDone",
        f"{step}: the subtask names no {field}",
    )


def test_a_plan_step_without_a_field_its_behavior_needs_is_refused() -> None:
    from roboasm.planner.decompose import decompose
    from roboasm.verify.plan import verify_plan

    layout = load_layout(TRUCK)
    plan = decompose(build_facts(layout))
    assert verify_plan(plan, layout.assembly, layout.config) == []
    k = next(k for k, s in enumerate(plan) if s.behavior is Behavior.INSERT)
    broken = [*plan[:k], plan[k].model_copy(update={"host": None, "robot": None}), *plan[k + 1 :]]
    messages = [f.message for f in verify_plan(broken, layout.assembly, layout.config)]
    assert messages == [
        f'{plan[k].id} (Insert): names no "robot", "host" (Insert needs "robot", "part", "host")'
    ]
