"""The reachability report: the truck's cell is reachable; a far tray and a blocked tray are caught."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from roboasm.planning.reach import ReachReport, reachability
from roboasm.workcell.layout import Layout, load_layout

TRUCK = Path(__file__).resolve().parents[1] / "examples" / "skateboard_truck"
TRAY = "pose = { position = [0.0, 0.32, 0.0] }"
ROBOTS = ["robot_left", "robot_right"]


def truck_with_tray_at(tmp: Path, x: float, y: float) -> Layout:
    """A copy of the truck's design folder with the kit tray moved to (x, y)."""
    folder = tmp / f"truck_{x:+.2f}_{y:+.2f}"
    folder.mkdir()
    shutil.copy(TRUCK / "assembly.json", folder / "assembly.json")
    for sub in ("meshes", "collision"):
        shutil.copytree(TRUCK / sub, folder / sub)
    text = (TRUCK / "workcell.toml").read_text(encoding="utf-8")
    assert TRAY in text
    moved = text.replace(TRAY, f"pose = {{ position = [{x}, {y}, 0.0] }}")
    (folder / "workcell.toml").write_text(moved, encoding="utf-8")
    return load_layout(folder)


@pytest.fixture(scope="module")
def truck() -> Layout:
    return load_layout(TRUCK)


@pytest.fixture(scope="module")
def report(truck: Layout) -> ReachReport:
    return reachability(truck)


@pytest.fixture(scope="module")
def far(tmp_path_factory: pytest.TempPathFactory) -> ReachReport:
    return reachability(truck_with_tray_at(tmp_path_factory.mktemp("far"), 2.5, 0.32))


def test_every_target_of_the_truck_is_reached(truck: Layout, report: ReachReport) -> None:
    assert report.problems() == []
    assert report.suggestions == ()
    assert all(row.ok for row in report.rows)
    parts = [p.id for p in truck.assembly.parts]
    expected = {f"slot:{p}" for p in parts} | {f"above:{p}" for p in parts} | {f"approach:{p}" for p in parts}
    expected |= {f"mate:{p}" for p in parts if p != truck.assembly.base_part} | {"vise"}
    expected |= {f"rack:{t}" for t in truck.tool_slots}
    assert {row.target for row in report.rows} == expected
    for name in expected:
        assert report.reached_by(name), name


def test_the_report_names_the_robots_per_target(report: ReachReport) -> None:
    lines = report.lines()
    assert len(lines) == len(report.rows) + 1
    assert lines[-1].startswith("every target is reached")
    slot = next(line for line in lines if line.startswith("slot:part_03 "))
    assert re.search(r"robot_left ok \(\d+( of \d+)? branch(es)?\)", slot)
    assert re.search(r"robot_right ok \(\d+( of \d+)? branch(es)?\)", slot)
    vise = next(row for row in report.rows if row.target == "vise")
    assert vise.kind == "vise" and [r.robot for r in vise.robots] == ROBOTS
    assert all(0 < r.branches <= r.solutions <= 8 for r in vise.robots)


def test_the_report_serialises(report: ReachReport) -> None:
    data = json.loads(report.to_json())
    assert data["problems"] == [] and len(data["rows"]) == len(report.rows)
    row = data["rows"][0]
    assert set(row) >= {"target", "kind", "part", "tool", "position", "robots"}
    assert set(row["robots"][0]) >= {"robot", "ok", "branches", "distance", "reach", "reason"}


def test_the_slender_axle_is_targeted_with_its_configured_grasp(report: ReachReport, truck: Layout) -> None:
    """One grasp for everyone: the report checks the grasp ``grasp_pose`` gives (near the axle's
    trailing end in the truck's workcell.toml), composed with the slot."""
    grasp = truck.grasps[("part_04", "all_purpose_gripper")]
    assert grasp.position[2] > 0.1, "the truck's axle grasp is near the end that goes in last"
    row = next(r for r in report.rows if r.target == "slot:part_04")
    want = truck.part_start["part_04"].compose(grasp).position
    assert np.allclose(row.position, want, atol=1e-6)


def test_a_far_tray_names_its_slots_and_says_where_to_move_it(far: ReachReport, truck: Layout) -> None:
    bad = far.unreachable()
    assert {f"slot:{p.id}" for p in truck.assembly.parts} <= set(bad)
    assert all(name.split(":")[0] in ("slot", "above") for name in bad)
    assert len(far.problems()) >= len(truck.assembly.parts)
    assert all(p.startswith(("slot:", "above:")) and "no robot reaches it" in p for p in far.problems())
    slot = next(row for row in far.rows if row.target == "slot:part_03")
    assert len(slot.robots) == 2 and all(
        not r.ok and r.cause == "beyond reach" and r.distance > r.reach for r in slot.robots
    )
    assert re.search(r"robot_right no: \d\.\d\d m from the shoulder, reach \d\.\d\d m", slot.line())
    (tip,) = far.suggestions
    match = re.search(r"move the tray (\d+\.\d\d) m toward robot_right \(-x\)", tip)
    assert match, tip
    assert 0.4 < float(match.group(1)) < 1.5
    assert any(line.startswith("suggestion: ") and "move the tray" in line for line in far.lines())


def test_the_suggested_move_brings_the_tray_within_reach(far: ReachReport, tmp_path: Path) -> None:
    match = re.search(r"move the tray (\d+\.\d\d) m", far.suggestions[0])
    assert match
    moved = reachability(truck_with_tray_at(tmp_path, 2.5 - float(match.group(1)), 0.32))
    assert moved.problems() == []


def test_a_tray_pushed_into_the_vise_is_blocked_by_named_bodies(tmp_path: Path) -> None:
    blocked = reachability(truck_with_tray_at(tmp_path, 0.0, -0.3))
    bad = blocked.unreachable()
    assert "slot:part_03" in bad
    slot = next(row for row in blocked.rows if row.target == "slot:part_03")
    assert len(slot.robots) == 2
    for answer in slot.robots:
        assert answer.cause == "collision" and answer.solutions > 0 and answer.branches == 0
        assert "vise" in answer.reason and "tool/all_purpose_gripper" in answer.reason
        assert any({"vise", "tool/all_purpose_gripper"} == {c.a, c.b} for c in answer.collisions)
    tips = [s for s in blocked.suggestions if "blocked on every branch by vise" in s]
    assert tips and re.search(r"move the tray \d+\.\d\d m \+y to clear vise", tips[0]), blocked.suggestions
