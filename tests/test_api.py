"""The workcell API: simulator-free, documented and typed (its reference is built from this)."""

from __future__ import annotations

import inspect
import subprocess
import sys

import pytest

from roboasm import api
from roboasm.types import Pose


def test_api_imports_no_simulator_or_cad() -> None:
    code = (
        "import sys, roboasm.api; print(sorted(m for m in ('mujoco', 'OCP', 'trimesh') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("protocol", [api.Workcell, api.Robot, api.Gripper, api.Camera, api.Vise])
def test_every_command_has_a_docstring_and_full_type_hints(protocol: type) -> None:
    members = [(n, m) for n, m in vars(protocol).items() if not n.startswith("_")]
    assert members
    for name, member in members:
        func = member.fget if isinstance(member, property) else member
        assert inspect.getdoc(func), f"{protocol.__name__}.{name} has no docstring"
        hints = inspect.signature(func)
        assert hints.return_annotation is not inspect.Signature.empty, name
        for param in list(hints.parameters.values())[1:]:
            assert param.annotation is not inspect.Parameter.empty, f"{name}({param.name})"


def test_errors_form_one_tree_and_carry_their_facts() -> None:
    target = Pose(position=(2.0, 0.0, 0.5))
    err = api.UnreachableError("robot_left", target, distance=2.06, reach=1.3, reason="beyond reach")
    assert isinstance(err, api.MotionError) and isinstance(err, api.WorkcellError)
    assert api.MotionException is api.MotionError
    assert "unreachable position" in str(err) and "2.060 m" in str(err) and err.reach == 1.3
    collision = api.CollisionError("robot_left/forearm", "table", "robot-table", 0.004, 0.25)
    assert "4.0 mm deep" in str(collision) and "25% along" in str(collision)
    missing = api.NameNotFoundError("tool", "hammer", ["all_purpose_gripper", "ratcheting_gripper"])
    assert str(missing) == "tool 'hammer' not found; valid tools: all_purpose_gripper, ratcheting_gripper"
    assert isinstance(missing, KeyError)
    insertion = api.InsertionError("part_04", "part_03", 2.5, 1.25, "1.0 mm, 2.0 degrees")
    assert "2.50 mm and 1.25 degrees" in str(insertion)


def test_the_reference_for_prompts_is_generated_from_the_api() -> None:
    from roboasm.api.reference import render_reference

    text = render_reference()
    for protocol in (api.Workcell, api.Robot, api.Gripper, api.Camera, api.Vise):
        for name in (n for n in vars(protocol) if not n.startswith("_")):
            assert name in text, f"{protocol.__name__}.{name} missing from the reference"
    assert "insert(host: str, distance: float | None = None, stop_short: float = 0.0) -> None" in text
    assert "push(part: str, host: str) -> None" in text
    assert "class UnreachableError(MotionError)" in text and "MotionException = MotionError" in text
    assert "class PartInfo:" in text and "compose(other: Pose) -> Pose" in text
    again = render_reference.__wrapped__()  # rendered anew, not the cached text
    assert again == text, "deterministic, so prompts are byte-identical prefixes"


def test_the_reference_states_the_thread_start_the_workcell_uses() -> None:
    from roboasm.api.commands import Robot
    from roboasm.constants import THREAD_START

    said = f"{THREAD_START * 1e3:.0f} mm"
    assert said in (Robot.insert.__doc__ or "") and said in (Robot.fasten.__doc__ or "")


def test_the_reference_states_the_lead_in_tolerance_the_workcell_uses() -> None:
    from roboasm.api.commands import Robot
    from roboasm.constants import LEAD_IN_ANGLE_DEG, LEAD_IN_MM

    said = f"{LEAD_IN_MM:.1f} mm off the axis or {LEAD_IN_ANGLE_DEG:.1f} degrees tilted"
    assert said in " ".join((Robot.insert.__doc__ or "").split())


def test_the_reference_states_the_rest_gap_the_workcell_uses() -> None:
    """What ``release()`` says rests and what falls is the workcell's own ``REST_GAP``."""
    from roboasm.api.commands import Gripper
    from roboasm.constants import REST_GAP

    said = " ".join((Gripper.release.__doc__ or "").split())
    assert f"within {REST_GAP * 1e3:.0f} mm below it" in said and "recorded as dropped" in said
