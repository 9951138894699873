"""The one place for units: every unit name used by any groundsim FMU variable.

Each unit is given by its exponents of the SI base units (kg, m, s, A, K, mol, cd) plus rad,
exactly as FMI 2.0 ``<UnitDefinitions><Unit><BaseUnit .../></Unit>`` expects. Every Real
variable of every FMU must use one of these names; ``unit_definition`` raises for any other,
so a typo in a port definition fails the build instead of producing an FMU without units.
"""

from __future__ import annotations

# name -> base-unit exponents (keys as FMI 2.0 BaseUnit attributes)
UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "m": {"m": 1},
    "m2": {"m": 2},
    "m3": {"m": 3},
    "m4": {"m": 4},
    "s": {"s": 1},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "kg/m3": {"kg": 1, "m": -3},
    "kg/s": {"kg": 1, "s": -1},
    "kg.m2/s": {"kg": 1, "m": 2, "s": -1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "m2/s": {"m": 2, "s": -1},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "1/s": {"s": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "N/m3": {"kg": 1, "m": -2, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "N.s": {"kg": 1, "m": 1, "s": -1},
    "N.s/rad": {"kg": 1, "m": 1, "s": -1, "rad": -1},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
}


def unit_definition(name: str) -> dict[str, int]:
    """Base-unit exponents of ``name``; raises ``KeyError`` naming the allowed units."""
    try:
        return UNITS[name]
    except KeyError:
        raise KeyError(f"unknown unit {name!r}; allowed: {', '.join(sorted(UNITS))}") from None
