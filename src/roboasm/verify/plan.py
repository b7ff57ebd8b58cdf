"""Plan verification: is a decomposition (a list of :class:`Subtask`) possible for this design and cell?

Checked: ids unique; each step names the fields its behavior needs; robots, tools, parts and hosts
exist (unknown names listed with the valid ones); every part assembled exactly once (one
Place/Insert with a host, the base part placed or clamped); nothing goes onto or into a part before
that part is in place (hosts from the assembly sequence); each Pick followed, before that robot's
next Pick, by a Place, Insert or Fasten of the same part; the gripper a Pick uses (named, or mounted
by an earlier ChangeTool) can hold the part.
"""

from __future__ import annotations

from collections.abc import Sequence

from roboasm.behaviors import behavior, putting
from roboasm.design.model import Assembly
from roboasm.errors import valid_names
from roboasm.failures import Failure
from roboasm.types import Behavior, Subtask
from roboasm.workcell.config import WorkcellConfig
from roboasm.workcell.layout import able_grippers

__all__ = ["verify_plan"]

_PUT = putting()
"""Behaviors that put a part where it belongs (Place, Insert, Fasten)."""
_ASSEMBLE = putting(again=False)
"""Of those, the ones that assemble it (a Fasten may continue its Insert)."""


def _problem(step: Subtask | None, message: str) -> Failure:
    where = f"{step.id} ({step.behavior.value}): " if step is not None else ""
    return Failure("verify", "PlanError", where + message)


def verify_plan(plan: Sequence[Subtask], assembly: Assembly, config: WorkcellConfig) -> list[Failure]:
    """Every problem of ``plan``, each naming its step; an empty list means it is sound."""
    problems = _ids(plan) + _fields(plan) + _names(plan, assembly, config)
    if problems:
        return problems
    return (
        _assembled_once(plan, assembly)
        + _precedence(plan, assembly)
        + _picks(plan)
        + _tools(plan, assembly, config)
    )


def _ids(plan: Sequence[Subtask]) -> list[Failure]:
    seen: set[str] = set()
    out = []
    for step in plan:
        if step.id in seen:
            out.append(_problem(step, f"duplicate step id {step.id}"))
        seen.add(step.id)
    return out


def _fields(plan: Sequence[Subtask]) -> list[Failure]:
    """Each step names the fields its behavior needs (see the primitives' list)."""
    out = []
    for step in plan:
        needs = behavior(step.behavior).needs
        missing = [f'"{f}"' for f in needs if getattr(step, f) is None]
        if missing:
            wanted = ", ".join(f'"{f}"' for f in needs)
            out.append(
                _problem(step, f"names no {', '.join(missing)} ({step.behavior.value} needs {wanted})")
            )
    return out


def _names(plan: Sequence[Subtask], assembly: Assembly, config: WorkcellConfig) -> list[Failure]:
    parts = {p.id for p in assembly.parts}
    robots, tools = {r.name for r in config.robots}, {g.name for g in config.grippers}
    out = []
    for step in plan:
        for field, value, valid in (
            ("robot", step.robot, robots),
            ("tool", step.tool, tools),
            ("part", step.part, parts),
            ("host", step.host, parts),
        ):
            if value is not None and value not in valid:
                out.append(_problem(step, f"unknown {field} {value!r} ({valid_names(valid)})"))
    return out


def _assembled_once(plan: Sequence[Subtask], assembly: Assembly) -> list[Failure]:
    out = []
    base = assembly.base_part
    for part in (p.id for p in assembly.parts):
        if part == base and any(s.behavior == Behavior.CLAMP for s in plan):
            continue
        puts = [
            s for s in plan if s.part == part and s.behavior in _PUT and (s.host is not None or part == base)
        ]
        placings = [s for s in puts if s.behavior in _ASSEMBLE]  # a Fasten may follow its Insert
        name = assembly.part(part).description or assembly.part(part).name
        if not puts:
            out.append(_problem(None, f"{name} ({part}) is never placed, inserted or fastened"))
        elif len(placings) > 1 or len({s.host for s in puts}) > 1:
            again = placings[1] if len(placings) > 1 else puts[-1]
            out.append(_problem(again, f"{name} ({part}) is assembled again (first in {puts[0].id})"))
    return out


def _precedence(plan: Sequence[Subtask], assembly: Assembly) -> list[Failure]:
    """A part goes onto its host only after the host is in place, and before the parts that would
    stand in its insertion path (the disassembly's blocking relation)."""
    host_of = {s.part: s.host for s in assembly.sequence}
    precedes = {s.part: s.precedes for s in assembly.sequence}
    in_place = {assembly.base_part} if not any(s.part == assembly.base_part for s in plan) else set()
    out = []
    for step in plan:
        if step.behavior == Behavior.CLAMP or (
            step.behavior in _ASSEMBLE and step.part == assembly.base_part
        ):
            in_place.add(assembly.base_part)
        if step.behavior in _PUT and step.part is not None and step.part != assembly.base_part:
            host = step.host or host_of.get(step.part)
            if host is not None and host not in in_place:
                out.append(_problem(step, f"{step.part} goes onto {host} before {host} is in place"))
            if host_of.get(step.part) not in (None, step.host):
                out.append(_problem(step, f"{step.part} belongs on {host_of[step.part]}, not {step.host}"))
            out += _in_the_way(
                step, step.part, [p for p in precedes.get(step.part, []) if p in in_place], assembly
            )
            in_place.add(step.part)
    return out


def _in_the_way(step: Subtask, part: str, blockers: list[str], assembly: Assembly) -> list[Failure]:
    if not blockers:
        return []
    names = ", ".join(f"{assembly.part(b).description or assembly.part(b).name} ({b})" for b in blockers)
    verb = "is" if len(blockers) == 1 else "are"
    message = (
        f"{part} cannot go in: {names} {verb} already in place, in its insertion path; "
        f"assemble {part} before {', '.join(blockers)}"
    )
    return [_problem(step, message)]


def _picks(plan: Sequence[Subtask]) -> list[Failure]:
    """Each Pick is put somewhere (Place/Insert/Fasten of that part) before the robot picks again."""
    holding: dict[str, Subtask] = {}
    out = []
    for step in plan:
        robot = step.robot or ""
        if step.behavior == Behavior.PICK:
            if robot in holding:
                held = holding[robot]
                out.append(
                    _problem(
                        step, f"{robot} picks {step.part} while still holding {held.part} (from {held.id})"
                    )
                )
            holding[robot] = step
        elif step.behavior in _PUT and robot in holding and holding[robot].part == step.part:
            del holding[robot]
    out += [
        _problem(s, f"{s.part} is picked but never placed, inserted or fastened") for s in holding.values()
    ]
    return out


def _tools(plan: Sequence[Subtask], assembly: Assembly, config: WorkcellConfig) -> list[Failure]:
    """The gripper a Pick uses can hold its part (named on the step, or the robot's mounted one)."""
    mounted = dict(config.mounted)
    out = []
    for step in plan:
        if step.behavior == Behavior.CHANGE_TOOL and step.robot and step.tool:
            mounted[step.robot] = step.tool
        if step.behavior != Behavior.PICK or step.part is None:
            continue
        tool = step.tool or mounted.get(step.robot or "")
        if tool is None:
            out.append(
                _problem(step, f"{step.robot} has no tool to pick {step.part} with (add a ChangeTool)")
            )
            continue
        klass = assembly.part(step.part).part_class
        able = able_grippers(config, assembly, step.part)
        if tool not in able:
            out.append(
                _problem(
                    step,
                    f"{tool} cannot hold {step.part} ({klass}); tools that can: {', '.join(able) or 'none'}",
                )
            )
    return out
