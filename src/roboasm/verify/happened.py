"""What a subtask did, judged from its motion log: only its part handled, let go only when it should.

End states can hide how they were reached: a part lifted out of the tray and put back, a part let
go above its seat that falls into it. The log's effects (``grasped``, ``released`` with where the
part came to rest) show it. Each rule fails with its own kind:

* ``OtherPartTouched``: a part other than the subtask's was grasped or let go;
* ``OtherRobotHandled``: a robot other than the subtask's grasped or let go of a part;
* ``UnexpectedGrasp``: a part was grasped in a subtask other than Pick;
* ``LetGoEarly``: a part was let go in a subtask other than Release (or an Insert that pushes it
  home after letting it go short of its seat);
* ``PartDropped``: a part fell when it was let go (a Release lets go where the part rests).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from roboasm.api.types import LogEntry
from roboasm.behaviors import behavior
from roboasm.failures import Failure
from roboasm.types import Behavior, Subtask

if TYPE_CHECKING:
    from roboasm.workcell.sim import Simulation

__all__ = ["HANDLING", "what_happened"]

HANDLING = ("grasped", "released")
"""The effects by which a command handles a part."""


def _name(sim: Simulation, part: str) -> str:
    info = sim.layout.assembly.part(part)
    return f"{info.description or info.name} ({part})"


def _handled(log: Sequence[LogEntry]) -> list[tuple[LogEntry, str, str]]:
    """(entry, effect, part) for every command that grasped or let go of a part."""
    return [(e, k, e.effects[k]) for e in log if e.result == "ok" for k in HANDLING if k in e.effects]


def _failure(subtask: Subtask, kind: str, message: str, entry: LogEntry, part: str) -> Failure:
    fields: dict[str, str | int | float] = {
        "part": part,
        "robot": entry.robot or "",
        "command": entry.command,
        "log_index": entry.index,
    }
    if "fell_mm" in entry.effects:
        fields["fell_mm"] = float(entry.effects["fell_mm"])
    return Failure("verify", kind, f"{subtask.id}: {message}", fields=fields)


def _touch(subtask: Subtask, sim: Simulation, entry: LogEntry, effect: str, part: str) -> Failure | None:
    verb = "grasped" if effect == "grasped" else "let go of"
    if part != subtask.part:
        mine = (
            f"this subtask handles {_name(sim, subtask.part)} only"
            if subtask.part
            else f"this {subtask.behavior.value} handles no part"
        )
        return _failure(
            subtask,
            "OtherPartTouched",
            f"{entry.robot} {verb} {_name(sim, part)} during this {subtask.behavior.value}, but {mine}; "
            "no other part may be touched, even if it is put back",
            entry,
            part,
        )
    if entry.robot != subtask.robot:
        return _failure(
            subtask,
            "OtherRobotHandled",
            f"{entry.robot} {verb} {_name(sim, part)}, but this subtask is {subtask.robot}'s",
            entry,
            part,
        )
    if effect == "grasped" and not behavior(subtask.behavior).grasps:
        return _failure(
            subtask,
            "UnexpectedGrasp",
            f"{entry.robot} grasped {_name(sim, part)} during this {subtask.behavior.value}; "
            "only a Pick grasps a part",
            entry,
            part,
        )
    return None


def _let_go(subtask: Subtask, sim: Simulation, entry: LogEntry, part: str) -> Failure | None:
    rest = entry.effects.get("rest", "")
    if rest == "dropped":
        return _failure(
            subtask,
            "PartDropped",
            f"{_name(sim, part)} fell {entry.effects.get('fell_mm', '?')} mm when {entry.robot} let go of "
            "it and was dropped; let go only where the part rests (at its mate pose, or on the fixture)",
            entry,
            part,
        )
    if not behavior(subtask.behavior).lets_go:
        return _failure(
            subtask,
            "LetGoEarly",
            f"{entry.robot} let go of {_name(sim, part)} during this {subtask.behavior.value} "
            f"(it came to rest {rest}); a part is held to the end of its "
            f"{subtask.behavior.value} and let go only in its Release subtask",
            entry,
            part,
        )
    return None


def _pushed_on(subtask: Subtask, log: Sequence[LogEntry], entry: LogEntry, part: str) -> bool:
    """True if, later in this Insert, the part let go at ``entry`` was pushed home by push()."""
    return subtask.behavior == Behavior.INSERT and any(
        e.index > entry.index and e.effects.get("seated") == part and e.effects.get("by") == "push"
        for e in log
    )


def what_happened(subtask: Subtask, sim: Simulation, log: Sequence[LogEntry]) -> Failure | None:
    """None if ``log`` (the subtask's commands) handled only the subtask's part, in the right way."""
    for entry, effect, part in _handled(log):
        failure = _touch(subtask, sim, entry, effect, part)
        if failure is None and effect == "released" and not _pushed_on(subtask, log, entry, part):
            failure = _let_go(subtask, sim, entry, part)
        if failure is not None:
            return failure
    return None
