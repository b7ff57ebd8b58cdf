"""The Agent: a chat history in the paper's three groups, sent whole with every prompt.

``system`` holds the role and the rules, ``context`` the task context (design, workcell constants,
reference docs, examples), ``runtime`` the replies and the simulation's feedback. Aliases hide
private terms in everything sent and reveal them in everything received.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

from roboasm.agents.aliases import Aliases
from roboasm.llm.base import Message, Provider, Reply, Usage

__all__ = ["Agent", "History"]


@dataclass
class History:
    """The three groups of an agent's history."""

    system: list[Message] = field(default_factory=list)
    context: list[Message] = field(default_factory=list)
    runtime: list[Message] = field(default_factory=list)

    def copy(self) -> History:
        """A history with the same messages in new lists (appending to one leaves the other)."""
        return History(list(self.system), list(self.context), list(self.runtime))

    def messages(self) -> list[Message]:
        """Everything, in order, as it is sent."""
        return [*self.system, *self.context, *self.runtime]

    def to_json(self) -> str:
        """The history for the run store (one object per group)."""
        groups = {g: [m.model_dump() for m in getattr(self, g)] for g in ("system", "context", "runtime")}
        return json.dumps(groups, indent=2)


class Agent:
    """Talks to one provider, keeps its history, counts its usage."""

    def __init__(self, provider: Provider, history: History, aliases: Aliases | None = None) -> None:
        self.provider, self.history = provider, history
        self.aliases = aliases or Aliases({})
        self.usage: list[Usage] = []

    def ask(self, prompt: str, images: tuple[str, ...] = ()) -> Reply:
        """Append ``prompt`` (with ``images``, base64 PNGs), send the whole history, append and
        return the (revealed) reply."""
        self.history.runtime.append(Message(role="user", content=prompt, images=images))
        sent = [
            m.model_copy(update={"content": self.aliases.hide(m.content)}) for m in self.history.messages()
        ]
        reply = self.provider.complete(sent)
        text = self.aliases.reveal(reply.text)
        self.history.runtime.append(Message(role="assistant", content=text))
        self.usage.append(reply.usage)
        return reply.model_copy(update={"text": text})
