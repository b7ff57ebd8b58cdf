"""The no-teleport rules, each shown by a concrete scenario in real MuJoCo."""

from __future__ import annotations

import numpy as np
import pytest

from roboasm.api import CollisionError, FastenError, GraspError, InsertionError, ToolError
from roboasm.boxes import moved
from roboasm.types import Pose
from roboasm.workcell.sim import Simulation


def _id(sim: Simulation, name: str, k: int = 0) -> str:
    return [p.id for p in sim.workcell.parts() if p.name == name][k]


def _at(frame: Pose, rel: Pose) -> Pose:
    return Pose.from_matrix(frame.matrix() @ rel.matrix())


def _up(p: Pose, dz: float, dx: float = 0.0, dy: float = 0.0) -> Pose:
    x, y, z = p.position
    return Pose(position=(x + dx, y + dy, z + dz), quaternion=p.quaternion)


def _pick(sim: Simulation, robot: str, tool: str, part: str, *, dx: float = 0.0, dy: float = 0.0) -> Pose:
    """Fetch ``tool`` and grasp ``part`` in its tray slot (optionally off-centre); return the grasp."""
    wc = sim.workcell
    r = wc.robot(robot)
    if r.gripper is None or r.gripper.name != tool:
        if r.gripper is not None:
            r.return_tool()
        r.pick_tool(tool)
    grasp = _up(_at(wc.frame(f"slot:{part}"), wc.grasp_pose(part, tool)), 0.0, dx, dy)
    r.move_to(_up(grasp, 0.1))
    r.move_linear(grasp)
    gripper = r.gripper
    assert gripper is not None
    gripper.grasp(part)
    r.move_linear(_up(grasp, 0.1))
    return grasp


def test_a_gripper_that_cannot_hold_the_part_says_which_can(sim: Simulation) -> None:
    wc = sim.workcell
    kingpin = _id(sim, "Kingpin")
    r = wc.robot("robot_right")
    gripper = r.pick_tool("baseplate_gripper")
    grasp = _at(wc.frame(f"slot:{kingpin}"), wc.grasp_pose(kingpin, "kingpin_gripper"))
    r.move_to(_up(grasp, 0.1))
    with pytest.raises(
        GraspError, match=r"baseplate_gripper cannot hold part_\d+ \(bolt\).*tools that can: kingpin_gripper"
    ):
        gripper.grasp(kingpin)
    assert sim.cell.state.parts[kingpin].parent == "world" and gripper.holding is None


def test_a_part_outside_the_fingers_cannot_be_grasped(sim: Simulation) -> None:
    r = sim.workcell.robot("robot_right")
    gripper = r.pick_tool("baseplate_gripper")
    base = _id(sim, "Base")
    centre = r"\(-?\d+\.\d, -?\d+\.\d, -?\d+\.\d\) mm in the TCP frame"
    with pytest.raises(
        GraspError, match=f"not between the open fingers of baseplate_gripper: its centre is at {centre}"
    ):
        gripper.grasp(base)  # the TCP is nowhere near the tray
    assert gripper.holding is None


def test_a_part_beside_the_fingers_is_grasped_only_if_it_reaches_under_them(sim: Simulation) -> None:
    """The fingers are 20 mm wide: a part whose edge is 5 mm under them is held, 5 mm beside them not."""
    wc, base = sim.workcell, _id(sim, "Base")
    r = wc.robot("robot_right")
    gripper = r.pick_tool("baseplate_gripper")
    grasp = _at(wc.frame(f"slot:{base}"), wc.grasp_pose(base, "baseplate_gripper"))
    _, hi = moved(*sim.handler.local_box[base], np.linalg.inv(grasp.matrix()) @ sim.cell.part_pose(base))
    half = sim.layout.config.gripper("baseplate_gripper").finger_size[1] / 2
    beside, under = (_at(grasp, Pose(position=(0.0, hi[1] + half + d, 0.0))) for d in (0.005, -0.005))
    r.move_to(_up(beside, 0.1))
    r.move_linear(beside)
    with pytest.raises(GraspError, match="not between the open fingers"):
        gripper.grasp(base)
    r.move_linear(under)
    gripper.grasp(base)
    assert gripper.holding == base


def _sim_with(layout, tool: str, holds: dict[str, float] | None = None, **fields: float) -> Simulation:  # type: ignore[no-untyped-def]
    """A fresh cell whose gripper ``tool`` is configured with ``fields`` (and ``holds`` limits)."""
    from dataclasses import replace

    def changed(g):  # type: ignore[no-untyped-def]
        update: dict[str, object] = dict(fields) | (
            {"holds": g.holds.model_copy(update=holds)} if holds else {}
        )
        return g.model_copy(update=update) if g.name == tool else g

    cfg = layout.config
    grippers = [changed(g) for g in cfg.grippers]
    return Simulation(replace(layout, config=cfg.model_copy(update={"grippers": grippers})))


def test_a_part_heavier_than_the_tool_carries_cannot_be_grasped(layout) -> None:  # type: ignore[no-untyped-def]
    base = _id(Simulation(layout), "Base")
    sim = _sim_with(layout, "baseplate_gripper", holds={"max_mass": layout.assembly.part(base).mass - 0.01})
    with pytest.raises(GraspError, match=rf"{base} weighs \d\.\d\d kg, more than baseplate_gripper's"):
        _pick(sim, "robot_right", "baseplate_gripper", base)
    assert sim.cell.state.parts[base].parent == "world"


def test_a_part_wider_than_the_tool_grips_cannot_be_grasped(layout) -> None:  # type: ignore[no-untyped-def]
    sim = _sim_with(layout, "baseplate_gripper", holds={"max_width": 0.07})  # the base is 80 mm across
    base = _id(sim, "Base")
    with pytest.raises(
        GraspError, match=rf"{base} is 80\.0 mm across the fingers; baseplate_gripper grips 50 to 70"
    ):
        _pick(sim, "robot_right", "baseplate_gripper", base)
    assert sim.cell.state.parts[base].parent == "world"


def test_an_empty_tool_opens_to_any_width_within_its_stroke(sim: Simulation) -> None:
    gripper = sim.workcell.robot("robot_right").pick_tool("baseplate_gripper")
    stroke = sim.layout.config.gripper("baseplate_gripper").stroke
    for width, want in ((0.03, 0.03), (stroke, stroke), (None, stroke)):
        gripper.open(width)
        assert sim.cell.state.fingers["baseplate_gripper"] == want
    gripper.close()
    assert sim.cell.state.fingers["baseplate_gripper"] == 0.0
    for width in (-0.001, stroke + 0.001):
        with pytest.raises(ToolError, match=r"baseplate_gripper opens 0 to 100 mm"):
            gripper.open(width)


def test_the_fingers_on_a_part_open_only_by_release(sim: Simulation) -> None:
    base = _id(sim, "Base")
    _pick(sim, "robot_right", "baseplate_gripper", base)
    gripper = sim.workcell.robot("robot_right").gripper
    assert gripper is not None
    for command in (gripper.open, gripper.close):
        with pytest.raises(ToolError, match="baseplate_gripper holds a part; use release"):
            command()
    assert gripper.holding == base


def test_a_release_backs_the_fingers_off_by_the_release_room(layout) -> None:  # type: ignore[no-untyped-def]
    sim = _sim_with(layout, "baseplate_gripper", release_room=0.004)
    base = _id(sim, "Base")
    grasp = _pick(sim, "robot_right", "baseplate_gripper", base)
    width = sim.cell.state.fingers["baseplate_gripper"]
    r = sim.workcell.robot("robot_right")
    r.move_linear(grasp)  # back down into the slot
    assert r.gripper is not None
    r.gripper.release()
    assert sim.cell.state.parts[base].reason == "placed" and base not in sim.cell.state.dropped
    assert sim.cell.state.fingers["baseplate_gripper"] == pytest.approx(width + 0.008, abs=1e-9)


def test_releasing_an_empty_tool_opens_it_fully(layout) -> None:  # type: ignore[no-untyped-def]
    """The release room spares a part's neighbours; with no part the fingers open all the way."""
    sim = _sim_with(layout, "baseplate_gripper", release_room=0.004)
    gripper = sim.workcell.robot("robot_right").pick_tool("baseplate_gripper")
    gripper.close()
    gripper.release()
    assert (
        sim.cell.state.fingers["baseplate_gripper"] == sim.layout.config.gripper("baseplate_gripper").stroke
    )
    assert gripper.holding is None and sim.log[-1].effects == {}


def test_an_off_centre_grasp_stays_off_centre(sim: Simulation) -> None:
    base = _id(sim, "Base")
    grasp = _pick(sim, "robot_right", "baseplate_gripper", base, dy=0.006)
    rel = np.linalg.inv(sim.cell.tcp("baseplate_gripper")) @ sim.cell.part_pose(base)
    start = sim.layout.part_start[base].matrix()
    assert np.allclose(np.linalg.inv(grasp.matrix()) @ start, rel, atol=1e-9), "part kept its actual offset"
    assert abs(rel[1, 3]) == pytest.approx(0.006, abs=1e-9)
    lifted = sim.cell.part_pose(base)
    assert lifted[2, 3] == pytest.approx(start[2, 3] + 0.1, abs=1e-6)


def test_a_part_released_in_the_air_falls_and_is_recorded_as_dropped(sim: Simulation) -> None:
    base = _id(sim, "Base")
    grasp = _pick(sim, "robot_right", "baseplate_gripper", base)
    r = sim.workcell.robot("robot_right")
    # over the bare table 0.3 m up, 7 cm beyond the vise's edge: only straight down misses the vise
    r.move_linear(_up(grasp, 0.2, dx=-0.16, dy=-0.85))
    gripper = r.gripper
    assert gripper is not None
    gripper.release()
    state = sim.cell.state
    assert state.parts[base].reason == "dropped" and base in state.dropped
    assert sim.cell.part_pose(base)[2, 3] == pytest.approx(0.0, abs=1e-3), "it lies on the table top"


def _kingpin_on_the_fixture(sim: Simulation, yaw_deg: float = 0.0) -> str:
    """robot_left sets the kingpin (the base part) on its head on the fixture, ``yaw_deg`` about its axis."""
    wc = sim.workcell
    kingpin = _id(sim, "Kingpin")
    assert sim.layout.assembly.base_part == kingpin
    _pick(sim, "robot_left", "kingpin_gripper", kingpin)
    r = wc.robot("robot_left")
    turn = Pose.from_axis_angle((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), np.radians(yaw_deg))
    place = _at(_at(wc.frame(f"mate:{kingpin}"), turn), wc.grasp_pose(kingpin, "kingpin_gripper"))
    r.move_to(_up(place, 0.1))
    r.move_linear(place)
    gripper = r.gripper
    assert gripper is not None
    gripper.release()
    return kingpin


def test_the_kingpin_set_on_the_fixture_rests_and_can_be_clamped(sim: Simulation) -> None:
    wc = sim.workcell
    with pytest.raises(GraspError, match="does not rest at the vise's clamp pose"):
        wc.vise.clamp()
    kingpin = _kingpin_on_the_fixture(sim, yaw_deg=1.0)  # the clamp takes up to 2 degrees
    assert sim.cell.state.parts[kingpin].reason == "placed", "it rests on its head on the fixture"
    wc.vise.clamp()
    assert wc.vise.holding == kingpin and sim.cell.state.parts[kingpin].parent == "vise"
    assert sim.cell.state.vise_opening == sim.layout.config.vise.jaw_opening, "a chuck leaves the jaws open"


def test_vise_jaws_close_on_the_part_they_clamp(layout) -> None:  # type: ignore[no-untyped-def]
    from dataclasses import replace

    cfg = layout.config
    jaws = cfg.model_copy(update={"vise": cfg.vise.model_copy(update={"clamp": "jaws"})})
    sim = Simulation(replace(layout, config=jaws))
    kingpin = _kingpin_on_the_fixture(sim)
    sim.workcell.vise.clamp()
    lo, hi = sim.handler.local_box[kingpin]  # it stands square to the vise: its x extent is across the jaws
    assert sim.cell.state.vise_opening == pytest.approx(float(hi[0] - lo[0]), abs=1e-9)
    assert sim.cell.state.vise_opening < cfg.vise.jaw_opening


def test_the_vise_lets_go_of_the_kingpin_where_it_stands(sim: Simulation) -> None:
    kingpin = _kingpin_on_the_fixture(sim)
    sim.workcell.vise.clamp()
    pose = sim.cell.part_pose(kingpin)
    sim.workcell.vise.release()
    att = sim.cell.state.parts[kingpin]
    assert sim.workcell.vise.holding is None and (att.parent, att.reason) == ("world", "placed")
    assert np.allclose(sim.cell.part_pose(kingpin), pose, atol=1e-9)


def test_insertion_fails_with_the_misalignment_and_moves_nothing(sim: Simulation) -> None:
    wc = sim.workcell
    base, hanger = _id(sim, "Base"), _id(sim, "Hanger")
    axle = _id(sim, "Axle")
    _pick(sim, "robot_left", "all_purpose_gripper", axle)
    r = wc.robot("robot_left")
    before = r.joints()
    with pytest.raises(InsertionError, match=r"misaligned by \d+\.\d\d mm and \d+\.\d\d degrees") as info:
        r.insert(hanger)
    assert info.value.offset_mm > 1.0
    assert r.joints() == before
    del base


def _up_to_the_kingpin_nut(sim: Simulation) -> tuple[str, str]:
    """Run the reference program's first steps; hold the kingpin nut 3 cm above its seat."""
    from .programs import truck_reference as ref

    wc = sim.workcell
    kingpin, plate, hanger = _id(sim, "Kingpin"), _id(sim, "Base"), _id(sim, "Hanger")
    ref.place_base(wc, "robot_left", "kingpin_gripper", kingpin)
    ref.mount(wc, "robot_right", plate, ref.pick(wc, "robot_right", "baseplate_gripper", plate), backoff=0.09)
    ref.mount(
        wc, "robot_left", hanger, ref.pick(wc, "robot_left", "all_purpose_gripper", hanger), backoff=0.06
    )
    nut = next(p.id for p in wc.parts() if p.name == "Nut" and p.host == kingpin)
    grasp = ref.pick(wc, "robot_right", "ratcheting_gripper", nut)
    above = ref._shift(ref._compose(wc.frame(f"mate:{nut}"), grasp), np.array([0.0, 0.0, 0.03]))
    right = wc.robot("robot_right")
    right.move_to(_up(above, 0.05))
    right.move_linear(above)
    return nut, kingpin


def test_fastening_needs_a_started_thread(sim: Simulation) -> None:
    nut, kingpin = _up_to_the_kingpin_nut(sim)
    right = sim.workcell.robot("robot_right")
    with pytest.raises(FastenError, match=r"no started thread: part_\d+ is 30\.0 mm from its seat"):
        right.fasten()
    right.insert(kingpin, distance=0.015)  # onto the end of the thread
    right.fasten()
    assert sim.cell.state.parts[nut].reason == "mated"


def test_fastening_needs_a_ratcheting_tool(layout) -> None:  # type: ignore[no-untyped-def]
    """Give the all-purpose gripper nuts to hold: it still cannot run one down a thread."""
    from dataclasses import replace

    cfg = layout.config
    grippers = [
        g.model_copy(update={"holds": g.holds.model_copy(update={"classes": [*g.holds.classes, "nut"]})})
        if g.name == "all_purpose_gripper"
        else g
        for g in cfg.grippers
    ]
    from .programs import truck_reference as ref

    sim = Simulation(replace(layout, config=cfg.model_copy(update={"grippers": grippers})))
    wc = sim.workcell
    nut = _id(sim, "Nut", 0)
    ref.pick(wc, "robot_left", "all_purpose_gripper", nut, wc.grasp_pose(nut, "ratcheting_gripper"))
    with pytest.raises(FastenError, match="all_purpose_gripper cannot run a nut down a thread"):
        wc.robot("robot_left").fasten()
    empty = Simulation(layout).workcell.robot("robot_right")
    with pytest.raises(ToolError, match=r"needs a held nut"):
        empty.fasten()


def _hanger_in_vise(sim: Simulation) -> tuple[str, str]:
    """robot_left sets the hanger on the fixture with its bore along y; returns (hanger, axle)."""
    wc = sim.workcell
    hanger, axle = _id(sim, "Hanger"), _id(sim, "Axle")
    _pick(sim, "robot_left", "all_purpose_gripper", hanger)
    left = wc.robot("robot_left")
    rel = np.linalg.inv(sim.cell.tcp("all_purpose_gripper")) @ sim.cell.part_pose(hanger)
    place = Pose.from_matrix(wc.frame("vise").matrix() @ np.linalg.inv(rel))
    left.move_to(_up(place, 0.1))
    left.move_linear(place)
    assert left.gripper is not None
    left.gripper.release()
    left.move_linear(_up(place, 0.1))
    return hanger, axle


def _axle_before_the_hanger(sim: Simulation) -> tuple[str, str, Pose]:
    """The hanger on the fixture, the axle held 24 cm before its seat on the bore axis: hanger, axle, TCP."""
    wc = sim.workcell
    hanger, axle = _hanger_in_vise(sim)
    left = wc.robot("robot_left")
    grasp_rel = wc.grasp_pose(axle, "all_purpose_gripper")  # near its trailing end: the middle goes in
    assert grasp_rel.position[2] > 0.1
    grasp = _at(wc.frame(f"slot:{axle}"), grasp_rel)
    left.move_to(_up(grasp, 0.1))
    left.move_linear(grasp)
    assert left.gripper is not None
    left.gripper.grasp(axle)
    left.move_linear(_up(grasp, 0.1))
    mate = sim.handler.mate(axle, hanger)
    rel = np.linalg.inv(sim.cell.tcp("all_purpose_gripper")) @ sim.cell.part_pose(axle)
    start = mate.target.copy()
    start[:3, 3] -= 0.24 * mate.axis
    return hanger, axle, Pose.from_matrix(start @ np.linalg.inv(rel))


def test_an_axle_2_mm_off_the_bore_axis_is_not_inserted(sim: Simulation) -> None:
    hanger, _, tcp_start = _axle_before_the_hanger(sim)
    left = sim.workcell.robot("robot_left")
    off = _up(tcp_start, 0.002)  # the bore runs along y: 2 mm up is 2 mm across its axis
    left.move_to(_up(off, 0.08))
    left.move_linear(off)
    with pytest.raises(InsertionError, match="misaligned by") as info:
        left.insert(hanger)
    assert info.value.offset_mm == pytest.approx(2.0, abs=0.01) and info.value.angle_deg < 0.1


def test_an_aligned_axle_slides_into_the_hanger_and_ends_at_its_mate_pose(sim: Simulation) -> None:
    hanger, axle, tcp_start = _axle_before_the_hanger(sim)
    left = sim.workcell.robot("robot_left")
    assert left.gripper is not None
    left.move_to(_up(tcp_start, 0.08))
    left.move_linear(tcp_start)
    left.insert(hanger)
    state = sim.cell.state
    assert state.parts[axle].parent == f"part:{hanger}" and state.parts[axle].reason == "mated"
    design = sim.layout.assembly
    want = np.linalg.inv(design.part(hanger).pose.matrix()) @ design.part(axle).pose.matrix()
    got = np.linalg.inv(sim.cell.part_pose(hanger)) @ sim.cell.part_pose(axle)
    assert np.allclose(got[:3, 3], want[:3, 3], atol=1e-3) and np.allclose(
        got[:3, :3], want[:3, :3], atol=0.017
    )
    with pytest.raises(ToolError, match="mated to its host; release"):
        left.move_linear(_up(left.tcp_pose(), 0.05))
    with pytest.raises(ToolError, match="holds a part; use release"):
        left.gripper.open()  # its fingers are still on the mated axle
    with pytest.raises(ToolError, match=f"already holds {axle}; release it first"):
        left.gripper.grasp(hanger)  # nor can they close on another part
    left.gripper.release()
    with pytest.raises(CollisionError, match="tool-part"):
        left.move_linear(_up(left.tcp_pose(), 0.05))  # the fingers straddle the axle vertically
    back_off = Pose.from_matrix(left.tcp_pose().matrix() @ Pose(position=(0, 0, -0.06)).matrix())
    left.move_linear(back_off)  # out along the tool axis
    assert sim.cell.state.parts[axle].parent == f"part:{hanger}", "the axle stays in the hanger"


def test_a_part_with_no_insertion_direction_is_not_inserted_and_says_why(sim: Simulation) -> None:
    hanger, axle, tcp_start = _axle_before_the_hanger(sim)
    sim.handler.step[axle] = sim.handler.step[axle].model_copy(update={"direction": None})
    left = sim.workcell.robot("robot_left")
    left.move_to(_up(tcp_start, 0.08))
    left.move_linear(tcp_start)
    with pytest.raises(InsertionError) as caught:
        left.insert(hanger)
    assert str(caught.value) == (
        f"cannot insert {axle} into {hanger}: the assembly sequence gives it no insertion direction: "
        "it is placed, not inserted"
    )
    assert sim.cell.state.parts[axle].kind == "tcp"


def test_a_part_let_go_short_of_its_seat_is_pushed_home_by_closed_fingertips(sim: Simulation) -> None:
    """The axle inserted 3 cm short of its seat and let go rests in the hanger's bore. push() needs
    empty, closed fingers behind its trailing end along its axis: the ``push:<part>`` frame; then the
    tips go onto the end and on with the axle to its mate pose, and nothing holds it after."""
    hanger, axle, tcp_start = _axle_before_the_hanger(sim)
    left = sim.workcell.robot("robot_left")
    assert left.gripper is not None
    left.move_to(_up(tcp_start, 0.08))
    left.move_linear(tcp_start)
    left.insert(hanger, stop_short=0.03)
    assert sim.handler.mate(axle, hanger).remaining == pytest.approx(0.03, abs=1e-4)
    left.gripper.release()
    assert sim.cell.state.parts[axle].reason == "placed", "let go on its axis, it rests in the bore"
    left.move_linear(Pose.from_matrix(left.tcp_pose().matrix() @ Pose(position=(0, 0, -0.08)).matrix()))
    with pytest.raises(ToolError, match="are open; close"):
        left.push(axle, hanger)
    left.gripper.close()
    with pytest.raises(InsertionError, match="not behind its trailing end"):
        left.push(axle, hanger)  # the TCP points down at it, across its axis
    left.move_to(sim.workcell.frame(f"push:{axle}"))
    left.push(axle, hanger)
    state = sim.cell.state
    assert state.parts[axle].parent == f"part:{hanger}" and state.parts[axle].reason == "mated"
    assert sim.handler.mate(axle, hanger).remaining == pytest.approx(0.0, abs=1e-4)
    assert left.gripper.holding is None and axle not in state.gripping.values()
    assert sim.log[-1].effects == {"seated": axle, "host": hanger, "by": "push"}
