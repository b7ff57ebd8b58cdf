"""The paper's three experiments: gripper selection (GLD vs DLD), script debugging, robotic assembly.

Each lives in its own module (``gripper_selection``, ``debugging``, ``assembly``) and returns a
result with ``lines()`` (Markdown for printing) and ``save(folder)`` (CSV and JSON). This package
imports nothing heavy, so the built-in planner can read the question formats in
:mod:`roboasm.experiments.blocks` without pulling in the experiments themselves.
"""

__all__: list[str] = []
