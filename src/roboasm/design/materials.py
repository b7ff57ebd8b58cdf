"""Material density table (kg/m^3) used to turn CAD volumes into masses."""

from __future__ import annotations

from roboasm.errors import ConfigError, valid_names

__all__ = ["DEFAULT_MATERIAL", "DENSITIES", "density_of"]

DENSITIES: dict[str, float] = {
    "steel": 7850.0,
    "zinc-plated steel": 7850.0,
    "alloy steel": 7850.0,
    "4140 steel": 7850.0,
    "stainless steel": 8000.0,
    "chrome steel": 7830.0,
    "aluminium": 2700.0,
    "aluminum": 2700.0,
    "cast aluminium": 2680.0,
    "brass": 8500.0,
    "copper": 8960.0,
    "titanium": 4430.0,
    "polyurethane": 1150.0,
    "nylon": 1150.0,
    "abs": 1050.0,
    "pla": 1240.0,
    "rubber": 1100.0,
    "tpe": 1150.0,
    "tpu": 1210.0,
    "petg": 1270.0,
    "pom": 1410.0,
    "acetal": 1410.0,
    "delrin": 1410.0,
    "al6061": 2700.0,
    "al7075": 2810.0,
    "ss303": 8000.0,
    "ss304": 8000.0,
    "ss316": 8000.0,
    "wood": 700.0,
}

DEFAULT_MATERIAL = "steel"


def density_of(material: str, where: str = "descriptions.yaml") -> float:
    """Density (kg/m^3) of ``material`` (case-insensitive); unknown names list the valid ones."""
    key = material.strip().lower()
    if key not in DENSITIES:
        raise ConfigError(f"unknown material {material!r}", where, valid_names(DENSITIES))
    return DENSITIES[key]
