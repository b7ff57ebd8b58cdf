"""workcell.toml, the layout it resolves to, and the MuJoCo scene built from it (no robots yet)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from roboasm.constants import WIDTH_TOLERANCE
from roboasm.errors import ConfigError
from roboasm.workcell.config import HoldSpec, PoseSpec, load_workcell_config
from roboasm.workcell.layout import load_layout

from .conftest import TRUCK


def test_the_truck_workcell_has_the_papers_four_grippers(layout) -> None:
    titles = {g.title for g in layout.config.grippers}
    assert titles == {
        "Custom Kingpin Gripper",
        "All-Purpose Gripper",
        "Ratcheting Gripper",
        "Custom Baseplate Gripper",
    }
    assert [r.name for r in layout.config.robots] == ["robot_left", "robot_right"]
    assert all(g.description for g in layout.config.grippers)
    assert layout.config.gripper("ratcheting_gripper").ratcheting


def test_every_part_has_a_tray_slot_and_a_mate_frame(layout) -> None:
    ids = {p.id for p in layout.assembly.parts}
    assert set(layout.part_start) == ids == set(layout.part_mate)
    base = layout.assembly.base_part
    kingpin = next(p.id for p in layout.assembly.parts if p.description == "Kingpin")
    plate = next(p.id for p in layout.assembly.parts if p.description == "Base")
    assert base == kingpin, "the kingpin stands on its head in the fixture"
    offset = np.subtract(layout.frame(f"mate:{base}").position, layout.frame("vise").position)
    assert offset == pytest.approx((0, 0, 0.006))
    offset = np.subtract(layout.frame(f"mate:{plate}").position, layout.frame("vise").position)
    assert offset == pytest.approx((0, 0, 0)), "the baseplate's deck face lands on the fixture top"
    assert layout.frame(f"slot:{kingpin}").position[2] == pytest.approx(0.02 + 0.006)


def test_grasps_by_cad_name_apply_to_every_instance(layout) -> None:
    wheels = [p.id for p in layout.assembly.parts if p.description == "Wheel"]
    assert len(wheels) == 2 and all((w, "all_purpose_gripper") in layout.grasps for w in wheels)


def test_unknown_frame_lists_valid_ones(layout) -> None:
    with pytest.raises(
        ConfigError, match=r"unknown frame 'slot:part_99'.*valid: approach:part_01, approach:part_02"
    ):
        layout.frame("slot:part_99")


def test_rpy_pose_spec_turns_about_fixed_axes() -> None:
    pose = PoseSpec(position=(1, 2, 3), rpy_deg=(0, 0, 90)).pose()
    assert pose.rotate((1, 0, 0)) == pytest.approx((0, 1, 0))
    flip = PoseSpec(rpy_deg=(180, 0, 0)).pose()
    assert flip.rotate((0, 0, 1)) == pytest.approx((0, 0, -1))
    with pytest.raises(ValueError, match="not both"):
        PoseSpec(rpy_deg=(0, 0, 0), quaternion=(1, 0, 0, 0))


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (('name = "robot_right"', 'name = "robot_left"'), "robots: duplicate names robot_left"),
        (('robot_left = "all_purpose_gripper"', 'robot_left = "hammer"'), "unknown name 'hammer'"),
        (("stroke = 0.03", "stroke = -0.03"), "key grippers.0.stroke"),
        (('mode = "kitted"', 'mode = "juggling"'), "key mode"),
        (('"Hardcore-Bearing[2]"', '"Flux-Capacitor"'), "unknown part 'Flux-Capacitor'"),
        (("[table]", "[tabel]"), "key tabel"),
    ],
)
def test_bad_workcell_files_name_the_key(tmp_path: Path, edit: tuple[str, str], message: str) -> None:
    folder = tmp_path / "truck"
    shutil.copytree(TRUCK, folder, ignore=shutil.ignore_patterns("*.step", "meshes", "collision"))
    text = (folder / "workcell.toml").read_text()
    assert edit[0] in text
    (folder / "workcell.toml").write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(ConfigError, match=message) as info:
        load_layout(folder)
    assert "workcell.toml" in str(info.value) and "\n" not in str(info.value)


def test_missing_workcell_file_says_so(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="file not found"):
        load_workcell_config(tmp_path / "workcell.toml")


def test_scene_compiles_and_renders_a_picture_that_is_not_blank(layout, tmp_path: Path) -> None:
    import mujoco

    from roboasm.workcell.render import render_image, write_png
    from roboasm.workcell.scene import build_scene_xml, part_body

    model = mujoco.MjModel.from_xml_string(build_scene_xml(layout, with_robots=False))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for pid, start in layout.part_start.items():
        body = model.body(part_body(pid)).id
        assert data.xpos[body] == pytest.approx(start.position, abs=1e-9)
    image = render_image(model, data, "overview", size=(320, 240))
    assert image.shape == (240, 320, 3) and image.std() > 20
    write_png(tmp_path / "cell.png", image)
    assert (tmp_path / "cell.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_width_a_rounding_short_of_a_range_is_in_it_and_a_tenth_of_a_millimetre_more_is_not() -> None:
    """A 3 to 16 mm range takes a 3 mm end measured 2.9999999 mm, not one 0.2 mm narrower."""
    holds = HoldSpec(classes=["screw"], min_width=0.003, max_width=0.016)
    assert holds.takes(0.0029999999) and holds.takes(0.016 + WIDTH_TOLERANCE / 2)
    assert not holds.takes(0.0028) and not holds.takes(0.0162)
    assert holds.takes(0.01)
