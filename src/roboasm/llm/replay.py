"""Record every exchange to a cassette; replay it later with no network, exactly.

A cassette is a JSON Lines file: one ``{"messages": [...], "reply": {...}}`` per call, in order.
Replaying answers each request with the first unused recording of exactly that request (calls made
in parallel may arrive in another order); a request never recorded is an error that names the
first difference from the next recording in order.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

from roboasm.errors import InputError
from roboasm.llm.base import Message, Provider, ReplayDivergenceError, Reply

__all__ = ["Recorder", "Replay"]


class Recorder:
    """Wraps a provider and appends each exchange to ``cassette``."""

    def __init__(self, inner: Provider, cassette: Path) -> None:
        self.inner, self.cassette = inner, cassette
        self._lock = threading.Lock()
        cassette.parent.mkdir(parents=True, exist_ok=True)

    @property
    def name(self) -> str:
        """The wrapped provider's name."""
        return self.inner.name

    def complete(self, messages: list[Message]) -> Reply:
        """Ask the wrapped provider and record the exchange."""
        reply = self.inner.complete(messages)
        record = {"messages": [m.model_dump() for m in messages], "reply": reply.model_dump()}
        with self._lock, self.cassette.open("a", encoding="utf-8") as out:
            out.write(json.dumps(record) + "\n")
        return reply


class Replay:
    """Answers from a cassette, in order; a request that differs is a :class:`ReplayDivergenceError`."""

    def __init__(self, cassette: Path) -> None:
        if not cassette.is_file():
            raise InputError("cassette not found", str(cassette))
        lines = [line for line in cassette.read_text(encoding="utf-8").splitlines() if line.strip()]
        self.records = [json.loads(line) for line in lines]
        self.cassette, self.position = cassette, 0
        self.used: set[int] = set()
        self._lock = threading.Lock()

    @property
    def name(self) -> str:
        """``replay:<cassette>``."""
        return f"replay:{self.cassette}"

    def complete(self, messages: list[Message]) -> Reply:
        """The recorded reply to this request: the first unused recording of it (calls made in
        parallel may come in another order); if none, the difference from the next one in order."""
        with self._lock:
            sent = [m.model_dump() for m in messages]
            for k, record in enumerate(self.records):
                if k not in self.used and record["messages"] == sent:
                    self.used.add(k)
                    return Reply.model_validate(record["reply"])
            self.position = next(
                (k for k in range(len(self.records)) if k not in self.used), len(self.records)
            )
            if self.position >= len(self.records):
                raise ReplayDivergenceError(
                    f"{self.cassette}: the run made more calls than the {len(self.records)} recorded"
                )
            self._compare(
                [Message.model_validate(m) for m in self.records[self.position]["messages"]], messages
            )
            raise ReplayDivergenceError(
                f"call {self.position + 1} differs from the recording"
            )  # pragma: no cover

    def _compare(self, recorded: list[Message], sent: list[Message]) -> None:
        call = self.position + 1
        for k, (old, new) in enumerate(zip(recorded, sent, strict=False)):
            if old != new:
                at = next(
                    (i for i, (a, b) in enumerate(zip(old.content, new.content, strict=False)) if a != b),
                    min(len(old.content), len(new.content)),
                )
                raise ReplayDivergenceError(
                    f"call {call}, message {k + 1} ({new.role}) differs from the recording "
                    f"at character {at}: recorded {old.content[at : at + 40]!r}, "
                    f"sent {new.content[at : at + 40]!r}"
                )
        if len(recorded) != len(sent):
            raise ReplayDivergenceError(f"call {call}: {len(sent)} messages sent, {len(recorded)} recorded")
