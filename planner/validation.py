"""One :class:`~primitives.errors.InputError` from a pydantic ``ValidationError`` (scenario files and family tables).

Examples
--------
>>> from pydantic import BaseModel, ValidationError
>>> class M(BaseModel):
...     x: int
>>> try:
...     M.model_validate({"x": "seven"})
... except ValidationError as exc:
...     print(pydantic_to_input_error(exc, "f.toml"))
f.toml: x: Input should be a valid integer, unable to parse string as an integer (got 'seven')
"""
from __future__ import annotations

import math

from pydantic import ValidationError

from primitives.errors import InputError

__all__ = ["pydantic_to_input_error"]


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
    ctx = err.get("ctx") or {}
    if t == "too_short" and ctx.get("min_length") == 1:
        return "must not be empty"
    if t in ("too_short", "too_long"):
        n = ctx.get("actual_length")
        lim = ctx.get("min_length") if t == "too_short" else ctx.get("max_length")
        return f"has {n} item(s); {'at least' if t == 'too_short' else 'the limit is'} {lim}"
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
            "greater_than_equal": 1, "too_long": 1, "too_short": 1, "missing": 3,
            # the wrong kind of value for one alternative of a union: the other alternative's error is better
            "model_type": 5, "dict_type": 5, "list_type": 5, "tuple_type": 5, "model_attributes_type": 5}

    def key(e):
        loc = _loc(e["loc"])
        depth = 0 if loc == "(top level)" else loc.count(".") + loc.count("[") + 1
        return (-depth, rank.get(e.get("type"), 2))

    e = min(exc.errors(), key=key)
    return InputError(_loc(e["loc"]), _reason(e), source)
