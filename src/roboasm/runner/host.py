"""Run one script isolated: a child in its own network, PID and mount namespaces, served by us.

The child (:mod:`roboasm.runner.child`) gets an environment from :data:`ENV_ALLOWLIST`, a fresh
temporary folder, rlimits on CPU, memory, file size and processes, and only a proxy of the
workcell: each command arrives here as a message and runs on the real simulation facade, limited
to the API's public members. A wall-clock deadline and an output cap kill everything the child
started (``unshare --kill-child`` plus a new PID namespace: when its init dies, all of it dies).
The verdict is ours: what the child prints, raises or exits with is recorded, never trusted.
"""

from __future__ import annotations

import contextlib
import os
import selectors
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

from roboasm.api.errors import WorkcellError
from roboasm.errors import RoboasmError
from roboasm.runner.wire import PROTOCOLS, REPORTED_MESSAGE, decode, encode, from_wire, to_wire
from roboasm.types import Pose

__all__ = ["ENV_ALLOWLIST", "IsolationUnavailableError", "Limits", "RunResult", "run_isolated"]

ENV_ALLOWLIST = ("LANG", "LC_ALL", "OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")


class IsolationUnavailableError(RoboasmError):
    """The kernel or the system lacks a mechanism the runner needs; nothing was run."""


@dataclass(frozen=True)
class Limits:
    """What one script may use."""

    cpu_seconds: int = 20
    wall_seconds: float = 60.0
    memory_mb: int = 2048
    file_mb: int = 16
    output_bytes: int = 64_000


@dataclass(frozen=True)
class RunResult:
    """What happened. ``stage`` is ``returned``, ``raised``, ``timeout``, ``limit`` or ``crashed``.

    ``error_type`` and ``fields`` name the error ``main`` raised; fields are only given for a workcell
    error the parent itself raised (the child's word is never taken for them).
    """

    stage: Literal["returned", "raised", "timeout", "limit", "crashed"]
    message: str
    line: int | None
    error_type: str | None
    commands: int
    stdout: str
    stderr: str
    seconds: float
    fields: dict[str, Any] = field(default_factory=dict)
    """The raised workcell error's facts (its attributes), taken from the parent's own record."""


def _namespaces() -> list[str]:
    """``unshare`` with fresh network, PID and mount namespaces; refuses without Landlock."""
    from roboasm.runner.landlock import LandlockUnavailableError, abi_version

    unshare = (
        shutil.which("unshare") or "/usr/bin/unshare"
    )  # ``and`` is mutation-equivalent where it is there
    if not Path(unshare).exists():
        raise IsolationUnavailableError(
            "util-linux unshare is not installed: cannot make network and PID namespaces"
        )
    try:
        abi_version()
    except LandlockUnavailableError as exc:
        raise IsolationUnavailableError(
            f"{exc.strerror}: cannot confine the script's files; refusing to run"
        ) from None
    # mutation-equivalent when run as root (as in CI): a user namespace works for root too
    user = [] if os.geteuid() == 0 else ["--user", "--map-root-user"]
    return [unshare, *user, "--net", "--pid", "--fork", "--kill-child", "--mount-proc"]


def _command(folder: Path, script: Path, inbox: int, outbox: int, limits: Limits) -> list[str]:
    child = [sys.executable, "-I", "-m", "roboasm.runner.child", str(inbox), str(outbox), str(script)]
    return _namespaces() + child + [str(limits.cpu_seconds), str(limits.memory_mb), str(limits.file_mb)]


def _env(folder: Path) -> dict[str, str]:
    env = {k: os.environ[k] for k in ENV_ALLOWLIST if k in os.environ}
    env |= {"HOME": str(folder), "TMPDIR": str(folder), "PATH": "/usr/bin:/bin", "OMP_NUM_THREADS": "1"}
    return env


_WIRED = (str, int, float, bool, list, tuple, Pose)
_CPU_SLACK = 0.1
"""A child whose CPU time came this close (fraction) to its limit ran out of it. The kernel checks
RLIMIT_CPU at scheduler ticks and wait4 reports sampled user+system time: children killed by the
limit were measured 3 to 6 % under it on a loaded machine (and ``unshare`` may then exit 1 instead
of dying of the signal)."""
_UNSHARE_SIGNALLED = (b"unshare: sigprocmask unblock failed", b"unshare: signal handler reset failed")
"""What util-linux ``unshare --fork`` prints before it exits 1 when its child was killed by a signal
and re-raising that signal on itself failed (``unshare.c``, the ``WIFSIGNALED`` branch): seen for
children killed by RLIMIT_CPU on a loaded machine."""
_SAID = 200
"""Longest stderr line quoted when a child ends without reporting (characters)."""
"""Attributes of a workcell error that are sent to the child with it."""


@dataclass(frozen=True)
class _Raised:
    """A workcell error the parent raised on a command of the child's: kind, message, fields."""

    kind: str
    message: str
    fields: dict[str, Any]


class _Server:
    """Answers the child's requests on the real facade; counts commands; keeps references."""

    def __init__(self, workcell: Any) -> None:
        self.refs: dict[int, tuple[Any, str]] = {0: (workcell, "Workcell")}
        self.commands = 0
        self.raised: _Raised | None = None

    def fields_of(self, kind: str, message: str) -> dict[str, Any]:
        """The fields of the last error we raised, if the child reports that very error (else none).

        What the child says is not trusted: an error it made up itself carries no fields.
        """
        last = self.raised
        mine = last is not None and last.kind == kind and last.message[:REPORTED_MESSAGE] == message
        return dict(last.fields) if mine and last is not None else {}

    def answer(self, request: dict[str, Any]) -> dict[str, Any]:
        try:
            return {"ok": self._ref_out(self._dispatch(request))}
        except WorkcellError as exc:
            self.raised = _Raised(type(exc).__name__, str(exc), exc.fields())
            attrs = {k: v for k, v in vars(exc).items() if isinstance(v, _WIRED)}
            return {
                "error": {"type": self.raised.kind, "message": self.raised.message, "attrs": to_wire(attrs)}
            }
        except (TypeError, ValueError, KeyError) as exc:  # bad arguments from the script
            return {"error": {"type": "WorkcellError", "message": f"{type(exc).__name__}: {exc}"}}

    def _dispatch(self, request: dict[str, Any]) -> Any:
        obj, kind = self.refs[int(request["ref"])]
        name = str(request.get("get") or request.get("call"))
        if name.startswith("_") or name not in vars(PROTOCOLS[kind]):
            raise TypeError(f"{kind} has no member {name!r}")
        self.commands += 1
        if "get" in request:
            return getattr(obj, name)
        args, kwargs = from_wire(request.get("args") or []), from_wire(request.get("kwargs") or {})
        return getattr(obj, name)(*args, **kwargs)

    def _ref_out(self, value: Any) -> Any:
        kind = getattr(type(value), "API_PROTOCOL", None)
        if kind not in PROTOCOLS:
            return to_wire(value)
        ref = len(self.refs)
        self.refs[ref] = (value, kind)
        return {"__ref__": ref, "kind": kind}


def run_isolated(
    source: str,
    workcell: Any,
    limits: Limits | None = None,
    folder: Path | None = None,
    *,
    fork_server: bool = True,
) -> RunResult:
    """Run ``source``'s ``main(workcell)`` in an isolated child against ``workcell`` (host side).

    By default the child is forked from a preloaded zygote (:mod:`roboasm.runner.zygote`): the same
    isolation as a fresh ``unshare`` child (``fork_server=False``) without Python's start-up each time.
    """
    limits = limits or Limits()
    own = folder is None
    work = Path(tempfile.mkdtemp(prefix="roboasm-run-")) if folder is None else folder
    try:
        if fork_server:
            return _run_forked(source, workcell, limits, work)
        return _run(source, workcell, limits, work)
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)


def _run(source: str, workcell: Any, limits: Limits, work: Path) -> RunResult:
    script = work / "script.py"
    script.write_text(source, encoding="utf-8")
    to_child_r, to_child_w = os.pipe()
    from_child_r, from_child_w = os.pipe()
    cmd = _command(work, script, to_child_r, from_child_w, limits)
    proc = subprocess.Popen(
        cmd,
        env=_env(work),
        cwd=work,
        pass_fds=(to_child_r, from_child_w),
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    os.close(to_child_r)
    os.close(from_child_w)
    child = _PopenChild(proc)
    try:
        return _Session(child, _Server(workcell), from_child_r, to_child_w, limits).serve()
    finally:
        child.kill()
        for fd in (from_child_r, to_child_w):
            with contextlib.suppress(OSError):
                os.close(fd)


_ZYGOTE: list[Any] = []
_ZYGOTE_LOCK = threading.Lock()


def _zygote() -> Any:
    """The process's fork server, started on first use."""
    from roboasm.runner.forkserver import Zygote

    with _ZYGOTE_LOCK:
        if not _ZYGOTE or _ZYGOTE[0].proc.poll() is not None:
            _ZYGOTE[:] = [Zygote(_namespaces(), _env(Path(tempfile.gettempdir())))]
        return _ZYGOTE[0]


def _run_forked(source: str, workcell: Any, limits: Limits, work: Path) -> RunResult:
    from roboasm.runner.forkserver import ZygoteChild

    script = work / "script.py"
    script.write_text(source, encoding="utf-8")
    pipes = [os.pipe() for _ in range(4)]  # to child, from child, stdout, stderr
    theirs = [pipes[0][0], pipes[1][1], pipes[2][1], pipes[3][1]]
    zygote = _zygote()
    with _ZYGOTE_LOCK:
        run_id, pidfd = zygote.start(
            work, script, (limits.cpu_seconds, limits.memory_mb, limits.file_mb), theirs
        )
    for fd in theirs:
        os.close(fd)
    child = ZygoteChild(zygote, run_id, pidfd, pipes[2][0], pipes[3][0])
    try:
        return _Session(child, _Server(workcell), pipes[1][0], pipes[0][1], limits).serve()
    finally:
        child.kill()
        for fd in (pipes[1][0], pipes[0][1]):
            with contextlib.suppress(OSError):
                os.close(fd)


class _Session:
    """One child's run: its streams, the server answering it, what it reported."""

    def __init__(self, child: Child, server: _Server, inbox: int, outbox: int, limits: Limits) -> None:
        self.child, self.server, self.inbox, self.outbox, self.limits = child, server, inbox, outbox, limits
        self.start = time.monotonic()
        self.buffers = {"msg": b"", "out": b"", "err": b""}
        self.verdict: dict[str, Any] | None = None

    def serve(self) -> RunResult:
        sel = selectors.DefaultSelector()
        for name, stream in (
            ("msg", self.inbox),
            ("out", self.child.out_fd),
            ("err", self.child.err_fd),
        ):
            os.set_blocking(stream, False)
            sel.register(stream, selectors.EVENT_READ, name)
        while sel.get_map():
            left = self.limits.wall_seconds - (time.monotonic() - self.start)
            if left <= 0:
                return self.result(
                    "timeout", f"the script ran longer than {self.limits.wall_seconds:g} s and was killed"
                )
            for sel_key, _ in sel.select(timeout=min(left, 0.5)):
                if not self._read(sel, sel_key):
                    return self.result(
                        "limit",
                        f"the script printed more than {self.limits.output_bytes} bytes and was killed",
                    )
        return self._final()

    def _read(self, sel: selectors.BaseSelector, sel_key: selectors.SelectorKey) -> bool:
        """Read one chunk; False if the output cap is exceeded."""
        chunk = os.read(sel_key.fd, 65536)
        if not chunk:
            sel.unregister(sel_key.fd)
            return True
        name = str(sel_key.data)
        self.buffers[name] += chunk
        if len(self.buffers["out"]) + len(self.buffers["err"]) > self.limits.output_bytes:
            return False
        while name == "msg" and b"\n" in self.buffers["msg"]:
            line, self.buffers["msg"] = self.buffers["msg"].split(b"\n", 1)
            self.verdict = _handle(self.server, line, self.outbox) or self.verdict
        return True

    def _signalled(self, code: int) -> bool:
        """``unshare`` said its child died of a signal it could not pass on (and exited 1)."""
        return code == 1 and any(said in self.buffers["err"] for said in _UNSHARE_SIGNALLED)

    def _final(self) -> RunResult:
        code, cpu = self.child.finish()
        if cpu >= self.limits.cpu_seconds * (1 - _CPU_SLACK):
            return self.result(
                "limit", f"the script used its {self.limits.cpu_seconds} s of CPU time and was killed"
            )
        if code < 0 or code in (128 + signal.SIGKILL, 128 + signal.SIGXCPU) or self._signalled(code):
            return self.result(
                "limit", f"the script was killed by the system (exit {code}: a CPU, memory or process limit)"
            )
        if self.verdict is None and b"MemoryError" in self.buffers["err"]:
            return self.result(
                "limit",
                f"the script ran out of its {self.limits.memory_mb} MB of memory and could not report",
            )
        if self.verdict is None:
            said = self._last_error_line()
            return self.result(
                "crashed",
                f"the script's process ended without reporting (exit code {code})"
                + (f": {said}" if said else ""),
            )
        if code != 0:
            reported = "raised an error" if "raised" in self.verdict else "returned"
            return self.result(
                "crashed", f"the script {reported}, but then its process exited with code {code}, not 0"
            )
        if "raised" in self.verdict:
            raised = self.verdict["raised"]
            line = raised.get("line") if isinstance(raised.get("line"), int) else None
            kind, message = str(raised.get("type")), str(raised.get("message", ""))
            fields = self.server.fields_of(kind, message)
            return self.result("raised", message, line=line, kind=kind, fields=fields)
        return self.result("returned", "main(workcell) returned")

    def _last_error_line(self) -> str:
        """The last line the child (or the sandbox around it) wrote to stderr, shortened."""
        lines = self.buffers["err"].decode("utf-8", "replace").strip().splitlines()
        return lines[-1][:_SAID] if lines else ""

    def result(
        self,
        stage: Any,
        message: str,
        *,
        line: int | None = None,
        kind: str | None = None,
        fields: dict[str, Any] | None = None,
    ) -> RunResult:
        text = {k: v.decode("utf-8", "replace")[-4000:] for k, v in self.buffers.items()}
        seconds = time.monotonic() - self.start
        return RunResult(
            stage, message, line, kind, self.server.commands, text["out"], text["err"], seconds, fields or {}
        )


def _handle(server: _Server, line: bytes, outbox: int) -> dict[str, Any] | None:
    try:
        message = decode(line)
    except ValueError:
        return {
            "raised": {"type": "ProtocolError", "message": "the child sent a malformed message", "line": None}
        }
    if "returned" in message or "raised" in message:
        return message
    with contextlib.suppress(OSError):
        os.write(outbox, encode(server.answer(message)))
    return None


class Child(Protocol):
    """A running isolated child: its output streams, how to wait for it and how to kill it."""

    out_fd: int
    err_fd: int

    def finish(self) -> tuple[int, float]:
        """Exit code and CPU seconds (of the child and everything it waited for)."""
        ...

    def kill(self) -> None:
        """Kill it and everything it started."""
        ...


class _PopenChild:
    """A child started afresh under ``unshare`` for this one run."""

    def __init__(self, proc: subprocess.Popen[bytes]) -> None:
        assert proc.stdout is not None and proc.stderr is not None
        self.proc, self.out_fd, self.err_fd = proc, proc.stdout.fileno(), proc.stderr.fileno()

    def finish(self) -> tuple[int, float]:
        if self.proc.returncode is not None:
            return self.proc.returncode, 0.0
        _, status, usage = os.wait4(self.proc.pid, 0)
        self.proc.returncode = os.waitstatus_to_exitcode(status)
        return self.proc.returncode, usage.ru_utime + usage.ru_stime

    def kill(self) -> None:
        _kill(self.proc)


def _kill(proc: subprocess.Popen[bytes]) -> None:
    """Kill the namespace's init (and with it everything in the namespace) and reap it."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    try:
        proc.wait(timeout=5)
    except subprocess.TimeoutExpired:
        proc.kill()
