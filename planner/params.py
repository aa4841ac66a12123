"""Typed parameter tables of the shipped primitive families and report analyses (scenario files).

A scenario's ``[primitives.<family>]`` and ``[report.<analysis>]`` tables are
checked against these models before anything is converted or run: unknown
keys, wrong types (``alternate = "yes"``), empty lists (``angles = []``),
values outside their domain (``final_factors = [-1]``, a conveyor angle of
120°) are errors naming the file, the table and the key, in the file's units
(degrees). Families registered at run time without a model here are checked
only against their ``candidates`` signature (:mod:`planner.query`).

Examples
--------
>>> check_family_table("fence_push", {"angles": [30, 60], "alternate": True})["angles"]
[30.0, 60.0]
>>> check_family_table("fence_push", {"alternate": "yes"})
Traceback (most recent call last):
...
primitives.errors.InputError: primitives.fence_push.alternate: Input should be a valid boolean (got 'yes')
>>> check_family_table("fence_push", {"angles": []})
Traceback (most recent call last):
...
primitives.errors.InputError: primitives.fence_push.angles: must not be empty
"""
from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictBool,
    StrictInt,
    ValidationError,
    model_validator,
)
from pydantic.types import FiniteFloat as _LaxFinite

from primitives.errors import InputError

from .limits import MAX_MAGNITUDE, MAX_VERTICES
from .validation import pydantic_to_input_error

__all__ = ["FAMILY_PARAMS", "REPORT_PARAMS", "check_family_table", "FencePushParams", "PushAsideParams",
           "SpiralHerdParams", "FenceAlignmentReport", "SpiralHerdingReport", "PushAsideReport"]

_MAX_ITEMS = 360


def _number(v):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"must be a number, got {v!r}")
    return v


def _bounded(v: float) -> float:
    if abs(v) > MAX_MAGNITUDE:
        raise ValueError(f"{v:g} is beyond the limit of {MAX_MAGNITUDE:g} in magnitude")
    return v


FiniteFloat = Annotated[_LaxFinite, BeforeValidator(_number), AfterValidator(_bounded)]

Point2 = tuple[FiniteFloat, FiniteFloat]
ConveyorAngle = Annotated[FiniteFloat, Field(gt=0, le=90, description="degrees to the belt, in (0, 90]")]
FrontAngle = Annotated[FiniteFloat, Field(gt=0, lt=180, description="degrees, in (0, 180)")]
Positive = Annotated[FiniteFloat, Field(gt=0)]


def _items(kind, description: str, **kw):
    return Field(None, min_length=1, max_length=_MAX_ITEMS, description=description, **kw)


class _Params(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class FencePushParams(_Params):
    """``[primitives.fence_push]``: conveyor fences (``angles``) or table fences (``directions``)."""

    angles: list[ConveyorAngle] | None = _items(ConveyorAngle, "conveyor: fence angles to the belt, degrees (0, 90]")
    sides: list[Literal["left", "right"]] | None = Field(None, min_length=1, max_length=2,
                                                          description="conveyor: belt sides to try")
    alternate: StrictBool = Field(False, description="conveyor: successive fences on opposite sides")
    directions: list[FiniteFloat] | None = _items(FiniteFloat, "table: fence motion directions, degrees")
    fence_angles: list[FrontAngle] | None = _items(FrontAngle, "table: front edge to motion, degrees (0, 180)")
    support: Literal["disk", "footprint"] = Field("disk", description="support region of the push-distance bound")
    travel: Annotated[FiniteFloat, Field(ge=0)] | None = Field(None, description="fence advance (default: least)")
    fence_length: Positive | None = Field(None, description="front edge length (default: long enough)")
    exclude_equilibria: Annotated[FiniteFloat, Field(ge=0, le=math.degrees(0.1))] = Field(
        0.0, description="degrees: opt-in exclusion around unstable equilibria, in [0, 5.73]")

    @model_validator(mode="after")
    def _mode(self):
        if self.directions is not None:
            conveyor = [k for k in ("angles", "sides") if getattr(self, k) is not None]
            if self.alternate:
                conveyor.append("alternate")
            if conveyor:
                raise ValueError(f"{', '.join(conveyor)} apply to conveyor fences; table fences (directions) "
                                 "take fence_angles")
        elif self.fence_angles is not None:
            raise ValueError("fence_angles applies to table fences: give directions too (or angles for a conveyor)")
        return self


class PushAsideParams(_Params):
    """``[primitives.push_aside]``: straight strokes of a point pusher past a disk."""

    directions: list[FiniteFloat] | None = _items(FiniteFloat, "stroke directions, degrees")
    direction: FiniteFloat | None = Field(None, description="one stroke direction, degrees")
    starts: list[Point2] | None = _items(Point2, "stroke start points")
    start: Point2 | None = None
    corridor: Annotated[list[Point2], Field(min_length=3, max_length=MAX_VERTICES)] | None = Field(
        None, description="polygon the strokes must stay inside")
    clearance: Positive | None = Field(None, description="offset of a stroke outside the region (default 0.05 a)")
    n_directions: StrictInt = Field(8, ge=1, le=_MAX_ITEMS, description="evenly spaced directions (default 8)")


class SpiralHerdParams(_Params):
    """``[primitives.spiral_herd]``: spirals of a point pusher herding a disk to a centre."""

    center: Point2 | None = Field(None, description="spiral centre (inside the workspace)")
    centers: list[Point2] | None = _items(Point2, "spiral centres")
    goal: Point2 | None = None
    final_radii: list[Positive] | None = _items(Positive, "final spiral radii")
    final_factors: list[Annotated[FiniteFloat, Field(gt=1)]] | None = _items(
        FiniteFloat, "final radii as multiples (> 1) of the limiting radius b_inf")
    margin: Annotated[FiniteFloat, Field(ge=0)] = 1e-6


class FenceAlignmentReport(_Params):
    """``[report.fence_alignment]``: the five alignment numbers of section 4."""

    orientation: FiniteFloat = Field(description="the part's orientation at first contact, degrees (fence frame)")
    fence_angle: FrontAngle = 90.0
    support: Literal["disk", "footprint"] = "footprint"
    rtol: Annotated[FiniteFloat, Field(gt=0, le=0.1)] = 1e-6


class SpiralHerdingReport(_Params):
    """``[report.spiral_herding]``: the limiting radius and the spirals of section 6."""

    start_radius: Annotated[FiniteFloat, Field(gt=1, le=1e6)] = Field(100.0, description="multiples of the radius a")
    final_factor: Annotated[FiniteFloat, Field(gt=1, le=1e6)] = 1.01
    mu_values: list[Annotated[FiniteFloat, Field(ge=0, le=100)]] = Field(
        [0.1, 0.25, 0.5, 1.0], min_length=1, max_length=16)


class PushAsideReport(_Params):
    """``[report.push_aside]``: encounter bounds of section 5 at given collision parameters."""

    betas: list[Annotated[FiniteFloat, Field(ge=math.degrees(0.01), le=90)]] = Field(
        [10.0, 30.0, 60.0], min_length=1, max_length=32, description="degrees, in [0.573, 90]")


FAMILY_PARAMS: dict[str, type[BaseModel]] = {
    "fence_push": FencePushParams,
    "push_aside": PushAsideParams,
    "spiral_herd": SpiralHerdParams,
}

REPORT_PARAMS: dict[str, type[BaseModel]] = {
    "fence_alignment": FenceAlignmentReport,
    "spiral_herding": SpiralHerdingReport,
    "push_aside": PushAsideReport,
}


def check_table(model: type[BaseModel], table: Any, field: str) -> dict[str, Any]:
    """Validate ``table`` against ``model``; the keys given, with their validated values."""
    if not isinstance(table, dict):
        raise InputError(field, f"must be a table, got {table!r}")
    try:
        m = model.model_validate(table)
    except ValidationError as exc:
        e = pydantic_to_input_error(exc)
        raise InputError(field if e.field == "(top level)" else f"{field}.{e.field}", e.reason) from None
    out = {}
    for k in table:
        v = getattr(m, k)
        out[k] = [list(x) if isinstance(x, tuple) else x for x in v] if isinstance(v, list) else (
            list(v) if isinstance(v, tuple) else v)
    return out


def check_family_table(name: str, table: Any) -> dict[str, Any]:
    """Validate a ``[primitives.<name>]`` table of a shipped family (others pass unchanged)."""
    model = FAMILY_PARAMS.get(name)
    if model is None:
        return dict(table)
    return check_table(model, table, f"primitives.{name}")
