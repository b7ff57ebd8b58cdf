"""Derive an assembly sequence by disassembly, checked against the exact geometry.

Repeatedly remove one part that can translate free of the parts still present: along its
joint (cylinder-fit) axis first, else along +-x, +-y, +-z. A removal must leave the remaining
parts connected through contacts, and the removed part must touch one of them, so that in the
reversed (assembly) order every part is placed against parts already there. Among removable
parts the least connected goes first. The reversed removal order is the assembly sequence and
the reversed removal direction the insertion direction.

A translation is checked by moving the part in steps no longer than half the smaller part's
extent along the direction, and measuring the exact shared volume with each other part whose
box it sweeps through (touching, sliding faces share no volume). Thin features of *both* parts
thinner than a step could tunnel; steps are capped at 5 mm.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from roboasm.boxes import extent
from roboasm.design.geometry import CylinderFit, boxes_overlap, common_volume, place, shape_bbox

__all__ = ["Holdable", "Removal", "derive_removals"]

_AXES = [
    np.array(v, dtype=float) for v in ((0, 0, 1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, -1))
]
"""Removal directions tried after the joint axes: up first (in the assembly frame +z is up in the
fixture, so a part removed upward goes in from above), then sideways, down last."""

Holdable = Callable[[int, NDArray[np.float64], frozenset[int]], int]
"""``holdable(part, insertion direction, parts present)``: how well something can hold the part while
it goes in along the direction with those parts already there, as a grade: 0 not at all, higher
better (the caller's: :mod:`roboasm.planning.holding` gives 2 for held to its seat, 1 for held to
a stop short of it and pushed home; this module knows no grippers)."""
_GRADES = (2, 1, 0)
"""The grades a removal is tried at, best first: then any removal at all."""
_BLOCK_EPS_MM3 = 1e-2
_MAX_STEP_MM = 5.0
_MIN_STEP_MM = 0.25


@dataclass(frozen=True)
class Removal:
    """Part ``index`` translates free along unit ``direction`` (assembly frame), once the parts
    ``blockers`` (removed before it) are gone: they stand in its way in the whole assembly."""

    index: int
    direction: NDArray[np.float64]
    blockers: tuple[int, ...] = ()


@dataclass
class _Planner:
    shapes: Sequence[Any]
    contacts: set[frozenset[int]]
    fits: Sequence[CylinderFit]
    base: int
    instances: Sequence[tuple[str, NDArray[np.float64]]] | None = None
    memo: dict[tuple[Any, ...], bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        boxes = [shape_bbox(s) for s in self.shapes]
        self.lo = np.array([b[0] for b in boxes])
        self.hi = np.array([b[1] for b in boxes])
        self.centers = (self.lo + self.hi) / 2
        self.adjacent: dict[int, set[int]] = {i: set() for i in range(len(self.shapes))}
        for pair in self.contacts:
            i, j = tuple(pair)
            self.adjacent[i].add(j)
            self.adjacent[j].add(i)
        self._directions: dict[int, list[NDArray[np.float64]]] = {}

    def box(self, i: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self.lo[i], self.hi[i]

    def neighbours(self, i: int, among: set[int]) -> set[int]:
        return self.adjacent[i] & among - {i}

    def connected(self, parts: set[int]) -> bool:
        if not parts:
            return True
        seen, todo = set(), [self.base if self.base in parts else next(iter(parts))]
        while todo:
            k = todo.pop()
            if k not in seen:
                seen.add(k)
                todo.extend(self.neighbours(k, parts) - seen)
        return seen == parts

    def directions(self, i: int) -> list[NDArray[np.float64]]:
        """Joint axes first (the sign leading away from the base first), then +-x, +-y, +-z."""
        if i not in self._directions:
            out: list[NDArray[np.float64]] = []
            for axis in (f.axis for f in self.fits if i in (f.pin, f.bore)):
                away = 1.0 if float(axis @ (self.centers[i] - self.centers[self.base])) >= 0 else -1.0
                out += [away * axis, -away * axis]
            unique: list[NDArray[np.float64]] = []
            for d in out + _AXES:
                if not any(float(d @ e) > 1 - 1e-9 for e in unique):
                    unique.append(d)
            self._directions[i] = unique
        return self._directions[i]

    def leads_away(self, i: int, d: NDArray[np.float64]) -> bool:
        """True if moving along ``d`` takes part ``i`` away from the base part."""
        return float(d @ (self.centers[i] - self.centers[self.base])) > 1e-6

    def free(self, i: int, d: NDArray[np.float64], others: set[int]) -> bool:
        """True if ``i`` translates along ``d`` to infinity without running into ``others``."""
        candidates = self.in_path(i, d, others)
        return not any(self.blocked(i, int(j), d) for j in candidates)

    def blockers(self, i: int, d: NDArray[np.float64], others: set[int]) -> tuple[int, ...]:
        """Those of ``others`` that ``i`` runs into when it translates along ``d``."""
        return tuple(sorted(j for j in self.in_path(i, d, others) if self.blocked(i, j, d)))

    def in_path(self, i: int, d: NDArray[np.float64], others: set[int]) -> list[int]:
        """Parts whose boxes the box of ``i`` sweeps through, nearest first (vectorised)."""
        idx = np.fromiter(others, dtype=int, count=len(others))
        if idx.size == 0:
            return []
        reach = float(np.max(np.abs(self.hi - self.lo).sum(axis=1))) + float(np.abs(self.hi - self.lo).sum())
        lo, hi = self.box(i)
        s_lo, s_hi = np.minimum(lo, lo + d * reach), np.maximum(hi, hi + d * reach)
        hit = np.all(self.lo[idx] <= s_hi, axis=1) & np.all(s_lo <= self.hi[idx], axis=1)
        near = idx[hit]
        order = np.argsort(np.linalg.norm(self.centers[near] - self.centers[i], axis=1), kind="stable")
        return [int(j) for j in near[order]]

    def blocked(self, i: int, j: int, d: NDArray[np.float64]) -> bool:
        key = self._key(i, j, d)
        if key not in self.memo:
            self.memo[key] = self._sweep_hits(i, j, d)
        return self.memo[key]

    def _key(self, i: int, j: int, d: NDArray[np.float64]) -> tuple[Any, ...]:
        """Identical relative geometry gives one key, so repeated fastener stations share results."""
        if self.instances is None:
            return (i, j, tuple(np.round(d, 9)))
        (ki, pi), (kj, pj) = self.instances[i], self.instances[j]
        rel = np.linalg.solve(pi, pj)
        local_d = pi[:3, :3].T @ d
        return (ki, kj, tuple(np.round(rel, 6).ravel()), tuple(np.round(local_d, 6)))

    def _sweep_hits(self, i: int, j: int, d: NDArray[np.float64]) -> bool:
        start, end = _travel(self.box(i), self.box(j), d)
        if end <= 0:
            return False
        ext_i, ext_j = _extent(self.box(i), d), _extent(self.box(j), d)
        step = min(_MAX_STEP_MM, max(_MIN_STEP_MM, 0.5 * min(ext_i, ext_j)))
        offsets = [
            d * min(k * step, end) for k in range(max(1, math.floor(start / step)), math.ceil(end / step) + 1)
        ]
        offsets = [o for o in offsets if boxes_overlap((self.lo[i] + o, self.hi[i] + o), self.box(j))]
        if not offsets:
            return False
        head, tail = offsets[:2], offsets[2:]
        if any(self._overlap(i, self.shapes[j], o) > _BLOCK_EPS_MM3 for o in head):
            return True
        obstacle = self._cropped(j, i, tail) if len(tail) > 2 else self.shapes[j]
        return any(self._overlap(i, obstacle, o) > _BLOCK_EPS_MM3 for o in tail)

    def _cropped(self, j: int, i: int, offsets: list[NDArray[np.float64]]) -> Any:
        """Part ``j`` cut down to the box swept by ``i``: same overlaps, far cheaper Booleans."""
        from OCP.BRepAlgoAPI import BRepAlgoAPI_Common

        from roboasm.design.step_writer import box

        lo = np.minimum(self.lo[i] + offsets[0], self.lo[i] + offsets[-1]) - 1.0
        hi = np.maximum(self.hi[i] + offsets[0], self.hi[i] + offsets[-1]) + 1.0
        return BRepAlgoAPI_Common(self.shapes[j], box(lo, hi)).Shape()

    def _overlap(self, i: int, obstacle: Any, offset: NDArray[np.float64]) -> float:
        m = np.eye(4)
        m[:3, 3] = offset
        return common_volume(place(self.shapes[i], m), obstacle)

    def cut_vertices(self, parts: set[int]) -> set[int]:
        """Parts whose removal would split ``parts`` (articulation points, iterative Tarjan)."""
        return _articulation_points(parts, self.adjacent)


def _extent(box: tuple[NDArray[np.float64], NDArray[np.float64]], d: NDArray[np.float64]) -> float:
    return float(np.abs(box[1] - box[0]) @ np.abs(d))


def _travel(
    a: tuple[NDArray[np.float64], ...], b: tuple[NDArray[np.float64], ...], d: NDArray[np.float64]
) -> tuple[float, float]:
    """Range of travel along ``d`` over which box ``a`` can meet box ``b`` (empty if end <= start)."""
    (a_lo, a_hi), (b_lo, b_hi) = extent(a[0], a[1], d), extent(b[0], b[1], d)
    return max(0.0, b_lo - a_hi), b_hi - a_lo


def derive_removals(
    shapes: Sequence[Any],
    contacts: Sequence[tuple[int, int]],
    fits: Sequence[CylinderFit],
    base: int,
    instances: Sequence[tuple[str, NDArray[np.float64]]] | None = None,
    *,
    holdable: Holdable | None = None,
) -> tuple[list[Removal], list[int]]:
    """Removal order (first removed first) and the parts that could not be removed.

    Each removal names its blockers: the parts removed before it that stand in its way, so that in
    the assembly order it must go in before them.

    ``instances`` (product key, 4x4 placement in mm) lets parts with identical relative
    geometry share sweep results. With ``holdable``, a removal after which the part could be held
    as it goes back in is preferred to one after which it could not (a pin removed after the bracket
    it locates, so that it goes in first, while nothing surrounds it), the higher grade first.
    """
    planner = _Planner(shapes, {frozenset(c) for c in contacts}, fits, base, instances)
    remaining = set(range(len(shapes)))
    order: list[Removal] = []
    while len(remaining) > 1:
        removal = _next_removal(planner, remaining, holdable)
        if removal is None:
            return order, sorted(remaining - {base})
        gone = set(range(len(shapes))) - remaining
        order.append(
            Removal(
                removal.index, removal.direction, planner.blockers(removal.index, removal.direction, gone)
            )
        )
        remaining.discard(removal.index)
    return order, []


def _next_removal(planner: _Planner, remaining: set[int], holdable: Holdable | None) -> Removal | None:
    """Removals after which the part could be held best first (with ``holdable``, grade by grade);
    within a grade, first only directions leading away from the base part, then any."""
    candidates = sorted(remaining - {planner.base}, key=lambda i: (len(planner.neighbours(i, remaining)), i))
    splits = planner.cut_vertices(remaining) if planner.connected(remaining) else None
    movable = [i for i in candidates if _keeps_connected(planner, i, remaining, splits)]
    for need in _GRADES if holdable is not None else (0,):
        for away_only in (True, False):
            for i in movable:
                for d in _free_directions(planner, i, remaining, away_only):
                    if need == 0 or (
                        holdable is not None and holdable(i, -d, frozenset(remaining - {i})) >= need
                    ):
                        return Removal(i, d)
    return None


def _free_directions(
    planner: _Planner, i: int, remaining: set[int], away_only: bool
) -> Iterator[NDArray[np.float64]]:
    """The directions along which ``i`` translates free of the other remaining parts, in the
    planner's order, each swept only when asked for."""
    for d in planner.directions(i):
        if (not away_only or planner.leads_away(i, d)) and planner.free(i, d, remaining - {i}):
            yield d


def _keeps_connected(planner: _Planner, i: int, remaining: set[int], splits: set[int] | None) -> bool:
    """``i`` touches the rest, and the rest stays connected without it."""
    rest = remaining - {i}
    if not planner.neighbours(i, rest):
        return False
    return i not in splits if splits is not None else planner.connected(rest)


def _articulation_points(parts: set[int], adjacent: dict[int, set[int]]) -> set[int]:
    """Vertices whose removal disconnects the subgraph induced by ``parts`` (iterative DFS)."""
    disc: dict[int, int] = {}
    low: dict[int, int] = {}
    cut: set[int] = set()
    for root in parts:
        if root in disc:
            continue
        disc[root] = low[root] = len(disc)
        stack = [(root, -1, iter(sorted(adjacent[root] & parts)))]
        children = 0
        while stack:
            v, parent, it = stack[-1]
            w = next(it, None)
            if w is None:
                stack.pop()
                if stack:
                    u = stack[-1][0]
                    low[u] = min(low[u], low[v])
                    if stack[-1][1] != -1 and low[v] >= disc[u]:
                        cut.add(u)
                continue
            if w not in disc:
                disc[w] = low[w] = len(disc)
                children += v == root
                stack.append((w, v, iter(sorted(adjacent[w] & parts))))
            elif w != parent:
                low[v] = min(low[v], disc[w])
        if children > 1:
            cut.add(root)
    return cut
