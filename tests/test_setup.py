"""Choosing the base part and the orientation together: the turn of an up axis, the face a turned
part rests on, and the search over candidates (which stops at the first feasible one and otherwise
keeps the one with the fewest problems)."""

from __future__ import annotations

import numpy as np
import pytest

from roboasm.design.extract import upright
from roboasm.planning.setup import (
    FEASIBLE,
    MOST_CANDIDATES,
    NO_SEQUENCE,
    UNHELD,
    UNREACHED,
    UPS,
    Setup,
    _under,
    candidates,
    choose_setup,
)
from roboasm.workcell.handling import _lowest_face


@pytest.mark.parametrize("up", UPS)
def test_each_up_axis_is_turned_to_plus_z_by_a_proper_rotation(up: str) -> None:
    turn = upright(up)[:3, :3]
    axis = np.zeros(3)
    axis["xyz".index(up[1])] = 1.0 if up[0] == "+" else -1.0
    assert np.allclose(turn @ axis, [0.0, 0.0, 1.0])
    assert np.allclose(turn @ turn.T, np.eye(3))
    assert np.isclose(np.linalg.det(turn), 1.0)
    assert np.allclose(upright(up)[:3, 3], 0.0)


def test_an_upside_down_part_rests_on_its_own_top_face() -> None:
    lo, hi = np.array([-0.01, -0.02, 0.0]), np.array([0.01, 0.02, 0.03])
    upside_down = upright("-z")[:3, :3]
    face = _lowest_face(lo, hi, upside_down)
    assert np.allclose(face[:, 2], 0.03)  # the part frame's top: it faces down now
    assert np.allclose(_lowest_face(lo, hi, np.eye(3))[:, 2], 0.0)
    on_its_side = upright("+x")[:3, :3]  # its +x face up, so its -x face down
    assert np.allclose(_lowest_face(lo, hi, on_its_side)[:, 0], -0.01)


class _Part:
    def __init__(self, name: str) -> None:
        self.name = name


class _Assembly:
    """The little of an Assembly that :func:`choose_setup` reads once candidates are given."""

    def part(self, pid: str) -> _Part:
        return _Part(pid.upper())


Judged = tuple[int, tuple[str, ...]]


def _search(monkeypatch: pytest.MonkeyPatch, problems: dict[tuple[str, str], Judged]) -> Setup:
    import roboasm.planning.setup as setup_module

    order = list(problems)
    monkeypatch.setattr(setup_module, "candidates", lambda assembly, geo: order)
    tried: list[tuple[str, str]] = []

    def attempt(base: str, up: str) -> Judged:
        tried.append((base, up))
        return problems[(base, up)]

    found = choose_setup(_Assembly(), {}, attempt)  # type: ignore[arg-type]
    assert [(c.base, c.up) for c in found.tried] == tried
    return found


def test_the_search_stops_at_the_first_feasible_candidate(monkeypatch: pytest.MonkeyPatch) -> None:
    found = _search(
        monkeypatch,
        {
            ("cabin", "+z"): (NO_SEQUENCE, ("part_01 goes in from below",)),
            ("chassis", "+z"): (FEASIBLE, ()),
            ("cabin", "-z"): (FEASIBLE, ()),
        },
    )
    assert (found.chosen.base, found.chosen.up) == ("chassis", "+z")
    assert len(found.tried) == 2
    lines = found.lines()
    assert lines[0] == "base part and orientation: chassis (CHASSIS), +z up: feasible"
    assert lines[1] == "  tried: cabin (CABIN), +z up: part_01 goes in from below"


def test_without_a_feasible_candidate_the_fewest_problems_win(monkeypatch: pytest.MonkeyPatch) -> None:
    problems = {
        (f"p{k}", "+z"): (UNREACHED, tuple(f"problem {j}" for j in range(1 + (k + 3) % 5))) for k in range(20)
    }
    found = _search(monkeypatch, problems)
    assert len(found.tried) == MOST_CANDIDATES
    assert len(found.chosen.problems) == 1
    assert found.untried == 20 - MOST_CANDIDATES
    assert "no candidate is free of problems" in found.lines()[0]
    assert found.lines()[-1].startswith(f"  not tried: {20 - MOST_CANDIDATES} more")


def test_candidates_are_every_host_on_every_face() -> None:
    from pathlib import Path

    from roboasm.design.model import load_assembly
    from roboasm.planning.grasps import shapes

    truck = Path(__file__).resolve().parents[1] / "examples" / "skateboard_truck"
    assembly = load_assembly(truck / "assembly.json")
    found = candidates(assembly, shapes(assembly, truck))
    assert len(found) == len(set(found))
    bases = {b for b, _ in found}
    assert assembly.base_part in bases
    assert {up for b, up in found if b == assembly.base_part} == set(UPS)
    assert found[0][1] == "+z"  # as drawn first
    geo = shapes(assembly, truck)
    touching: dict[str, set[str]] = {p.id: set() for p in assembly.parts}
    for c in assembly.contacts:
        touching[c.a].add(c.b)
        touching[c.b].add(c.a)
    under = [_under(geo, b, touching[b], up) for b, up in found]
    assert under == sorted(under)  # a part under the base part puts a candidate back
    hanger = next(p.id for p in assembly.parts if "Hanger" in p.name)
    assert _under(geo, hanger, touching[hanger], "+z") == 1  # the base plate is under it as drawn


def test_a_candidate_that_got_further_wins_whatever_its_count(monkeypatch: pytest.MonkeyPatch) -> None:
    """One part from below is worse than two unreached targets: that set-up can be built at all."""
    found = _search(
        monkeypatch,
        {
            ("plate", "+z"): (NO_SEQUENCE, ("part_02 goes in from below",)),
            ("plate", "+x"): (UNREACHED, ("approach:part_03: no robot reaches it", "slot:part_04: ...")),
            ("bolt", "+z"): (UNHELD, ("no gripper holds part_03 at its mate", "and part_05")),
        },
    )
    assert (found.chosen.base, found.chosen.up, found.chosen.stage) == ("plate", "+x", UNREACHED)
