"""The built-in planner: a deterministic, rule-based stand-in for a language model (``--llm builtin``)."""

from roboasm.planner.provider import NOTICE, BuiltinPlanner

__all__ = ["NOTICE", "BuiltinPlanner"]
