"""The numbers more than one concern shares, each named with where it comes from.

The workcell enforces them, the verifier judges by them, the planner and the grasp planner plan
with them, and the prompts quote them: defined once here so that none of them can drift apart.
"""

from __future__ import annotations

__all__ = [
    "APPROACH",
    "APPROACH_CLEARANCE",
    "END_MARGIN",
    "LEAD_IN_ANGLE_DEG",
    "LEAD_IN_MM",
    "NEAR",
    "REST_GAP",
    "SLENDER",
    "THREAD_START",
    "WIDTH_TOLERANCE",
]

REST_GAP = 0.003
"""A released part this close (m) above a surface rests on it; farther, it falls. About the
flatness and position tolerance of a kit tray and a fixture: a gap a part settles across."""
LEAD_IN_MM = 1.0
"""How far off its axis (mm) a part may be when insert() starts: the chamfer of a press-fit bore."""
LEAD_IN_ANGLE_DEG = 2.0
"""How far tilted (degrees) a part may be when insert() starts: what a chamfered lead-in forgives."""
THREAD_START = 0.02
"""A nut within this distance (m) of its seat, on its bolt's axis, has a started thread; pushed
with insert(), it goes no further than this (a few pitches of an M5..M12 thread past the tip)."""
APPROACH = 0.02
"""The least distance (m) the ``approach:<part>`` frame stands off the part's mate pose."""
APPROACH_CLEARANCE = 0.02
"""Gap (m) between a part at its approach frame and its host's extent along the insertion axis:
room for the lead-in and for the camera-based pose error (about 5 mm) with margin."""
SLENDER = 4.0
"""A part at least this many times longer than thick (a shaft, a pin) is held near its trailing end,
so the fingers stay clear of the bore it goes into."""
END_MARGIN = 0.008
"""How far from its trailing end (m) a slender part is held: the fingertip's half width plus a
little, so the fingers do not overhang the end."""
NEAR = 0.25
"""Robots this much farther (m, in the table plane) from a tool's rack slot than the closest still
count as near it: under a quarter of the 1.1 m between the two bases of the default cell, so a slot at
the middle of the rack is near both robots and one at either end only near its own."""
WIDTH_TOLERANCE = 1e-4
"""A width this close (m) to the end of a gripper's range is in it: measured through rotations, an
M3 set screw's 3 mm end came out 2.9999999 mm, below a range from 3 mm; across a tessellated mesh a
round part comes out short of its drawn diameter by a chord's sagitta. The design's own contact
tolerance (0.1 mm) covers both."""
