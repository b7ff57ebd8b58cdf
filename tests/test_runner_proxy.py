"""The child's side of the link, in process: the proxy exposes the API's public members only, and
errors the parent reports come back as the API's own classes."""

from __future__ import annotations

from typing import Any

import pytest

from roboasm.api import errors as api_errors
from roboasm.runner.child import Remote, _raise
from roboasm.runner.wire import PROTOCOLS


class _Channel:
    """Records what the proxy asks and answers every question with ``answer``."""

    def __init__(self, answer: Any) -> None:
        self.asked: list[dict[str, Any]] = []
        self.answer = answer

    def ask(self, message: dict[str, Any]) -> Any:
        self.asked.append(message)
        return self.answer


def test_a_property_is_read_and_a_method_is_called() -> None:
    channel = _Channel(["robot_left", "robot_right"])
    workcell = Remote(channel, 0, "Workcell")  # type: ignore[arg-type]
    assert workcell.robots == ["robot_left", "robot_right"]
    assert channel.asked == [{"ref": 0, "get": "robots"}]
    channel.answer = {"__ref__": 3, "kind": "Robot"}
    robot = workcell.robot("robot_left")
    assert channel.asked[-1] == {"ref": 0, "call": "robot", "args": ["robot_left"], "kwargs": {}}
    assert repr(robot) == "<Robot proxy>"


@pytest.mark.parametrize("name", ["_is_protocol", "_abc_impl", "_sim", "no_such_member"])
def test_private_and_unknown_members_do_not_exist(name: str) -> None:
    """Private names the Protocol class itself has (``_is_protocol``) are refused like unknown ones."""
    channel = _Channel(None)
    workcell = Remote(channel, 0, "Workcell")  # type: ignore[arg-type]
    with pytest.raises(api_errors.NameNotFoundError) as caught:
        getattr(workcell, name)
    assert channel.asked == []
    public = sorted(n for n in vars(PROTOCOLS["Workcell"]) if not n.startswith("_"))
    assert {"robot", "frame", "grasp_pose"} <= set(public)
    assert str(caught.value).endswith(f"valid Workcell members: {', '.join(public)}")


def test_the_proxy_is_read_only() -> None:
    workcell = Remote(_Channel(None), 0, "Workcell")  # type: ignore[arg-type]
    with pytest.raises(AttributeError, match="read-only"):
        workcell.robots = ()  # type: ignore[misc]


def test_a_reported_workcell_error_is_raised_as_its_api_class_with_its_facts() -> None:
    with pytest.raises(api_errors.UnreachableError) as caught:
        _raise({"type": "UnreachableError", "message": "too far", "attrs": {"distance": 2.0, "reach": 1.3}})
    assert (str(caught.value), caught.value.distance, caught.value.reach) == ("too far", 2.0, 1.3)


@pytest.mark.parametrize(
    "name", ["ValueError", "annotations", "Any", "Pose", "RoboasmError", "no_such_error", "None"]
)
def test_a_reported_name_that_is_no_workcell_error_becomes_a_plain_workcell_error(name: str) -> None:
    with pytest.raises(api_errors.WorkcellError) as caught:
        _raise({"type": name, "message": "m"})
    assert type(caught.value) is api_errors.WorkcellError and str(caught.value) == "m"
