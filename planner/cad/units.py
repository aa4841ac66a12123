"""Length units: names, their size in millimetres, and the DXF ``$INSUNITS`` codes.

Examples
--------
>>> length_unit("inch"), unit_scale("in", "mm")
('in', 25.4)
>>> dxf_unit_code("cm"), DXF_UNITS[4]
(5, 'mm')
"""
from __future__ import annotations

from primitives.errors import InputError

__all__ = ["MM_PER_UNIT", "DXF_UNITS", "length_unit", "unit_scale", "dxf_unit_code", "is_length_unit"]

#: size of each unit in millimetres
MM_PER_UNIT: dict[str, float] = {
    "nm": 1e-6, "um": 1e-3, "mm": 1.0, "cm": 10.0, "dm": 100.0, "m": 1000.0, "km": 1e6,
    "uin": 25.4e-6, "mil": 0.0254, "in": 25.4, "ft": 304.8, "yd": 914.4, "mi": 1609344.0,
    "pt": 25.4 / 72.0, "pc": 25.4 / 6.0, "px": 25.4 / 96.0, "q": 0.25,
}

_ALIASES = {
    "µm": "um", "μm": "um", "micron": "um", "microns": "um", "millimeter": "mm", "millimetre": "mm",
    "millimeters": "mm", "millimetres": "mm", "centimeter": "cm", "centimetre": "cm", "centimeters": "cm",
    "centimetres": "cm", "meter": "m", "metre": "m", "meters": "m", "metres": "m", "inch": "in", "inches": "in",
    '"': "in", "foot": "ft", "feet": "ft", "thou": "mil", "mils": "mil", "yard": "yd", "yards": "yd",
    "µin": "uin", "μin": "uin", "microinch": "uin",
}

#: DXF ``$INSUNITS`` codes of lengths a part can be drawn in (0 is "unitless"; 17-20 are astronomical)
DXF_UNITS: dict[int, str] = {1: "in", 2: "ft", 3: "mi", 4: "mm", 5: "cm", 6: "m", 7: "km", 8: "uin", 9: "mil",
                             10: "yd", 12: "nm", 13: "um", 14: "dm"}


def is_length_unit(name: str) -> bool:
    """Whether ``name`` names a length unit this module knows."""
    n = str(name).strip().lower()
    return n in MM_PER_UNIT or n in _ALIASES or str(name).strip() in _ALIASES


def length_unit(name: str, field: str = "units") -> str:
    """The canonical name of a length unit, or an :class:`InputError` naming the known ones."""
    raw = str(name).strip()
    n = raw.lower()
    if n in MM_PER_UNIT:
        return n
    if raw in _ALIASES:
        return _ALIASES[raw]
    if n in _ALIASES:
        return _ALIASES[n]
    raise InputError(field, f"unknown length unit {name!r}; known: {', '.join(sorted(MM_PER_UNIT))}")


def unit_scale(src: str, dst: str) -> float:
    """How many ``dst`` make one ``src``."""
    return MM_PER_UNIT[length_unit(src)] / MM_PER_UNIT[length_unit(dst)]


def dxf_unit_code(name: str) -> int:
    """The ``$INSUNITS`` code of a unit (0, unitless, when DXF has none for it)."""
    try:
        u = length_unit(name)
    except InputError:
        return 0
    for code, n in DXF_UNITS.items():
        if n == u:
            return code
    return 0
