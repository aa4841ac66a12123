"""Registry of primitive families the planner may compose.

A *family* is a class implementing :class:`primitives.contract.Primitive`:
a frozen dataclass with ``family``, ``apply(belief)``, ``params()`` and the
classmethod ``candidates(belief, **family_params)``, plus the contract's
optional hooks (``preview``, ``retreat``, ``needs_transit``, ``context``;
see :mod:`primitives.contract`). The search only ever talks to a family
through that contract, so adding a family is one entry in :data:`FAMILIES`
(or one call to :func:`register_family`) — no change to the search.

Each entry is a :class:`FamilySpec`, which says how to find the class and how
to read the family's table in a scenario file:

* ``target`` — ``"module:ClassName"``, imported lazily the first time the
  family is used (so ``sensorless validate`` does not import mechanics);
* ``angle_params`` — the ``[primitives.<family>]`` keys whose values are given
  in **degrees** in scenario files; they are converted to radians (scalars or
  lists, elementwise) before being passed to ``candidates``;
* ``point_params`` — keys whose values are points ``[x, y]`` (lists of points
  are accepted too); they are checked finite;
* ``geometry_params`` — keys whose values are polygons (lists of vertices);
  they are converted to shapely Polygons.

Examples
--------
>>> spec = FAMILIES["fence_push"]
>>> spec.target
'primitives.fence.push:FencePush'
>>> convert_params("fence_push", {"angles": [90.0]})["angles"]  # degrees -> radians
[1.5707963267948966]
"""
from __future__ import annotations

import importlib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from primitives.errors import InputError
from primitives.geometry import as_polygon, check_point

__all__ = ["FamilySpec", "FAMILIES", "register_family", "get_family", "convert_params"]


@dataclass(frozen=True)
class FamilySpec:
    """How to find a family's class and how to convert its scenario parameters."""

    name: str
    target: Any  # "module:Class" or the class itself
    angle_params: frozenset[str] = frozenset()
    point_params: frozenset[str] = frozenset()
    geometry_params: frozenset[str] = frozenset()
    description: str = ""

    def load(self):
        """Import and return the family's class."""
        if not isinstance(self.target, str):
            return self.target
        mod, _, cls = self.target.partition(":")
        try:
            module = importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name and mod.startswith(exc.name):
                raise InputError(f"primitives.{self.name}",
                                 f"primitive family {self.name!r} is not available in this build ({mod} missing)") from None
            raise
        try:
            return getattr(module, cls)
        except AttributeError:
            raise InputError(f"primitives.{self.name}",
                             f"primitive family {self.name!r} is not available ({self.target} missing)") from None


FAMILIES: dict[str, FamilySpec] = {
    "fence_push": FamilySpec(
        "fence_push", "primitives.fence.push:FencePush",
        angle_params=frozenset({"angles", "directions", "fence_angles", "exclude_equilibria"}),
        description="a straight fence (conveyor or table) aligns an edge of the part (section 4)"),
    "push_aside": FamilySpec(
        "push_aside", "primitives.disk.push_aside:PushAside",
        angle_params=frozenset({"directions", "direction"}),
        point_params=frozenset({"starts", "start"}),
        geometry_params=frozenset({"corridor"}),
        description="a point pusher moving along a line pushes a disk aside (section 5)"),
    "spiral_herd": FamilySpec(
        "spiral_herd", "primitives.disk.herding:SpiralHerd",
        point_params=frozenset({"center", "centers", "goal"}),
        description="a point pusher spirals in and herds a disk towards the centre (section 6)"),
}


def register_family(spec: FamilySpec) -> None:
    """Add (or replace) a family in the registry."""
    FAMILIES[spec.name] = spec


def get_family(name: str):
    """The class of family ``name`` (imported lazily).

    Raises
    ------
    InputError
        If ``name`` is not registered or its module is missing.
    """
    spec = FAMILIES.get(name)
    if spec is None:
        raise InputError(f"primitives.{name}", f"unknown primitive family; known: {sorted(FAMILIES)}")
    return spec.load()


def _deg(value, field: str):
    if isinstance(value, (list, tuple)):
        return [_deg(v, f"{field}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(field, f"must be an angle in degrees (a number), got {value!r}")
    if not math.isfinite(value):
        raise InputError(field, f"must be finite, got {value}")
    return math.radians(float(value))


def _point(value, field: str):
    if isinstance(value, (list, tuple)) and value and isinstance(value[0], (list, tuple)):
        return [tuple(check_point(v, f"{field}[{i}]").tolist()) for i, v in enumerate(value)]
    return tuple(check_point(value, field).tolist())


def _geometry(value, field: str):
    if hasattr(value, "geom_type"):
        return value
    return as_polygon(value, field)


def convert_params(name: str, params: Mapping[str, Any]) -> dict[str, Any]:
    """Convert a scenario's ``[primitives.<name>]`` table to ``candidates`` keyword arguments.

    Degrees become radians for the family's ``angle_params``; points and
    polygons are validated. Other values pass through unchanged (the family's
    own ``candidates`` validates them).

    Raises
    ------
    InputError
        Naming ``primitives.<name>.<key>`` and the reason.
    """
    spec = FAMILIES.get(name)
    if spec is None:
        raise InputError(f"primitives.{name}", f"unknown primitive family; known: {sorted(FAMILIES)}")
    out: dict[str, Any] = {}
    for key, value in params.items():
        fld = f"primitives.{name}.{key}"
        if key in spec.angle_params and value is not None:
            out[key] = _deg(value, fld)
        elif key in spec.point_params and value is not None:
            out[key] = _point(value, fld)
        elif key in spec.geometry_params and value is not None:
            out[key] = _geometry(value, fld)
        else:
            out[key] = value
    return out
