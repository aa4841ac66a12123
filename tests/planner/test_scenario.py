"""Scenario files: schema validation, geometry checks, and errors naming file + field + reason."""
from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import pytest
import shapely

from planner.query import detect_symmetry, load_scenario
from planner.scenario import json_schema, read_scenario
from primitives import InputError

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

BASE = """
schema_version = 1
name = "t"
mu_c = 0.1
[part]
polygon = [[0, 0], [2, 0], [2, 1], [0, 1]]
[initial]
positions = { circle = { center = [0, 0], radius = 1.0 } }
orientations = "any"
[goal]
point = [3, 0]
tolerance = 0.5
[workspace]
bounds = [-5, -5, 5, 5]
obstacles = [[[4, 4], [5, 4], [5, 5], [4, 5]]]
[primitives.push_aside]
"""


def write(tmp_path, text, name="s.toml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def err(tmp_path, text) -> InputError:
    p = write(tmp_path, text)
    with pytest.raises(InputError) as ei:
        load_scenario(p)
    e = ei.value
    assert e.source == str(p), "the error must name the file"
    assert str(p) in str(e)
    return e


def test_base_loads(tmp_path):
    q = load_scenario(write(tmp_path, BASE))
    b = q.objects[0]
    # CM at the area centroid (1, 0.5): the part frame is shifted so the CM is the origin
    assert b.shape.bounds == pytest.approx((-1.0, -0.5, 1.0, 0.5))
    assert b.symmetry == 2
    assert b.mu_c == (0.0, 0.1)
    assert b.orientations.is_full
    # the initial circle is circumscribed (contains the true disk), the goal circle inscribed
    assert b.positions.covers(shapely.Point(0, 0).buffer(1.0, quad_segs=256))
    assert shapely.Point(3, 0).buffer(0.5, quad_segs=256).covers(q.goal.positions)


@pytest.mark.parametrize("patch, field, reason", [
    (("[part]", "[part]\ncolour = 'red'"), "part.colour", "unknown key"),
    (("name = \"t\"", "name = \"t\"\nfoo = 1"), "foo", "unknown key"),
    (("mu_c = 0.1", "mu_c = 'high'"), "mu_c", ""),
    (("mu_c = 0.1", "mu_c = -0.1"), "mu_c", "non-negative"),
    (("mu_c = 0.1", "mu_c = nan"), "mu_c", "finite"),
    (("mu_c = 0.1", "mu_c = [0.3, 0.1]"), "mu_c", "reversed"),
    (("polygon = [[0, 0], [2, 0], [2, 1], [0, 1]]", "polygon = [[0, 0], [1, 1], [1, 0], [0, 1]]"),
     "part.polygon", "not simple"),
    (("polygon = [[0, 0], [2, 0], [2, 1], [0, 1]]", "polygon = [[0, 0], [2, 0], [2, 1], [0, 1]]\ncm = [5, 5]"),
     "part.cm", "outside the part"),
    (("polygon = [[0, 0], [2, 0], [2, 1], [0, 1]]", "polygon = [[0, 0], [2, 0], [2, nan], [0, 1]]"),
     "part.polygon[2][1]", "finite"),
    (("radius = 1.0 }", "radius = 9.0 }"), "initial.positions", "outside the workspace"),
    (("point = [3, 0]", "point = [4.5, 4.5]"), "goal.point", "obstacle"),
    (("tolerance = 0.5", "tolerance = -0.5"), "goal.tolerance", "greater than 0"),
    (("[primitives.push_aside]", "[primitives.teleport]"), "primitives", "unknown primitive family"),
    (("schema_version = 1", "schema_version = 7"), "schema_version", "unsupported"),
    (("orientations = \"any\"", "orientations = [[10, 5]]"), "initial.orientations[0]", "precedes"),
    (("bounds = [-5, -5, 5, 5]", "bounds = [5, -5, -5, 5]"), "workspace.bounds", "xmin < xmax"),
    (("[workspace]", "[workspace]\nbelt = { width = 'wide' }"), "workspace.belt.width", ""),
])
def test_errors_name_file_field_and_reason(tmp_path, patch, field, reason):
    old, new = patch
    assert old in BASE
    e = err(tmp_path, BASE.replace(old, new, 1))
    assert e.field == field, str(e)
    assert reason.lower() in e.reason.lower(), str(e)


def test_wrong_type_and_missing(tmp_path):
    e = err(tmp_path, BASE.replace("[initial]\n", "[initial]\nextra = 1\n"))
    assert e.field == "initial.extra"
    e = err(tmp_path, BASE.replace("schema_version = 1\n", ""))
    assert e.field == "schema_version" and "missing" in e.reason
    e = err(tmp_path, BASE.replace("[part]\npolygon = [[0, 0], [2, 0], [2, 1], [0, 1]]", "[part]\nradius = 'big'"))
    assert e.field == "part.radius"
    e = err(tmp_path, "schema_version = 1\nmu_c = [0.1\n")
    assert e.field == "(file)" and "TOML" in e.reason


def test_missing_file_is_input_error(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_scenario(tmp_path / "nope.toml")


def test_family_parameter_names_are_checked(tmp_path):
    e = err(tmp_path, BASE.replace("[primitives.push_aside]", "[primitives.push_aside]\nwarp_speed = 3"))
    assert e.field == "primitives.push_aside.warp_speed" or e.field.startswith("primitives.push_aside")


def test_degrees_in_files_radians_inside(tmp_path):
    q = load_scenario(write(tmp_path, BASE.replace('orientations = "any"', "orientations = [[10, 20]]")
                            + "directions = [0, 90]\n"))
    (s, m), = q.objects[0].orientations.arcs
    assert s == pytest.approx(math.radians(10)) and m == pytest.approx(math.radians(10))
    kw = {f.name: f.kwargs for f in q.families}["push_aside"]
    assert kw["directions"] == pytest.approx([0.0, math.pi / 2])


def test_several_objects_and_outside_goal(tmp_path):
    text = """
    schema_version = 1
    mu_c = 0.2
    [part]
    radius = 0.5
    [[initial]]
    positions = { box = [-1, -1, 1, 1] }
    [[initial]]
    positions = { circle = { center = [3, 0], radius = 0.5 } }
    [goal]
    outside = [[[-10, -0.5], [10, -0.5], [10, 0.5], [-10, 0.5]]]
    [workspace]
    bounds = [-10, -10, 10, 10]
    [primitives.push_aside]
    """
    q = load_scenario(write(tmp_path, text))
    assert len(q.objects) == 2
    # the CM must stay a radius (0.5) away from the lane: y = 0.9 is fine, y = 0.9 - 0.5 is not
    assert q.goal.positions.covers(shapely.Point(0, 1.01))
    assert not q.goal.positions.covers(shapely.Point(0, 0.99))


def test_symmetry_detection():
    from shapely.geometry import Polygon

    assert detect_symmetry(shapely.box(-1, -1, 1, 1)) == 4
    assert detect_symmetry(shapely.box(-2, -1, 2, 1)) == 2
    tri = Polygon([(math.cos(t), math.sin(t)) for t in (0, 2 * math.pi / 3, 4 * math.pi / 3)])
    assert detect_symmetry(tri) == 3
    assert detect_symmetry(Polygon([(0, 0), (3, 0), (0, 1)]).__class__(
        [(x - 1, y - 1 / 3) for x, y in [(0, 0), (3, 0), (0, 1)]])) == 1


def test_json_schema_is_json_and_forbids_extra():
    s = json_schema()
    json.dumps(s)
    assert s["additionalProperties"] is False
    assert "part" in s["properties"] and "primitives" in s["properties"]


def test_shipped_scenarios_validate():
    import importlib.util

    files = sorted(SCENARIOS.glob("*.toml"))
    assert files, "no scenarios shipped"
    cad = importlib.util.find_spec("ezdxf") is not None
    for f in files:
        sc = read_scenario(f)     # schema level
        if sc.part.outline is not None and not cad:
            continue              # an outline file needs the 'cad' extra (tests/planner/test_cad.py)
        load_scenario(f)          # geometry level
