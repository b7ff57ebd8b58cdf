"""The run report: Markdown and self-contained HTML of real runs, with a picture after each subtask.

The runs are the pulley block's first subtasks, written by the built-in planner and verified on a
live cell (see ``report_builder``): a verified run with one failed attempt, and a stopped run (one
subtask failed, one pending) costed as if a priced model had written it.
"""

from __future__ import annotations

import struct
import zlib
from html.parser import HTMLParser
from pathlib import Path

import pytest

from roboasm.api.types import Via
from roboasm.export.pictures import CLOSE_UP, INITIAL, PictureError, close_up, render_steps
from roboasm.export.report import BUILTIN_SENTENCE, ReportPaths, write_report
from roboasm.planner import NOTICE
from roboasm.records import RunRecord

from .report_builder import Built, build_steps, priced, stopped_run, verified_run

COUNT = 12
"""Subtasks verified: through the second tool change (a failed attempt at s02)."""
SIZE = (320, 240)
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def built() -> Built:
    return build_steps(COUNT)


@pytest.fixture(scope="module")
def verified(built: Built) -> RunRecord:
    return verified_run(built)


@pytest.fixture(scope="module")
def stopped(built: Built) -> RunRecord:
    return priced(stopped_run(built), "gpt-4o")


@pytest.fixture(scope="module")
def verified_report(
    built: Built, verified: RunRecord, tmp_path_factory: pytest.TempPathFactory
) -> ReportPaths:
    folder = tmp_path_factory.mktemp("verified")
    pictures = render_steps(verified, built.layout, folder / "pictures", size=SIZE)
    return write_report(verified, folder, pictures)


@pytest.fixture(scope="module")
def stopped_report(stopped: RunRecord, tmp_path_factory: pytest.TempPathFactory) -> ReportPaths:
    return write_report(stopped, tmp_path_factory.mktemp("stopped"), None, pictures_error="no EGL here")


def _decode_png(data: bytes) -> tuple[int, int, bytes]:
    """Width, height and the raw scanlines of an 8-bit RGB PNG (what ``write_png`` writes)."""
    assert data.startswith(PNG)
    at, idat, size = 8, b"", (0, 0)
    while at < len(data):
        (length,) = struct.unpack(">I", data[at : at + 4])
        tag, body = data[at + 4 : at + 8], data[at + 8 : at + 8 + length]
        assert struct.unpack(">I", data[at + 8 + length : at + 12 + length])[0] == zlib.crc32(tag + body)
        if tag == b"IHDR":
            size = struct.unpack(">II", body[:8])
        idat += body if tag == b"IDAT" else b""
        at += 12 + length
    raw = zlib.decompress(idat)
    assert len(raw) == size[1] * (1 + 3 * size[0])
    return size[0], size[1], raw


class _Tags(HTMLParser):
    """Checks that every non-void element is closed in order; collects the tags seen."""

    VOID = frozenset({"meta", "img", "br", "hr", "link", "input"})

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.seen: list[tuple[str, dict[str, str | None]]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.seen.append((tag, dict(attrs)))
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag: str) -> None:
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes {self.stack[-1:]}"
        self.stack.pop()


def test_the_markdown_of_a_verified_run(verified: RunRecord, verified_report: ReportPaths) -> None:
    text = verified_report.markdown.read_text(encoding="utf-8")
    assert text.startswith("# Run report: pulley_block")
    assert NOTICE in text and BUILTIN_SENTENCE in text
    assert f"| Subtasks verified | {COUNT} / {COUNT} |" in text
    totals = verified.totals()
    assert f"| Model calls | {int(totals['model_calls'])} |" in text
    assert f"| Script attempts | {COUNT + 1} (1 failed) |" in text
    for step in verified.steps:
        assert f"### {step.subtask.id} {step.subtask.behavior.value}: verified" in text
        assert f"| {step.subtask.id} | {step.subtask.behavior.value} |" in text
        assert f"![the cell after {step.subtask.id}](pictures/{step.subtask.id}.png)" in text
        assert step.script is not None and step.script.splitlines()[0] in text
    assert "![the cell before the first subtask](pictures/initial.png)" in text
    assert "Pictures are missing" not in text
    folder = verified_report.markdown.parent
    assert (folder / "pictures" / "s01.png").is_file()


def test_the_markdown_of_a_stopped_run(stopped: RunRecord, stopped_report: ReportPaths) -> None:
    text = stopped_report.markdown.read_text(encoding="utf-8")
    failed, pending = stopped.steps[-2].subtask, stopped.steps[-1].subtask
    assert failed.id == f"s{COUNT + 1:02d}"
    reason = f"{failed.id}: no attempt of 2 passed (max_attempts reached)"
    lines = text.splitlines()
    assert f"| Stop reason | {reason} |" in lines and f"> **Stopped:** {reason}" in lines, text[:1500]
    assert "| Status | **stopped** |" in text
    assert f"| {failed.id} | {failed.behavior.value} |" in text and f"### {failed.id} " in text
    assert f"{failed.id} {failed.behavior.value}: failed" in text
    assert f"{pending.id} {pending.behavior.value}: pending" in text and "Not attempted." in text
    assert NOTICE not in text.split("## Plan")[0], "a priced model: no built-in notice in the header"
    totals = stopped.totals()
    assert totals["input_tokens"] > 0 and totals["cost_usd"] > 0
    assert f"| Input tokens | {int(totals['input_tokens']):,} |" in text
    assert f"| Output tokens | {int(totals['output_tokens']):,} |" in text
    assert f"| Estimated cost | ${totals['cost_usd']:.4f} (from list prices) |" in text
    assert f"| Subtasks verified | {COUNT} / {COUNT + 2} |" in text
    assert "| Wall time (created to finished) | 30.00 s |" in text
    assert "> Pictures are missing: no EGL here" in text
    assert "![" not in text


def test_the_html_is_self_contained_escaped_and_well_formed(
    verified: RunRecord, verified_report: ReportPaths
) -> None:
    page = verified_report.html.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and "<style>" in page
    assert 'src="http' not in page and 'href="http' not in page and "<script" not in page.lower()
    assert "<link" not in page and "url(" not in page
    parser = _Tags()
    parser.feed(page)
    parser.close()
    assert parser.stack == []
    images = [attrs["src"] or "" for tag, attrs in parser.seen if tag == "img"]
    assert len(images) == 2 * len(verified.verified()) + 1  # overview and close-up per subtask
    assert all(src.startswith("data:image/png;base64,") for src in images)
    for step in verified.verified():
        assert f'alt="the cell after {step.subtask.id}"' in page
        assert f'alt="where {step.subtask.id} happened, close up"' in page
    assert "no_such_command(1 &lt; 2, &#39;&lt;b&gt;&#39;)" in page
    assert "failed at run (NameNotFoundError)" in page, "the failure's kind, from the record's data"
    assert "1 < 2" not in page and "<b>" not in page
    assert page.count("<details>") >= len(verified.verified())
    assert NOTICE in page


def test_the_html_of_a_stopped_run(stopped: RunRecord, stopped_report: ReportPaths) -> None:
    page = stopped_report.html.read_text(encoding="utf-8")
    assert stopped.stop_reason in page and "Pictures are missing: no EGL here" in page
    assert "<img" not in page and 'class="status-failed">failed' in page
    assert f"{int(stopped.totals()['input_tokens']):,}" in page
    assert "No picture of the cell after s01." in page


def test_pictures_decode_and_differ_between_states(built: Built, verified_report: ReportPaths) -> None:
    folder = verified_report.markdown.parent / "pictures"
    names = sorted(p.name for p in folder.iterdir())
    steps = [s.subtask.id for s in built.steps]
    assert names == sorted([f"{INITIAL}.png"] + [f"{k}{e}.png" for k in steps for e in ("", CLOSE_UP)])
    decoded = {p.stem: _decode_png(p.read_bytes()) for p in folder.iterdir()}
    assert all(w == SIZE[0] and h == SIZE[1] for w, h, _ in decoded.values())
    assert decoded[INITIAL][2] != decoded["s01"][2], "the tool change shows"
    assert decoded["s01"][2] != decoded["s02"][2], "the pick shows"


def _pixels_of(built: Built, state: dict[str, object], part: str, camera: object) -> int:
    """How many pixels of a 320 x 240 picture from ``camera`` show ``part`` (MuJoCo segmentation)."""
    import mujoco

    from roboasm.workcell.cell import Cell
    from roboasm.workcell.state import CellState

    cell = Cell(built.layout)
    cell.apply(CellState.model_validate(state))
    model = cell.model
    renderer = mujoco.Renderer(model, SIZE[1], SIZE[0])
    try:
        renderer.enable_segmentation_rendering()
        option = mujoco.MjvOption()
        option.geomgroup[:] = (1, 1, 1, 0, 0, 0)
        mujoco.mj_camlight(model, cell.data)
        renderer.update_scene(
            cell.data,
            camera=close_up(cell, camera) if not isinstance(camera, str) else camera,
            scene_option=option,
        )
        seg = renderer.render()
    finally:
        renderer.close()
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"part/{part}")
    geoms = {g for g in range(model.ngeom) if model.geom_bodyid[g] == body}
    ids, kinds = seg[..., 0], seg[..., 1]
    return int(sum(((ids == g) & (kinds == int(mujoco.mjtObj.mjOBJ_GEOM))).sum() for g in geoms))


def test_a_close_up_shows_the_subtasks_part_far_larger_than_the_overview(built: Built) -> None:
    """The overview shows the picked part as a few pixels; its close-up makes it the subject."""
    step = next(s for s in built.steps if s.subtask.behavior.value == "Pick" and s.state_after)
    assert step.subtask.part is not None and step.state_after is not None
    part = step.subtask.part
    overview = _pixels_of(built, step.state_after, part, "overview")
    near = _pixels_of(built, step.state_after, part, step.subtask)
    assert near >= 10 * max(overview, 1) and near >= 0.02 * SIZE[0] * SIZE[1], (overview, near)


def test_rendering_is_optional(
    built: Built, verified: RunRecord, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    import mujoco

    def no_gl(*args: object, **kwargs: object) -> None:
        raise RuntimeError("EGL: no display")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    with pytest.raises(PictureError, match="headless GL") as caught:
        render_steps(verified, built.layout, tmp_path / "pictures")
    paths = write_report(verified, tmp_path, None, pictures_error=str(caught.value))
    assert "Pictures are missing: cannot render offscreen" in paths.markdown.read_text(encoding="utf-8")
    assert "<img" not in paths.html.read_text(encoding="utf-8")


def test_bad_cameras_and_states_are_picture_errors(built: Built, verified: RunRecord, tmp_path: Path) -> None:
    with pytest.raises(PictureError, match=r"unknown camera 'nowhere'.*overview"):
        render_steps(verified, built.layout, tmp_path, camera="nowhere")
    broken = verified.model_copy(update={"initial_state": {"joints": "none"}})
    with pytest.raises(PictureError, match="initial: the recorded cell state is not valid"):
        render_steps(broken, built.layout, tmp_path)
    nothing = verified.model_copy(update={"initial_state": None, "steps": []})
    assert render_steps(nothing, built.layout, tmp_path) == {}


def test_scripts_with_fences_and_pipes_stay_in_their_blocks(verified: RunRecord, tmp_path: Path) -> None:
    step = verified.steps[0]
    script = 'TEXT = """\n```\n"""  # a | b\n'
    odd = verified.model_copy(
        update={
            "steps": [step.model_copy(update={"script": script})],
            "plan": [step.subtask.model_copy(update={"description": "a | b <c>"})],
        }
    )
    text = write_report(odd, tmp_path).markdown.read_text(encoding="utf-8")
    assert f"````python\n{script}````" in text
    assert "a \\| b &lt;c&gt;" in text


def test_planned_moves_are_named_with_their_via_points(verified: RunRecord, tmp_path: Path) -> None:
    step = next(s for s in verified.steps if any(e.joint_path for e in s.log))
    moving = next(e for e in step.log if e.joint_path)
    corners = [Via(joints=tuple(moving.joint_path[0]), blend=0.05)] * 2
    planned = [e.model_copy(update={"via": corners}) if e is moving else e for e in step.log]
    odd = verified.model_copy(
        update={"steps": [step.model_copy(update={"log": planned})], "plan": [step.subtask]}
    )
    text = write_report(odd, tmp_path).markdown.read_text(encoding="utf-8")
    assert f"planned around obstacles: {moving.command} through 2 via points" in text
    unplanned = odd.model_copy(
        update={
            "steps": [step.model_copy(update={"log": [e.model_copy(update={"via": []}) for e in step.log]})]
        }
    )
    plain = write_report(unplanned, tmp_path / "plain").markdown.read_text(encoding="utf-8")
    assert "planned around obstacles" not in plain


def test_a_failed_attempts_collision_is_pictured_with_the_pair_in_magenta(
    built: Built, verified: RunRecord, tmp_path: Path
) -> None:
    """An attempt that collided gets a picture: the cell as its subtask started, the robot at the
    joints the error names, the colliding pair drawn magenta; the report shows it with the attempt."""
    import numpy as np

    from roboasm.api.errors import CollisionError
    from roboasm.workcell.sim import Simulation
    from roboasm.workcell.state import CellState

    step = verified.steps[1]
    sim = Simulation(built.layout)
    sim.restore(CellState.model_validate(verified.steps[0].state_after))
    arm = sim.workcell.robot("robot_right")
    low = list(arm.joints())
    low[1] += 1.2  # the shoulder drops the arm onto the table
    with pytest.raises(CollisionError) as caught:
        arm.move_joints(low)
    failure = {"stage": "run", "kind": "CollisionError", "message": str(caught.value), "line": 3}
    failure["fields"] = caught.value.fields()
    failed = step.attempts[0].model_copy(update={"passed": False, "stage": "run", "failure": failure})
    record = verified.model_copy(
        update={
            "steps": [verified.steps[0], step.model_copy(update={"attempts": [failed]}), *verified.steps[2:]]
        }
    )
    pictures = render_steps(record, built.layout, tmp_path / "pictures", size=SIZE)
    key = f"{step.subtask.id}-a{failed.attempt}"
    _, _, raw = _decode_png(pictures[key].read_bytes())
    rgb = (
        np.frombuffer(raw, dtype=np.uint8)
        .reshape(SIZE[1], 1 + 3 * SIZE[0])[:, 1:]
        .reshape(SIZE[1], SIZE[0], 3)
    )
    magenta = (rgb[..., 0] > 120) & (rgb[..., 1] < 60) & (rgb[..., 2] > 120)
    assert magenta.mean() > 0.02, "the pair is drawn magenta"
    plain = render_steps(verified, built.layout, tmp_path / "plain", size=SIZE)
    assert not any(k.endswith("-a1") for k in plain), "only a collision gets a picture"
    page = write_report(record, tmp_path, pictures).html.read_text(encoding="utf-8")
    assert "where it collided, the pair in magenta" in page
