"""The prompts carry every fact a real model needs, with the workcell's real values.

The SGA's and the TDA's prompts for the bundled truck are rendered as a run renders them, and each
fact is read back from the text a model reads: the named frames' numbers against the simulation's
``frame(name)``, the grasp convention against what ``handling`` accepts between the fingers, the
camera noise against the workcell's constants, the Pose constructor and plain type names in the
API reference, the ratcheting tool, the grasp frames for Pick and the TDA's rules for choosing a robot.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from roboasm.agents.agent import History
from roboasm.agents.tda import tda_history
from roboasm.api.commands import Camera, Gripper, Workcell
from roboasm.api.errors import GraspError
from roboasm.api.reference import render_reference, type_name
from roboasm.facts import CellFacts, facts_from_text
from roboasm.pipeline.agents import make_sga
from roboasm.pipeline.context import build_facts
from roboasm.pipeline.plan import demonstration
from roboasm.planner import BuiltinPlanner
from roboasm.types import Behavior, PartId, Pose
from roboasm.workcell import vision
from roboasm.workcell.config import CameraConfig
from roboasm.workcell.layout import Layout
from roboasm.workcell.sim import Simulation

MM = 1e-3
_NUMBER = r"-?\d+(?:\.\d+)?"
_TUPLE = rf"\(({_NUMBER}(?:, {_NUMBER})*)\)"


@pytest.fixture(scope="module")
def facts(layout: Layout) -> CellFacts:
    return build_facts(layout)


@pytest.fixture(scope="module")
def sga(facts: CellFacts) -> History:
    return make_sga(BuiltinPlanner(), facts, Behavior.PICK).history


@pytest.fixture(scope="module")
def tda(facts: CellFacts) -> History:
    return tda_history(facts, demonstration())


@pytest.fixture(scope="module")
def sim(layout: Layout) -> Simulation:
    return Simulation(layout)


def _context(history: History) -> str:
    return history.context[0].content


def _numbers(text: str) -> tuple[float, ...]:
    return tuple(float(v) for v in text.split(", "))


def _frame_line(text: str, name: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The position and quaternion the prompt's frame list gives ``name``."""
    match = re.search(rf"^- {re.escape(name)}: {_TUPLE}; {_TUPLE}$", text, re.MULTILINE)
    assert match, f"no line for frame {name}"
    return _numbers(match.group(1)), _numbers(match.group(2))


def _same_rotation(q: tuple[float, ...], r: tuple[float, ...]) -> bool:
    return abs(abs(float(np.dot(q, r))) - 1.0) < 1e-3  # q and -q are the same rotation


def _frame_names(layout: Layout) -> list[str]:
    names = [f"slot:{p}" for p in layout.part_start] + ["vise"]
    names += [f"rack:{t}" for t in layout.tool_slots] + [f"home:{r.name}" for r in layout.config.robots]
    names += [f"{kind}:{p.id}" for kind in ("mate", "approach") for p in layout.assembly.parts]
    return names


# --- 1. W: named frames, the world frame, the robots' bases ------------------------------------
def test_every_named_frame_is_given_with_the_simulations_numbers(
    layout: Layout, sim: Simulation, sga: History, tda: History
) -> None:
    names = _frame_names(layout)
    assert len([n for n in names if n.startswith("slot:")]) == len(layout.assembly.parts)
    for text in (_context(sga), _context(tda)):
        for name in names:
            position, quaternion = _frame_line(text, name)
            truth = sim.frame(name)
            assert np.allclose(position, truth.position, atol=1 * MM), name
            assert _same_rotation(quaternion, truth.quaternion), name
    hanger = next(p.id for p in layout.assembly.parts if p.part_class == "hanger")
    position, _ = _frame_line(_context(sga), f"slot:{hanger}")
    assert math.dist(position, sim.frame(f"slot:{hanger}").position) < 1 * MM


def test_each_tool_says_how_far_its_tcp_is_from_the_wrist_centre(
    layout: Layout, sim: Simulation, sga: History, tda: History
) -> None:
    """Measured on the simulated arm: the wrist centre is ``d6`` behind the flange along its z."""
    from roboasm.workcell.kinematics import UR10E

    robot, tool = next(iter(layout.config.mounted.items()))
    flange = sim.cell.flange(robot)
    wrist = flange[:3, 3] - UR10E.d6 * flange[:3, 2]
    measured = float(np.linalg.norm(sim.cell.tcp(tool)[:3, 3] - wrist))
    for text in (_context(sga), _context(tda)):
        match = re.search(rf"^- {tool}\b.*; TCP ({_NUMBER}) m from the wrist centre", text, re.MULTILINE)
        assert match, tool
        assert abs(float(match.group(1)) - measured) < 1 * MM
    assert "`reach` from the shoulder" in _context(tda)


def test_the_world_frame_and_the_robots_bases_are_stated(
    layout: Layout, sim: Simulation, sga: History
) -> None:
    for text in (_context(sga),):
        assert "World frame: origin at the centre of the table top, z up" in text
        for robot in layout.config.robots:
            match = re.search(rf"^- {robot.name}: base at {_TUPLE}, quaternion {_TUPLE};", text, re.MULTILINE)
            assert match, robot.name
            base = Pose.from_matrix(sim.cell.base(robot.name))
            assert np.allclose(_numbers(match.group(1)), base.position, atol=1 * MM)
            assert _same_rotation(_numbers(match.group(2)), base.quaternion)


def test_the_facts_block_parses_back_and_is_the_same_for_every_sga(facts: CellFacts, sga: History) -> None:
    parsed = facts_from_text(_context(sga))
    assert parsed == facts and parsed.frames and parsed.frame("vise").position == facts.frame("vise").position
    fasten = make_sga(BuiltinPlanner(), facts, Behavior.FASTEN).history
    assert _context(fasten) == _context(sga)  # byte-identical: a cached prefix


# --- 2. the grasp convention --------------------------------------------------------------------
CONVENTION = (
    "TCP sits at the finger tips",
    "TCP +z points out of the flange along the tool",
    "towards the part at a grasp",
    "the fingers close along TCP x",
    "a finger's width lies along TCP y",
    "CAD product frame",
)


def test_the_grasp_convention_is_in_the_prompt_and_the_api() -> None:
    from roboasm.api import commands

    for phrase in CONVENTION:
        assert phrase in " ".join((commands.__doc__ or "").split()), phrase
    for doc in (Workcell.grasp_pose.__doc__, Gripper.grasp.__doc__, Gripper.held_grasp.__doc__):
        text = " ".join((doc or "").split())
        assert "finger tips" in text and "+z along the tool towards the part" in text, doc
    grasp = " ".join((Gripper.grasp.__doc__ or "").split())
    assert "along x, the direction the fingers close in" in grasp and "width along y" in grasp
    assert "``-finger_length`` (towards the flange) to 0 (the tips)" in grasp


def test_the_prompt_states_the_convention(sga: History) -> None:
    text = " ".join(_context(sga).split())
    for phrase in CONVENTION:
        assert phrase in text, phrase


def test_the_convention_is_what_the_fingers_accept(sim: Simulation, layout: Layout) -> None:
    """A part centred just behind the finger tips is between the fingers; moved out along TCP x, y or
    beyond ``finger_length`` along -z it is not (``handling._width_between_fingers``)."""
    tool = "all_purpose_gripper"
    wheel = next(p.id for p in layout.assembly.parts if p.part_class == "wheel")
    spec, opening = layout.config.gripper(tool), sim.cell.state.fingers[tool]
    lo, hi = sim.handler.local_box[wheel]
    half = (hi - lo) / 2

    def rel(x: float, y: float, z: float) -> np.ndarray:
        m = np.eye(4)
        m[:3, 3] = np.array([x, y, z]) - (lo + hi) / 2
        return m

    width = sim.handler._width_between_fingers(tool, wheel, rel(0.0, 0.0, -half[2]))
    assert width == pytest.approx(2 * half[0])
    for outside in (
        rel(opening / 2, 0.0, -half[2]),  # along x: into a finger
        rel(0.0, half[1] + spec.finger_size[1] / 2 + MM, -half[2]),  # along y: beside the fingers
        rel(0.0, 0.0, half[2] + MM),  # along +z: beyond the tips, away from the flange
        rel(0.0, 0.0, -spec.finger_length - half[2] - MM),  # along -z: behind the palm
    ):
        with pytest.raises(GraspError):
            sim.handler._width_between_fingers(tool, wheel, outside)


def test_each_parts_box_centre_and_each_tools_fingers_are_given(
    sim: Simulation, layout: Layout, sga: History
) -> None:
    text = _context(sga)
    for part in layout.assembly.parts:
        match = re.search(rf"^- {part.id} .*box centre at {_TUPLE} in its frame", text, re.MULTILINE)
        assert match, part.id
        lo, hi = sim.handler.local_box[part.id]
        assert np.allclose(_numbers(match.group(1)), (lo + hi) / 2, atol=1 * MM), part.id
    for g in layout.config.grippers:
        line = next(x for x in text.splitlines() if x.startswith(f"- {g.name} ("))
        assert f"fingers {g.finger_length * 1000:.1f} mm long" in line
        assert (
            f"{g.finger_size[0] * 1000:.1f} mm thick (TCP x) by {g.finger_size[1] * 1000:.1f} mm wide (TCP y)"
            in line
        )
    assert "fingers 90.0 mm long" in text  # the baseplate gripper's long fingers


# --- 3. and 6. the reference: Pose's constructor, plain type names -----------------------------
def test_the_reference_shows_the_pose_constructor_and_attributes() -> None:
    text = render_reference()
    assert '    Pose(position=(x, y, z), quaternion=(w, x, y, z), frame="world")' in text
    assert "    position: tuple[float, float, float] = (0.0, 0.0, 0.0)" in text
    assert "    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)" in text
    assert '    frame: str = "world"' in text
    assert Pose(position=(0.1, 0.2, 0.3), quaternion=(1.0, 0.0, 0.0, 0.0), frame="world").frame == "world"


def test_types_render_as_plain_names() -> None:
    text = render_reference()
    for raw in ("<class", "Annotated[", "StringConstraints", "typing.", "Optional[", "NoneType"):
        assert raw not in text, raw
    for line in (
        "    id: PartId",
        "    host: PartId | None",
        "    name: str",
        "    mass: float",
        "    parts() -> list[PartInfo]",
        "    size: tuple[float, float, float]",
        "    mounted_on: str | None",
        "    frame(name: str) -> Pose",
        "PartId = str",
    ):
        assert line in text, line
    assert (
        type_name(str) == "str"
        and type_name(PartId) == "PartId"
        and type_name(PartId | None) == "PartId | None"
    )
    assert type_name(str | None) == "str | None" and type_name(list[Pose]) == "list[Pose]"
    assert type_name(tuple[float, ...]) == "tuple[float, ...]"


# --- 4. the ratcheting tool ---------------------------------------------------------------------
def test_tools_say_whether_they_ratchet(sim: Simulation, layout: Layout, sga: History, tda: History) -> None:
    assert "    ratcheting: bool  # " in render_reference()
    info = {t.name: t.ratcheting for t in sim.workcell.tools()}
    assert info == {g.name: g.ratcheting for g in layout.config.grippers} and info["ratcheting_gripper"]
    for text in (_context(sga), _context(tda)):
        for g in layout.config.grippers:
            line = next(x for x in text.splitlines() if x.startswith(f"- {g.name}"))
            assert ("ratcheting" in line.replace(g.name, "")) == g.ratcheting, line


# --- 5. the camera's noise ----------------------------------------------------------------------
def test_detect_states_the_noise_the_workcell_adds(layout: Layout, sga: History) -> None:
    doc = " ".join((Camera.detect.__doc__ or "").split())
    noise = CameraConfig.model_fields["noise_position"].default
    angle = CameraConfig.model_fields["noise_angle_deg"].default
    assert f"{noise * 1000:.1f} mm per axis" in doc and f"{angle} degrees" in doc
    assert f"always {vision.CONFIDENCE}" in doc
    assert f"{vision.NEAR} to {vision.FAR} m in front" in doc and "meets the part before anything else" in doc
    text = _context(sga)
    for robot in layout.config.robots:
        assert robot.camera is not None
        said = f"{robot.camera.name} (detections off by {robot.camera.noise_position * 1000:.1f} mm per axis"
        assert said in text and f"{robot.camera.noise_angle_deg} degrees" in text


# --- 7. the TDA's rules for choosing a robot ----------------------------------------------------
def test_the_tda_is_told_how_to_choose_a_robot(layout: Layout, tda: History) -> None:
    rules = " ".join(tda.system[0].content.split())
    assert "Choosing the robot for a part" in rules
    assert 'It must reach the part\'s tray slot, its "approach:<part>" target' in rules
    assert (
        "A robot prefers tools on its own side of the rack" in rules
        and "takes it from the other side" in rules
    )
    assert "A robot must not work where the other robot is working" in rules
    assert 'the other one goes home first: plan a "Home" subtask for it' in rules
    text = _context(tda)
    bases = {r.name: r.base.position for r in layout.config.robots}
    for tool, slot in layout.tool_slots.items():
        nearest = min(bases, key=lambda r: math.dist(bases[r][:2], slot.position[:2]))
        line = next(x for x in text.splitlines() if x.startswith(f"- {tool}:"))
        assert line.endswith(f"on {nearest}'s side of the rack."), line
    for robot in layout.config.robots:
        assert f"- {robot.name}: base at ({', '.join(str(v) for v in robot.base.position)})" in text


# --- 8. grasps for Pick -------------------------------------------------------------------------
def test_grasp_pose_is_the_grasp_for_pick(sga: History) -> None:
    doc = " ".join((Workcell.grasp_pose.__doc__ or "").split())
    assert "the one to use for Pick" in doc and "checked to let the part be inserted while held there" in doc
    system = " ".join(sga.system[0].content.split())
    assert "Pick with `grasp_pose(part, tool)`" in system
    assert "grasp_pose for all_purpose_gripper" in _context(sga)


def test_each_parts_bores_are_given_as_the_design_has_them(layout: Layout, sga: History) -> None:
    """An inside grip is chosen by bore diameter: every part's line lists its holes' diameters (mm),
    read back from the text against the assembly's holes."""
    text = _context(sga)
    holed = {h.part for h in layout.assembly.holes}
    assert holed
    for part in layout.assembly.parts:
        line = next(row for row in text.splitlines() if row.startswith(f"- {part.id} "))
        match = re.search(r"; bores ([\d., ]+) mm across", line)
        if part.id not in holed:
            assert match is None
            continue
        assert match, line
        said = sorted(float(v) for v in match.group(1).split(", "))
        want = sorted({round(h.diameter * 1e3, 1) for h in layout.assembly.holes if h.part == part.id})
        assert said == pytest.approx(want, abs=0.051)


def test_a_script_reads_each_parts_box_centre_as_the_prompt_gives_it(
    facts: CellFacts, sim: Simulation
) -> None:
    """The facts say "box centre at ... in its frame"; PartInfo carries the same numbers, so a script
    need not copy them from the prompt (some of the truck's parts have their CAD origin off their middle)."""
    infos = {p.id: p for p in sim.workcell.parts()}
    assert {p.id: p.centre for p in facts.parts} == {pid: infos[pid].centre for pid in infos}
    assert any(math.dist(p.centre, (0.0, 0.0, 0.0)) > 0.01 for p in infos.values())
