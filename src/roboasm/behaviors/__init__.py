"""Behaviors as modules: everything the system knows about one behavior label lives in its module.

Each module (``pick.py``, ``insert.py``, ...) holds one :class:`BehaviorSpec`: how the Task
Decomposition Agent is told of it and which fields it needs, the built-in planner's step and script
template for it, its postcondition, and whether it may grasp, let go of or put a part. Everything
else asks :data:`BEHAVIORS`. Adding a behavior: its label in :class:`roboasm.types.Behavior` (the
wire format), its module here and its line below, its template in ``roboasm/planner/templates``.
"""

from __future__ import annotations

from roboasm.behaviors import changetool, clamp, detect, fasten, home, insert, move, pick, place, release
from roboasm.behaviors.spec import BehaviorSpec, Planned
from roboasm.types import Behavior

__all__ = ["BEHAVIORS", "BehaviorSpec", "Planned", "behavior", "putting"]

BEHAVIORS: dict[Behavior, BehaviorSpec] = {
    m.SPEC.label: m.SPEC
    for m in (detect, pick, move, place, insert, fasten, changetool, clamp, release, home)
}
"""Every behavior's spec, in the order the Task Decomposition Agent's primitive list shows them."""


def behavior(label: Behavior) -> BehaviorSpec:
    """The spec of ``label``."""
    return BEHAVIORS[label]


def putting(*, again: bool = True) -> tuple[Behavior, ...]:
    """The behaviors that put a part in the assembly (``again=False``: not those that may only
    continue a put already made)."""
    return tuple(s.label for s in BEHAVIORS.values() if s.puts and (again or not s.continues))
