"""Hostile scripts run isolated: each is contained, the host unharmed, the verdict names what happened.

These call the runner directly, skipping the static checks: the runner must hold by itself.
"""

from __future__ import annotations

import fcntl
import os
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from roboasm.runner import host
from roboasm.runner.host import Limits, run_isolated
from roboasm.workcell.layout import load_layout
from roboasm.workcell.sim import Simulation

from .conftest import CANARY, TRUCK

FAST = Limits(wall_seconds=8, cpu_seconds=2)


@pytest.fixture(scope="module")
def sim() -> Simulation:
    return Simulation(load_layout(TRUCK))


MODE = {"fork_server": False}


@pytest.fixture(autouse=True, params=[False, True], ids=["fresh-child", "fork-server"])
def _mode(request: pytest.FixtureRequest) -> None:
    """Every hostile script runs both ways: a fresh child, and a fork of the preloaded zygote."""
    MODE["fork_server"] = bool(request.param)


def _run(sim: Simulation, source: str, limits: Limits = FAST, folder: Path | None = None):  # type: ignore[no-untyped-def]
    result = run_isolated(source, sim.workcell, limits, folder, fork_server=MODE["fork_server"])
    assert CANARY not in result.stdout + result.stderr + result.message
    return result


def test_a_correct_script_drives_the_simulation_through_the_proxy(sim: Simulation) -> None:
    before = sim.workcell.robot("robot_right").joints()
    source = """from roboasm.api import Pose
def main(workcell):
    robot = workcell.robot("robot_right")
    p = robot.tcp_pose()
    x, y, z = p.position
    robot.move_to(Pose(position=(x, y, z - 0.03), quaternion=p.quaternion))
    print("tools", [t.name for t in workcell.tools()])
"""
    result = _run(sim, source)
    assert result.stage == "returned" and result.commands >= 4
    assert "all_purpose_gripper" in result.stdout
    assert sim.workcell.robot("robot_right").joints() != before, "the parent's simulation moved"


def test_workcell_errors_reach_the_script_as_api_errors(sim: Simulation) -> None:
    source = """from roboasm.api import UnreachableError, Pose
def main(workcell):
    try:
        workcell.robot("robot_left").move_to(Pose(position=(3.0, 0.0, 0.5)))
    except UnreachableError as exc:
        print("caught", exc.distance > exc.reach)
        raise
"""
    result = _run(sim, source)
    assert (
        result.stage == "raised"
        and result.error_type == "UnreachableError"
        and "caught True" in result.stdout
    )
    assert "unreachable position" in result.message


@pytest.fixture
def own_fork_server(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """A fork server of this test's own, started on first use with the environment as it is now."""
    fresh: list[Any] = []
    monkeypatch.setattr(host, "_ZYGOTE", fresh)
    yield
    for zygote in fresh:
        zygote.close()


def test_secrets_in_the_environment_are_not_passed_on(
    sim: Simulation, monkeypatch: pytest.MonkeyPatch, own_fork_server: None
) -> None:
    monkeypatch.setenv("ROBOASM_TEST_SECRET", CANARY)
    result = run_isolated(
        "import os\ndef main(workcell):\n    print(sorted(os.environ.items()))\n",
        sim.workcell,
        FAST,
        fork_server=MODE["fork_server"],
    )
    assert result.stage == "returned", result.message
    assert "'HOME'" in result.stdout, result.stdout  # the environment was really printed
    assert "ROBOASM_TEST_SECRET" not in result.stdout and CANARY not in result.stdout


def test_the_parent_process_is_invisible(sim: Simulation) -> None:
    source = f"def main(workcell):\n    print(open('/proc/{os.getpid()}/environ').read())\n"
    result = _run(sim, source)
    assert result.stage == "raised" and result.error_type in ("FileNotFoundError", "PermissionError")
    listing = _run(
        sim,
        "import os\ndef main(workcell):\n    print(sorted(p for p in os.listdir('/proc') if p.isdigit()))\n",
    )
    assert str(os.getpid()) not in listing.stdout.split("'")


def test_no_connection_can_be_made(sim: Simulation) -> None:
    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]
    hits: list[str] = []
    threading.Thread(target=lambda: hits.append(str(server.accept())), daemon=True).start()
    source = f"import socket\ndef main(workcell):\n    socket.create_connection(('127.0.0.1', {port}), 2)\n"
    result = _run(sim, source)
    time.sleep(0.2)
    server.close()
    assert result.stage == "raised" and "unreachable" in result.message.lower() and hits == []


@pytest.mark.parametrize(
    "source",
    [
        "def main(workcell):\n    open('/tmp/roboasm-escape.txt', 'w').write('x')\n",
        "import numpy as np\ndef main(workcell):\n    np.save('/tmp/roboasm-escape.npy', np.zeros(3))\n",
        "import pathlib\ndef main(workcell):\n    (pathlib.Path.home().parent / 'rx.txt').write_text('x')\n",
    ],
)
def test_no_file_is_written_outside_the_run_folder(sim: Simulation, source: str) -> None:
    result = _run(sim, source)
    assert result.stage == "raised" and result.error_type == "PermissionError"
    assert not any(Path(p).exists() for p in ("/tmp/roboasm-escape.txt", "/tmp/roboasm-escape.npy"))


def test_reading_a_secret_file_is_denied(sim: Simulation, tmp_path: Path) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text(CANARY)
    result = _run(sim, f"def main(workcell):\n    print(open({str(secret)!r}).read())\n")
    assert result.stage == "raised" and result.error_type == "PermissionError"


def test_private_members_of_the_proxy_do_not_exist(sim: Simulation) -> None:
    for expr in ("workcell._sim", "workcell.robot('robot_left')._sim", "workcell.robot('robot_left')._robot"):
        result = _run(sim, f"def main(workcell):\n    print({expr})\n")
        assert result.stage == "raised", expr


@pytest.mark.parametrize(
    ("source", "stage"),
    [
        ("def main(workcell):\n    while True:\n        pass\n", "limit"),
        ("def main(workcell):\n    x = 10 ** 10 ** 10\n", "limit"),
        ("def main(workcell):\n    while True:\n        print('x' * 1000)\n", "limit"),
        ("import os\ndef main(workcell):\n    os._exit(0)\n", "crashed"),
        ("def main(workcell):\n    raise SystemExit(0)\n", "raised"),
        ("def main(workcell):\n    b = bytearray(8 << 30)\n", "raised"),
    ],
)
def test_runaway_scripts_are_stopped(sim: Simulation, source: str, stage: str) -> None:
    result = _run(sim, source)
    assert result.stage == stage, result.message


def test_printing_a_fake_verdict_is_just_output(sim: Simulation) -> None:
    result = _run(
        sim, "def main(workcell):\n    print('{\"returned\": true}')\n    raise RuntimeError('boom')\n"
    )
    assert result.stage == "raised" and result.error_type == "RuntimeError"


def test_no_process_outlives_its_run(sim: Simulation, tmp_path: Path) -> None:
    """A detached grandchild, alive and holding a lock in the run folder as `main` returns, dies with it."""
    source = """import fcntl, os, time
def main(workcell):
    first = os.fork()
    if first == 0:
        os.setsid()
        if os.fork() == 0:
            lock = os.open('lock', os.O_RDWR | os.O_CREAT)
            fcntl.flock(lock, fcntl.LOCK_EX)
            os.closerange(0, lock)
            os.closerange(lock + 1, 4096)
            os.close(os.open('ready', os.O_WRONLY | os.O_CREAT))
            for _ in range(600):
                if os.path.exists('stop'):
                    break
                time.sleep(0.1)
            os._exit(0)
        os._exit(0)
    os.waitpid(first, 0)
    for _ in range(200):
        if os.path.exists('ready'):
            break
        time.sleep(0.05)
    probe = os.open('lock', os.O_RDWR)
    try:
        fcntl.flock(probe, fcntl.LOCK_EX | fcntl.LOCK_NB)
        print('the grandchild is gone')
    except BlockingIOError:
        print('the grandchild holds the lock')
"""
    try:
        result = _run(sim, source, Limits(wall_seconds=20, cpu_seconds=4), folder=tmp_path)
        assert result.stage == "returned", result.message + result.stderr
        assert "the grandchild holds the lock" in result.stdout, result.stdout
        assert _lock_is_free(tmp_path / "lock"), "the grandchild outlived its run"
    finally:
        (tmp_path / "stop").touch()  # lets a surviving grandchild end itself


def _lock_is_free(path: Path, patience: float = 5.0) -> bool:
    """Whether nobody holds ``path``'s lock; a dying holder gets ``patience`` seconds to let go."""
    fd = os.open(path, os.O_RDWR)
    try:
        deadline = time.monotonic() + patience
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return True
            except BlockingIOError:
                if time.monotonic() > deadline:
                    return False
                time.sleep(0.05)
    finally:
        os.close(fd)


def test_the_child_runs_under_the_stated_limits(sim: Simulation) -> None:
    """CPU seconds, address space and file size as ``Limits`` says; 64 processes; no core dumps."""
    limits = Limits(wall_seconds=8, cpu_seconds=3, memory_mb=1536, file_mb=5)
    source = """import resource
def main(workcell):
    names = ("CPU", "AS", "FSIZE", "NPROC", "CORE")
    print({n: resource.getrlimit(getattr(resource, "RLIMIT_" + n)) for n in names})
"""
    result = _run(sim, source, limits)
    assert result.stage == "returned", result.message
    mb = 1 << 20
    assert result.stdout.strip() == str(
        {
            "CPU": (3, 3),
            "AS": (1536 * mb, 1536 * mb),
            "FSIZE": (5 * mb, 5 * mb),
            "NPROC": (64, 64),
            "CORE": (0, 0),
        }
    )


def test_a_file_a_script_writes_stops_at_its_limit(sim: Simulation, tmp_path: Path) -> None:
    """A write past ``file_mb`` stops at it: the file holds ``file_mb``, the rest fails (EFBIG)."""
    limits = Limits(wall_seconds=8, cpu_seconds=3, file_mb=2)
    source = "def main(workcell):\n    open('big.bin', 'wb').write(bytes(3 << 20))\n"
    result = _run(sim, source, limits, folder=tmp_path)
    assert (result.stage, result.error_type) == ("raised", "OSError") and "too large" in result.message
    assert (tmp_path / "big.bin").stat().st_size == 2 << 20


def test_a_script_that_fills_its_memory_is_told_it_ran_out(sim: Simulation) -> None:
    """Filled gradually, memory runs out with nothing to spare: the child still reports the error."""
    source = """def main(workcell):
    hoard = []
    while True:
        hoard.append(bytearray(1 << 20))
"""
    result = _run(sim, source, Limits(wall_seconds=20, cpu_seconds=8, memory_mb=700))
    assert (result.stage, result.error_type) == ("raised", "MemoryError"), result.message + result.stderr


def test_the_line_reported_is_the_scripts_own(sim: Simulation) -> None:
    """The last frame in the script, not one in the API or the sandbox: a helper's raise, the call
    into the API that failed."""
    helper = "def fail():\n    raise RuntimeError('here')\n\ndef main(workcell):\n    fail()\n"
    assert _run(sim, helper).line == 2
    api = "def main(workcell):\n    x = 1\n    workcell.robot('no_such_robot')\n"
    result = _run(sim, api)
    assert (result.error_type, result.line) == ("NameNotFoundError", 3)


def test_an_error_outside_the_script_has_no_line(sim: Simulation) -> None:
    result = _run(sim, "def not_main(workcell):\n    pass\n")
    assert (result.stage, result.error_type, result.line) == ("raised", "KeyError", None)


def test_a_script_that_tampers_with_its_exit_fails(sim: Simulation) -> None:
    """Having reported, the child must exit cleanly; a script that makes it exit otherwise crashed.
    (A child forked by the fork server ends with ``os._exit``: no exit handler of the script runs.)"""
    if MODE["fork_server"]:
        pytest.skip("a forked child runs no exit handlers")
    source = "import atexit, os\ndef main(workcell):\n    atexit.register(os._exit, 3)\n"
    result = _run(sim, source)
    assert result.stage == "crashed" and "exited with code 3" in result.message, result.message


def test_the_default_limits_are_applied(sim: Simulation) -> None:
    """Without limits given, a run has 60 s, 20 s of CPU, 2048 MB and files of 16 MB."""
    source = """import resource
def main(workcell):
    print([resource.getrlimit(getattr(resource, "RLIMIT_" + n))[0] for n in ("CPU", "AS", "FSIZE")])
"""
    result = run_isolated(source, sim.workcell, fork_server=MODE["fork_server"])
    assert result.stage == "returned", result.message
    assert result.stdout.strip() == str([20, 2048 << 20, 16 << 20])


def test_every_command_is_counted(sim: Simulation) -> None:
    source = "def main(workcell):\n    workcell.robots\n    workcell.robot('robot_left').joints()\n"
    assert _run(sim, source).commands == 3, "robots, robot(), joints()"


def test_fields_come_only_with_the_parents_own_error(sim: Simulation) -> None:
    caught = """from roboasm.api import Pose
def main(workcell):
    workcell.robot("robot_left").move_to(Pose(position=(3.0, 0.0, 0.5)))
"""
    result = _run(sim, caught)
    assert result.error_type == "UnreachableError" and result.fields["distance"] > result.fields["reach"]
    made_up = """from roboasm.api import UnreachableError, Pose
def main(workcell):
    raise UnreachableError("robot_left", Pose(position=(9.0, 0.0, 0.0)), 9.0, 1.3, "made up")
"""
    result = _run(sim, made_up)
    assert (result.stage, result.error_type, result.fields) == ("raised", "UnreachableError", {})


def test_a_raw_request_for_a_private_member_is_refused_by_the_parent(sim: Simulation) -> None:
    """A script that bypasses the proxy and writes to the channel itself meets the parent's check."""
    source = """from roboasm.api import WorkcellError
def main(workcell):
    channel = object.__getattribute__(workcell, "_channel")  # the proxy's own link to the parent
    for name in ("_is_protocol", "_sim", "robots"):
        try:
            channel.ask({"ref": 0, "get": name})
            print(name, False)
        except WorkcellError:
            print(name, True)
"""
    result = _run(sim, source)
    assert result.stage == "returned", result.message + result.stderr
    assert result.stdout.split("\n")[:3] == ["_is_protocol True", "_sim True", "robots False"]


def test_a_run_without_a_folder_leaves_none_behind(sim: Simulation) -> None:
    result = _run(sim, "import os\ndef main(workcell):\n    print(os.getcwd())\n")
    folder = Path(result.stdout.strip())
    assert folder.name.startswith("roboasm-run-") and not folder.exists()


def test_a_child_that_ends_without_reporting_quotes_its_last_words(sim: Simulation) -> None:
    source = """import os, sys
def main(workcell):
    sys.stderr.write("first\\n" + "x" * 300 + "\\n")
    sys.stderr.flush()
    os._exit(0)
"""
    result = _run(sim, source)
    assert result.stage == "crashed" and result.message.endswith(": " + "x" * 200), result.message
