"""The reachability report's data: every target with every robot's answer, as text and as JSON.

A :class:`ReachReport` holds one :class:`ReachRow` per target (and tool), each with one
:class:`RobotReach` per robot, the :class:`Collision` behind a blocked answer, the problems (the
targets no robot reaches), the suggestions for them and the notes (parts that cannot be checked).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from typing import Literal

from roboasm.types import Vec3

__all__ = ["Collision", "Kind", "ReachReport", "ReachRow", "RobotReach"]

Kind = Literal["slot", "above", "vise", "mate", "approach", "rack"]


@dataclass(frozen=True)
class Collision:
    """A forbidden contact at one configuration: the two bodies and how deep (mm)."""

    a: str
    b: str
    depth_mm: float

    def text(self) -> str:
        """``a - b 3.2 mm``."""
        return f"{self.a} - {self.b} {self.depth_mm:.1f} mm"


@dataclass(frozen=True)
class RobotReach:
    """Whether one robot reaches one target, with the numbers behind the answer.

    ``solutions``: IK branches within the joint limits; ``branches``: of them, those free of
    collisions. ``distance``: the TCP from the shoulder; ``reach``: the farthest the TCP gets from
    it with this tool (m). ``cause`` is ``""`` when ok, else an IK reason or ``"collision"``.
    """

    robot: str
    ok: bool
    branches: int
    solutions: int
    distance: float
    reach: float
    cause: str
    reason: str
    collisions: tuple[Collision, ...] = ()

    def text(self) -> str:
        """``robot_left ok (4 branches)`` or ``robot_right no: <reason>``."""
        if not self.ok:
            return f"{self.robot} no: {self.reason}"
        of = "" if self.branches == self.solutions else f" of {self.solutions}"
        return f"{self.robot} ok ({self.branches}{of} branch{'' if self.solutions == 1 else 'es'})"


@dataclass(frozen=True)
class ReachRow:
    """One target (with one tool) and, per robot, whether it is reached.

    ``position``: the TCP (for a rack slot: the tool's mount frame) in the world (m), with the
    configured grasp (what ``grasp_pose`` gives every script) for a part target.
    """

    target: str
    kind: Kind
    part: str | None
    tool: str | None
    fixture: str
    position: Vec3
    robots: tuple[RobotReach, ...]

    @property
    def ok(self) -> bool:
        """True if at least one robot reaches the target."""
        return any(r.ok for r in self.robots)

    def line(self, width: int = 0) -> str:
        """The row as one line: the target, then each robot's answer."""
        return "  ".join([f"{self.target:<{width}}", *(r.text() for r in self.robots)])


@dataclass(frozen=True)
class ReachReport:
    """Every target with every robot's answer, the problems and a suggestion for each."""

    rows: tuple[ReachRow, ...]
    suggestions: tuple[str, ...]
    notes: tuple[str, ...]
    seconds: float

    def reached_by(self, target: str) -> list[str]:
        """The robots that reach ``target`` (with any of its tools)."""
        names = {r.robot for row in self.rows if row.target == target for r in row.robots if r.ok}
        return sorted(names)

    def unreachable(self) -> list[str]:
        """Names of the targets no robot reaches, in report order."""
        names = dict.fromkeys(row.target for row in self.rows)
        return [n for n in names if not self.reached_by(n)]

    def problems(self) -> list[str]:
        """One sentence per target no robot reaches (and per part that cannot be checked)."""
        out = []
        for name in self.unreachable():
            row = next(r for r in self.rows if r.target == name)
            why = "; ".join(f"{r.robot}: {r.reason}" for r in row.robots)
            out.append(f"{name}: no robot reaches it ({why})")
        return out + list(self.notes)

    def lines(self) -> list[str]:
        """A readable table, one line per target, then a summary and the suggestions."""
        width = max((len(r.target) for r in self.rows), default=0)
        out = [row.line(width) for row in self.rows]
        bad = self.unreachable()
        if bad or self.notes:
            out.append(f"{len(bad)} of {len(dict.fromkeys(r.target for r in self.rows))} targets unreached")
            out += [f"problem: {p}" for p in self.notes]
        else:
            out.append(f"every target is reached by at least one robot ({self.seconds:.2f} s)")
        return out + [f"suggestion: {s}" for s in self.suggestions]

    def to_json(self) -> str:
        """The whole report as JSON (rows, problems, suggestions, notes, seconds)."""
        data = {
            "rows": [asdict(r) for r in self.rows],
            "problems": self.problems(),
            "suggestions": list(self.suggestions),
            "notes": list(self.notes),
            "seconds": round(self.seconds, 3),
        }
        return json.dumps(data, indent=2) + "\n"
