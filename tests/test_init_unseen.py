"""The issue's two ordinary assemblies, written the way engineers name parts, assemble after
``roboasm init`` with no hand edit: base part, orientation, sequence and grippers decided together by
what the cell can do (the rest of the corpus is ``benchmarks/bench_designs.py``'s)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from roboasm.design.corpus import CORPUS
from roboasm.design.extract import extract_design
from roboasm.pipeline.budget import RunOptions
from roboasm.pipeline.init import InitReport, init_design
from roboasm.pipeline.jobs import start_run
from roboasm.workcell.layout import Layout


def _init(kind: str, root: Path) -> tuple[InitReport, dict[str, str]]:
    design = CORPUS[kind](root / f"{kind}.step", 0)
    report = init_design(design.path, root / kind)
    assembly = json.loads((root / kind / "assembly.json").read_text())
    return report, {p["name"]: p["id"] for p in assembly["parts"]}


def _run(folder: Path, out: Path) -> None:
    outcome = start_run(folder, "Assemble it", "builtin", out, RunOptions(pictures=False, max_calls=None))
    assert outcome.ok, outcome.record.stop_reason


_WHEEL_DIAMETER = 0.032  # WHL-32x12


def _wheels_lie_in_v_slots(folder: Path, wheels: list[str]) -> None:
    """Every wheel has a V-slot: two rails in the scene, either side of its lowest line, under it."""
    import mujoco

    from roboasm.workcell.layout import load_layout
    from roboasm.workcell.sim import Simulation

    layout = load_layout(folder)
    assert layout.config.tray is not None and set(layout.config.tray.cradles) == set(wheels)
    sim = Simulation(layout)
    model = sim.cell.model
    for wheel in wheels:
        rails = [model.geom(f"tray/cradle/{wheel}/{side}").id for side in "ab"]
        mujoco.mj_forward(model, sim.cell.data)
        centres = [sim.cell.data.geom_xpos[g] for g in rails]
        gap = layout.config.tray.cradles[wheel].size[1]
        apart = float(np.linalg.norm(centres[0] - centres[1]))
        assert gap < apart < _WHEEL_DIAMETER  # either side of its lowest line, under the wheel
        assert np.allclose((centres[0][:2] + centres[1][:2]) / 2, _footprint_centre(layout, wheel), atol=1e-3)
        across = (centres[0] - centres[1]) / apart
        rail = sim.cell.data.geom_xmat[rails[0]].reshape(3, 3)[:, 0]  # a rail's length
        assert abs(float(across @ rail)) < 1e-6 and abs(float(across[2])) < 1e-6


def _footprint_centre(layout: Layout, part: str) -> np.ndarray:
    """The middle of the part's box in its tray slot, seen from above (world x, y)."""
    from roboasm.boxes import corners

    info = layout.assembly.part(part)
    to_part = np.linalg.inv(info.pose.matrix())
    box = corners(info.bbox.min, info.bbox.max) @ to_part[:3, :3].T + to_part[:3, 3]
    slot = layout.part_start[part].matrix()
    world = box @ slot[:3, :3].T + slot[:3, 3]
    return np.asarray((world.min(axis=0)[:2] + world.max(axis=0)[:2]) / 2)


def _order(folder: Path) -> list[str]:
    assembly = json.loads((folder / "assembly.json").read_text())
    return [s["part"] for s in sorted(assembly["sequence"], key=lambda s: s["index"])]


@pytest.mark.slow
def test_the_toy_car_is_built_on_its_chassis_and_assembles(tmp_path: Path) -> None:
    report, ids = _init("toy_car", tmp_path)
    assert report.ready, report.lines()
    chassis = ids["CH-2210-Chassis-ABS-v3"]
    design = (tmp_path / "toy_car" / "design.toml").read_text()
    assert 'up = "+z"' in design and "CH-2210-Chassis-ABS-v3" in design
    assert report.reach[0].startswith(f"base part and orientation: {chassis} (CH-2210-Chassis-ABS-v3), +z up")
    # the cabin is the largest part: the old rule made it the base, with the chassis going in from below
    assert max(
        json.loads((tmp_path / "toy_car" / "assembly.json").read_text())["parts"], key=lambda p: p["volume"]
    )["name"].startswith("CB-Cabin")
    order = _order(tmp_path / "toy_car")
    for k in range(1, 5):  # each wheel before the cap that holds it on
        assert order.index(ids[f"WHL-32x12-TPE-Shore85A-{k}"]) < order.index(ids[f"CAP-6mm-PushOn-Nylon-{k}"])
    cell = (tmp_path / "toy_car" / "workcell.toml").read_text()
    assert "riser" in cell and "pocket" not in cell  # the wheels hang beside the chassis: lifted clear
    _wheels_lie_in_v_slots(tmp_path / "toy_car", [i for n, i in ids.items() if n.startswith("WHL-")])
    assert not any("lies unstably" in w for w in report.warnings)
    _run(tmp_path / "toy_car", tmp_path / "car_run")


@pytest.mark.slow
def test_the_fixture_plates_pins_go_in_before_the_bracket_they_locate(tmp_path: Path) -> None:
    report, ids = _init("fixture_plate", tmp_path)
    assert report.ready, report.lines()
    order = _order(tmp_path / "fixture_plate")
    bracket = next(i for n, i in ids.items() if n.startswith("BRKT-"))
    pins = [i for n, i in ids.items() if n.startswith("DP-")]
    assert len(pins) == 2 and all(order.index(p) < order.index(bracket) for p in pins)
    # the order the cell decided is kept in sequence.yaml, so a plain re-extract gives it again
    again = [s.part for s in extract_design(tmp_path / "fixture_plate").assembly.sequence]
    assert again == order
    # without it (and the grasp check) the disassembly takes the pins out first (they slide up
    # through the bracket's holes), so they would go in last, inside the holes, out of reach
    (tmp_path / "fixture_plate" / "sequence.yaml").unlink()
    plain = [s.part for s in extract_design(tmp_path / "fixture_plate").assembly.sequence]
    assert all(plain.index(p) > plain.index(bracket) for p in pins)
    descriptions = (tmp_path / "fixture_plate" / "descriptions.yaml").read_text()
    assert "socket head cap screw" in descriptions  # SHCS, read as the catalogue writes it
    _run(tmp_path / "fixture_plate", tmp_path / "plate_run")


@pytest.mark.slow
def test_the_casters_nut_is_run_down_by_a_ratcheting_tool(tmp_path: Path) -> None:
    """A ratchet is an ability, not a class: the nut that runs down the axle bolt gets a grasp only
    from a ratcheting gripper, and the run fastens it with one."""
    from roboasm.workcell.config import load_workcell_config

    report, ids = _init("caster", tmp_path)
    assert report.ready, report.lines()
    config = load_workcell_config(tmp_path / "caster" / "workcell.toml")
    nuts = [i for n, i in ids.items() if n.startswith("NUT-")]
    assert nuts
    ratcheting = {g.name for g in config.grippers if g.ratcheting}
    for nut in nuts:
        held = {g.gripper for g in config.grasps if g.part == nut}
        assert held and held <= ratcheting
    outcome = start_run(
        tmp_path / "caster", "Assemble it", "builtin", tmp_path / "run", RunOptions(pictures=False)
    )
    assert outcome.ok, outcome.record.stop_reason
    fastened = [s for s in outcome.record.plan if s.behavior == "Fasten"]
    assert {s.part for s in fastened} >= set(nuts)


@pytest.mark.slow
def test_a_bar_slid_in_along_the_plate_clears_the_vise_on_a_riser(tmp_path: Path) -> None:
    """The linkage's crank goes in sideways, low along its 10 mm plate: at its mate it is over the
    plate, but from its approach it sweeps over the vise top beside it, lower than the open jaws.
    The vise must be clear along the whole insertion: the plate stands on a riser."""
    design = CORPUS["linkage"](tmp_path / "linkage.step", 1)
    report = init_design(design.path, tmp_path / "linkage")
    assert report.ready, report.lines()
    assembly = json.loads((tmp_path / "linkage" / "assembly.json").read_text())
    assert any(s.get("host") and abs(s["direction"][2]) < 0.7 for s in assembly["sequence"])  # sideways
    assert "riser" in (tmp_path / "linkage" / "workcell.toml").read_text()
    _run(tmp_path / "linkage", tmp_path / "run")


def _grippers_of(folder: Path, part: str) -> set[str]:
    from roboasm.workcell.config import load_workcell_config

    return {g.gripper for g in load_workcell_config(folder / "workcell.toml").grasps if g.part == part}


@pytest.mark.slow
def test_a_bearing_pressed_flush_into_its_housing_is_held_by_its_bore(tmp_path: Path) -> None:
    """At its mate a 608 bearing sits flush in the housing's pocket: no fingers get round its outer
    ring, so only the bore gripper, standing closed in its 8 mm bore and opened against it, holds it;
    the run picks it so and presses it home. The same gripper refuses a grasp where its fingers are
    not in a bore, and the bit driver has no fingers to open."""
    from roboasm.api.errors import GraspError, ToolError
    from roboasm.workcell.layout import load_layout
    from roboasm.workcell.sim import Simulation

    report, ids = _init("bearing_block", tmp_path)
    assert report.ready, report.lines()
    folder = tmp_path / "bearing_block"
    bearing = ids["BRG-608ZZ"]
    assert _grippers_of(folder, bearing) == {"bore_gripper"}
    outcome = start_run(folder, "Assemble it", "builtin", tmp_path / "run", RunOptions(pictures=False))
    assert outcome.ok, outcome.record.stop_reason
    picks = [s for s in outcome.record.plan if s.behavior == "Pick" and s.part == bearing]
    assert [s.tool for s in picks] == ["bore_gripper"]
    cell = Simulation(load_layout(folder)).workcell
    right = cell.robot("robot_right")
    right.pick_tool("bore_gripper")
    assert right.gripper is not None
    with pytest.raises(GraspError, match="do not stand in a bore"):
        right.gripper.grasp(bearing)  # the TCP is up at the rack, nowhere near the bearing's bore
    left = cell.robot("robot_left")
    left.return_tool()
    left.pick_tool("bit_driver")
    assert left.gripper is not None
    with pytest.raises(ToolError, match="no fingers"):
        left.gripper.open()


@pytest.mark.slow
def test_set_screws_sunk_in_collars_are_driven_on_a_bit(tmp_path: Path) -> None:
    """A set screw (SHSS ... ISO 4026: the standard says which SHSS) goes radially into its collar
    and ends below the collar's surface: only a bit in its socket holds it there. The block stays
    the base: the vise's jaws are lowered out of the driver's way by a riser, not the screw clamped."""
    report, ids = _init("collar_set", tmp_path)
    assert report.ready, report.lines()
    folder = tmp_path / "collar_set"
    block = ids[next(n for n in ids if n.startswith("BLK-"))]
    assert json.loads((folder / "assembly.json").read_text())["base_part"] == block
    screws = [i for n, i in ids.items() if n.startswith("SHSS-")]
    assert screws and "set screw" in (folder / "descriptions.yaml").read_text()
    for screw in screws:
        assert _grippers_of(folder, screw) == {"bit_driver"}
    outcome = start_run(folder, "Assemble it", "builtin", tmp_path / "run", RunOptions(pictures=False))
    assert outcome.ok, outcome.record.stop_reason
    fastened = {s.part: s.robot for s in outcome.record.plan if s.behavior == "Fasten"}
    assert set(screws) <= set(fastened)


def _init_and_run(kind: str, seed: int, root: Path) -> None:
    design = CORPUS[kind](root / f"{kind}.step", seed)
    report = init_design(design.path, root / kind)
    assert report.ready, report.lines()
    _run(root / kind, root / "run")


@pytest.mark.slow
def test_a_set_screw_whose_bit_hangs_by_the_far_robot_is_driven_by_that_robot(tmp_path: Path) -> None:
    """The collar set of seed 1: a set screw goes in sideways from the right, but the bit driver
    hangs at the left end of the rack, out of the right robot's reach: the left one fetches it and
    drives the screw from the far side (before, the right robot went for the bit and could not)."""
    _init_and_run("collar_set", 1, tmp_path)


@pytest.mark.slow
def test_a_bit_backs_off_a_sideways_set_screw_only_as_far_as_it_reaches_in(tmp_path: Path) -> None:
    """The collar set of seed 2: the left robot drives a set screw sideways near its own base; a
    straight 10 cm retreat folded its arm into itself. It backs off its bit's length and a
    centimetre, and goes home the planned way."""
    _init_and_run("collar_set", 2, tmp_path)


@pytest.mark.slow
def test_a_planned_path_is_judged_by_the_planners_own_contact_rule(tmp_path: Path) -> None:
    """The toy car of seed 1: a wheel carried past an axle. Tested with the motion check's 3 cm
    margin, MuJoCo put the two meshes 0.59 mm deep; without it (the planner's test), under the
    0.5 mm tolerance, so every path the planner found was refused and the Move failed. A contact
    found under the margin is confirmed without it."""
    _init_and_run("toy_car", 1, tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_nested_drive_module_assembles(tmp_path: Path, seed: int) -> None:
    """Its 608 bearing goes in sideways, flush into a pillow block whose axis is 22 mm over the base
    plate: the bore gripper's body, long along its jaws' travel and 40 mm across it, passes over the
    plate (an 80 mm square body met it). The pulley's M3 set screw stands sunk in the hub: the bit,
    as thin as the M3 set screw's 1.5 mm key, follows it into the tapped hole, and its 3 mm end is
    in the bit driver's 3 to 16 mm whatever the rounding (2.9999999 mm was refused). Seed 2 carries
    the pulley past the housing with 1 mm to spare, where the planner's first path grazed it between
    its checks: the search again takes the next seed (the same seed found the same path)."""
    _init_and_run("drive_module", seed, tmp_path)


@pytest.mark.slow
def test_a_headed_pin_flush_in_its_knuckles_is_let_go_short_and_pushed_home(tmp_path: Path) -> None:
    """The hinge's ISO 2341 pin sits in its knuckles to its 1 mm head at its mate: no fingers fit
    there. Its grasp holds it to a stop short of its seat, at most half its length (engaged over the
    rest, it rests on its axis let go); its Insert lets go there and pushes it home, and the plan has
    no Release for it."""
    report, ids = _init("hinge", tmp_path)
    assert report.ready, report.lines()
    pin = next(pid for name, pid in ids.items() if "ISO2341" in name)
    from roboasm.workcell.config import load_workcell_config

    config = load_workcell_config(tmp_path / "hinge" / "workcell.toml")
    pushes = [g.push for g in config.grasps if g.part == pin]
    assert pushes and all(0 < p <= 0.5 * 0.079 for p in pushes), pushes  # PIN-4x79
    _run(tmp_path / "hinge", tmp_path / "run")
    plan = json.loads((tmp_path / "run" / "plan.json").read_text())
    steps = plan["subtasks"] if isinstance(plan, dict) else plan
    assert [s["behavior"] for s in steps if s.get("part") == pin] == ["Pick", "Move", "Insert"]
