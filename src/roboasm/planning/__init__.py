"""Deciding how things move in the cell: collision-free joint paths (OMPL)."""

from roboasm.planning.paths import PathSettings, Search, search_path

__all__ = ["PathSettings", "Search", "search_path"]
