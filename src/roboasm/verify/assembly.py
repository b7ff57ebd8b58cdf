"""The final check of a run: is the whole assembly built as designed?

Every part but the base sits at its design pose on its host (the Insert postcondition, 1 mm and 1
degree), and the base part is clamped in the fixture.
"""

from __future__ import annotations

from roboasm.types import Behavior, Subtask
from roboasm.verify.common import seat_failure
from roboasm.workcell.sim import Simulation

__all__ = ["assembly_problems"]


def assembly_problems(sim: Simulation) -> list[str]:
    """What differs from the design (empty: the assembly is complete and correct)."""
    a = sim.layout.assembly
    problems = []
    for step in a.sequence:
        if step.host is None:
            continue
        check = Subtask(
            id="s00", behavior=Behavior.INSERT, part=step.part, host=step.host, description="final check"
        )
        failure = seat_failure(check, sim)
        if failure is not None:
            problems.append(failure.message.removeprefix("s00: "))
    if sim.cell.state.vise_clamped != a.base_part:
        problems.append(f"the base part {a.base_part} is not clamped in the fixture")
    return problems
