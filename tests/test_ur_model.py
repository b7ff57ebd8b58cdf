"""The UR-10e MJCF arm in real MuJoCo: exact FK, self-collision, table contact, offset envelope."""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from typing import Any

import mujoco
import numpy as np
import pytest

from roboasm.workcell.kinematics import forward, link_frames
from roboasm.workcell.ur_model import (
    BODIES,
    SHOULDER_OFFSET,
    CameraSpec,
    arm_element,
    arm_excludes,
    joint_qpos_addresses,
)

HOME = np.array([0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0])
TOL = 1e-3  # penetration (m) that counts as a collision


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def tilted_base() -> np.ndarray:
    """An arbitrary base pose: rotated about a skew axis and lifted off the origin."""
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    m = np.eye(4)
    m[:3, :3] = np.eye(3) + math.sin(0.9) * k + (1 - math.cos(0.9)) * k @ k
    m[:3, 3] = [0.4, -0.2, 0.9]
    return m


def scene(
    arms: dict[str, np.ndarray],
    table: bool = True,
    excludes: bool = True,
    filterparent: bool = True,
    camera: CameraSpec | None = None,
) -> Any:
    """A compiled model: a table whose top is z = 0 (optional) and the given arms."""
    root = ET.Element("mujoco", model="test")
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false")
    if not filterparent:
        ET.SubElement(ET.SubElement(root, "option"), "flag", filterparent="disable")
    world = ET.SubElement(root, "worldbody")
    if table:
        ET.SubElement(world, "geom", name="table", type="box", pos="0 0 -0.05", size="1.5 1.5 0.05")
    contact = ET.SubElement(root, "contact")
    for name, base in arms.items():
        world.append(arm_element(name, base, camera=camera))
        for a, b in arm_excludes(name) if excludes else []:
            ET.SubElement(contact, "exclude", body1=a, body2=b)
    return mujoco.MjModel.from_xml_string(ET.tostring(root, encoding="unicode"))


def pose_of(data: Any, body: int) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = data.xmat[body].reshape(3, 3)
    m[:3, 3] = data.xpos[body]
    return m


def collide(model: Any, data: Any, q: np.ndarray, arm: str = "ur") -> list[tuple[str, str, float]]:
    """Contacts deeper than TOL at q: (body1, body2, depth) with body names."""
    data.qpos[joint_qpos_addresses(model, arm)] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_collision(model, data)
    out = []
    for c in data.contact[: data.ncon]:
        if c.dist < -TOL:
            b1, b2 = (model.body(model.geom_bodyid[g]).name for g in (c.geom1, c.geom2))
            out.append((b1, b2, -float(c.dist)))
    return out


def self_pairs(hits: list[tuple[str, str, float]], arm: str = "ur") -> set[frozenset[str]]:
    return {frozenset((a, b)) for a, b, _ in hits if a.startswith(f"{arm}/") and b.startswith(f"{arm}/")}


@pytest.fixture(scope="module")
def tilted() -> tuple[Any, Any, np.ndarray]:
    base = tilted_base()
    model = scene({"ur": base}, table=False)
    return model, mujoco.MjData(model), base


@pytest.fixture(scope="module")
def on_table() -> tuple[Any, Any]:
    model = scene({"ur": np.eye(4)}, filterparent=False)
    return model, mujoco.MjData(model)


def test_flange_equals_forward_for_random_q(tilted: tuple[Any, Any, np.ndarray]) -> None:
    model, data, base = tilted
    adr, flange = joint_qpos_addresses(model, "ur"), model.body("ur/flange").id
    for q in np.random.default_rng(7).uniform(-2 * math.pi, 2 * math.pi, (200, 6)):
        data.qpos[adr] = q
        mujoco.mj_kinematics(model, data)
        np.testing.assert_allclose(pose_of(data, flange), base @ forward(q), atol=1e-9, rtol=0)


def test_link_bodies_sit_on_the_dh_frames(tilted: tuple[Any, Any, np.ndarray]) -> None:
    model, data, base = tilted
    adr = joint_qpos_addresses(model, "ur")
    for q in np.random.default_rng(8).uniform(-math.pi, math.pi, (50, 6)):
        data.qpos[adr] = q
        mujoco.mj_kinematics(model, data)
        frames = base @ link_frames(q)
        np.testing.assert_allclose(pose_of(data, model.body("ur/base").id), frames[0], atol=1e-12)
        for i in range(1, 7):
            body = pose_of(data, model.body(f"ur/link{i}").id)
            np.testing.assert_allclose(body, frames[i - 1] @ rot_z(q[i - 1]), atol=1e-9, rtol=0)


def test_joint_addresses_and_two_arms() -> None:
    right = np.eye(4)
    right[:3, 3] = [1.2, 0.0, 0.0]
    model = scene({"left": np.eye(4), "right": right})
    left_adr, right_adr = joint_qpos_addresses(model, "left"), joint_qpos_addresses(model, "right")
    assert left_adr.shape == right_adr.shape == (6,)
    assert not set(left_adr) & set(right_adr)
    data = mujoco.MjData(model)
    data.qpos[right_adr] = HOME
    assert not collide(model, data, HOME, "left")
    np.testing.assert_allclose(pose_of(data, model.body("right/flange").id), right @ forward(HOME), atol=1e-9)
    with pytest.raises(KeyError, match="nobody"):
        joint_qpos_addresses(model, "nobody")


@pytest.mark.parametrize("q", [HOME, np.zeros(6)], ids=["home", "zero"])
def test_no_self_collision_at_home_and_zero(on_table: tuple[Any, Any], q: np.ndarray) -> None:
    model, data = on_table  # filterparent disabled: only arm_excludes keeps neighbours apart
    assert collide(model, data, q) == []


def test_excludes_are_the_neighbours_and_needed() -> None:
    assert arm_excludes("ur") == [(f"ur/{a}", f"ur/{b}") for a, b in itertools.pairwise(BODIES)]
    model = scene({"ur": np.eye(4)}, excludes=False, filterparent=False)
    pairs = self_pairs(collide(model, mujoco.MjData(model), HOME))
    assert frozenset(("ur/link3", "ur/link4")) in pairs  # the forearm tube ends in the wrist 1 housing
    assert pairs <= {frozenset(p) for p in arm_excludes("ur")}


def test_no_pair_outside_the_excludes_overlaps_everywhere(on_table: tuple[Any, Any]) -> None:
    model, data = on_table
    pairs = [frozenset((f"ur/{a}", f"ur/{b}")) for a, b in itertools.combinations(BODIES, 2)]
    free = {p: False for p in pairs if p not in {frozenset(e) for e in arm_excludes("ur")}}
    for q in np.random.default_rng(9).uniform(-math.pi, math.pi, (200, 6)):
        hit = self_pairs(collide(model, data, q))
        free.update({p: True for p in free if p not in hit})
    assert free and all(free.values()), [sorted(p) for p, ok in free.items() if not ok]


@pytest.mark.parametrize("elbow", [2.9, -2.9])
def test_folded_elbow_collides_with_itself(on_table: tuple[Any, Any], elbow: float) -> None:
    model, data = on_table
    q = np.array([0.0, -math.pi / 2, elbow, 0.0 if elbow > 0 else math.pi, 0.0, 0.0])
    pairs = self_pairs(collide(model, data, q))
    wrist = {"ur/link4", "ur/link5", "ur/link6"}
    assert any("ur/link2" in p and p & wrist for p in pairs), pairs


def test_table_home_is_free_and_wrist_through_the_top_collides(on_table: tuple[Any, Any]) -> None:
    model, data = on_table
    assert collide(model, data, HOME) == []
    downs = (
        np.array([0, q2, math.pi / 2, -q2 - math.pi, -math.pi / 2, 0]) for q2 in np.linspace(-1.5, 0, 61)
    )
    q = next(q for q in downs if forward(q)[2, 3] < -0.05)
    hits = [h for h in collide(model, data, q) if "world" in h[:2]]
    assert hits, f"no table contact with the flange at z={forward(q)[2, 3]:.3f}"
    links = {n for h in hits for n in h[:2] if n != "world"}
    assert links and all(n.startswith("ur/link") for n in links), links


def test_shoulder_housing_is_offset_along_joint_2(tilted: tuple[Any, Any, np.ndarray]) -> None:
    model, data, base = tilted
    data.qpos[joint_qpos_addresses(model, "ur")] = 0.0
    mujoco.mj_kinematics(model, data)
    frame1 = base @ link_frames(np.zeros(6))[1]
    rel = frame1[:3, :3].T @ (data.geom_xpos[model.geom("ur/shoulder_housing").id] - frame1[:3, 3])
    assert 0.16 < rel[2] < 0.19  # along joint 2's axis, out of the DH plane
    assert np.linalg.norm(rel[:2]) < 1e-9  # centred on the joint axis
    tube = frame1[:3, :3].T @ (data.geom_xpos[model.geom("ur/upper_arm_0").id] - frame1[:3, 3])
    assert tube[2] == pytest.approx(SHOULDER_OFFSET)
    frame3 = base @ link_frames(np.zeros(6))[3]
    fore = frame3[:3, :3].T @ (data.geom_xpos[model.geom("ur/forearm_1").id] - frame3[:3, 3])
    assert fore[2] == pytest.approx(0.1762 - 0.137)


def test_geoms_are_primitives_with_collision_and_visual_groups(on_table: tuple[Any, Any]) -> None:
    model, _ = on_table
    allowed = {
        int(t)
        for t in (mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_SPHERE)
    }
    geoms = [model.geom(i) for i in range(model.ngeom) if model.geom(i).name.startswith("ur/")]
    assert len(geoms) > 20
    for g in geoms:
        assert int(g.type[0]) in allowed, g.name
        visual = g.name.endswith("/visual")
        assert (g.group[0], g.contype[0], g.conaffinity[0]) == ((1, 0, 0) if visual else (3, 1, 1)), g.name
    assert {g.name for g in geoms if not g.name.endswith("/visual")} == {
        g.name.removesuffix("/visual") for g in geoms if g.name.endswith("/visual")
    }
    assert all(model.body(f"ur/link{i}").mass[0] > 0.5 for i in range(1, 7))


def test_wrist_camera_on_the_flange() -> None:
    spec = CameraSpec("ur/wrist_cam", (0.0, 0.06, 0.02), (0.0, 1.0, 0.0, 0.0), 58.0)
    model = scene({"ur": tilted_base()}, camera=spec)
    data = mujoco.MjData(model)
    data.qpos[joint_qpos_addresses(model, "ur")] = HOME
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    cam = model.camera("ur/wrist_cam")
    assert cam.bodyid[0] == model.body("ur/flange").id
    assert cam.fovy[0] == pytest.approx(58.0)
    flange = tilted_base() @ forward(HOME)
    np.testing.assert_allclose(data.cam_xpos[cam.id], flange[:3, :3] @ spec.pos + flange[:3, 3], atol=1e-9)
    np.testing.assert_allclose(data.cam_xmat[cam.id].reshape(3, 3)[:, 2], -flange[:3, 2], atol=1e-9)


def test_bad_inputs_raise() -> None:
    with pytest.raises(ValueError, match="4x4"):
        arm_element("ur", np.eye(3))
    with pytest.raises(ValueError, match="name"):
        arm_element("a/b", np.eye(4))
    with pytest.raises(ValueError, match="fovy"):
        arm_element("ur", np.eye(4), camera=CameraSpec("c", (0, 0, 0), (1, 0, 0, 0), 0.0))
