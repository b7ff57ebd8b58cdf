"""A best guess at what a part is, from its CAD name: description (GLD), class and material.

``roboasm init`` pre-fills ``descriptions.yaml`` with these guesses, each marked ``guess: true``
for the user to confirm. Names are split into words (``Hex-Head-Screw-ISO4017-M6x16`` -> hex,
head, screw, ...). Of the rules whose words all appear, the one whose words come last in the name
wins (the head noun of ``Shaft-Support-Block`` is the block), then the more specific one; a
standard number (``ISO4026``) says it more exactly where it agrees with them or they say nothing,
and abbreviations are read only where neither names a kind of part; a material named in the name
(steel, aluminium, brass...) is the material, else the class's usual.
"""

from __future__ import annotations

import re

from roboasm.design.folder import DescriptionEntry
from roboasm.design.materials import DENSITIES

__all__ = ["ABBREVIATIONS", "RULES", "STANDARDS", "guess_entry", "material_for", "words"]

ABBREVIATIONS: dict[str, tuple[str, ...]] = {
    "shcs": ("socket", "head", "cap", "screw"),
    "bhcs": ("button", "head", "cap", "screw"),
    "fhcs": ("flat", "head", "cap", "screw"),
    "shss": ("socket", "head", "shoulder", "screw"),
    "hhcs": ("hex", "head", "cap", "screw"),
    "smcs": ("socket", "head", "cap", "screw"),
    "dp": ("dowel", "pin"),
    "ax": ("axle",),
    "axl": ("axle",),
    "whl": ("wheel",),
    "brg": ("bearing",),
    "wshr": ("washer",),
    "wsh": ("washer",),
    "ch": ("chassis",),
    "stdf": ("standoff",),
    "stnd": ("standoff",),
    "brkt": ("bracket",),
    "bkt": ("bracket",),
    "hsg": ("housing",),
    "plt": ("plate",),
    "spcr": ("spacer",),
    "shft": ("shaft",),
    "blk": ("block",),
    "lnk": ("link",),
    "flg": ("flange",),
}
"""Abbreviations engineers write in part names (fastener catalogues: SHCS socket head cap screw,
BHCS button head, FHCS flat head, SHSS shoulder screw; drawing practice: DP dowel pin, BRG bearing,
WSHR washer, STDF standoff, ...), read as the words they stand for only where the words of the name
themselves name no kind of part (``Shaft-DP-Coated`` is a shaft; ``HEX-NUT-M6-GR8`` a nut)."""

RULES: tuple[tuple[tuple[str, ...], str, str], ...] = (
    (("socket", "head", "cap", "screw"), "screw", "socket head cap screw"),
    (("button", "head", "cap", "screw"), "screw", "button head cap screw"),
    (("flat", "head", "cap", "screw"), "screw", "flat head cap screw"),
    (("socket", "head", "shoulder", "screw"), "screw", "shoulder screw"),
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
    (("push", "on", "cap"), "cap", "push-on cap"),
    (("stud",), "screw", "stud"),
    (("standoff",), "standoff", "standoff"),
    (("chassis",), "block", "chassis"),
    (("housing",), "block", "housing"),
    (("flange",), "plate", "flange"),
    (("link",), "bracket", "link"),
)
"""(words that must all appear, class, description), most specific first."""

STANDARDS: dict[str, tuple[str, str]] = {
    **dict.fromkeys(("iso4762", "din912"), ("screw", "socket head cap screw")),
    **dict.fromkeys(("iso7380",), ("screw", "button head cap screw")),
    **dict.fromkeys(("iso10642", "din7991"), ("screw", "flat head cap screw")),
    **dict.fromkeys(
        ("iso4026", "iso4027", "iso4028", "iso4029", "din913", "din914", "din915", "din916"),
        ("screw", "set screw"),
    ),
    **dict.fromkeys(("iso7379",), ("screw", "shoulder screw")),
    **dict.fromkeys(("iso4017", "din933"), ("screw", "hex head screw")),
    **dict.fromkeys(("iso4014", "din931"), ("bolt", "hex head bolt")),
    **dict.fromkeys(("iso4032", "iso4035", "din934", "din439"), ("nut", "hex nut")),
    **dict.fromkeys(("iso7040", "din985"), ("nut", "lock nut")),
    **dict.fromkeys(("iso7089", "iso7090", "din125"), ("washer", "washer")),
    **dict.fromkeys(("iso2338", "iso8734", "din6325", "din7"), ("pin", "dowel pin")),
    **dict.fromkeys(("iso2341", "din1444"), ("pin", "clevis pin")),
    **dict.fromkeys(("iso8752", "din1481"), ("pin", "spring pin")),
    **dict.fromkeys(("din705",), ("washer", "shaft collar")),
    **dict.fromkeys(("din938", "din939", "din835", "din940"), ("screw", "stud")),
    **dict.fromkeys(("din625", "iso15"), ("bearing", "ball bearing")),
}
"""Standard numbers in part names (ISO and DIN fastener and bearing standards), joined as
``iso4026``: each names one kind of part exactly, so it settles what an abbreviation leaves open
(SHSS is a socket head shoulder screw in one catalogue, a socket head set screw in another)."""

_STANDARD = re.compile(r"(?<![a-z])(iso|din)[\s_-]*(\d{1,5})(?!\d)", re.IGNORECASE)
"""A standard number in a name: ``ISO4026``, ``ISO-4026``, ``DIN_912``."""

_USUAL = {"plate": "aluminium", "baseplate": "aluminium", "bracket": "aluminium", "block": "aluminium"}


def words(name: str) -> list[str]:
    """The lower-case words of a CAD name (split at non-letters and at lower-to-upper changes)."""
    spaced = re.sub(r"([a-z])([A-Z])", r"\1 \2", name)
    return [w for w in re.split(r"[^a-zA-Z]+", spaced.lower()) if w]


def _expanded(found: list[str]) -> list[str]:
    """``words`` with every abbreviation in :data:`ABBREVIATIONS` written out."""
    return [w for word in found for w in ABBREVIATIONS.get(word, (word,))]


def guess_entry(name: str) -> DescriptionEntry:
    """The guessed description, class and material of a part called ``name`` (always ``guess``)."""
    found = _best_rule(words(name))
    standard = _standard(name)
    if standard is not None and (found is None or found[0] == standard[0]):
        found = standard  # the standard says exactly what the words say in general
    found = found or _best_rule(_expanded(words(name)))
    part_class, description = found or ("part", _fallback(name))
    return DescriptionEntry(
        description=description, part_class=part_class, material=material_for(name, part_class), guess=True
    )


def _best_rule(found: list[str]) -> tuple[str, str] | None:
    """(class, description) of the rule whose words all appear in ``found`` and come last, the more
    specific on a tie; None if no rule's words all appear."""
    best: tuple[int, int] = (-1, 0)
    out: tuple[str, str] | None = None
    for needed, klass, text in RULES:
        if set(needed) <= set(found):
            rank = (max(len(found) - 1 - found[::-1].index(w) for w in needed), len(needed))
            if rank > best:
                best, out = rank, (klass, text)
    return out


def _standard(name: str) -> tuple[str, str] | None:
    """(class, description) of the first standard number in ``name`` that :data:`STANDARDS` knows."""
    for match in _STANDARD.finditer(name):
        if (known := STANDARDS.get(f"{match.group(1).lower()}{match.group(2)}")) is not None:
            return known
    return None


def _fallback(name: str) -> str:
    text = " ".join(w for w in words(name) if len(w) > 1)
    return text or "part"


def material_for(name: str, part_class: str) -> str:
    """The material named in ``name`` (whole words), else the usual one of ``part_class``."""
    tokens = [w for w in re.split(r"[^a-z0-9]+", name.lower()) if w]  # grades: ss303, al6061
    lowered = f" {' '.join(words(name))} {' '.join(tokens)} "
    for material in sorted(DENSITIES, key=len, reverse=True):
        if f" {material} " in lowered:
            return material
    return _USUAL.get(part_class, "steel")
