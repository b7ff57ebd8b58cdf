"""``files:DIR``: a person or any program acts as the model, through files in a folder.

Each request is written as ``request-NNNN.json`` (the whole message list, as sent); the run waits
for ``reply-NNNN.txt`` (the reply text) until the timeout. Air-gapped sites, or an expert by hand.

Safe for parallel runs (``--parallel N``: several agents ask at once from threads of one process)
and for several processes sharing one folder:

* **Numbers.** A request takes the next free number under a lock, and claims it atomically: the
  message list is written to a temporary file with a name of its own (``.request-<random>.tmp``),
  then hard-linked to ``request-NNNN.json``, which fails if that name exists (then the next number
  is tried). No two requests get one number, and a request file is whole the moment it appears.
  Numbering starts past the highest number of any request or reply already in the folder, so a
  reply left from an earlier run is never taken for a new request. On a filesystem without hard
  links (FAT, some network shares) the name is claimed with ``O_CREAT | O_EXCL`` instead and the
  finished file renamed over it: the request is then empty for an instant (never half-written); a
  reader should skip empty request files.
* **Replies.** The writer should write ``reply-NNNN.txt.tmp`` and rename it to ``reply-NNNN.txt``
  when done. The reply is read once ``reply-NNNN.txt`` exists and its size and modification time
  have not changed for ``settle`` seconds (default 1 s), and is read again if it changed while
  being read; so a writer that writes in place (an editor, ``echo >``) is not read half-written
  unless it pauses for longer than ``settle`` in the middle.
* **Tokens.** No tokenizer sees the text, so usage is estimated (:data:`CHARS_PER_TOKEN`) and the
  reply's model is ``files (tokens estimated)``; the cost is 0 (the model is unknown). The
  estimated tokens count against ``--max-tokens`` like any other provider's
  (:class:`~roboasm.pipeline.budget.Budget` charges every reply's input + output tokens).
"""

from __future__ import annotations

import base64
import hashlib
import json
import math
import os
import re
import struct
import threading
import time
import uuid
from pathlib import Path

from roboasm.llm.base import Message, ProviderTimeoutError, Reply, Usage

__all__ = [
    "CHARS_PER_TOKEN",
    "ESTIMATED_MODEL",
    "PIXELS_PER_TOKEN",
    "FileExchange",
    "estimate_tokens",
    "estimate_usage",
    "image_tokens",
]

CHARS_PER_TOKEN = 4.0
"""Characters per token, to estimate usage: the usual rule of thumb of about 4 characters of English
text per token for the GPT and Claude tokenizers (code and other languages differ). An estimate."""
PIXELS_PER_TOKEN = 750.0
"""Pixels per token of a picture: Anthropic's published estimate (tokens = width x height / 750);
OpenAI's tiles (85 + 170 per 512 px tile) give about the same for a 640 x 480 picture. An estimate."""

ESTIMATED_MODEL = "files (tokens estimated)"
"""The model name of a ``files:`` reply, so reports can tell its tokens are estimated."""

_NUMBERED = re.compile(r"(?:request-(\d+)\.json|reply-(\d+)\.txt(?:\.tmp)?)\Z")


def estimate_tokens(chars: int) -> int:
    """Tokens of ``chars`` characters: ``ceil(chars / CHARS_PER_TOKEN)``."""
    return math.ceil(chars / CHARS_PER_TOKEN)


def estimate_usage(messages: list[Message], text: str) -> Usage:
    """Estimated usage: input from the characters of every message's content and its pictures,
    output from ``text``."""
    sent = sum(len(m.content) for m in messages)
    pictures = sum(image_tokens(b) for m in messages for b in m.images)
    return Usage(input_tokens=estimate_tokens(sent) + pictures, output_tokens=estimate_tokens(len(text)))


def image_tokens(png_base64: str) -> int:
    """Tokens a picture costs: width x height / :data:`PIXELS_PER_TOKEN` (from its PNG header)."""
    head = base64.b64decode(png_base64[:44])
    width, height = (int(v) for v in struct.unpack(">II", head[16:24]))
    return math.ceil(width * height / PIXELS_PER_TOKEN)


class FileExchange:
    """A provider that writes requests and reads replies in ``folder``; thread-safe."""

    def __init__(self, folder: Path, timeout: float = 3600.0, poll: float = 0.2, settle: float = 1.0) -> None:
        self.folder, self.timeout, self.poll, self.settle = folder, timeout, poll, settle
        folder.mkdir(parents=True, exist_ok=True)
        self._lock = threading.Lock()
        self.count = self._highest()  # the last number claimed (a hint: claiming checks the folder)

    @property
    def name(self) -> str:
        """``files:<folder>``."""
        return f"files:{self.folder}"

    def complete(self, messages: list[Message]) -> Reply:
        """Write the request, wait for the whole reply file, return its text with estimated usage.
        A message's pictures are written beside it (``image-<digest>.png``), named in its
        ``images``."""
        body = json.dumps({"messages": [self._dumped(m) for m in messages]}, indent=2)
        tmp = self.folder / f".request-{uuid.uuid4().hex}.tmp"
        tmp.write_text(body, encoding="utf-8")
        try:
            number = self._claim(tmp)
        finally:
            tmp.unlink(missing_ok=True)
        text = self._wait(self.folder / f"reply-{number:04d}.txt")
        return Reply(text=text, model=ESTIMATED_MODEL, usage=estimate_usage(messages, text))

    def _dumped(self, message: Message) -> dict[str, object]:
        names = []
        for picture in message.images:
            data = base64.b64decode(picture)
            file = self.folder / f"image-{hashlib.sha256(data).hexdigest()[:16]}.png"
            if not file.exists():
                file.write_bytes(data)
            names.append(file.name)
        return message.model_dump() | ({"images": names} if names else {})

    def _highest(self) -> int:
        """The highest number a request or reply in the folder has (0 if none)."""
        numbers = [0]
        for path in self.folder.iterdir():
            match = _NUMBERED.match(path.name)
            if match:
                numbers.append(int(match.group(1) or match.group(2)))
        return max(numbers)

    def _claim(self, tmp: Path) -> int:
        """Put ``tmp`` in place as the next free ``request-NNNN.json``; its number."""
        with self._lock:
            number = self.count
            while True:
                number += 1
                request = self.folder / f"request-{number:04d}.json"
                if self._place(tmp, request):
                    self.count = number
                    return number

    @staticmethod
    def _place(tmp: Path, request: Path) -> bool:
        """Make ``tmp``'s content appear as ``request`` if that name is free, atomically; False if taken."""
        try:
            os.link(tmp, request)
        except FileExistsError:
            return False
        except OSError:
            try:  # no hard links here: claim the name, then rename the finished file over it
                os.close(os.open(request, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            except FileExistsError:
                return False
            os.replace(tmp, request)
        return True

    def _wait(self, reply: Path) -> str:
        """The text of ``reply`` once it exists and has not changed for ``settle`` seconds."""
        deadline = time.monotonic() + self.timeout
        seen: tuple[int, int, int] | None = None
        since = 0.0
        while True:
            state = _state(reply)
            now = time.monotonic()
            if state is not None and state != seen:
                seen, since = state, now
            elif state is not None and now - since >= self.settle:
                data = reply.read_bytes()
                if _state(reply) == state:
                    return data.decode("utf-8")
            if now > deadline:
                raise ProviderTimeoutError(f"no {reply.name} in {self.folder} within {self.timeout:g} s")
            time.sleep(self.poll)


def _state(path: Path) -> tuple[int, int, int] | None:
    """``(inode, size, modification time in ns)`` of ``path``, or None if it does not exist."""
    try:
        stat = path.stat()
    except FileNotFoundError:
        return None
    return stat.st_ino, stat.st_size, stat.st_mtime_ns
