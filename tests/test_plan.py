"""Plan verification on the truck: a sound plan passes; each kind of mistake is named with its step."""

from __future__ import annotations

from roboasm.design.model import SequenceStep
from roboasm.types import Behavior, Subtask
from roboasm.verify.plan import verify_plan

TOOL_FOR = {"bolt": "kingpin_gripper", "baseplate": "baseplate_gripper", "nut": "ratcheting_gripper"}


def _sound_plan(layout, sequence: list[SequenceStep] | None = None) -> list[Subtask]:  # type: ignore[no-untyped-def]
    """From the assembly sequence (or ``sequence``): change tool, pick, insert/fasten, clamp the base."""
    a = layout.assembly
    steps: list[dict] = []  # type: ignore[type-arg]
    mounted = dict(layout.config.mounted)
    for s in sequence or a.sequence:
        klass = a.part(s.part).part_class
        tool = TOOL_FOR.get(klass, "all_purpose_gripper")
        robot = "robot_right" if tool in ("ratcheting_gripper", "baseplate_gripper") else "robot_left"
        if mounted.get(robot) != tool:
            steps.append({"behavior": "ChangeTool", "robot": robot, "tool": tool})
            mounted[robot] = tool
        steps.append({"behavior": "Pick", "robot": robot, "part": s.part})
        if s.host is None:
            steps += [
                {"behavior": "Place", "robot": robot, "part": s.part, "target": "vise"},
                {"behavior": "Clamp"},
            ]
        else:
            kind = "Fasten" if klass == "nut" else "Insert"
            steps.append({"behavior": kind, "robot": robot, "part": s.part, "host": s.host})
    return [Subtask(id=f"s{k + 1:02d}", description=f"step {k + 1}", **d) for k, d in enumerate(steps)]


def test_a_sound_plan_passes(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    assert len(plan) > 22
    assert verify_plan(plan, layout.assembly, layout.config) == []


def _problems(layout, plan: list[Subtask]) -> str:  # type: ignore[no-untyped-def]
    return "\n".join(f.message for f in verify_plan(plan, layout.assembly, layout.config))


def _without(plan: list[Subtask], k: int) -> list[Subtask]:
    return plan[:k] + plan[k + 1 :]


def test_a_missing_part_is_reported(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    k = next(i for i, s in enumerate(plan) if s.behavior == Behavior.INSERT)
    text = _problems(layout, _without(plan, k))
    assert "is never placed, inserted or fastened" in text
    assert "is picked but never placed" in text or "while still holding" in text


def test_putting_a_part_on_before_its_host_is_reported(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    axle = next(
        k
        for k, s in enumerate(plan)
        if s.behavior == Behavior.PICK and layout.assembly.part(s.part).part_class == "axle"
    )
    first = next(k for k, s in enumerate(plan) if s.behavior == Behavior.PICK and s.robot == "robot_left")
    moved = plan[axle : axle + 2] + plan[:axle] + plan[axle + 2 :]
    del first
    text = _problems(layout, moved)
    assert "before" in text and "is in place" in text


def test_unknown_names_list_the_valid_ones(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    plan[1] = plan[1].model_copy(update={"robot": "robot_middle"})
    text = _problems(layout, plan)
    assert "unknown robot 'robot_middle' (valid: robot_left, robot_right)" in text


def test_a_tool_that_cannot_hold_the_part(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    k = next(
        i
        for i, s in enumerate(plan)
        if s.behavior == Behavior.PICK and layout.assembly.part(s.part).part_class == "bolt"
    )
    plan[k] = plan[k].model_copy(update={"tool": "all_purpose_gripper"})
    assert "all_purpose_gripper cannot hold" in _problems(
        layout, plan
    ) and "tools that can: kingpin_gripper" in _problems(layout, plan)


def test_picking_twice_without_putting_down(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    k = next(
        i for i, s in enumerate(plan) if s.behavior == Behavior.PICK and s.robot == "robot_left" and i > 3
    )
    assert "while still holding" in _problems(layout, _without(plan, k + 1))


def test_a_part_assembled_twice_and_on_the_wrong_host(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    k = next(i for i, s in enumerate(plan) if s.behavior == Behavior.INSERT)
    twice = [*plan, plan[k].model_copy(update={"id": "s99"})]
    assert "is assembled again" in _problems(layout, twice)
    wrong = plan[k].model_copy(update={"host": plan[k].part})
    plan[k] = wrong
    assert "belongs on" in _problems(layout, plan)


def test_a_part_put_in_after_a_part_in_its_insertion_path_is_reported(layout) -> None:  # type: ignore[no-untyped-def]
    """The baseplate goes down the kingpin before the hanger: with the hanger first (its host, the
    kingpin, is in place, so the host rule passes), the hanger stands in the baseplate's path."""
    a = layout.assembly
    index = {s.part: k for k, s in enumerate(a.sequence)}
    baseplate = next(s for s in a.sequence if a.part(s.part).part_class == "baseplate")
    hanger = next(s for s in a.sequence if s.part in baseplate.precedes and s.host == baseplate.host)
    order = list(a.sequence)
    order[index[baseplate.part]], order[index[hanger.part]] = hanger, baseplate
    text = _problems(layout, _sound_plan(layout, order))
    name = a.part(hanger.part).description or a.part(hanger.part).name
    assert text == (
        f"{_put(_sound_plan(layout, order), baseplate.part)} (Insert): {baseplate.part} cannot go in: "
        f"{name} ({hanger.part}) is already in place, in its insertion path; "
        f"assemble {baseplate.part} before {hanger.part}"
    )
    assert _problems(layout, _sound_plan(layout)) == ""


def _put(plan: list[Subtask], part: str) -> str:
    return next(s.id for s in plan if s.part == part and s.behavior == Behavior.INSERT)


def test_a_part_put_twice_is_named_at_its_second_put(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    k = next(i for i, s in enumerate(plan) if s.behavior == Behavior.INSERT)
    first, part = plan[k], str(plan[k].part)
    again = first.model_copy(update={"id": "s99"})
    name = layout.assembly.part(part).description or layout.assembly.part(part).name
    problems = [f.message for f in verify_plan([*plan, again], layout.assembly, layout.config)]
    assert f"s99 (Insert): {name} ({part}) is assembled again (first in {first.id})" in problems


def test_a_fasten_after_its_insert_is_not_assembling_again(layout) -> None:  # type: ignore[no-untyped-def]
    plan = _sound_plan(layout)
    k = next(i for i, s in enumerate(plan) if s.behavior == Behavior.FASTEN)
    started = plan[k].model_copy(update={"behavior": Behavior.INSERT})
    run_down = plan[k].model_copy(update={"id": "s99"})
    assert _problems(layout, [*plan[:k], started, run_down, *plan[k + 1 :]]) == ""
    host = next(p.id for p in layout.assembly.parts if p.id not in (run_down.host, run_down.part))
    other_host = run_down.model_copy(update={"host": host})
    assert "is assembled again" in _problems(layout, [*plan[:k], started, other_host, *plan[k + 1 :]])


def test_the_base_part_is_in_place_when_clamped_or_placed(layout) -> None:  # type: ignore[no-untyped-def]
    """A plan that clamps the base part needs no Place of it; one that does neither misses it."""
    plan = _sound_plan(layout)
    base = layout.assembly.base_part
    name = layout.assembly.part(base).description or layout.assembly.part(base).name
    no_place = [s for s in plan if not (s.behavior == Behavior.PLACE and s.part == base)]
    no_place = [s for s in no_place if not (s.behavior == Behavior.PICK and s.part == base)]
    assert _problems(layout, no_place) == ""
    neither = [s for s in no_place if s.behavior != Behavior.CLAMP]
    assert _problems(layout, neither) == f"{name} ({base}) is never placed, inserted or fastened", (
        "a plan that never names the base part counts it in place: one problem, not one per part on it"
    )


def test_a_part_put_on_the_base_part_before_it_is_clamped_is_reported(layout) -> None:  # type: ignore[no-untyped-def]
    plan, a = _sound_plan(layout), layout.assembly
    base = a.base_part
    first = next(s for s in a.sequence if s.host == base).part
    late = [s for s in plan if s.part != base and s.behavior != Behavior.CLAMP]
    late += [s for s in plan if s.part == base or s.behavior == Behavior.CLAMP]
    assert f"{first} goes onto {base} before {base} is in place" in _problems(layout, late)


def test_two_robots_may_each_hold_a_part(layout) -> None:  # type: ignore[no-untyped-def]
    """Holding is per robot: the other robot's pick in between is no double pick."""
    plan = _sound_plan(layout)
    k = next(
        i for i, s in enumerate(plan) if s.behavior == Behavior.PICK and s.robot == "robot_left" and i > 3
    )
    other = next(
        i for i, s in enumerate(plan) if i > k and s.behavior == Behavior.PICK and s.robot == "robot_right"
    )
    reordered = [*plan[:k], plan[other], *[s for i, s in enumerate(plan[k:], start=k) if i != other]]
    messages = _problems(layout, reordered)
    assert "while still holding" not in messages
