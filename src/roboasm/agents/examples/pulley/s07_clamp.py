"""Close the vise jaws on the block.

Subtask: {"id": "s07", "behavior": "Clamp", "description": "Close the vise jaws on the block", "part": "part_01"}

The block was placed at the vise's clamp pose and released; clamping fixes it there so that the
shaft can be pushed into it.
"""  # noqa: E501

from roboasm.api import Workcell


def main(workcell: Workcell) -> None:
    """Clamp the base part."""
    workcell.vise.clamp()
