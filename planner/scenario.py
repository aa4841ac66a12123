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

from typing import Annotated, Any, Literal, Union

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic.types import FiniteFloat as _FiniteFloat

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from primitives.errors import InputError
from primitives.geometry import MAX_SYMMETRY

from .limits import MAX_MAGNITUDE, MAX_OBJECTS, MAX_SEARCH_TIME, MAX_VERTICES, check_nesting, read_text_file
from .params import FenceAlignmentReport, PushAsideReport, SpiralHerdingReport
from .validation import pydantic_to_input_error

__all__ = [
    "SCHEMA_VERSION",
    "Scenario",
    "read_scenario",
    "validate_dict",
    "json_schema",
    "pydantic_to_input_error",
]

SCHEMA_VERSION = 1

def _bounded(v: float) -> float:
    if abs(v) > MAX_MAGNITUDE:
        raise ValueError(f"{v:g} is beyond the limit of {MAX_MAGNITUDE:g} in magnitude")
    return v


def _number(v):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"must be a number, got {v!r}")
    return v


# a TOML number (not a string or a boolean), finite and within planner.limits.MAX_MAGNITUDE
FiniteFloat = Annotated[_FiniteFloat, BeforeValidator(_number), AfterValidator(_bounded)]
Point2 = tuple[FiniteFloat, FiniteFloat]
Vertices = Annotated[list[Point2], Field(max_length=MAX_VERTICES)]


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
    polygon: Vertices | None = Field(None, description="vertices [[x, y], ...]")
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

    polygon: Vertices | None = Field(None, description="vertices in the part's own frame")
    radius: FiniteFloat | None = Field(None, gt=0, description="a disk (washer) of this radius")
    outline: str | None = Field(None, description="a DXF or SVG file (relative to the scenario) holding the outline")
    layer: str | None = Field(None, description="outline: the DXF layer or SVG group (id or Inkscape label)")
    id: str | None = Field(None, description="outline: the DXF entity handle or SVG element id")
    outline_units: str | None = Field(None, description="outline: the file's unit, for files that do not state it")
    chord_tolerance: FiniteFloat | None = Field(
        None, gt=0, description="outline: chord tolerance of the flattening, in `units` (default 1e-3 x diagonal)")
    cm: Point2 | None = Field(None, description="centre of mass; default the area centroid (with holes)")
    symmetry: int | None = Field(
        None, ge=1, le=MAX_SYMMETRY, strict=True,
        description="rotational symmetry order about the CM; verified against the polygon; default detected")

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
    outside: list[Vertices] | None = Field(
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
    obstacles: list[Vertices] = Field(default_factory=list, description="obstacle polygons")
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
    max_nodes: int = Field(20000, ge=1, strict=True)
    max_time: FiniteFloat = Field(30.0, gt=0, le=MAX_SEARCH_TIME, description="seconds (at most one day)")
    max_depth: int = Field(12, ge=1, strict=True)
    transit_time: FiniteFloat = Field(0.5, gt=0, le=600, description="seconds per OMPL transit query")


class Report(_Model):
    """Extra analyses printed (and plotted with --plot) beside the plan."""

    fence_alignment: FenceAlignmentReport | None = None
    push_aside: PushAsideReport | None = None
    spiral_herding: SpiralHerdingReport | None = None


class Scenario(_Model):
    """A planning scenario (schema version 1)."""

    schema_version: Literal[1]
    name: str = ""
    description: str = ""
    units: str = Field("unit", description="the length unit (mm, cm, in, ...): outline files are converted to it; "
                                           "otherwise a label")
    seed: int = Field(0, ge=0, le=2**62, strict=True, description="seed of the transit planner (non-negative)")
    part: Part
    initial: Initial | Annotated[list[Initial], Field(min_length=1, max_length=MAX_OBJECTS)] = Field(
        description="one object, or [[initial]] for several")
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
# pydantic_to_input_error lives in planner.validation (shared with planner.params)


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
    """Read and validate a scenario file (schema level), within the limits of :mod:`planner.limits`."""
    src = str(path)
    text = read_text_file(path, what="scenario file")
    check_nesting(text, "toml", src)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("(file)", f"TOML syntax error: {exc}", src) from None
    except RecursionError:
        raise InputError("(file)", "nested too deeply", src) from None
    return validate_dict(data, source=src)


def json_schema() -> dict:
    """The scenario schema as JSON Schema (``sensorless schema``)."""
    s = Scenario.model_json_schema()
    s["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    s["title"] = "sensorless scenario"
    return s
