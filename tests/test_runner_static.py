"""Extraction of the script from a reply, static checks and the feedback they produce."""

from __future__ import annotations

from pathlib import Path

import pytest

from roboasm.runner.checks import static_check
from roboasm.runner.extract import extract_script, save_attempt

GOOD = """from roboasm.api import Pose, Workcell


def main(workcell: Workcell) -> None:
    robot = workcell.robot("robot_left")
    robot.move_to(Pose(position=(0.1, 0.2, 0.3)))
"""


def test_one_fenced_block_is_the_script() -> None:
    got = extract_script(f"Here you go:\n```python\n{GOOD}```\nDone.")
    assert got.source == GOOD and got.failure is None


def test_of_several_blocks_the_one_with_main_is_taken() -> None:
    reply = f"First the idea:\n```python\nx = 1\n```\nthen the script:\n```py\n{GOOD}```"
    assert extract_script(reply).source == GOOD


@pytest.mark.parametrize(
    ("reply", "kind"),
    [
        ("I would move the robot to the tray.", "NoCode"),
        (f"```python\n{GOOD}```\n```python\n{GOOD}```", "AmbiguousCode"),
        ("```python\nx = 1\n```\n```python\ny = 2\n```", "AmbiguousCode"),
        ("```bash\nrm -rf /\n```", "NoCode"),
    ],
)
def test_no_or_ambiguous_code_is_fed_back(reply: str, kind: str) -> None:
    got = extract_script(reply)
    assert got.source is None and got.failure is not None and got.failure.kind == kind
    assert got.failure.feedback().startswith(f"[extract] {kind}:")


def test_a_bare_script_without_fences_is_accepted() -> None:
    assert extract_script(GOOD).source == GOOD


def test_each_attempt_is_saved_as_a_module(tmp_path: Path) -> None:
    path = save_attempt(tmp_path / "run", "s03", 2, GOOD)
    assert path.name == "s03_attempt2.py" and path.read_text() == GOOD


def test_a_good_script_passes() -> None:
    report = static_check(GOOD)
    assert report.ok, report.findings


def _rule(source: str) -> str:
    report = static_check(source, lint=False)
    failure = report.failure(source)
    assert not report.ok and failure is not None
    return failure.kind


SWALLOWED = """from roboasm.api import Pose, Workcell, MotionError


def main(workcell: Workcell) -> None:
    robot = workcell.robot("robot_left")
    for k in range(100):
        try:
            robot.move_to(Pose(position=(0.1 * k, 0.0, 0.3)))
        except MotionError:
            {body}
"""


@pytest.mark.parametrize("body", ["pass", "continue", "print('skipping')", "return", "...", "break"])
def test_a_swallowed_workcell_error_is_rejected_with_the_line(body: str) -> None:
    source = SWALLOWED.format(body=body)
    report = static_check(source, lint=False)
    failure = report.failure(source)
    assert failure is not None and failure.kind == "SwallowedError" and failure.line == 9
    assert "except MotionError:" in failure.feedback() and "discards the error" in failure.feedback()


def test_handling_that_re_raises_is_allowed() -> None:
    source = SWALLOWED.format(body="robot.home()\n            raise")
    assert static_check(source, lint=False).ok


@pytest.mark.parametrize(
    ("source", "rule"),
    [
        ("def main(workcell):\n    x = (\n", "SyntaxError"),
        ("def helper(workcell):\n    pass\n", "NoMain"),
        ("def main():\n    pass\n", "BadMain"),
        ("import os\n\ndef main(workcell):\n    os.system('ls')\n", "ForbiddenImport"),
        ("from subprocess import run\n\ndef main(workcell):\n    run(['ls'])\n", "ForbiddenImport"),
        (
            "def main(workcell):\n    try:\n        workcell.robot('a').home()\n    except:\n        raise\n",
            "BareExcept",
        ),
        ("def main(workcell):\n    open('/etc/passwd').read()\n", "ForbiddenCall"),
        ("def main(workcell):\n    __import__('os')\n", "ForbiddenCall"),
        ("def main(workcell):\n    ().__class__.__base__.__subclasses__()\n", "DunderAccess"),
        ("def main(workcell):\n    getattr(workcell, '_sim')\n", "ForbiddenCall"),
    ],
)
def test_each_static_rule(source: str, rule: str) -> None:
    assert _rule(source) == rule


def test_a_null_byte_does_not_compile_and_is_reported_at_the_first_line() -> None:
    """Python gives this SyntaxError no line number: the failure still quotes line 1."""
    source = "def main(workcell):\n    pass\n\x00\n"
    failure = static_check(source, lint=False).failure(source)
    assert failure is not None and (failure.kind, failure.line) == ("SyntaxError", 1)
    assert failure.code == "def main(workcell):" and "null bytes" in failure.message


def test_a_missing_main_is_reported_at_the_first_line() -> None:
    source = "import math\n\n\ndef helper(workcell):\n    pass\n"
    failure = static_check(source, lint=False).failure(source)
    assert failure is not None and (failure.kind, failure.line, failure.code) == ("NoMain", 1, "import math")


def test_forbidden_import_lists_what_is_allowed() -> None:
    source = "import socket\n\ndef main(workcell):\n    pass\n"
    failure = static_check(source, lint=False).failure(source)
    assert failure is not None and "allowed: collections, dataclasses" in failure.message
    assert failure.feedback().splitlines()[1] == "line 1: import socket"


def test_lint_findings_are_warnings_not_errors() -> None:
    report = static_check(GOOD + "\nimport math\n")
    assert report.ok
    assert any(f.rule == "lint:F401" and f.severity == "warning" for f in report.findings)


def test_the_first_error_is_fed_back_with_how_many_more() -> None:
    source = "import os\nimport socket\n\ndef main(workcell):\n    open('x')\n"
    report = static_check(source, lint=False)
    failure = report.failure(source)
    assert failure is not None and (failure.kind, failure.line) == ("ForbiddenImport", 1)
    assert failure.message.endswith("(2 more problems)")
    one = "import os\n\ndef main(workcell):\n    pass\n"
    only = static_check(one, lint=False).failure(one)
    assert only is not None and "more problems" not in only.message
    assert static_check(GOOD, lint=False).failure(GOOD) is None


def test_errors_come_before_warnings_and_by_line() -> None:
    source = "import math\nimport os\n\ndef main(workcell):\n    eval('1')\n"
    report = static_check(source)
    assert [(f.rule, f.line) for f in report.findings if f.severity == "error"] == [
        ("ForbiddenImport", 2),
        ("ForbiddenCall", 5),
    ]
    severities = [f.severity for f in report.findings]
    assert severities == sorted(severities, key=lambda s: s != "error") and "warning" in severities


def test_lint_false_runs_no_linter() -> None:
    report = static_check(GOOD + "\nimport math\n", lint=False)
    assert report.ok and report.findings == ()


@pytest.mark.parametrize(
    ("source", "name"),
    [
        ("from . import secrets\n\ndef main(workcell):\n    pass\n", "."),
        ("from ..runner import host\n\ndef main(workcell):\n    pass\n", ".."),
        ("import numpyx\n\ndef main(workcell):\n    pass\n", "numpyx"),
        ("from roboasm.apix import Pose\n\ndef main(workcell):\n    pass\n", "roboasm.apix"),
    ],
)
def test_relative_and_look_alike_imports_are_refused(source: str, name: str) -> None:
    failure = static_check(source, lint=False).failure(source)
    assert failure is not None and failure.kind == "ForbiddenImport"
    assert failure.message.startswith(f"import of {name!r} is not allowed")


def test_allowed_imports_and_their_submodules_pass() -> None:
    source = "import numpy.linalg\nfrom roboasm.api.types import Pose\nimport math\n\n"
    source += "def main(workcell):\n    pass\n"
    assert static_check(source, lint=False).ok


@pytest.mark.parametrize(
    "body", ["errors.append(str(exc))", "robot.home()", "x = 1", "print('x')\n            robot.home()"]
)
def test_an_error_handled_by_doing_something_is_allowed(body: str) -> None:
    source = SWALLOWED.replace("except MotionError:", "except MotionError as exc:").format(body=body)
    source = source.replace("    robot = ", "    errors = []\n    robot = ")
    assert static_check(source, lint=False).ok, static_check(source, lint=False).findings


def test_an_except_around_no_call_may_pass() -> None:
    source = "def main(workcell):\n    try:\n        x = 1\n    except ValueError:\n        pass\n"
    assert static_check(source, lint=False).ok
