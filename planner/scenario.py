"""Scenario files: TOML, validated with pydantic v2, turned into a :class:`~planner.api.PlanQuery`.

The schema is documented in ``scenarios/README.md`` and printed as JSON
Schema by ``sensorless schema``. Files give angles in **degrees**; inside,
everything is radians. Every problem — an unknown key, a wrong type, a NaN,
impossible geometry, a region outside the workspace — raises
:class:`primitives.errors.InputError` naming the file, the field path and
the reason.

Examples
--------
>>> from planner.scenario import tomllib
>>> text = '''
... schema_version = 1
... mu_c = 0.0
... [part]
... polygon = [[0, 0], [2, 0], [2, 1], [0, 1]]
... [initial]
... positions = { point = [0, 0] }
... [goal]
... orientations = [[0, 0]]
... [primitives.fence_push]
... angles = [45, 60]
... '''
>>> sc = validate_dict(tomllib.loads(text), source="inline.toml")
>>> sc.part.polygon[1]
(2.0, 0.0)
>>> validate_dict({"schema_version": 1, "colour": "red"}, source="x.toml")
Traceback (most recent call last):
...
primitives.errors.InputError: x.toml: colour: unknown key (extra inputs are not permitted)
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator
from pydantic.types import FiniteFloat

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from primitives.errors import InputError

__all__ = [
    "SCHEMA_VERSION",
    "Scenario",
    "read_scenario",
    "validate_dict",
    "json_schema",
    "pydantic_to_input_error",
]

SCHEMA_VERSION = 1

Point2 = tuple[FiniteFloat, FiniteFloat]


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Circle(_Model):
    """A disk region."""

    center: Point2
    radius: FiniteFloat = Field(gt=0, description="radius (> 0)")


class Region(_Model):
    """Exactly one of ``point``, ``circle``, ``polygon``, ``box``."""

    point: Point2 | None = Field(None, description="a known position [x, y]")
    circle: Circle | None = Field(None, description="{ center = [x, y], radius = r }")
    polygon: list[Point2] | None = Field(None, description="vertices [[x, y], ...]")
    box: tuple[FiniteFloat, FiniteFloat, FiniteFloat, FiniteFloat] | None = Field(
        None, description="[xmin, ymin, xmax, ymax]")

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("point", "circle", "polygon", "box") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of point, circle, polygon, box (got {given or 'none'})")
        return self


Arcs = Union[Literal["any"], list[tuple[FiniteFloat, FiniteFloat]]]  # noqa: UP007 - a runtime alias (Python 3.10)


class Part(_Model):
    """The part: a polygon (its own frame), a disk radius, or an outline file (DXF or SVG)."""

    polygon: list[Point2] | None = Field(None, description="vertices in the part's own frame")
    radius: FiniteFloat | None = Field(None, gt=0, description="a disk (washer) of this radius")
    outline: str | None = Field(None, description="a DXF or SVG file (relative to the scenario) holding the outline")
    layer: str | None = Field(None, description="outline: the DXF layer or SVG group (id or Inkscape label)")
    id: str | None = Field(None, description="outline: the DXF entity handle or SVG element id")
    outline_units: str | None = Field(None, description="outline: the file's unit, for files that do not state it")
    chord_tolerance: FiniteFloat | None = Field(
        None, gt=0, description="outline: chord tolerance of the flattening, in `units` (default 1e-3 x diagonal)")
    cm: Point2 | None = Field(None, description="centre of mass; default the area centroid (with holes)")
    symmetry: int | None = Field(None, ge=1, description="rotational symmetry order; default detected")

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("polygon", "radius", "outline") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of polygon, radius, outline (got {given or 'none'})")
        if self.outline is None:
            extra = [k for k in ("layer", "id", "outline_units", "chord_tolerance") if getattr(self, k) is not None]
            if extra:
                raise ValueError(f"{', '.join(extra)} only go with outline")
        if self.radius is not None and self.cm is not None and tuple(self.cm) != (0.0, 0.0):
            raise ValueError("a disk's centre of mass is its centre; leave cm out")
        return self


class Initial(_Model):
    """What is known about an object before the plan."""

    positions: Region
    orientations: Arcs = Field("any", description='"any" or [[start_deg, end_deg], ...]')


class Goal(_Model):
    """The goal: a region for the CM, or a tolerance around a point, or outside a corridor; orientations."""

    positions: Region | None = None
    point: Point2 | None = Field(None, description="goal point, with tolerance")
    tolerance: FiniteFloat | None = Field(None, gt=0, description="radius around point")
    outside: list[list[Point2]] | None = Field(
        None, description="polygons (e.g. a lane) the whole part must end outside of")
    orientations: Literal["unique"] | Arcs | None = Field(
        None, description='"any", "unique" (one orientation, whichever; up to symmetry) or [[start_deg, end_deg], ...]')
    orientation_tolerance: FiniteFloat = Field(
        1e-6, ge=0, description='degrees: width allowed for "unique" orientations')

    @model_validator(mode="after")
    def _forms(self):
        forms = [k for k in ("positions", "point", "outside") if getattr(self, k) is not None]
        if len(forms) > 1:
            raise ValueError(f"give at most one of positions, point (+ tolerance), outside (got {forms})")
        if (self.point is None) != (self.tolerance is None):
            raise ValueError("point and tolerance go together")
        return self


class Belt(_Model):
    """A conveyor belt: a strip of the workspace moving along ``direction``."""

    direction: FiniteFloat = Field(0.0, description="belt motion direction, degrees")
    width: FiniteFloat = Field(gt=0, description="belt width")
    y: FiniteFloat = Field(0.0, description="offset of the belt's centre line from the origin")


class WorkspaceSpec(_Model):
    bounds: tuple[FiniteFloat, FiniteFloat, FiniteFloat, FiniteFloat] | None = Field(
        None, description="[xmin, ymin, xmax, ymax]")
    obstacles: list[list[Point2]] = Field(default_factory=list, description="obstacle polygons")
    belt: Belt | None = None

    @field_validator("bounds")
    @classmethod
    def _bounds(cls, v):
        if v is not None and not (v[0] < v[2] and v[1] < v[3]):
            raise ValueError(f"need xmin < xmax and ymin < ymax, got {list(v)}")
        return v


class Pusher(_Model):
    radius: FiniteFloat = Field(0.0, ge=0, description="pusher radius (0 = point)")
    start: Point2 | None = Field(None, description="pusher start; unknown = first transit free")


class SearchSpec(_Model):
    objective: Literal["steps", "travel"] = "steps"
    max_nodes: int = Field(20000, ge=1)
    max_time: FiniteFloat = Field(30.0, gt=0, description="seconds")
    max_depth: int = Field(12, ge=1)
    transit_time: FiniteFloat = Field(0.5, gt=0, description="seconds per OMPL transit query")


class Report(_Model):
    """Extra analyses printed (and plotted with --plot) beside the plan."""

    fence_alignment: dict[str, Any] | None = None
    push_aside: dict[str, Any] | None = None
    spiral_herding: dict[str, Any] | None = None


class Scenario(_Model):
    """A planning scenario (schema version 1)."""

    schema_version: Literal[1]
    name: str = ""
    description: str = ""
    units: str = Field("unit", description="the length unit (mm, cm, in, ...): outline files are converted to it; "
                                           "otherwise a label")
    seed: int = 0
    part: Part
    initial: Initial | list[Initial] = Field(description="one object, or [[initial]] for several")
    goal: Goal
    mu_c: FiniteFloat | tuple[FiniteFloat, FiniteFloat] = Field(
        description="pusher-part friction: m (= [0, m]) or [min, max]")
    workspace: WorkspaceSpec = WorkspaceSpec()
    pusher: Pusher = Pusher()
    primitives: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="allowed families and their candidates() parameters (angles in degrees)")
    search: SearchSpec = SearchSpec()
    report: Report | None = None

    @field_validator("mu_c")
    @classmethod
    def _mu(cls, v):
        lo, hi = (0.0, v) if not isinstance(v, tuple) else v
        if lo < 0 or hi < 0:
            raise ValueError(f"friction must be non-negative, got {v}")
        if lo > hi:
            raise ValueError(f"interval is reversed: {lo} > {hi}")
        return v

    @field_validator("primitives")
    @classmethod
    def _families(cls, v):
        from .families import FAMILIES

        for name in v:
            if name not in FAMILIES:
                raise ValueError(f"unknown primitive family {name!r}; known: {sorted(FAMILIES)}")
        return v

    @property
    def objects(self) -> list[Initial]:
        return list(self.initial) if isinstance(self.initial, list) else [self.initial]


# ------------------------------------------------------------------ errors
def _loc(loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            s = str(part)
            # union/validator tags that pydantic inserts into locations
            if s.startswith(("function-", "tuple[", "list[", "literal[", "union[", "json-or-python")) or "[" in s or s in (
                    "float", "int", "str", "bool", "Initial", "Region", "constrained-float", "finite_float"):
                continue
            out += ("." if out else "") + s
    return out or "(top level)"


def _reason(err: dict) -> str:
    t = err.get("type", "")
    msg = err.get("msg", "invalid value")
    if t == "extra_forbidden":
        return "unknown key (extra inputs are not permitted)"
    if t == "missing":
        return "required key is missing"
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
    inp = err.get("input")
    if t in ("finite_number",) or (isinstance(inp, float) and not math.isfinite(inp)):
        return f"must be a finite number, got {inp!r}"
    if t not in ("value_error", "assertion_error") and inp is not None and not isinstance(inp, (dict, list)):
        return f"{msg} (got {inp!r})"
    return msg


def pydantic_to_input_error(exc: ValidationError, source: str | None = None) -> InputError:
    """One :class:`InputError` (field path + reason) from a pydantic ``ValidationError``.

    With unions pydantic reports one error per alternative; the one with the
    longest location (the deepest, most specific) is reported.
    """
    rank = {"extra_forbidden": 0, "value_error": 1, "finite_number": 1, "greater_than": 1,
            "greater_than_equal": 1, "missing": 3}

    def key(e):
        loc = _loc(e["loc"])
        depth = 0 if loc == "(top level)" else loc.count(".") + loc.count("[") + 1
        return (-depth, rank.get(e.get("type"), 2))

    e = min(exc.errors(), key=key)
    return InputError(_loc(e["loc"]), _reason(e), source)


# ------------------------------------------------------------------ reading
def validate_dict(data: dict[str, Any], source: str | None = None) -> Scenario:
    """Validate a parsed TOML document against the schema (types and keys only)."""
    if not isinstance(data, dict):
        raise InputError("(top level)", "a scenario must be a TOML table", source)
    if "schema_version" in data and data["schema_version"] != SCHEMA_VERSION:
        raise InputError("schema_version", f"unsupported schema version {data['schema_version']!r}; "
                                           f"this build reads version {SCHEMA_VERSION}", source)
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise pydantic_to_input_error(exc, source) from None


def read_scenario(path) -> Scenario:
    """Read and validate a scenario file (schema level)."""

    p = Path(path)
    src = str(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError("(file)", "no such file", src) from None
    except OSError as exc:
        raise InputError("(file)", f"cannot read: {exc.strerror}", src) from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError("(file)", "not UTF-8 text", src) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError("(file)", f"TOML syntax error: {exc}", src) from None
    return validate_dict(data, source=src)


def json_schema() -> dict:
    """The scenario schema as JSON Schema (``sensorless schema``)."""
    s = Scenario.model_json_schema()
    s["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    s["title"] = "sensorless scenario"
    return s
