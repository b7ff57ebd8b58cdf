"""The isolated child: sets its limits, builds the workcell proxy, runs the script's ``main``.

Started by :mod:`roboasm.runner.host` as ``python -I -m roboasm.runner.child IN OUT SCRIPT`` inside
fresh network, PID and mount namespaces. It holds no simulation: every workcell command becomes a
message to the parent. What it reports at the end (``returned`` or ``raised``) is advisory only;
the parent decides the outcome from its own state.
"""

from __future__ import annotations

import os
import resource
import sys
import traceback
from typing import Any

from roboasm.api import errors as api_errors
from roboasm.runner.wire import PROTOCOLS, REPORTED_MESSAGE, decode, encode, from_wire, to_wire

__all__ = ["Remote", "main"]


class _Channel:
    def __init__(self, inbox: int, outbox: int) -> None:
        self._in = os.fdopen(inbox, "rb")
        self._out = os.fdopen(outbox, "wb")

    def ask(self, message: dict[str, Any]) -> Any:
        self._out.write(encode(message))
        self._out.flush()
        reply = decode(self._in.readline())
        if "error" in reply:
            _raise(reply["error"])
        return reply.get("ok")

    def tell(self, message: dict[str, Any]) -> None:
        self._out.write(encode(message))
        self._out.flush()


def _raise(error: dict[str, Any]) -> None:
    """Raise the workcell error the parent reported, as the API class of that name."""
    cls = getattr(api_errors, str(error.get("type")), None)
    if not (isinstance(cls, type) and issubclass(cls, api_errors.WorkcellError)):
        cls = api_errors.WorkcellError
    exc = cls.__new__(cls)
    Exception.__init__(exc, str(error.get("message", "")))
    for key, value in (error.get("attrs") or {}).items():
        setattr(exc, key, value)
    raise exc


class Remote:
    """A stand-in for a workcell object in the parent: only the API's public members exist."""

    def __init__(self, channel: _Channel, ref: int, kind: str) -> None:
        object.__setattr__(self, "_channel", channel)
        object.__setattr__(self, "_ref", ref)
        object.__setattr__(self, "_kind", kind)

    def __getattr__(self, name: str) -> Any:
        protocol = PROTOCOLS[self._kind]
        member = vars(protocol).get(name)
        if name.startswith("_") or member is None:
            valid = sorted(n for n in vars(protocol) if not n.startswith("_"))
            raise api_errors.NameNotFoundError(f"{self._kind} member", name, valid)
        if isinstance(member, property):
            return self._wrap(self._channel.ask({"ref": self._ref, "get": name}))
        return lambda *args, **kwargs: self._wrap(
            self._channel.ask(
                {"ref": self._ref, "call": name, "args": to_wire(list(args)), "kwargs": to_wire(kwargs)}
            )
        )

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{self._kind} is read-only")

    def _wrap(self, value: Any) -> Any:
        if isinstance(value, dict) and "__ref__" in value:
            return Remote(self._channel, int(value["__ref__"]), str(value["kind"]))
        return from_wire(value)

    def __repr__(self) -> str:
        return f"<{self._kind} proxy>"


def _limit(cpu_seconds: int, memory_mb: int, file_mb: int) -> None:
    resource.setrlimit(resource.RLIMIT_CPU, (cpu_seconds, cpu_seconds))
    resource.setrlimit(resource.RLIMIT_AS, (memory_mb << 20, memory_mb << 20))
    resource.setrlimit(resource.RLIMIT_FSIZE, (file_mb << 20, file_mb << 20))
    resource.setrlimit(resource.RLIMIT_NPROC, (64, 64))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def _confine(folder: str) -> None:
    """Read-only: the Python installation and system libraries; read-write: the run folder only."""
    from roboasm.runner import landlock

    system = [
        "/usr",
        "/lib",
        "/lib64",
        "/etc/ld.so.cache",
        "/etc/localtime",
        "/dev/null",
        "/dev/urandom",
        "/proc",
    ]
    python = [sys.prefix, sys.base_prefix, sys.exec_prefix, *(p for p in sys.path if p)]
    landlock.restrict(read_only=python + system, writable=[folder])


def _script_line(exc: BaseException, script: str) -> int | None:
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if f.filename == script]
    return frames[-1].lineno if frames else None


def main(argv: list[str]) -> int:
    """Run the script at ``argv[2]`` with a proxy talking over fds ``argv[0]``/``argv[1]``."""
    inbox, outbox, script = int(argv[0]), int(argv[1]), argv[2]
    cpu, memory, files = (int(v) for v in argv[3:6])
    channel = _Channel(inbox, outbox)
    _limit(cpu, memory, files)
    _confine(os.getcwd())
    with open(script, encoding="utf-8") as handle:
        source = handle.read()
    namespace: dict[str, Any] = {"__name__": "generated_script"}
    reserve = [bytearray(1 << 20)]  # mutation-equivalent here: CPython reports a MemoryError in what
    # the failed allocation left free (tested), so a larger or no reserve passes too; kept as margin
    try:
        exec(compile(source, script, "exec"), namespace)
        namespace["main"](Remote(channel, 0, "Workcell"))
    except BaseException as exc:  # report everything; the parent judges
        reserve.clear()  # room to report a MemoryError in
        channel.tell(
            {
                "raised": {
                    "type": type(exc).__name__,
                    "message": str(exc)[:REPORTED_MESSAGE],
                    "line": _script_line(exc, script),
                }
            }
        )
        return 0
    channel.tell({"returned": True})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
