"""Deciding how an assembly is built in a cell: its set-up (base part and orientation, :mod:`.setup`),
who holds what (:mod:`.holding`, :mod:`.grasps`), the kit (:mod:`.kitting`), the generated cell
(:mod:`.autocell`) and its reachability report (:mod:`.reach`); and collision-free joint paths with
OMPL (:mod:`.paths`, which imports nothing of roboasm, so the workcell's moves can use it)."""

from roboasm.planning.paths import PathSettings, Search, search_path

__all__ = ["PathSettings", "Search", "search_path"]
