"""``sensorless schema --plan``: the plan file's JSON Schema, consistent with docs/plan-schema.md and with
the documents the planner writes."""
from __future__ import annotations

import json
import math
import re
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import shapely

from planner.cli import main
from planner.plan_schema import plan_json_schema

DOC = Path(__file__).resolve().parents[2] / "docs" / "plan-schema.md"


@cache
def fence_plan() -> dict:
    """One fence push of a triangle, through the primitive contract (no search)."""
    from planner.result import Plan, PlanStep
    from primitives.arcs import ArcSet
    from primitives.contract import Belief
    from primitives.fence.push import FencePush

    tri = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.2, 1.0)])
    tri = tri - tri.mean(axis=0)
    b0 = Belief.make(tri, shapely.box(0, 0, 1, 0.5), ArcSet.from_arcs([(0.2, 0.5)]), mu_c=0.2)
    prim = FencePush(direction=0.3, angle=math.pi / 2)
    out = prim.apply(b0)
    assert out.success, out.message
    step = PlanStep(object=0, family=prim.family, params=prim.params(), pusher_path=out.pusher_path,
                    transit=None, transit_length=0.0, cost=1.0, belief=out.belief, bounds=out.bounds,
                    message=out.message, travel=out.cost, detail=dict(out.detail))
    plan = Plan(success=True, status="success", message="", steps=[step], cost=1.0,
                travel=out.cost, initial=(b0,), final=(out.belief,))
    return json.loads(plan.to_json())


def _doc_keys(section: str) -> set:
    """The backticked keys in the first column of a table under ``section`` of docs/plan-schema.md."""
    text = DOC.read_text(encoding="utf-8")
    body = text.split(section, 1)[1].split("\n#", 1)[0]
    keys = set()
    for line in body.splitlines():
        m = re.match(r"\|\s*(`[^|]*`)\s*\|", line)
        if m:
            keys |= set(re.findall(r"`([a-z_]+)`", m.group(1)))
    return keys


def test_schema_plan_prints_the_plan_schema(capsys):
    assert main(["schema", "--plan"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == plan_json_schema()
    assert printed["properties"]["schema"]["const"] == "sensorless-plan"
    for word in ("radians", "counter-clockwise", "world frame", "CM + R(theta) p", "WKT"):
        assert word in printed["description"]
    assert main(["schema"]) == 0          # the scenario schema stays the default
    assert json.loads(capsys.readouterr().out)["title"] == "sensorless scenario"


@pytest.mark.parametrize("section, path", [
    ("## Top level", ()),
    ("## A step", ("steps", "items")),
    ("## The fence record", ("steps", "items", "fence")),
])
def test_every_documented_key_is_in_the_schema(section, path):
    node = plan_json_schema()
    for p in path:
        node = node["properties"][p] if p != "items" else node["items"]
    keys = _doc_keys(section)
    assert len(keys) >= 8, keys            # the table was found
    assert keys <= set(node["properties"]), keys - set(node["properties"])


def test_a_written_plan_validates_and_a_damaged_one_does_not():
    jsonschema = pytest.importorskip("jsonschema")
    schema, doc = plan_json_schema(), fence_plan()
    jsonschema.validate(doc, schema)
    assert doc["steps"][0]["fence"]["frame"] == "world"
    broken = json.loads(json.dumps(doc))
    del broken["steps"][0]["fence"]["length"]
    with pytest.raises(jsonschema.ValidationError, match="length"):
        jsonschema.validate(broken, schema)
    broken = json.loads(json.dumps(doc))
    broken["steps"][0]["belief"]["orientations"] = [[0.1]]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(broken, schema)
