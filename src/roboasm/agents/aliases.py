"""Privacy aliases: sensitive terms swapped for aliases on the way out, and back on the way in.

Matching is case-insensitive and longest-first, so ``ACME-4140`` is replaced before ``ACME``. Inside
an identifier (next to ``_``) an all-lower- or all-upper-case occurrence gets its replacement in the
same case, so ``acme_gripper`` survives the round trip (hidden, then revealed) unchanged.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

__all__ = ["Aliases"]


@dataclass(frozen=True)
class Aliases:
    """A map of private terms to public aliases."""

    terms: Mapping[str, str]

    def _swap(self, text: str, pairs: list[tuple[str, str]]) -> str:
        if not pairs:
            return text
        pattern = re.compile("|".join(re.escape(a) for a, _ in pairs), re.IGNORECASE)
        lookup = {a.lower(): b for a, b in pairs}
        return pattern.sub(lambda m: _in_case(m, lookup[m.group(0).lower()]), text)

    def hide(self, text: str) -> str:
        """Replace every private term by its alias."""
        return self._swap(text, sorted(self.terms.items(), key=lambda kv: -len(kv[0])))

    def reveal(self, text: str) -> str:
        """Replace every alias by its private term."""
        return self._swap(text, sorted(((v, k) for k, v in self.terms.items()), key=lambda kv: -len(kv[0])))


def _in_case(match: re.Match[str], replacement: str) -> str:
    """``replacement``, lower- or upper-cased like the match when the match is part of an identifier.

    ``acme_gripper`` hides as ``alias_gripper`` and reveals as ``acme_gripper`` again; in prose
    (``ACME ships``, ``by acme.``) the replacement is written as configured.
    """
    found, text = match.group(0), match.string
    before = text[match.start() - 1] if match.start() > 0 else ""
    after = text[match.end()] if match.end() < len(text) else ""
    if "_" not in (before, after):
        return replacement
    if found.islower():
        return replacement.lower()
    return replacement.upper() if found.isupper() else replacement
