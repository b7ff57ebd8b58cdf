"""Guessing what a part is from its CAD name (for descriptions.yaml written by roboasm init)."""

from __future__ import annotations

import pytest

from roboasm.design.guess import guess_entry, words


@pytest.mark.parametrize(
    ("name", "description", "klass", "material"),
    [
        ("Kingpin-Bolt-91257A662-Zinc-Plated-Hex-Head-Screw", "hex head screw", "screw", "steel"),
        ("Hex-Head-Screw-ISO4017-M6x16", "hex head screw", "screw", "steel"),
        (
            "Kingpin-Nut-93298A135-Medium-Strength-Steel-Nylon-Insert-Flange-Locknut",
            "lock nut",
            "nut",
            "steel",
        ),
        ("Shaft-Support-Block-SSB-12-Cast-Aluminium", "block", "block", "cast aluminium"),
        ("Base-Plate-120x80x10", "plate", "plate", "aluminium"),
        ("Dowel-Pin-ISO8734-6x20", "dowel pin", "pin", "steel"),
        ("Split-Lock-Washer-DIN127-M12", "lock washer", "washer", "steel"),
        ("V-Belt-Pulley-60mm-Brass", "pulley", "pulley", "brass"),
        ("HexNut", "hex nut", "nut", "steel"),
        ("QX-4471", "qx", "part", "steel"),
        # abbreviations engineers write (fastener catalogues, drawing practice)
        ("SHCS-M5x16-91290A228", "socket head cap screw", "screw", "steel"),
        ("BHCS-M4x10-A2", "button head cap screw", "screw", "steel"),
        ("FHCS-M3x8", "flat head cap screw", "screw", "steel"),
        ("SHSS-M6x20", "shoulder screw", "screw", "steel"),
        ("DP-4x12-98381A471-Dowel", "dowel pin", "pin", "steel"),
        ("AX-6mm-SS303-Rod-L84", "axle", "axle", "ss303"),
        ("WHL-32x12-TPE-Shore85A", "wheel", "wheel", "tpe"),
        ("CAP-6mm-PushOn-Nylon", "push-on cap", "cap", "nylon"),
        ("BRG-608ZZ", "bearing", "bearing", "steel"),
        ("WSHR-M5-ISO7089-A2", "washer", "washer", "steel"),
        ("STDF-M3x20-Hex", "standoff", "standoff", "steel"),
        ("CH-2210-Chassis-ABS-v3", "chassis", "block", "abs"),
        ("BRKT-Angle-50x40x6-AL6061", "bracket", "bracket", "al6061"),
        # an abbreviation is read only where the name's own words name no kind of part
        ("HEX-NUT-M6-GR8", "hex nut", "nut", "steel"),
        ("Shaft-DP-Coated", "shaft", "shaft", "steel"),
        ("Bracket-Ti-GR5", "bracket", "bracket", "aluminium"),
        # a standard number settles what an abbreviation leaves open, and sharpens a general word
        ("SHSS-M5x5-ISO4026", "set screw", "screw", "steel"),
        ("SHSS-M8x25-ISO7379", "shoulder screw", "screw", "steel"),
        ("PIN-4x79-ISO2341-B-SS304", "clevis pin", "pin", "ss304"),
        ("Nut_DIN-934_M6", "hex nut", "nut", "steel"),
        ("STUD-M6x30-DIN938", "stud", "screw", "steel"),
        # ... but never overrules the words where they name another kind of part
        ("Washer-Plate-ISO4762", "plate", "plate", "aluminium"),
        # an unknown or partial standard number says nothing
        ("QX-ISO40261", "qx iso", "part", "steel"),
    ],
)
def test_the_head_noun_decides(name: str, description: str, klass: str, material: str) -> None:
    entry = guess_entry(name)
    assert (entry.description, entry.part_class, entry.material, entry.guess) == (
        description,
        klass,
        material,
        True,
    )


def test_words_split_at_separators_and_case() -> None:
    assert words("Hex-Head_Screw M6x16") == ["hex", "head", "screw", "m", "x"]
    assert words("AngleBracket") == ["angle", "bracket"]
    assert "pla" not in words("Zinc-Plated")  # materials match whole words only
