"""A corpus of realistic generated STEP assemblies, to judge ``roboasm init`` + ``run`` on designs
nobody has tuned for (issue 15, item 6).

:data:`CORPUS` maps a kind to its ``write_<kind>(path, seed) -> GeneratedDesign``: the three
kinds of :mod:`roboasm.design.generators` and twelve more, in modules by family:

- the issue's two failing examples (:mod:`~roboasm.design.corpus_issue`): ``toy_car`` (14 parts,
  the cabin outweighs the chassis it sits on) and ``fixture_plate`` (8 parts, socket head cap
  screws and dowels that must go in before the bracket they locate);
- pin joints (:mod:`~roboasm.design.corpus_mechanisms`): ``hinge``, ``linkage``, ``toggle_clamp``;
- shafts and bearings (:mod:`~roboasm.design.corpus_drives`): ``gearbox``, ``bearing_block``,
  ``collar_set``;
- layered builds (:mod:`~roboasm.design.corpus_frames`): ``standoff_stack``, ``flange``, ``caster``;
- a STEP tree with sub-assemblies nested two deep (:mod:`~roboasm.design.corpus_nested`):
  ``drive_module``.

Every generator follows the rules of ``generators.py``: parts touch face to face or sit in coaxial
bores with 0.02-0.3 mm radial clearance, nothing interpenetrates, every part comes off along a
straight line; each part is modelled in its own frame and placed by a non-identity location in a
seeded file frame; millimetres; parts 2-100 mm across and under about 1 kg in their real
materials, base footprints under 200 mm. Names are engineer-style (``SHCS-M5x16-91290A228``,
``BRG-608ZZ``, ``STDF-M3x20-Hex``), with ``-k`` suffixes on repeated instances. Standard hardware
comes from :mod:`~roboasm.design.corpus_hardware`, each table named with its standard.

A design's ``hosts`` name the part each part is assembled onto or into as its designer would say
it (a bracket located by dowels in a plate is on the plate); the derived sequence of the extractor
may pick another touching part. ``base`` is the part the designer builds on, which is not always
the heaviest (the toy car's cabin, a caster's wheel by guessed density).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from roboasm.design.corpus_drives import write_bearing_block, write_collar_set, write_gearbox
from roboasm.design.corpus_frames import write_caster, write_flange, write_standoff_stack
from roboasm.design.corpus_issue import write_fixture_plate, write_toy_car
from roboasm.design.corpus_mechanisms import write_hinge, write_linkage, write_toggle_clamp
from roboasm.design.corpus_nested import write_drive_module
from roboasm.design.generators import GENERATORS, GeneratedDesign

__all__ = ["CORPUS", "NEW_KINDS"]

NEW_KINDS: dict[str, Callable[[Path, int], GeneratedDesign]] = {
    "toy_car": write_toy_car,
    "fixture_plate": write_fixture_plate,
    "hinge": write_hinge,
    "linkage": write_linkage,
    "toggle_clamp": write_toggle_clamp,
    "gearbox": write_gearbox,
    "bearing_block": write_bearing_block,
    "collar_set": write_collar_set,
    "standoff_stack": write_standoff_stack,
    "flange": write_flange,
    "caster": write_caster,
    "drive_module": write_drive_module,
}
"""The corpus kinds beyond :data:`~roboasm.design.generators.GENERATORS`."""

CORPUS: dict[str, Callable[[Path, int], GeneratedDesign]] = {**GENERATORS, **NEW_KINDS}
"""Kind -> generator, for every kind of generated assembly."""
