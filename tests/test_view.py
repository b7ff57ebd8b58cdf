"""``roboasm view``: the run's verified motion in 3D, checked as data and in a real browser.

The run is the pulley block's first subtasks, written by the built-in planner and verified on a
live cell (``report_builder``). The browser is Debian's Chromium driven by Playwright (``make test``
installs both); WebGL runs on SwiftShader, on the CPU.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from roboasm.export.view import ViewData, view_data, write_view
from roboasm.records import RunRecord
from roboasm.workcell.cell import Cell
from roboasm.workcell.state import CellState

from .report_builder import Built, build_steps, verified_run

CHROMIUM = "/usr/bin/chromium"


@pytest.fixture(scope="module")
def built() -> Built:
    return build_steps(12)


@pytest.fixture(scope="module")
def record(built: Built) -> RunRecord:
    return verified_run(built)


@pytest.fixture(scope="module")
def view(built: Built, record: RunRecord) -> ViewData:
    return view_data(record, built.layout)


def _pose(view: ViewData, frame: int, body: str) -> np.ndarray:
    return np.asarray(view.frames[frame][view.bodies.index(body)], dtype=float)


def _part_position(built: Built, state: dict[str, Any], part: str) -> np.ndarray:
    cell = Cell(built.layout)
    cell.apply(CellState.model_validate(state))
    return cell.part_pose(part)[:3, 3]


def test_each_subtask_ends_where_the_run_left_the_cell(
    built: Built, record: RunRecord, view: ViewData
) -> None:
    """The frame before each subtask's first is the previous subtask's stored end state."""
    steps = record.verified()
    assert [m["id"] for m in view.marks] == [s.subtask.id for s in steps]
    for step, following in zip(steps, [*view.marks[1:], {"frame": len(view.frames)}], strict=True):
        assert step.state_after is not None
        for part in CellState.model_validate(step.state_after).parts:
            got = _pose(view, following["frame"] - 1, f"part/{part}")[:3]
            assert got == pytest.approx(_part_position(built, step.state_after, part), abs=1e-5), part


def test_a_carried_part_moves_with_its_tool_between_subtask_ends(record: RunRecord, view: ViewData) -> None:
    """Within a Move, replayed from the motion log, the part held goes where the tool goes: it
    moves, and its distance to the tool's body stays what it was."""
    move = next(s for s in record.verified() if s.subtask.behavior.value == "Move" and s.subtask.part)
    start = next(m["frame"] for m in view.marks if m["id"] == move.subtask.id)
    end = next((m["frame"] for m in view.marks if m["frame"] > start), len(view.frames))
    tool = move.subtask.tool or next(
        t
        for t, p in CellState.model_validate(move.state_after).tools.items()
        if p.robot == move.subtask.robot
    )
    part, body = f"part/{move.subtask.part}", f"tool/{tool}"
    frames = range(start, end)
    travelled = np.linalg.norm(_pose(view, end - 1, part)[:3] - _pose(view, start, part)[:3])
    gaps = [np.linalg.norm(_pose(view, k, part)[:3] - _pose(view, k, body)[:3]) for k in frames]
    assert travelled > 0.05 and len(gaps) > 5
    assert max(gaps) - min(gaps) < 1e-4


def test_the_page_is_self_contained(built: Built, record: RunRecord, tmp_path: Path) -> None:
    page = write_view(record, built.layout, tmp_path).read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and "Three.js Authors" in page
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page), "nothing from the network"
    assert "window.roboasmView" in page


# --- in a real browser ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        chromium = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
        )
        yield chromium
        chromium.close()


@pytest.fixture
def page(browser: Any, built: Built, record: RunRecord, tmp_path: Path) -> Iterator[tuple[Any, list[str]]]:
    path = write_view(record, built.layout, tmp_path)
    tab = browser.new_page(viewport={"width": 960, "height": 600})
    errors: list[str] = []
    tab.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    tab.on("pageerror", lambda e: errors.append(str(e)))
    tab.goto(path.as_uri())
    tab.wait_for_function("window.roboasmView && window.roboasmView.ready")
    yield tab, errors
    tab.close()


def _picture(tab: Any) -> np.ndarray:
    from io import BytesIO

    from matplotlib.image import imread

    return np.asarray(imread(BytesIO(tab.locator("#view").screenshot()), format="png"))


def test_the_page_loads_without_errors_and_draws_the_cell(page: tuple[Any, list[str]]) -> None:
    tab, errors = page
    assert errors == []
    picture = _picture(tab)
    assert picture.std() > 0.05, "the canvas is not blank"
    assert tab.evaluate("window.roboasmView.frames") > 100


def test_stepping_from_the_first_to_the_last_subtask_changes_the_picture(page: tuple[Any, list[str]]) -> None:
    tab, errors = page
    first = _picture(tab)
    tab.click("#next")
    assert tab.evaluate("window.roboasmView.frame()") == tab.evaluate("window.roboasmView.marks[0].frame")
    for _ in range(tab.evaluate("window.roboasmView.marks.length")):
        tab.click("#next")
    last = _picture(tab)
    assert tab.evaluate("window.roboasmView.frame()") == tab.evaluate("window.roboasmView.frames") - 1
    changed = float((np.abs(first - last).max(axis=2) > 0.1).mean())
    assert changed > 0.002 and errors == [], changed  # robots, tools and parts moved
    assert tab.locator("#script").inner_text().strip().startswith('"""')


def test_at_the_end_each_part_is_drawn_where_the_run_left_it(
    page: tuple[Any, list[str]], built: Built, record: RunRecord
) -> None:
    """What the page draws, read from its scene: every part at its pose in the last stored state."""
    tab, _ = page
    tab.evaluate("window.roboasmView.setFrame(window.roboasmView.frames - 1)")
    last = record.verified()[-1].state_after
    assert last is not None
    for part in CellState.model_validate(last).parts:
        drawn = tab.evaluate(f"window.roboasmView.bodyPosition('part/{part}')")
        assert drawn == pytest.approx(_part_position(built, last, part), abs=1e-5), part


def test_roboasm_view_writes_the_page_and_serves_it(tmp_path: Path) -> None:
    """The command on a stored run: the page's path on stdout; with ``--serve`` the page is served
    on 127.0.0.1 until the process is stopped. A folder with no run is one line, exit code 2."""
    import subprocess
    import sys
    import urllib.request

    from roboasm.design.generators import write_dowel_plate
    from roboasm.pipeline.budget import RunOptions
    from roboasm.pipeline.init import init_design
    from roboasm.pipeline.jobs import start_run

    design = init_design(write_dowel_plate(tmp_path / "d.step", seed=0).path, tmp_path / "design").folder
    start_run(design, "Assemble it", "builtin", tmp_path / "run", RunOptions(pictures=False))
    roboasm = [sys.executable, "-m", "roboasm.cli"]
    done = subprocess.run(
        [*roboasm, "view", str(tmp_path / "run")], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0 and done.stdout.strip() == str(tmp_path / "run" / "view" / "index.html")
    bad = subprocess.run([*roboasm, "view", str(tmp_path)], capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "no run" in bad.stderr
    server = subprocess.Popen(
        [*roboasm, "view", str(tmp_path / "run"), "--serve"], stdout=subprocess.PIPE, text=True
    )
    try:
        assert server.stdout is not None
        server.stdout.readline()
        url = server.stdout.readline().split()[1]
        assert url.startswith("http://127.0.0.1:") and url.endswith("/index.html")
        with urllib.request.urlopen(url, timeout=10) as reply:
            assert b"window.roboasmView" in reply.read()
    finally:
        server.terminate()
        server.wait(timeout=10)


@pytest.fixture(scope="module")
def collided(built: Built, record: RunRecord) -> RunRecord:
    """The record with a failed first attempt at s02: robot_right's shoulder drops its arm onto the
    rack, the motion log and the failure as a run stores them."""
    from roboasm.api.errors import CollisionError
    from roboasm.workcell.sim import Simulation

    step = record.steps[1]
    sim = Simulation(built.layout)
    assert record.steps[0].state_after is not None
    sim.restore(CellState.model_validate(record.steps[0].state_after))
    arm = sim.workcell.robot("robot_right")
    arm.move_joints([v + 0.2 * (k == 0) for k, v in enumerate(arm.joints())])  # a move that works
    low = list(arm.joints())
    low[1] += 1.2
    with pytest.raises(CollisionError) as caught:
        arm.move_joints(low)
    failure = {"stage": "run", "kind": "CollisionError", "message": str(caught.value), "line": 3}
    failure["fields"] = caught.value.fields()
    failed = step.attempts[0].model_copy(
        update={
            "passed": False,
            "stage": "run",
            "failure": failure,
            "log": list(sim.log),
            "feedback": "collision",
        }
    )
    steps = [
        record.steps[0],
        step.model_copy(update={"attempts": [failed, *step.attempts[1:]]}),
        *record.steps[2:],
    ]
    return record.model_copy(update={"steps": steps})


def test_a_failed_attempt_plays_after_the_run_to_where_it_failed(built: Built, collided: RunRecord) -> None:
    """``--attempts``: the attempt's segment starts where its subtask started and ends with its
    robot at the joints the error names."""
    view = view_data(collided, built.layout, attempts=True)
    plain = view_data(collided, built.layout)
    extra = [m for m in view.marks if m["attempt"] is not None]
    assert [m["id"] for m in extra] == ["s02"] and not [m for m in plain.marks if m["attempt"] is not None]
    pair = extra[0]["pair"]
    assert len(pair) == 2 and pair[0].startswith("robot_right/")
    start, end = extra[0]["frame"], len(view.frames) - 1
    fields = collided.steps[1].attempts[0].failure["fields"]  # type: ignore[index]
    cell = Cell(built.layout)
    before = CellState.model_validate(collided.steps[0].state_after)
    cell.apply(before)
    assert _pose(view, start, "robot_right/link2")[:3] == pytest.approx(
        cell.data.xpos[_body(cell, "robot_right/link2")], abs=1e-5
    )
    cell.apply(before.model_copy(update={"joints": before.joints | {"robot_right": tuple(fields["joints"])}}))
    assert _pose(view, end, "robot_right/link2")[:3] == pytest.approx(
        cell.data.xpos[_body(cell, "robot_right/link2")], abs=1e-5
    )
    assert end - start > 2, "the commands before the failing one are played"


def _body(cell: Cell, name: str) -> int:
    import mujoco

    return int(mujoco.mj_name2id(cell.model, mujoco.mjtObj.mjOBJ_BODY, name))


def test_in_the_browser_the_colliding_pair_is_magenta_where_the_attempt_failed(
    browser: Any, built: Built, collided: RunRecord, tmp_path: Path
) -> None:
    path = write_view(collided, built.layout, tmp_path, attempts=True)
    tab = browser.new_page(viewport={"width": 960, "height": 600})
    errors: list[str] = []
    tab.on("pageerror", lambda e: errors.append(str(e)))
    tab.goto(path.as_uri())
    tab.wait_for_function("window.roboasmView && window.roboasmView.ready")
    mark = tab.evaluate("window.roboasmView.marks.find((m) => m.attempt !== null)")
    body = mark["pair"][0]
    tab.evaluate("window.roboasmView.setFrame(window.roboasmView.frames - 1)")
    assert tab.evaluate(f"window.roboasmView.colorOf('{body}')") == pytest.approx([0.95, 0.0, 0.95], abs=1e-6)
    tab.evaluate(f"window.roboasmView.setFrame({mark['frame']})")
    assert tab.evaluate(f"window.roboasmView.colorOf('{body}')") != pytest.approx([0.95, 0.0, 0.95], abs=1e-6)
    assert errors == [] and "attempt 1" in tab.locator("#now").inner_text()
    tab.close()
