"""URScript export of a verified truck run, replayed against the simulation's motion log.

One real run (the built-in planner's plan and scripts, judged on one cell) is built once per
session; its programs are parsed back and checked statement by statement against the log: the
joints of every ``movej``, the TCP pose of every ``movel`` (frames evaluated, FK and IK in the
base frame), ``set_tcp``/``set_payload`` at every tool change, grasp and release, and the
handshake, by running both programs' IO against each other in many interleavings.
"""

from __future__ import annotations

import ast
import dataclasses
import itertools
import math
import random
import re
import socket
import threading
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from roboasm.api.types import LogEntry
from roboasm.errors import RoboasmError
from roboasm.export.send import send_program
from roboasm.export.urscript import (
    JOINT_COMMANDS,
    LINEAR_COMMANDS,
    ExportError,
    UrExport,
    UrOptions,
    export_urscript,
    move_seconds,
    rotation_vector,
)
from roboasm.records import RunRecord, StepRecord
from roboasm.workcell import kinematics
from roboasm.workcell.layout import Layout

from .run_builder import build_run
from .urscript_parse import Program, Statement, parse, pose_matrix, target

ROBOTS = ("robot_left", "robot_right")
PREFIX = 25
"""Subtasks of the partial run (a prefix of the full one) that the option tests export."""


@pytest.fixture(scope="session")
def run(layout: Layout) -> RunRecord:
    """The whole truck, verified subtask by subtask (built once)."""
    record, _ = build_run(layout)
    return record


@pytest.fixture(scope="session")
def partial(run: RunRecord) -> RunRecord:
    """The first subtasks of the run, as a run still in progress."""
    return run.model_copy(update={"steps": run.steps[:PREFIX], "status": "running"})


@pytest.fixture(scope="session")
def export(run: RunRecord, layout: Layout) -> UrExport:
    return export_urscript(run, layout)


@pytest.fixture(scope="session")
def programs(export: UrExport) -> dict[str, Program]:
    return {robot: parse(text) for robot, text in export.programs.items()}


def _entries(record: RunRecord, robot: str) -> list[tuple[StepRecord, LogEntry]]:
    """The robot's successful commands of the verified steps, in order."""
    return [(s, e) for s in record.verified() for e in s.log if e.robot == robot and e.result == "ok"]


def _tcps(program: Program) -> dict[int, np.ndarray]:
    """Statement line -> the TCP (set_tcp) in effect there."""
    tcp, out = np.eye(4), {}
    for s in program.statements:
        if s.kind == "set_tcp":
            tcp = pose_matrix(s.values)
        out[s.line] = tcp
    return out


def _motions(program: Program) -> dict[int, list[Statement]]:
    out: dict[int, list[Statement]] = {}
    for s in program.statements:
        if s.kind in ("movej", "movel") and s.log is not None:
            out.setdefault(s.log, []).append(s)
    return out


def _rotation_error(a: np.ndarray, b: np.ndarray) -> float:
    cos = (float(np.trace(a[:3, :3].T @ b[:3, :3])) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, cos)))


def _matches(program: Program, s: Statement, q: np.ndarray, tcp: np.ndarray) -> bool:
    """``s`` goes to joints ``q``: movej exactly (1e-6), movel by pose (0.1 mm) and by IK."""
    if s.kind == "movej":
        return bool(np.max(np.abs(np.array(s.values) - q)) < 1e-6)
    goal, reached = target(program, s), kinematics.forward(q) @ tcp
    if np.linalg.norm(goal[:3, 3] - reached[:3, 3]) > 1e-4 or _rotation_error(goal, reached) > 1e-4:
        return False
    ik = kinematics.solve_nearest(goal @ np.linalg.inv(tcp), q)
    return bool(np.max(np.abs(ik.q - q)) < 1e-5)


def _check_entry(
    program: Program, tcps: dict[int, np.ndarray], entry: LogEntry, got: list[Statement]
) -> None:
    path = np.array(entry.joint_path)
    kinds = [s.kind for s in got]
    vias = [np.array(v.joints) for v in entry.via]
    for s, via, blend in zip(got, vias, [v.blend for v in entry.via], strict=False):
        assert s.kind == "movej" and _matches(program, s, via, tcps[s.line]) and s.r == blend, entry
    got = got[len(vias) :]
    kinds = kinds[len(vias) :]
    if entry.command in JOINT_COMMANDS | LINEAR_COMMANDS:
        assert kinds == ["movej" if entry.command in JOINT_COMMANDS else "movel"], entry
        assert _matches(program, got[0], path[-1], tcps[got[0].line]), entry
        return
    assert entry.command in ("pick_tool", "return_tool") and kinds == ["movej", "movel", "movel"], entry
    k = 0  # each target is a waypoint of the log's path, in order, the last one its end
    for s in got:
        k = next(j for j in range(k, len(path)) if _matches(program, s, path[j], tcps[s.line]))
    assert k == len(path) - 1


def test_programs_are_whole_urscript_programs(export: UrExport, layout: Layout) -> None:
    assert set(export.programs) == set(ROBOTS)
    for robot, text in export.programs.items():
        lines = text.rstrip("\n").split("\n")
        assert lines[0] == f"def {robot}_program():" and lines[-2:] == ["end", f"{robot}_program()"]
        opened = sum(1 for ln in lines if re.match(r"^\s*(def|while|if) ", ln))
        assert opened == sum(1 for ln in lines if ln.strip() == "end")
        assert "# s05 Release: robot_left releases" in export.programs["robot_left"]


def test_frames_are_declared_in_each_robots_base_frame(programs: dict[str, Program], layout: Layout) -> None:
    world = {"vise": layout.vise_top.matrix(), "rack": layout.config.rack.pose.pose().matrix()}
    assert layout.tray_top is not None
    world["tray"] = layout.tray_top.matrix()
    for robot in layout.config.robots:
        frames = programs[robot.name].frames
        assert set(frames) == set(world)
        for name, m in world.items():
            expected = np.linalg.inv(robot.base.pose().matrix()) @ m
            assert np.allclose(pose_matrix(frames[name]), expected, atol=1e-7)


def test_every_motion_replays_the_motion_log(run: RunRecord, programs: dict[str, Program]) -> None:
    assert len(run.verified()) == len(run.plan) > 40  # the whole truck
    for robot in ROBOTS:
        program, entries = programs[robot], _entries(run, robot)
        motions, tcps = _motions(program), _tcps(program)
        assert set(motions) == {e.index for _, e in entries if e.joint_path}
        for _, entry in entries:
            if entry.joint_path:
                _check_entry(program, tcps, entry, motions[entry.index])
        start = [s for s in program.statements if s.kind == "movej" and s.log is None]
        assert len(start) == 1 and np.allclose(start[0].values, run.initial_state["joints"][robot])  # type: ignore[index]


def test_linear_targets_are_relative_to_the_frame_they_concern(
    run: RunRecord, programs: dict[str, Program]
) -> None:
    by_index = {e.index: (s, e) for s in run.verified() for e in s.log}
    seen: set[str] = set()
    for program in programs.values():
        for s in program.of("movel"):
            step, entry = by_index[s.log or 0]
            if entry.command in ("pick_tool", "return_tool"):
                want = "rack"
            elif entry.command in ("insert", "fasten") or step.subtask.behavior.value in ("Place", "Release"):
                want = "vise"
            elif step.subtask.behavior.value == "Pick":
                want = "tray"
            else:
                continue
            assert s.frame == want, (step.subtask.id, entry.command, s.frame)
            seen.add(want)
    assert seen == {"rack", "vise", "tray"}


def test_set_tcp_follows_the_mounted_tool(
    run: RunRecord, programs: dict[str, Program], layout: Layout
) -> None:
    for robot in layout.config.robots:
        tcps = [s for s in programs[robot.name].of("set_tcp") if s.log is not None]
        changes = [e for _, e in _entries(run, robot.name) if e.command in ("pick_tool", "return_tool")]
        assert [s.log for s in tcps] == [e.index for e in changes]
        for s, e in zip(tcps, changes, strict=True):
            z = 0.0
            if e.command == "pick_tool":
                z = (
                    robot.tool_changer_length
                    + layout.config.gripper(ast.literal_eval(e.args["tool"])).tcp.position[2]
                )
            assert np.allclose(s.values, (0.0, 0.0, z, 0.0, 0.0, 0.0), atol=1e-9)


def test_set_payload_at_every_grasp_and_release(
    run: RunRecord, programs: dict[str, Program], layout: Layout
) -> None:
    handled = 0
    for robot in ROBOTS:
        payloads = {s.log: s for s in programs[robot].of("set_payload")}
        for _, e in _entries(run, robot):
            if e.command not in ("grasp", "release", "pick_tool", "return_tool"):
                assert e.index not in payloads
                continue
            mass = payloads[e.index].values[0]
            if e.command == "grasp":
                part = layout.assembly.part(ast.literal_eval(e.args["part"]))
                assert mass == pytest.approx(1.0 + part.mass, abs=1e-4)
                handled += 1
            elif e.command == "release":
                assert mass == pytest.approx(1.0)
                handled += 1
            else:
                assert mass == pytest.approx(1.0 if e.command == "pick_tool" else 0.0)
    assert handled == 2 * len(layout.assembly.parts)


def test_handshakes_balance_between_the_programs(programs: dict[str, Program]) -> None:
    left, right = programs["robot_left"], programs["robot_right"]
    for giver, taker in ((left, right), (right, left)):
        assert [s.step for s in giver.of("handoff")] == [s.step for s in taker.of("accept_handoff")]
    for program in (left, right):
        kinds = [s.kind for s in program.statements if s.kind in ("handoff", "accept_handoff")]
        assert all(a != b for a, b in itertools.pairwise(kinds))  # they alternate
    assert left.of("handoff") and right.of("handoff")


_SET = re.compile(r"^set_standard_digital_out\((\d+), (True|False)\)$")
_WAIT = re.compile(r"^while (not )?get_standard_digital_in\((\d+)\):$")


def _function_ops(body: list[str]) -> list[tuple[str, int | None, bool]]:
    ops: list[tuple[str, int | None, bool]] = []
    for line in (ln.strip() for ln in body):
        if (m := _SET.match(line)) is not None:
            ops.append(("set", int(m.group(1)), m.group(2) == "True"))
        elif (m := _WAIT.match(line)) is not None:
            ops.append(("wait", int(m.group(2)), m.group(1) is not None))
    return ops


def _ops(program: Program) -> list[tuple[str, int | None, bool]]:
    """The program as IO and motion steps: a motion is a start and a stop."""
    ops: list[tuple[str, int | None, bool]] = []
    for s in program.statements:
        if s.kind in ("movej", "movel"):
            ops += [("start", s.log, True), ("stop", s.log, True)]
        elif s.kind in ("handoff", "accept_handoff"):
            ops += _function_ops(program.functions[s.kind])
        elif (m := _SET.match(s.text)) is not None:
            ops.append(("set", int(m.group(1)), m.group(2) == "True"))
    return ops


def _interleave(programs: dict[str, Program], seed: int) -> list[int]:
    """Run both programs' steps in a random interleaving, each DO n wired to the other's DI n."""
    ops = {r: _ops(p) for r, p in programs.items()}
    other = {"robot_left": "robot_right", "robot_right": "robot_left"}
    pc = dict.fromkeys(ops, 0)
    out: dict[str, dict[int | None, bool]] = {r: {} for r in ops}
    moving: set[str] = set()
    order: list[int] = []
    rng = random.Random(seed)
    while any(pc[r] < len(ops[r]) for r in ops):
        ready = [
            r
            for r in ops
            if pc[r] < len(ops[r])
            and not (
                ops[r][pc[r]][0] == "wait" and out[other[r]].get(ops[r][pc[r]][1], False) != ops[r][pc[r]][2]
            )
        ]
        assert ready, "deadlock"
        robot = rng.choice(ready)
        kind, line, value = ops[robot][pc[robot]]
        if kind == "start":
            assert not moving, f"{robot} starts while {moving} moves"
            moving.add(robot)
            order += [] if line is None else [line]
        elif kind == "stop":
            moving.discard(robot)
        elif kind == "set":
            out[robot][line] = value
        pc[robot] += 1
    return order


def test_the_interlock_moves_one_robot_at_a_time_in_plan_order(programs: dict[str, Program]) -> None:
    for seed in range(5):
        order = _interleave(programs, seed)
        assert order == sorted(order)  # the cell runs the motions in the verified order
        assert len(order) == sum(len(s) for p in programs.values() for s in _motions(p).values())


def test_cycle_seconds(export: UrExport) -> None:
    assert move_seconds(2.0, 1.0, 1.0) == pytest.approx(3.0)  # cruising: d/v + v/a
    assert move_seconds(0.25, 1.0, 1.0) == pytest.approx(1.0)  # triangular: 2 sqrt(d/a)
    assert move_seconds(0.0, 1.0, 1.0) == 0.0
    for robot in ROBOTS:
        assert export.cycle_seconds[robot] > 10.0
        assert export.wait_seconds[robot] == pytest.approx(export.cell_seconds - export.cycle_seconds[robot])
        assert f"estimated {export.cycle_seconds[robot]:.1f} s moving" in export.programs[robot]


def test_cycle_time_halves_with_double_speed_and_four_times_acceleration(
    partial: RunRecord, layout: Layout
) -> None:
    slow = export_urscript(partial, layout, UrOptions(settle_seconds=0))
    fast = UrOptions(
        settle_seconds=0,
        joint_speed=2.1,
        joint_accel=5.6,
        linear_speed=0.5,
        linear_accel=4.8,
        contact_speed=0.04,
    )
    quick = export_urscript(partial, layout, fast)
    for robot in ROBOTS:
        assert quick.cycle_seconds[robot] == pytest.approx(slow.cycle_seconds[robot] / 2, rel=1e-9)
    assert "a=5.6, v=2.1" in quick.programs["robot_left"] and "a=4.8, v=0.04" in quick.programs["robot_left"]


def test_blend_radius_only_between_motions(partial: RunRecord, layout: Layout) -> None:
    """The option's radius blends motions into the next; a planned move's via points keep the blend
    the simulator checked free for them."""
    export = export_urscript(partial, layout, UrOptions(blend_radius=0.01))
    vias = {
        tuple(round(v, 8) for v in via.joints): via.blend
        for s in partial.steps
        for e in s.log
        for via in e.via
    }
    blended = 0
    for text in export.programs.values():
        statements = parse(text).statements
        for s, after in zip(statements, [*statements[1:], None], strict=True):
            if s.kind == "movej" and tuple(round(v, 8) for v in s.values) in vias:
                assert s.r == vias[tuple(round(v, 8) for v in s.values)]
            elif s.kind in ("movej", "movel"):
                between = after is not None and after.kind in ("movej", "movel")
                assert s.r == (0.01 if between else 0.0)
                blended += between
    assert blended > 10


def test_configured_calls_replace_the_defaults(partial: RunRecord, layout: Layout) -> None:
    calls = {"grasp": "rq_close_and_wait()  # {part}", "open": "rq_move_and_wait_mm({width_mm})\nsync()"}
    text = export_urscript(partial, layout, UrOptions(calls=calls)).programs["robot_left"]
    assert "rq_close_and_wait()  # part_02" in text and "rq_move_and_wait_mm(28.5)\n  sync()" in text
    assert "set_tool_digital_out(0, False)" in text  # release keeps its default


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"calls": {"squeeze": "x()"}}, "unknown call 'squeeze'"),
        ({"calls": {"open": "rq_open({speed})"}}, "bad placeholder"),
        ({"handoff_io": 2, "ack_io": 2}, "two different digital lines"),
        ({"joint_speed": 0}, "greater than 0"),
    ],
)
def test_bad_options_are_refused(options: dict[str, object], message: str) -> None:
    with pytest.raises(ValidationError, match=re.escape(message)):
        UrOptions.model_validate(options)


def test_options_are_frozen() -> None:
    with pytest.raises(ValidationError):
        UrOptions().blend_radius = 0.1  # type: ignore[misc]


def test_write_one_script_per_robot(export: UrExport, tmp_path: Path) -> None:
    paths = export.write(tmp_path / "ur")
    assert sorted(p.name for p in paths) == ["robot_left.script", "robot_right.script"]
    assert all(p.read_text(encoding="utf-8") == export.programs[p.stem] for p in paths)


def test_partial_run_exports_and_balances(partial: RunRecord, layout: Layout, export: UrExport) -> None:
    short = export_urscript(partial, layout)
    parsed = {r: parse(t) for r, t in short.programs.items()}
    test_handshakes_balance_between_the_programs(parsed)
    assert short.cell_seconds < export.cell_seconds


def _one_step(run: RunRecord, entry: LogEntry) -> RunRecord:
    step = run.steps[0].model_copy(update={"log": [entry]})
    return run.model_copy(update={"steps": [step]})


def test_errors_are_one_line(run: RunRecord, layout: Layout) -> None:
    q = [tuple(run.initial_state["joints"]["robot_left"])] * 2  # type: ignore[index]
    cases = [
        (run.model_copy(update={"steps": []}), "no verified subtask"),
        (
            _one_step(
                run, LogEntry(index=0, robot="robot_left", command="teleport", joint_path=q, result="ok")
            ),
            "unknown motion command 'teleport'",
        ),
        (
            _one_step(
                run,
                LogEntry(
                    index=0,
                    robot="robot_left",
                    command="pick_tool",
                    args={"tool": "'kingpin_gripper'"},
                    joint_path=q,
                    result="ok",
                ),
            ),
            "no slide into the slot",
        ),
        (
            _one_step(run, LogEntry(index=0, robot="robot_up", command="home", joint_path=q, result="ok")),
            "robot 'robot_up' is not in the workcell",
        ),
    ]
    for record, message in cases:
        with pytest.raises(ExportError, match=re.escape(message)) as info:
            export_urscript(record, layout)
        assert "\n" not in str(info.value)
    robots = layout.config.robots
    three = layout.config.model_copy(
        update={"robots": [*robots, robots[0].model_copy(update={"name": "robot_3"})]}
    )
    with pytest.raises(ExportError, match="two robots"):
        export_urscript(run, dataclasses.replace(layout, config=three))


def test_failed_commands_of_the_verified_attempt_are_skipped(run: RunRecord, layout: Layout) -> None:
    q = [tuple(run.initial_state["joints"]["robot_left"]), (0.0,) * 6]  # type: ignore[index]
    failed = LogEntry(
        index=0, robot="robot_left", command="move_joints", joint_path=q, result="error", error="x"
    )
    text = export_urscript(_one_step(run, failed), layout).programs["robot_left"]
    assert "rolled back: skipped" in text and len(parse(text).of("movej")) == 1  # the start pose only


def test_rotation_vectors() -> None:
    for axis, angle in (
        ((1.0, 0.0, 0.0), math.pi),
        ((0.0, 0.6, 0.8), 1.0),
        ((1.0, 1.0, 0.0), math.pi - 1e-3),
    ):
        a = np.array(axis) / np.linalg.norm(axis)
        m = pose_matrix((0.0, 0.0, 0.0, *(a * angle)))
        assert np.allclose(pose_matrix((0.0, 0.0, 0.0, *rotation_vector(m))), m, atol=1e-12)
    assert rotation_vector(np.eye(4)) == (0.0, 0.0, 0.0)
    assert rotation_vector(pose_matrix((0, 0, 0, -math.pi, 0, 0)))[0] > 0  # half turns print one way


def test_send_program_delivers_exactly_the_program(export: UrExport) -> None:
    text = export.programs["robot_left"]
    server = socket.create_server(("127.0.0.1", 0))
    received: list[bytes] = []

    def serve() -> None:
        conn, _ = server.accept()
        with conn:
            chunks = []
            while data := conn.recv(65536):
                chunks.append(data)
            received.append(b"".join(chunks))

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    sent = send_program(text, "127.0.0.1", server.getsockname()[1], timeout=5.0)
    thread.join(5.0)
    server.close()
    assert received == [text.encode("utf-8")] and sent == len(received[0])


def test_send_program_refused_is_one_line() -> None:
    probe = socket.create_server(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    with pytest.raises(ExportError, match="connection refused") as info:
        send_program("def p():\nend\np()\n", "127.0.0.1", port, timeout=2.0)
    assert isinstance(info.value, RoboasmError) and "\n" not in str(info.value)
    assert f"127.0.0.1:{port}" in str(info.value)
