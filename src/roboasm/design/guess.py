"""A best guess at what a part is, from its CAD name: description (GLD), class and material.

``roboasm init`` pre-fills ``descriptions.yaml`` with these guesses, each marked ``guess: true``
for the user to confirm. Names are split into words (``Hex-Head-Screw-ISO4017-M6x16`` -> hex,
head, screw, ...). Of the rules whose words all appear, the one whose words come last in the name
wins (the head noun of ``Shaft-Support-Block`` is the block), then the more specific one; a
material named in the name (steel, aluminium, brass...) is the material, else the class's usual.
"""

from __future__ import annotations

import re

from roboasm.design.folder import DescriptionEntry
from roboasm.design.materials import DENSITIES

__all__ = ["RULES", "guess_entry", "material_for", "words"]

RULES: tuple[tuple[tuple[str, ...], str, str], ...] = (
    (("hex", "head", "screw"), "screw", "hex head screw"),
    (("socket", "head", "screw"), "screw", "socket head screw"),
    (("cap", "screw"), "screw", "cap screw"),
    (("set", "screw"), "screw", "set screw"),
    (("screw",), "screw", "screw"),
    (("lock", "nut"), "nut", "lock nut"),
    (("locknut",), "nut", "lock nut"),
    (("hex", "nut"), "nut", "hex nut"),
    (("nut",), "nut", "nut"),
    (("lock", "washer"), "washer", "lock washer"),
    (("washer",), "washer", "washer"),
    (("kingpin",), "bolt", "kingpin bolt"),
    (("bolt",), "bolt", "bolt"),
    (("dowel", "pin"), "pin", "dowel pin"),
    (("dowel",), "pin", "dowel pin"),
    (("pin",), "pin", "pin"),
    (("axle",), "axle", "axle"),
    (("shaft",), "shaft", "shaft"),
    (("bearing",), "bearing", "bearing"),
    (("pulley",), "pulley", "pulley"),
    (("wheel",), "wheel", "wheel"),
    (("gear",), "wheel", "gear"),
    (("bracket",), "bracket", "bracket"),
    (("baseplate",), "baseplate", "baseplate"),
    (("plate",), "plate", "plate"),
    (("block",), "block", "block"),
    (("hanger",), "hanger", "hanger"),
    (("spacer",), "washer", "spacer"),
    (("collar",), "washer", "shaft collar"),
)
"""(words that must all appear, class, description), most specific first."""

_USUAL = {"plate": "aluminium", "baseplate": "aluminium", "bracket": "aluminium", "block": "aluminium"}


def words(name: str) -> list[str]:
    """The lower-case words of a CAD name (split at non-letters and at lower-to-upper changes)."""
    spaced = re.sub(r"([a-z])([A-Z])", r"\1 \2", name)
    return [w for w in re.split(r"[^a-zA-Z]+", spaced.lower()) if w]


def guess_entry(name: str) -> DescriptionEntry:
    """The guessed description, class and material of a part called ``name`` (always ``guess``)."""
    found = words(name)
    best: tuple[int, int] = (-1, 0)
    part_class, description = "part", _fallback(name)
    for needed, klass, text in RULES:
        if set(needed) <= set(found):
            rank = (max(len(found) - 1 - found[::-1].index(w) for w in needed), len(needed))
            if rank > best:
                best, part_class, description = rank, klass, text
    return DescriptionEntry(
        description=description, part_class=part_class, material=material_for(name, part_class), guess=True
    )


def _fallback(name: str) -> str:
    text = " ".join(w for w in words(name) if len(w) > 1)
    return text or "part"


def material_for(name: str, part_class: str) -> str:
    """The material named in ``name`` (whole words), else the usual one of ``part_class``."""
    lowered = f" {' '.join(words(name))} "
    for material in sorted(DENSITIES, key=len, reverse=True):
        if f" {material} " in lowered:
            return material
    return _USUAL.get(part_class, "steel")
