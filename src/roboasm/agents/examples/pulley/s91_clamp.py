"""Clamp the block in the vise unless the vise holds it already.

Subtask: {"id": "s91", "behavior": "Clamp", "description": "Clamp the block in the vise, checking first what the vise holds", "part": "part_01"}
After: s06

``workcell.vise.holding`` says what is clamped. A vise that already holds the block needs nothing;
one that holds another part is a mistake to report, not to paper over. Afterwards the script checks
the vise really holds the block.
"""  # noqa: E501

from roboasm.api import Workcell

PART = "part_01"  # the block


def main(workcell: Workcell) -> None:
    """Clamp the block if it is not clamped yet, and confirm it."""
    base = next(p.id for p in workcell.parts() if p.host is None)
    if base != PART:
        raise RuntimeError(f"the vise holds the base part {base}, not {PART}")
    vise = workcell.vise
    if vise.holding == PART:
        return  # clamped already
    if vise.holding is not None:
        raise RuntimeError(f"the vise holds {vise.holding}; release it before clamping {PART}")
    vise.clamp()
    if vise.holding != PART:
        raise RuntimeError(f"after clamping the vise holds {vise.holding}, not {PART}")
