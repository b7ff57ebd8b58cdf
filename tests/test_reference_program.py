"""The hand-written reference program assembles the truck through the public API only."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from roboasm.workcell.layout import load_layout
from roboasm.workcell.sim import Simulation

from .conftest import TRUCK
from .programs import truck_reference

PROGRAM = Path(truck_reference.__file__)


def test_the_program_imports_only_the_public_api() -> None:
    tree = ast.parse(PROGRAM.read_text())
    modules = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    modules |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert modules <= {"__future__", "numpy", "roboasm.api"}, modules


@pytest.mark.slow
def test_reference_program_assembles_the_whole_truck_within_tolerance() -> None:
    sim = Simulation(load_layout(TRUCK))
    truck_reference.main(sim.workcell)
    state, design = sim.cell.state, sim.layout.assembly
    steps = {s.part: s for s in design.sequence}
    assembled = [p for p, a in state.parts.items() if a.reason in ("mated", "clamped")]
    assert sorted(assembled) == sorted(p.id for p in design.parts), "every part is assembled"
    for part in assembled:
        host = steps[part].host
        if host is None:
            continue
        want = np.linalg.inv(design.part(host).pose.matrix()) @ design.part(part).pose.matrix()
        got = np.linalg.inv(sim.cell.part_pose(host)) @ sim.cell.part_pose(part)
        assert np.linalg.norm(got[:3, 3] - want[:3, 3]) < 1e-3, part
        axis = np.asarray(steps[part].direction)
        assert np.degrees(np.arccos(np.clip((got[:3, :3] @ axis) @ (want[:3, :3] @ axis), -1, 1))) < 1.0, part
    assert state.vise_clamped == design.base_part
    assert sim.log and all(e.result == "ok" for e in sim.log), [e.error for e in sim.log if e.error]
