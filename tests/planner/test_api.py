"""The plan-query API: load_scenario -> PlanQuery -> plan -> Plan, JSON round trip, determinism."""
from __future__ import annotations

import json
import math
import textwrap
from dataclasses import dataclass, replace
from typing import ClassVar

import pytest
from shapely.geometry import LineString, Point
from test_search import from_idx, make_family, random_maps, to_idx

from planner.api import Plan, load_scenario, plan
from planner.families import FAMILIES, FamilySpec, register_family
from planner.io import atomic_write
from planner.serialize import SCHEMA, VERSION, plan_from_json
from primitives import Bound, ErrorDirection, Guarantee, InputError, Outcome, Status


# ------------------------------------------------------------------ fake families
@dataclass(frozen=True)
class Toward:
    """Toy disk family (not mechanics): the pusher strokes from ``start`` along +x by 2 and
    moves the position region halfway towards the stroke's end, halving it."""

    start: tuple
    family: ClassVar[str] = "toward"

    def apply(self, b):
        x, y = self.start
        end = (x + 2.0, y)
        c = b.positions.centroid
        r = math.sqrt(max(b.positions.area, 1e-12) / math.pi)
        nb = b.with_(positions=Point((c.x + end[0]) / 2, (c.y + end[1]) / 2).buffer(r / 2))
        path = LineString([self.start, end])
        return Outcome(Status.OK, "toy", nb, path, 2.0,
                       {"shrink": Bound(0.5, Guarantee.EXACT_NUMERIC, True, 1e-12, ErrorDirection.CONSERVATIVE, "toy"),
                        "paper": Bound(0.45, Guarantee.APPROXIMATION, False, note="eq. 0")},
                       swept_region=b.occupancy().union(nb.occupancy()), pusher_swept=path)

    def params(self):
        return {"start": list(self.start)}

    @classmethod
    def candidates(cls, belief, starts=((0.0, 0.0),)):
        return [cls(tuple(s)) for s in starts]


MAPS = random_maps(11)
FakeMap = make_family(MAPS)
# rotations of the 12 sampled orientations never shrink a set: no plan can exist
PermMap = make_family(tuple(tuple((i + k) % 12 for i in range(12)) for k in (1, 5)), name="perm_map")


@pytest.fixture(autouse=True)
def _families():
    saved = dict(FAMILIES)
    register_family(FamilySpec("fake_map", FakeMap))
    register_family(FamilySpec("perm_map", PermMap))
    register_family(FamilySpec("toward", Toward, point_params=frozenset({"starts"})))
    yield
    FAMILIES.clear()
    FAMILIES.update(saved)


ORIENT = """
schema_version = 1
name = "fake orienting"
mu_c = 0.0
seed = 4
[part]
polygon = [[0, 0], [3, 0], [3, 1], [0, 1.5]]
[initial]
positions = { point = [0, 0] }
orientations = "any"
[goal]
orientations = [[0, 0]]
[primitives.fake_map]
ks = [0, 1, 2, 3, 4, 5]
"""

DISK = """
schema_version = 1
name = "toy disk"
mu_c = [0.1, 0.2]
[part]
radius = 0.2
[[initial]]
positions = { circle = { center = [0, 0], radius = 1.0 } }
[[initial]]
positions = { circle = { center = [0, -4], radius = 0.5 } }
[goal]
positions = { box = [0.5, -3.0, 2.5, 3.0] }
[workspace]
bounds = [-6, -6, 6, 6]
obstacles = [[[4, -6], [6, -6], [6, -5], [4, -5]]]
[pusher]
radius = 0.05
start = [-3, 2]
[primitives.toward]
starts = [[-0.5, 2.0], [-0.5, -2.0]]
[search]
objective = "travel"
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def full_start(q):
    # the fake map acts on 12 sampled orientations: start from all of them
    return replace(q, objects=(q.objects[0].with_(orientations=from_idx(range(12))),))


def test_plan_orienting_and_json_round_trip(tmp_path):
    q = full_start(load_scenario(write(tmp_path, ORIENT)))
    p = plan(q)
    assert p.success and p.status == "success" and p.cost == len(p.steps) >= 1
    assert to_idx(p.final[0].orientations) == {0}
    assert p.stats["expanded"] >= 1 and "discarded" in p.stats
    j = p.to_json()
    d = json.loads(j)
    assert d["schema"] == SCHEMA and d["version"] == VERSION
    p2 = Plan.from_json(j)
    assert p2.to_json() == j                        # round trip is exact
    assert [s.params for s in p2.steps] == [s.params for s in p.steps]
    assert p2.steps[0].bounds["d"] == p.steps[0].bounds["d"]
    assert p2.final[0].orientations == p.final[0].orientations
    assert "step 1: fake_map" in p.summary()


def test_plan_is_deterministic(tmp_path):
    q = load_scenario(write(tmp_path, DISK))
    a = plan(q).to_json()
    b = plan(q).to_json()
    da, db = json.loads(a), json.loads(b)
    for d in (da, db):  # wall-clock times differ
        d["stats"].pop("time")
        for po in d["stats"]["per_object"]:
            po.pop("time")
    assert da == db
    # the seed override is recorded
    assert json.loads(plan(q, seed=9).to_json())["seed"] == 9


def test_several_objects_planned_in_sequence_without_disturbing_each_other(tmp_path):
    q = load_scenario(write(tmp_path, DISK))
    p = plan(q)
    assert p.success, p.message
    objs = [s.object for s in p.steps]
    assert objs == sorted(objs) and set(objs) == {0, 1}
    # every step's swept part region and pusher avoid the other object's occupancy at that time
    current = list(p.initial)
    for s in p.steps:
        for j, other in enumerate(current):
            if j != s.object:
                assert not s.pusher_path.buffer(q.settings.pusher_radius).intersects(other.occupancy().buffer(-1e-9))
        current[s.object] = s.belief
    for b in p.final:
        assert b.contained_in(q.goal.positions)
    # travel objective: cost = primitive travel + transits
    assert p.cost == pytest.approx(sum(s.travel + s.transit_length for s in p.steps))
    assert p.travel == pytest.approx(p.cost)
    assert p.steps[0].transit is not None  # from the given pusher start


def test_no_plan_carries_reason_and_best_belief(tmp_path):
    text = ORIENT.replace("[primitives.fake_map]\nks = [0, 1, 2, 3, 4, 5]", "[primitives.perm_map]\nks = [0, 1]")
    q = load_scenario(write(tmp_path, text))
    q = replace(q, objects=(q.objects[0].with_(orientations=from_idx([0, 3, 7])),))
    p = plan(q)
    assert not p.success and p.status == "no_plan"
    assert "no plan exists" in p.message and math.isinf(p.cost) and p.steps == []
    assert to_idx(p.final[0].orientations) and len(to_idx(p.final[0].orientations)) == 3
    assert p.best_measure
    j = p.to_json()
    assert Plan.from_json(j).to_json() == j
    assert "best belief reached" in p.summary()


def test_unknown_family_parameter_is_input_error(tmp_path):
    with pytest.raises(InputError) as ei:
        load_scenario(write(tmp_path, ORIENT.replace("ks = [0, 1, 2, 3, 4, 5]", "kz = [0]")))
    assert ei.value.field == "primitives.fake_map.kz"


def test_search_graph_export(tmp_path):
    import networkx as nx

    q = full_start(load_scenario(write(tmp_path, ORIENT)))
    p = plan(q)
    p.export_search_graph(tmp_path / "g.graphml")
    g = nx.read_graphml(tmp_path / "g.graphml")
    assert g.number_of_nodes() == p.search_graph.number_of_nodes() >= len(p.steps) + 1
    p.export_search_graph(tmp_path / "g.json")
    assert json.loads((tmp_path / "g.json").read_text())["nodes"]
    pg = p.plan_graph()
    assert nx.is_path(pg, list(range(len(p.steps) + 1)))


def test_plan_json_rejects_other_documents():
    with pytest.raises(InputError, match="not a sensorless-plan"):
        plan_from_json(json.dumps({"schema": "other"}))
    with pytest.raises(InputError, match="version"):
        plan_from_json(json.dumps({"schema": SCHEMA, "version": 99}))
    with pytest.raises(InputError, match="not JSON"):
        plan_from_json("{")


def test_atomic_write_keeps_old_file_on_error(tmp_path):
    f = tmp_path / "out.json"
    atomic_write(f, "old")

    class Boom(str):
        pass

    with pytest.raises(TypeError):
        atomic_write(f, 12345)  # not str/bytes: the write fails
    assert f.read_text() == "old"
    assert [x.name for x in tmp_path.iterdir()] == ["out.json"]  # no temp file left behind
    atomic_write(f, "new")
    assert f.read_text() == "new"


@pytest.mark.slow
def test_plot_plan_writes_png_and_svg(tmp_path):
    from planner.plots.plan import plot_plan

    q = load_scenario(write(tmp_path, DISK))
    p = plan(q)
    for suffix in ("png", "svg"):
        out = plot_plan(p, tmp_path / f"p.{suffix}")
        assert out.stat().st_size > 1000
    head = (tmp_path / "p.png").read_bytes()[:8]
    assert head == b"\x89PNG\r\n\x1a\n"
