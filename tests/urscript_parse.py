"""A tiny URScript reader for the tests: the statements roboasm's export writes, in order.

It reads one program (``def name(): ... end`` and the call line): the declared ``global
<name>_frame`` poses, the nested function definitions (their bodies as lines), and every top-level
statement with the subtask (``# sNN ...``) and motion-log entry (``# log N: ...``) it is written
under. ``movej``/``movel`` carry their numbers; :func:`target` evaluates a ``movel`` target
(``pose_trans`` with its declared frame) as a 4x4 matrix in the robot's base frame.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Program", "Statement", "exported", "parse", "pose_matrix", "target"]

Mat = NDArray[np.float64]

_NUM = r"[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"
_LIST = rf"\[\s*((?:{_NUM}\s*,\s*)*{_NUM})\s*\]"
_KW = rf"a=({_NUM}),\s*v=({_NUM}),\s*r=({_NUM})"
_MOVEJ = re.compile(rf"^movej\({_LIST},\s*{_KW}\)$")
_MOVEL = re.compile(rf"^movel\((?:pose_trans\((\w+)_frame,\s*p{_LIST}\)|p{_LIST}),\s*{_KW}\)$")
_TCP = re.compile(rf"^set_tcp\(p{_LIST}\)$")
_PAYLOAD = re.compile(rf"^set_payload\(({_NUM}),\s*{_LIST}\)$")
_SLEEP = re.compile(rf"^sleep\(({_NUM})\)$")
_FRAME = re.compile(rf"^global (\w+)_frame = p{_LIST}$")
_HANDSHAKE = re.compile(r"^(handoff|accept_handoff)\(\)\s*#\s*(s\d+)")
_LOG = re.compile(r"^# log (\d+): (\S+)")
_STEP = re.compile(r"^# (s\d+) ")


def _floats(text: str) -> tuple[float, ...]:
    return tuple(float(v) for v in text.split(","))


@dataclass(frozen=True)
class Statement:
    """One top-level statement: its kind, numbers, and where in the run it belongs."""

    kind: str
    text: str
    line: int
    step: str | None
    log: int | None
    values: tuple[float, ...] = ()
    frame: str | None = None
    a: float | None = None
    v: float | None = None
    r: float | None = None


@dataclass
class Program:
    """A parsed program."""

    name: str
    frames: dict[str, tuple[float, ...]] = field(default_factory=dict)
    functions: dict[str, list[str]] = field(default_factory=dict)
    statements: list[Statement] = field(default_factory=list)

    def of(self, kind: str) -> list[Statement]:
        """The statements of one kind, in order."""
        return [s for s in self.statements if s.kind == kind]


def parse(text: str) -> Program:
    """Read a program written by :func:`roboasm.export.urscript.export_urscript`."""
    lines = text.rstrip("\n").split("\n")
    head = re.match(r"^def (\w+)\(\):$", lines[0])
    if head is None or lines[-2:] != ["end", f"{head.group(1)}()"]:
        raise ValueError("not a program: def name(): ... end, then name()")
    program = Program(head.group(1))
    _body(program, lines[1:-2])
    return program


def _body(program: Program, lines: list[str]) -> None:
    step: str | None = None
    log: int | None = None
    k = 0
    while k < len(lines):
        number, text = k + 2, lines[k].strip()
        if (fn := re.match(r"^def (\w+)\(\):$", text)) is not None:
            end = lines.index("  end", k)
            program.functions[fn.group(1)] = [ln[2:] for ln in lines[k + 1 : end]]
            k = end + 1
            continue
        if (m := _FRAME.match(text)) is not None:
            program.frames[m.group(1)] = _floats(m.group(2))
        elif (m := _STEP.match(text)) is not None:
            step = m.group(1)
        elif (m := _LOG.match(text)) is not None:
            log = int(m.group(1))
        elif text and not text.startswith("#"):
            program.statements.append(_statement(text, number, step, log))
        k += 1


def _statement(text: str, line: int, step: str | None, log: int | None) -> Statement:
    if (m := _MOVEJ.match(text)) is not None:
        a, v, r = (float(x) for x in m.groups()[1:])
        return Statement("movej", text, line, step, log, _floats(m.group(1)), None, a, v, r)
    if (m := _MOVEL.match(text)) is not None:
        frame, rel, plain = m.group(1), m.group(2), m.group(3)
        a, v, r = (float(x) for x in m.groups()[3:])
        return Statement("movel", text, line, step, log, _floats(rel or plain), frame, a, v, r)
    if (m := _TCP.match(text)) is not None:
        return Statement("set_tcp", text, line, step, log, _floats(m.group(1)))
    if (m := _PAYLOAD.match(text)) is not None:
        return Statement("set_payload", text, line, step, log, (float(m.group(1)), *_floats(m.group(2))))
    if (m := _SLEEP.match(text)) is not None:
        return Statement("sleep", text, line, step, log, (float(m.group(1)),))
    if (m := _HANDSHAKE.match(text)) is not None:
        return Statement(m.group(1), text, line, m.group(2), log)
    return Statement("call", text, line, step, log)


def pose_matrix(p: tuple[float, ...]) -> Mat:
    """A URScript pose ``p[x, y, z, rx, ry, rz]`` (rotation vector) as a 4x4 matrix."""
    m = np.eye(4)
    m[:3, 3] = p[:3]
    rv = np.asarray(p[3:6], dtype=float)
    angle = float(np.linalg.norm(rv))
    if angle > 0:
        k = rv / angle
        skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        m[:3, :3] = np.eye(3) + math.sin(angle) * skew + (1 - math.cos(angle)) * skew @ skew
    return m


def target(program: Program, statement: Statement) -> Mat:
    """The TCP target of a ``movel`` in the robot's base frame (``pose_trans`` evaluated)."""
    rel = pose_matrix(statement.values)
    if statement.frame is None:
        return rel
    return pose_matrix(program.frames[statement.frame]) @ rel


def exported(layout: Any, initial: Any, subtask: Any, entry: Any) -> Program:
    """The URScript of one verified subtask whose motion log is ``entry``, from state ``initial``,
    parsed: the program of the subtask's robot."""
    from roboasm.export.urscript import export_urscript
    from roboasm.records import RunRecord, StepRecord

    record = RunRecord(
        run_id="one-step",
        design=str(layout.folder),
        task=subtask.description,
        llm="builtin",
        plan=[subtask],
        initial_state=initial.model_dump(mode="json"),
        steps=[StepRecord(subtask=subtask, position=0, status="verified", log=[entry])],
    )
    return parse(export_urscript(record, layout).programs[subtask.robot])
