"""Assembly sequences: resolve a hand-written ``sequence.yaml``, or turn removals into steps.

Part references in sidecars are resolved by :class:`PartIndex`: a part id, a unique CAD name,
``name[k]`` (k-th instance of the name in tree order, 1-based) or an instance path.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from roboasm.design.disassembly import Removal
from roboasm.design.folder import SequenceFile
from roboasm.design.geometry import CylinderFit
from roboasm.design.model import SequenceStep
from roboasm.errors import ConfigError, valid_names

__all__ = ["PartIndex", "steps_from_file", "steps_from_removals"]

_INDEXED = re.compile(r"^(?P<name>.+)\[(?P<k>\d+)\]$")


@dataclass(frozen=True)
class PartIndex:
    """Ids, names and paths of the parts, in tree order, for resolving references."""

    ids: Sequence[str]
    names: Sequence[str]
    paths: Sequence[str]

    def resolve(self, ref: str, where: str) -> int:
        """Index of the part ``ref`` names; a clear error lists what would be valid."""
        if ref in self.ids:
            return list(self.ids).index(ref)
        if ref in self.paths:
            return list(self.paths).index(ref)
        matches = [i for i, n in enumerate(self.names) if n == ref]
        if len(matches) == 1:
            return matches[0]
        if len(matches) > 1:
            raise ConfigError(
                f"part name {ref!r} is ambiguous ({len(matches)} instances)",
                where,
                f"write {ref}[1] .. {ref}[{len(matches)}] or a part id",
            )
        return self._indexed(ref, where)

    def _indexed(self, ref: str, where: str) -> int:
        m = _INDEXED.match(ref)
        matches = [i for i, n in enumerate(self.names) if m and n == m["name"]]
        if m and 1 <= int(m["k"]) <= len(matches):
            return matches[int(m["k"]) - 1]
        raise ConfigError(f"unknown part {ref!r}", where, valid_names(list(self.ids) + list(self.names)))


def steps_from_file(spec: SequenceFile, index: PartIndex, where: str) -> list[SequenceStep]:
    """Steps of a hand-written ``sequence.yaml``; directions are normalised."""
    steps, seen = [], set()
    for k, entry in enumerate(spec.steps, start=1):
        at = f"{where}: steps[{k - 1}]"
        part = index.resolve(entry.part, at)
        if part in seen:
            raise ConfigError(f"part {entry.part!r} appears twice in the sequence", at)
        seen.add(part)
        host_ref, relation = entry.host()
        host = None if host_ref is None else index.ids[index.resolve(host_ref, at)]
        steps.append(
            SequenceStep(
                index=k,
                part=index.ids[part],
                host=host,
                relation=relation,
                direction=_unit(entry.direction, at),
            )
        )
    return steps


def _unit(direction: tuple[float, float, float] | None, where: str) -> tuple[float, float, float] | None:
    if direction is None:
        return None
    v = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(v))
    if norm < 1e-9:
        raise ConfigError("direction must not be the zero vector", where)
    return _vec(v / norm)


def steps_from_removals(
    base: int,
    removals: Sequence[Removal],
    contacts: set[frozenset[int]],
    fits: Sequence[CylinderFit],
    ids: Sequence[str],
) -> list[SequenceStep]:
    """Reverse a disassembly: the base first, then each part against the parts already placed."""
    steps = [SequenceStep(index=1, part=ids[base], host=None, relation="base")]
    placed = [base]
    fit_pairs = {(f.pin, f.bore) for f in fits}
    for removal in reversed(removals):
        i = removal.index
        host, relation = _host(i, placed, contacts, fit_pairs)
        direction = _vec(-removal.direction)
        steps.append(
            SequenceStep(
                index=len(steps) + 1,
                part=ids[i],
                host=ids[host],
                relation=relation,
                direction=direction,
                precedes=[ids[j] for j in removal.blockers],
            )
        )
        placed.append(i)
    return steps


def _host(
    i: int, placed: list[int], contacts: set[frozenset[int]], fit_pairs: set[tuple[int, int]]
) -> tuple[int, str]:
    """Prefer a placed part whose bore takes ``i`` (into), then one ``i`` slides over (onto)."""
    for b in placed:
        if (i, b) in fit_pairs:
            return b, "into"
    for b in placed:
        if (b, i) in fit_pairs:
            return b, "onto"
    touching = [b for b in placed if frozenset((i, b)) in contacts]
    return (touching[0] if touching else placed[0]), "against"


def _vec(v: np.ndarray) -> tuple[float, float, float]:
    return (round(float(v[0]), 9) + 0.0, round(float(v[1]), 9) + 0.0, round(float(v[2]), 9) + 0.0)
