"""Send an exported program to a UR controller: a plain TCP socket, no extra dependency.

A UR controller runs a URScript program (``def ...(): ... end`` and the call) sent as text to its
secondary client interface, port 30002 (30001 is the primary, 30003 the real-time interface; the
controller must be in remote control on e-Series). The controller streams its state back on the
same socket; this sends the program and closes, it does not read the stream or wait for the end
of the program.
"""

from __future__ import annotations

import socket

from roboasm.export.urscript import ExportError

__all__ = ["SECONDARY_PORT", "send_program"]

SECONDARY_PORT = 30002
"""The UR controller's secondary client interface, which takes URScript programs."""


def send_program(text: str, host: str, port: int = SECONDARY_PORT, timeout: float = 5.0) -> int:
    """Send URScript ``text`` (a newline added if missing) to ``host:port``; the bytes sent."""
    data = (text if text.endswith("\n") else text + "\n").encode("utf-8")
    where = f"{host}:{port}"
    try:
        with socket.create_connection((host, port), timeout=timeout) as conn:
            conn.sendall(data)
            conn.shutdown(socket.SHUT_WR)
    except ConnectionRefusedError:
        raise ExportError("connection refused", where, _HINT) from None
    except TimeoutError:
        raise ExportError(f"no answer within {timeout:g} s", where, _HINT) from None
    except OSError as exc:
        raise ExportError(f"cannot send the program: {exc.strerror or exc}", where, _HINT) from None
    return len(data)


_HINT = "is the controller on, reachable, in remote control, and its secondary interface (30002) open?"
